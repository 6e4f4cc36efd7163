#!/usr/bin/env bash
# Study: `pavedem calibrate compaction` on the built-in default's own specimen, a twin experiment
# (docs/validation.md, "A twin on the default's specimen"). The "lab" curve is the mean %Gmm at gyrations 0-8 of the
# default at its own stone modulus (2e8 Pa) and stone-stone friction (0.5), over random seeds 101 and 102; the
# calibration (replicates with seeds 1 and 2) searches E in [1e8, 4e8] Pa and the friction in [0.2, 0.8]: a
# sensitivity study of 5 candidates, then 8 of Optuna's TPE, 26 runs of 8 gyrations. The scene is the default with 8
# gyrations and no snapshots (runs/default_twin/scene.toml). About 1.5 minutes a run on one core: 25 minutes on 2
# cores. Started again, it keeps what it has done (the lab runs and every evaluation).
#   bash studies/default_twin.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out=runs/default_twin
mkdir -p "$out"
/usr/bin/python3 - examples/default.toml "$out/scene.toml" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
for pattern, new in ((r"^gyrations = 16$", "gyrations = 8"), (r"^layers_at = .*$", "layers_at = [0]"),
                     (r"^vtk_at = .*$", "vtk_at = []")):
    text, n = re.subn(pattern, new, text, count=1, flags=re.M)
    assert n == 1, pattern
open(sys.argv[2], "w").write(f"# {sys.argv[1]} to 8 gyrations, no snapshots (studies/default_twin.sh)\n" + text)
PY
lab_run() {  # seed
  local d=$out/lab-s$1
  [ -f "$d/summary.json" ] && return
  ./build/pavedem run "$out/scene.toml" --out "$d" --overwrite --threads 1 --set simulation.seed="$1" >"$d.log" 2>&1
}
lab_run 101 & lab_run 102 & wait
/usr/bin/python3 - "$out" <<'PY'
import csv, os, sys
out = sys.argv[1]
curves = []
for s in (101, 102):
    with open(os.path.join(out, f"lab-s{s}", "gyrations.csv"), newline="") as f:
        curves.append({int(r["gyration"]): float(r["gmm_percent"]) for r in csv.DictReader(f)})
with open(os.path.join(out, "lab.csv"), "w") as f:
    f.write("# twin lab curve: the built-in default at its own values, mean of random seeds 101 and 102\n")
    f.write("gyration,gmm_percent\n")
    for g in range(9):
        f.write(f"{g},{sum(c[g] for c in curves) / len(curves)!r}\n")
PY
./build/pavedem calibrate compaction --lab "$out/lab.csv" --scene "$out/scene.toml" \
  --param 'material[0].youngs_modulus=1e8:4e8' --param 'interaction[0].friction=0.2:0.8' \
  --replicates 2 --budget 8 --workers 2 --out "$out/calibration"
