#!/usr/bin/env bash
# What sensor fusion costs (docs/benchmarks.md, "Sensor fusion"): the Wang et al. 2025 example
# (examples/wang2025_ac.toml, 12,418 spheres, two sensors) run for GYR gyrations without fusion, then with [fusion] at
# 16 Hz of lab time from a lab file made of the first run's sensors (pavedem make-lab-file), then (STREAM=1) with the
# same file replayed at lab speed through standard input (scripts/replay_lab_file.py), which shows whether the model
# keeps up with a live sensor. The replay starts with the run, so the stream is ahead by the settling time from the
# start; whether the model keeps up shows in the lag at the end against the lag at the first update (summary.json
# fusion.lag_*). Settling is shortened (gyratory.settle_max) so that the runs are about the gyrations.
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
SCENE=$ROOT/examples/wang2025_ac.toml
SET=(--set "gyratory.gyrations=$GYR" "gyratory.settle_max=$SETTLE_MAX" "gyratory.settle_min=0.05"
     "gyratory.vtk_at=[]" "gyratory.layers_at=[0]" "output.progress=false")
say() { echo "[fusion_overhead $(date +%H:%M:%S)] $*" >&2; }

if [ "${REPORT_ONLY:-0}" != 1 ]; then  # REPORT_ONLY=1: only the table, from the runs already in bench/work/fusion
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
  "$PY" "$ROOT/scripts/replay_lab_file.py" "$WORK/lab.csv" --speed 1 |
    "$BIN" run "$WORK/stream.toml" --out "$WORK/stream" --threads "$THREADS" "${SET[@]}" --sensor-stream - \
      2>"$WORK/stream.err"
fi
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
rate = lambda j: j["particle_steps_per_second"]  # noqa: E731  (whole run, settling and loading included)
lines = [f"# Sensor fusion overhead, {rev}, {p['particles']} spheres (examples/wang2025_ac.toml), {gyr} gyration(s), "
         f"{threads} thread(s)", "",
         "| run | wall s in all | particle-steps/s (whole run) | overhead by throughput | wall s per gyration | "
         "fusion updates | s in the updates | share of the run's wall time | stream lag at the first update / at the end, lab s |",
         "|---|---|---|---|---|---|---|---|---|",
         f"| no fusion | {p['wall_seconds']:.1f} | {rate(p):.4g} | - | {wp:.1f} | - | - | - | - |",
         f"| fusion, lab file, 16 Hz | {f['wall_seconds']:.1f} | {rate(f):.4g} | {100 * (rate(p) / rate(f) - 1):+.1f} % | "
         f"{wf:.1f} | {fu['updates']} | {fu['wall_seconds']:.3f} | {100 * fu['wall_seconds'] / f['wall_seconds']:.3f} % | - |"]
if stream == "1":
    st = s("stream")
    ws = st["gyratory"]["wall_seconds_per_gyration"]
    sf = st["fusion"]
    lines.append(f"| fusion, stream at lab speed | {st['wall_seconds']:.1f} | {rate(st):.4g} | "
                 f"{100 * (rate(p) / rate(st) - 1):+.1f} % | {ws:.1f} | {sf['updates']} | {sf['wall_seconds']:.3f} "
                 f"(waiting {sf['wall_seconds_waiting']:.3f}) | "
                 f"{100 * (sf['wall_seconds'] - sf['wall_seconds_waiting']) / st['wall_seconds']:.3f} % | "
                 f"{sf['lag_first_s']:.1f} / {sf['lag_final_s']:.1f} |")
lines += ["", "The overhead by throughput compares whole runs (same steps give or take the loading phase's end); the "
          "wall time per gyration is from the start of gyrating and moves with where loading ended. Lab speed is "
          f"30 rpm, 2 s per gyration: the model keeps up with a live stream when its wall time per gyration is at "
          f"most 2 s; here it is {wp:.0f} s, {wp / 2:.0f} times slower than the lab.", ""]
text = "\n".join(lines)
print(text)
open(out, "w").write(text)
PYEOF
