#!/usr/bin/env bash
# Study: how far one specimen's sensor trends and top-or-bottom compaction carry over to replicate specimens
# (docs/validation.md, "Sensors and replicate specimens"). One realisation of a specimen is chaotic (a
# round-off change in the engine moves each sensor's relative rotation by tens of percent), so the trends are judged
# over specimens drawn with other seeds, as a lab judges them over replicate specimens. Runs the built-in default
# and studies/scenes/depth_sensors.toml (four 12 mm sensors at depths 0.15-0.85), 20 gyrations each, for every
# specimen seed given (default 2025 1 2 3 4; 2025 is the main job's), two runs at a time on one thread each, into
# runs/replicates/{default,depth}_s<seed>; then studies/replicate_specimens.py summarises them (docs/data/
# gyratory_ensemble.csv, docs/img/gyratory_ensemble.png and gyratory_depth.png). About 6 minutes a run, 30 minutes
# on 2 cores. A run whose summary.json is there is not redone; a specimen that stops (e.g. at the overlap limit) is
# left out of the summary, and its log says why.
#   bash studies/replicate_specimens.sh [SEED ...]
set -euo pipefail
cd "$(dirname "$0")/.."
source studies/lib/specimen_runs.sh
specimen_runs runs/replicates 2025 1 2 3 4 -- "$@"
for s in "${seeds[@]}"; do
  for k in default depth; do [ -f "$out/${k}_s$s/summary.json" ] || jobs+=("$k|$s"); done
done
run() {  # kind|seed
  IFS='|' read -r k s <<<"$1"
  local scene=()
  [ "$k" = depth ] && scene=(studies/scenes/depth_sensors.toml)
  pavedem_run "$out/${k}_s$s" ${scene[@]+"${scene[@]}"} --set simulation.seed="$s" --set gyratory.gyrations=20
}
two_at_a_time run ${jobs[@]+"${jobs[@]}"}
/usr/bin/python3 studies/replicate_specimens.py "$out"
