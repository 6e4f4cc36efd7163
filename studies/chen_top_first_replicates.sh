#!/usr/bin/env bash
# Study: over replicate specimens of Chen, Huang and Shu's five gradations, does the top compact before the bottom
# over gyrations 0-20 (their Fig. 6)? (docs/validation.md, "The gradations of Chen, Huang and Shu".) Each gradation as
# in the full-length set of studies/chen_gradations.sh (density scaling 16, stone 1e9 Pa, plates following the
# mould), 20 gyrations, with the specimen drawn from each SEED (default 1 2), two runs at a time on one thread each,
# into ${OUT}<gradation>_s<seed>/ (OUT defaults to runs/chen_replicates_). A run whose summary.json is there is not
# redone. Then, computed here from layers.csv, the packing the lower and the upper half of the layers gained over
# gyrations 0-20, per specimen, with the full-length runs of the examples' own seed (2004) from FULL (default
# runs/chen_gradations_S16_E1e9_) when they are there; written to CSV (default
# docs/data/chen_top_first_replicates_S16.csv). About 4 minutes a specimen on one thread, 30 minutes on 2 cores.
#   bash studies/chen_top_first_replicates.sh [SEED ...]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-runs/chen_replicates_}
FULL=${FULL:-runs/chen_gradations_S16_E1e9_}
CSV=${CSV:-docs/data/chen_top_first_replicates_S16.csv}
seeds=("$@")
((${#seeds[@]})) || seeds=(1 2)
grads=(upper mid lower sma superpave)
jobs=()
for s in "${seeds[@]}"; do
  for g in "${grads[@]}"; do
    [ -f "${OUT}${g}_s$s/summary.json" ] || jobs+=("$g|$s")
  done
done
run() {  # gradation|seed
  IFS='|' read -r g s <<<"$1"
  local d=${OUT}${g}_s$s
  ./build/pavedem run "examples/chen_huang_shu_$g.toml" --out "$d" --threads 1 --set simulation.seed="$s" \
    --set gyratory.gyrations=20 --set simulation.density_scaling=16 --set 'material[0].youngs_modulus=1e9' \
    >"$d.log" 2>&1 || echo "$d stopped: see $d.log" >&2
}
source studies/lib/two_at_a_time.sh
two_at_a_time run ${jobs[@]+"${jobs[@]}"}
PYTHONPATH=studies /usr/bin/python3 - "$OUT" "$FULL" "$CSV" "${seeds[@]}" <<'PY'
import os, sys
from lib.run_outputs import half_gains
out, full, csv, seeds = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
rows = ["gradation,seed,lower_gain_0_20,upper_gain_0_20,top_first"]
print(f"{'gradation':10} {'seed':>5}  lower / upper half gained, N 0-20")
total = top = 0
for g in ("upper", "mid", "lower", "sma", "superpave"):
    runs = [(2004, f"{full}{g}")] + [(int(s), f"{out}{g}_s{s}") for s in seeds]
    n = t = 0
    for seed, run in runs:
        if not os.path.exists(f"{run}/layers.csv"):
            continue
        gain = half_gains(run, 0, 20)
        if gain is None:
            print(f"{g:10} {seed:5}  (no layers at gyrations 0 and 20: stopped early?)")
            continue
        lo, up = gain
        n += 1
        t += up > lo
        print(f"{g:10} {seed:5}  {lo:.4f} / {up:.4f}  {'top first' if up > lo else 'bottom first'}")
        rows.append(f"{g},{seed},{lo:.6f},{up:.6f},{int(up > lo)}")
    print(f"{g:10} top first in {t} of {n}")
    total += n
    top += t
print(f"all gradations: top first in {top} of {total} specimens")
with open(csv, "w") as f:
    f.write("\n".join(rows) + "\n")
PY
