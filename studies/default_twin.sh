#!/usr/bin/env bash
# Study: `pavedem calibrate compaction` on the built-in default's specimen, a twin experiment (docs/validation.md,
# "A twin on the default's specimen"). The "lab" curve is the mean %Gmm at gyrations 0-8 of the scene at its own
# values over random seeds 101 and 102; the calibration (replicates with seeds 1 and 2) searches two keys in a box
# around them: a sensitivity study of 5 candidates, then 8 of Optuna's TPE, 26 runs of 8 gyrations. Started again,
# it keeps what it has done (the lab runs and every evaluation). TWIN picks the scene:
#   TWIN=default    the default (runs/default_twin/): the stone's modulus, E in [1e8, 4e8] Pa (its own 2e8), and the
#                   stone-stone friction in [0.2, 0.8] (its own 0.5). About 1.5 minutes a run on one core.
#   TWIN=lab_level  the lab-level scene of studies/lab_level.sh (runs/lab_level_twin/: 0.6 kg, mastic balls 50 % of
#                   the particle volume, the coarse estimate, speed-up 16): the mastic share in [40, 60] % and the
#                   stone-stone friction in [0.2, 0.8] (its own 50 and 0.5). About 1.5 minutes a run on one core.
# WORKERS (default 2): the local cluster's workers.
#   TWIN=default bash studies/default_twin.sh
set -euo pipefail
cd "$(dirname "$0")/.."
case ${TWIN:=default} in
  default) out=runs/default_twin src=examples/default.toml
    params=(--param 'material[0].youngs_modulus=1e8:4e8' --param 'interaction[0].friction=0.2:0.8') ;;
  lab_level) out=runs/lab_level_twin src=$out/hertz.toml
    mkdir -p "$out"
    /usr/bin/python3 studies/lib/lab_level_scenes.py examples/default.toml "$out"
    params=(--param 'mix.mastic_volume_percent=40:60' --param 'interaction[0].friction=0.2:0.8') ;;
  *) echo "TWIN must be default or lab_level, not '$TWIN'" >&2; exit 2 ;;
esac
mkdir -p "$out"
/usr/bin/python3 - "$src" "$out/scene.toml" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
for pattern, new in ((r"^gyrations = (16|32)$", "gyrations = 8"), (r"^layers_at = .*$", "layers_at = [0]"),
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
    f.write("# twin lab curve: the scene at its own values, mean of random seeds 101 and 102\n")
    f.write("gyration,gmm_percent\n")
    for g in range(9):
        f.write(f"{g},{sum(c[g] for c in curves) / len(curves)!r}\n")
PY
./build/pavedem calibrate compaction --lab "$out/lab.csv" --scene "$out/scene.toml" "${params[@]}" \
  --replicates 2 --budget 8 --workers "${WORKERS:-2}" --out "$out/calibration"
