#!/usr/bin/env bash
# What sensor fusion costs (issue 8, docs/benchmarks.md "Sensor fusion"): the seed-000 example (examples/seed000_ac.toml,
# 12,418 spheres, two sensors) run for GYR gyrations without fusion, then with [fusion] at 16 Hz of lab time from a
# lab file made of the first run's sensors (pavedem make-lab-file), then (STREAM=1) with the same file replayed at lab
# speed through standard input (scripts/replay_lab_file.py), which shows whether the model keeps up with a live
# sensor. Settling is shortened (gyratory.settle_max) so that the runs are about the gyrations.
#
#   bench/fusion_overhead.sh            GYR=1 THREADS=2 SETTLE_MAX=0.15 STREAM=1 BIN=build/pavedem
#
# Prints a table and writes it to bench/results/<date>_fusion_overhead.md. The overhead is measured two ways: the
# wall time per gyration of the two runs (noisy: other load on the machine changes it), and the wall time the fused
# run spent in the fusion updates themselves (summary.json fusion.wall_seconds), over its wall time per gyration.
set -euo pipefail
ROOT=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
BIN=${BIN:-$ROOT/build/pavedem}
GYR=${GYR:-1}
THREADS=${THREADS:-2}
SETTLE_MAX=${SETTLE_MAX:-0.15}
STREAM=${STREAM:-1}
WORK=$ROOT/bench/work/fusion
PY=/usr/bin/python3
mkdir -p "$WORK" "$ROOT/bench/results"
SCENE=$ROOT/examples/seed000_ac.toml
SET=(--set "gyratory.gyrations=$GYR" "gyratory.settle_max=$SETTLE_MAX" "gyratory.settle_min=0.05"
     "gyratory.vtk_at=[]" "gyratory.layers_at=[0]" "output.progress=false")
say() { echo "[fusion_overhead $(date +%H:%M:%S)] $*" >&2; }

say "plain run: $GYR gyration(s), $THREADS thread(s)"
"$BIN" run "$SCENE" --out "$WORK/plain" --threads "$THREADS" "${SET[@]}" 2>"$WORK/plain.err"
"$BIN" make-lab-file "$WORK/plain" --out "$WORK/lab.csv" --angle-noise 0.1 --omega-noise 1 --seed 1 2>>"$WORK/plain.err"
{ cat "$SCENE"; printf '\n[fusion]\nlab_file = "%s"\nrate = 16\ncutoff = 0.03\n' "$WORK/lab.csv"; } >"$WORK/fused.toml"
say "fused run (lab file, 16 Hz)"
"$BIN" run "$WORK/fused.toml" --out "$WORK/fused" --threads "$THREADS" "${SET[@]}" 2>"$WORK/fused.err"
if [ "$STREAM" = 1 ]; then
  sed '/^lab_file = /d' "$WORK/fused.toml" >"$WORK/stream.toml"
  say "fused run, the lab file replayed at lab speed on standard input"
  rm -rf "$WORK/stream"
  "$PY" "$ROOT/scripts/replay_lab_file.py" "$WORK/lab.csv" --speed 1 --when "$WORK/stream/sensors.csv" |
    "$BIN" run "$WORK/stream.toml" --out "$WORK/stream" --threads "$THREADS" "${SET[@]}" --sensor-stream - \
      2>"$WORK/stream.err"
fi

"$PY" - "$WORK" "$GYR" "$THREADS" "$STREAM" "$(git -C "$ROOT" rev-parse --short HEAD)" \
  "$ROOT/bench/results/$(date +%Y-%m-%d)_fusion_overhead.md" <<'PYEOF'
import json, os, sys
work, gyr, threads, stream, rev, out = sys.argv[1:7]
def s(name):
    return json.load(open(os.path.join(work, name, "summary.json")))
p, f = s("plain"), s("fused")
wp, wf = p["gyratory"]["wall_seconds_per_gyration"], f["gyratory"]["wall_seconds_per_gyration"]
fu = f["fusion"]
lines = [f"# Sensor fusion overhead, {rev}, {p['particles']} spheres (examples/seed000_ac.toml), {gyr} gyration(s), "
         f"{threads} thread(s)", "",
         "| run | wall s per gyration | fusion updates | s in fusion updates | share of the run's time per gyration | stream lag at the end / largest, lab s |",
         "|---|---|---|---|---|---|",
         f"| no fusion | {wp:.2f} | - | - | - | - |",
         f"| fusion, lab file, 16 Hz | {wf:.2f} ({100 * (wf / wp - 1):+.1f} %) | {fu['updates']} | {fu['wall_seconds']:.3f} | "
         f"{100 * fu['wall_seconds'] / (wf * int(gyr)):.2f} % | - |"]
if stream == "1":
    st = s("stream")
    ws = st["gyratory"]["wall_seconds_per_gyration"]
    sf = st["fusion"]
    lines.append(f"| fusion, stream at lab speed | {ws:.2f} ({100 * (ws / wp - 1):+.1f} %) | {sf['updates']} | "
                 f"{sf['wall_seconds']:.3f} (waiting {sf['wall_seconds_waiting']:.3f}) | "
                 f"{100 * (sf['wall_seconds'] - sf['wall_seconds_waiting']) / (ws * int(gyr)):.2f} % | "
                 f"{sf['lag_final_s']:.1f} / {sf['lag_max_s']:.1f} |")
lines += ["", "Lab speed is 30 rpm, 2 s per gyration: the model keeps up with a live stream when its wall time per "
          "gyration is at most 2 s (the stream then waits for it: lag near 0).", ""]
text = "\n".join(lines)
print(text)
open(out, "w").write(text)
PYEOF
