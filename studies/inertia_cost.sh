#!/usr/bin/env bash
# Study: what density scaling and the gyration speed-up cost in compaction, through the specimen's inertial number
# (docs/validation.md, "Density scaling and the speed-up: the inertial number"). The built-in default, 20 gyrations,
# for each specimen seed (default 2025 1 2 3 4) at simulation.density_scaling = 1, 4, 16 and 64 (S1, S4, S16, S64),
# and at scaling 1 with the gyration speed-up raised from 8 to 32 (U32: the same inertial number as S16 at speed-up
# 8, for the same number of steps per gyration), two runs at a time on one thread each, into runs/inertia_cost/.
# VARIANTS="U1" (not in the default set) runs the lab's pace instead: scaling 1 at speed-up 1, 10 gyrations (each
# gyration 8 times the steps of the default's; about 22 minutes a specimen on one thread).
# A run whose summary.json is already there is not redone. Then studies/inertia_cost.py compares them
# (docs/data/density_scaling.csv, docs/img/density_scaling.png). About 40 minutes on 2 cores (the unscaled runs are
# most of it).
#   [VARIANTS="S1 S4 S16 S64 U32"] bash studies/inertia_cost.sh [SEED ...]
set -euo pipefail
cd "$(dirname "$0")/.."
source studies/lib/specimen_runs.sh
specimen_runs runs/inertia_cost 2025 1 2 3 4 -- "$@"
for s in "${seeds[@]}"; do
  for v in ${VARIANTS:-S1 S4 S16 S64 U32}; do
    case $v in
      S*) set_=(--set "simulation.density_scaling=${v#S}" --set gyratory.gyrations=20) ;;
      U1) set_=(--set "gyratory.speed_up=1" --set gyratory.gyrations=10) ;;
      U*) set_=(--set "gyratory.speed_up=${v#U}" --set gyratory.gyrations=20) ;;
    esac
    d=$out/${v}_s$s
    [ -f "$d/summary.json" ] && continue
    jobs+=("$d|${set_[*]}|$s")
  done
done
run() {  # dir|sets|seed
  IFS='|' read -r d sets s <<<"$1"
  # shellcheck disable=SC2086
  pavedem_run "$d" $sets --set simulation.seed="$s"
}
two_at_a_time run ${jobs[@]+"${jobs[@]}"}
/usr/bin/python3 studies/inertia_cost.py "$out"
