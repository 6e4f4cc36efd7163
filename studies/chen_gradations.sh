#!/usr/bin/env bash
# Study: how Chen, Huang and Shu's five gradations pack (their Table 2: coarse packing and estimated air voids) and
# whether their top compacts before their bottom (their Fig. 6) (docs/validation.md, "The gradations of Chen, Huang
# and Shu"). Runs examples/chen_huang_shu_{upper,mid,lower,sma,superpave}.toml into ${OUT}<gradation>/ (OUT defaults to
# runs/chen_gradations_) and prints, from each run's summary.json, the coarse packing and estimated air voids at its
# last gyration beside Table 2, and, computed here from layers.csv, the packing the lower and the upper half of the
# layers gained from gyration 0 to 20 and from 20 to the last. Extra arguments go to every run. The runs behind
# docs/validation.md (one thread each; 3 gyrations: 5-15 minutes a gradation, 100 gyrations at density scaling 16:
# 12-31 minutes):
#   OUT=runs/chen_gradations_n3_ CSV=docs/data/chen_gradations_n3.csv bash studies/chen_gradations.sh --threads 1 \
#     --set gyratory.gyrations=3
#   OUT=runs/chen_gradations_S16_E1e9_ CSV=docs/data/chen_gradations_full_S16.csv bash studies/chen_gradations.sh \
#     --threads 1 --set simulation.density_scaling=16 --set 'material[0].youngs_modulus=1e9'
# A run whose summary.json is there is not redone; with SKIP_RUNS=1 only the table is printed, from runs already
# there; with CSV=FILE it is also written there.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-runs/chen_gradations_}
if [ -z "${SKIP_RUNS:-}" ]; then
  for g in upper mid lower sma superpave; do
    [ -f "${OUT}$g/summary.json" ] || ./build/pavedem run "examples/chen_huang_shu_$g.toml" --out "${OUT}$g" "$@"
  done
fi
PYTHONPATH=studies /usr/bin/python3 - "$OUT" "${CSV:-}" <<'PY'
import os, sys
from lib.run_outputs import half_gains, packing_by_gyration, summary
out, csv = sys.argv[1], sys.argv[2]
lines = ["gradation,coarse_packing_percent,table2_coarse_percent,air_voids_percent,lower_gain_0_20,upper_gain_0_20,"
         "lower_gain_20_last,upper_gain_20_last"]
table2 = {"upper": 69.03, "mid": 69.77, "lower": 69.38, "sma": 67.13, "superpave": 64.23}
print(f"{'gradation':10} {'coarse %':>9} {'Table 2':>8} {'air voids %':>12}   lower / upper half gained, N 0-20 and 20-last")
for g in table2:
    run = f"{out}{g}"
    if not os.path.exists(f"{run}/summary.json"):
        print(f"{g:10} (no run)")
        continue
    s = summary(run)["gyratory"]
    last = max(packing_by_gyration(run))
    g4, gains = [float("nan")] * 4, ""
    if last > 20 and half_gains(run, 0, 20):
        g4 = list(half_gains(run, 0, 20) + half_gains(run, 20, last))
        gains = f"   {g4[0]:.4f} / {g4[1]:.4f}, {g4[2]:.4f} / {g4[3]:.4f}"
    print(f"{g:10} {s['coarse_packing_percent_final']:9.2f} {table2[g]:8.2f} {s['air_voids_percent_final']:12.2f}{gains}")
    lines.append(f"{g},{s['coarse_packing_percent_final']:.4f},{table2[g]},{s['air_voids_percent_final']:.4f}," +
                 ",".join(f"{x:.6f}" for x in g4))
if csv:
    with open(csv, "w") as f:
        f.write("\n".join(lines) + "\n")
PY
