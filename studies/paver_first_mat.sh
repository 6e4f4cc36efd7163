#!/usr/bin/env bash
# Study: the mat the paver lays behind its screed, along the paved length (docs/validation.md, "The paver's first
# mat"). The tests' paver (tests/data/scenes/paver_tiny.toml: 4-6.3 mm stones, a 40 mm lane, the screed's trailing
# edge 15 mm up, 5 m/min) paving 0.1 m instead of 0.01 m, for each seed (about 20 s a run on one thread), into
# runs/paver_first_mat/s<seed>; then studies/paver_first_mat.py writes docs/data/paver_first_mat.csv and
# docs/img/paver_first_mat.png. A run whose summary.json is there is not redone.
#   bash studies/paver_first_mat.sh [SEED ...]      (default: 3 4 5)
set -euo pipefail
cd "$(dirname "$0")/.."
out=runs/paver_first_mat
mkdir -p "$out"
seeds=("$@")
((${#seeds[@]})) || seeds=(3 4 5)
for s in "${seeds[@]}"; do
  d=$out/s$s
  [ -f "$d/summary.json" ] && continue
  rm -rf "$d"
  ./build/pavedem run tests/data/scenes/paver_tiny.toml --out "$d" --set paver.length=0.1 --set simulation.seed="$s" \
    --threads 1 >"$d.log" 2>&1 || echo "$d stopped: see $d.log" >&2
done
/usr/bin/python3 studies/paver_first_mat.py "$out" "${seeds[@]}"
