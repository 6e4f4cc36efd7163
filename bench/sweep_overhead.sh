#!/usr/bin/env bash
# What `pavedem sweep` costs over the runs themselves (docs/benchmarks.md, "Sweeps"): RUNS equal runs (the main job's
# specimen, examples/default.toml, cut to GYR gyrations, seeds 1..RUNS, one thread each) on a local Dask cluster of
# two workers, against the same runs made one after another by `pavedem run`: the sum of their times over two is
# what two workers would take with no overhead at all (target: the sweep within 1.15 x of it, under 1 s per run).
#
#   bench/sweep_overhead.sh            RUNS=8 GYR=2 BIN=build/pavedem
#
# The difference is split in two from the sweep's own table: the time the runs took inside the sweep (its
# wall_seconds column, summed per worker) against the same runs alone (two runs side by side on two cores run slower
# than one alone: the machine, not Dask), and the rest, the sweep's own time (Python and the cluster started, the
# runs handed out and collected, the table written, the cluster stopped). Prints a table and writes it to
# bench/results/<date>_sweep_overhead.md.
set -euo pipefail
ROOT=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
BIN=${BIN:-$ROOT/build/pavedem}
RUNS=${RUNS:-8}
GYR=${GYR:-2}
WORK=$ROOT/bench/work/sweep
mkdir -p "$WORK" "$ROOT/bench/results"
say() { echo "[sweep_overhead $(date +%H:%M:%S)] $*" >&2; }
now() { date +%s.%N; }

cat >"$WORK/study.toml" <<EOF
# bench/sweep_overhead.sh: $RUNS runs of the main job's specimen, $GYR gyration(s), seeds 1..$RUNS.
[study]
scene = "$ROOT/examples/default.toml"
replicates = $RUNS
[[study.vary]]
key = "gyratory.gyrations"
values = [$GYR]
EOF

: >"$WORK/single_seconds.txt"
for k in $(seq 1 "$RUNS"); do
  say "run $k of $RUNS alone"
  t0=$(now)
  "$BIN" run "$ROOT/examples/default.toml" --out "$WORK/single_$k" --overwrite --threads 1 \
    --set "gyratory.gyrations=$GYR" "simulation.seed=$k" 2>"$WORK/single_$k.err"
  echo "$k $(echo "$(now) - $t0" | bc)" >>"$WORK/single_seconds.txt"
done
say "the same $RUNS runs as a sweep on 2 local workers"
rm -rf "$WORK/sweep"
t0=$(now)
"$BIN" sweep "$WORK/study.toml" --out "$WORK/sweep" --workers 2 --no-plots 2>"$WORK/sweep.err"
sweep_seconds=$(echo "$(now) - $t0" | bc)

/usr/bin/python3 - "$WORK" "$sweep_seconds" "$RUNS" "$GYR" "$(git -C "$ROOT" rev-parse --short HEAD)" \
  "$ROOT/bench/results/$(date +%Y-%m-%d)_sweep_overhead.md" <<'PYEOF'
import csv, os, sys
work, sweep_s, runs, gyr, rev, out = sys.argv[1:7]
sweep_s, runs = float(sweep_s), int(runs)
single = [float(line.split()[1]) for line in open(os.path.join(work, "single_seconds.txt"))]
rows = list(csv.DictReader(open(os.path.join(work, "sweep", "sweep.csv"))))
assert len(rows) == runs and all(r["status"] == "done" for r in rows), "the sweep did not finish every run"
inside = [float(r["wall_seconds"]) for r in rows]
per_worker = {}
for r in rows:
    per_worker[r["worker"]] = per_worker.get(r["worker"], 0.0) + float(r["wall_seconds"])
ideal = sum(single) / 2
busiest = max(per_worker.values())
lines = [
    f"# pavedem sweep overhead, {rev}: {runs} runs of examples/default.toml at {gyr} gyration(s), one thread each, "
    f"2 local workers", "",
    "| measure | value |", "|---|---|",
    f"| the runs alone, one after another (pavedem run, wall s each) | {min(single):.2f} - {max(single):.2f}, "
    f"sum {sum(single):.1f} |",
    f"| ideal on two workers: that sum / 2 | {ideal:.1f} s |",
    f"| the sweep, start to end (pavedem sweep --workers 2) | {sweep_s:.1f} s |",
    f"| **sweep / ideal** | **{sweep_s / ideal:.3f} x** |",
    f"| overhead per run: (sweep - ideal) / ({runs} / 2) | {(sweep_s - ideal) / (runs / 2):.2f} s |",
    f"| the runs inside the sweep (its wall_seconds, wall s each) | {min(inside):.2f} - {max(inside):.2f}, "
    f"sum {sum(inside):.1f} ({sum(inside) / sum(single):.3f} x the runs alone: two side by side) |",
    f"| runs per worker | {', '.join(str(sum(1 for r in rows if r['worker'] == w)) for w in sorted(per_worker))} |",
    f"| the sweep's own time: sweep - the busiest worker's runs ({busiest:.1f} s) | {sweep_s - busiest:.2f} s, "
    f"{(sweep_s - busiest) / (runs / 2):.2f} s per run |",
]
text = "\n".join(lines) + "\n"
open(out, "w").write(text)
print(text)
PYEOF
