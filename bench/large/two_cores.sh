#!/usr/bin/env bash
# What two cores give this engine, apart from its own threading: the tiled 10^4 bed of best_of.sh run
#   (a) alone on one thread, (b) as two independent one-thread processes at once, (c) as one process on two threads.
# If (b) gives each process the speed of (a), the two cores are independent and a shortfall of (c) against 2 x (a)
# is the engine's (serial parts, fork/join, imbalance); if each copy in (b) slows down, the cores share something
# (an SMT core, memory bandwidth, a neighbour tenant) and (c) cannot reach 2 x either. Best of ROUNDS (default 3).
#
#   bench/large/two_cores.sh [-n ROUNDS] [-s STEPS] BUILD_DIR
#
# Needs the settled bed of `bench/run_cases.sh dense` (bench/work/cases/settled_*.xyz).
set -euo pipefail
source "$(dirname "$0")/common.sh"
((${#ARGS[@]} == 1)) || { sed -n 2,9p "$0"; exit 2; }
B=${ARGS[0]}
"$PY" "$ROOT/bench/large/tile_bed.py" "$SETTLED" 1 1 "$WORK/t1.xyz" >/dev/null
one() { rate "$B" "$1" "$WORK/t1.xyz" 0.1 0.1 >"$2"; }
best_a=0 best_b=0 best_c=0
for r in $(seq "$ROUNDS"); do
  one 1 "$WORK/a"
  one 1 "$WORK/b1" & one 1 "$WORK/b2" & wait
  one 2 "$WORK/c"
  a=$(cat "$WORK/a") b=$("$PY" -c "print(min($(cat "$WORK/b1"), $(cat "$WORK/b2")))") c=$(cat "$WORK/c")
  echo "round $r: alone $a, each of two at once (slower) $b, two threads $c" >&2
  best_a=$("$PY" -c "print(max($a, $best_a))")
  best_b=$("$PY" -c "print(max($b, $best_b))")
  best_c=$("$PY" -c "print(max($c, $best_c))")
done
"$PY" - "$best_a" "$best_b" "$best_c" <<'EOF'
import sys
a, b, c = map(float, sys.argv[1:])
print(f"one thread alone          {a:.4g} particle-steps/s")
print(f"each of two processes     {b:.4g}  ({b / a:.2f} x alone: two cores' worth of independent work "
      f"{2 * b / a:.2f} x)")
print(f"one process, two threads  {c:.4g}  ({c / a:.2f} x one thread; {c / (2 * b):.2f} of what two independent "
      f"processes get)")
EOF
