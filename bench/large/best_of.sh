#!/usr/bin/env bash
# Compares builds on the tiled 10^4 and 10^5 beds of run_cases.sh ("large"), alternating them so that both see the
# same machine: each round runs every build on the 1 x 1 and the 5 x 2 bed; the best of the rounds is kept per
# build and bed (this VM's speed drifts by up to 30 % from one minute to the next, so single runs mislead).
#
#   bench/large/best_of.sh [-n ROUNDS] [-s STEPS] BUILD_DIR [BUILD_DIR ...]
#
# BUILD_DIR: a build with bench/pavedem_bench (e.g. build-bench, or a worktree's). Needs the settled bed of the last
# `bench/run_cases.sh dense` (bench/work/cases/settled_*.xyz). THREADS (default 1) as in run_cases.sh.
set -euo pipefail
usage() { sed -n 2,9p "$0"; exit 2; }
source "$(dirname "$0")/common.sh"
set -- "${ARGS[@]}"
(($#)) || usage
"$PY" "$ROOT/bench/large/tile_bed.py" "$SETTLED" 1 1 "$WORK/t1.xyz" >/dev/null
"$PY" "$ROOT/bench/large/tile_bed.py" "$SETTLED" 5 2 "$WORK/t10.xyz" >/dev/null
declare -A best
for r in $(seq "$ROUNDS"); do
  for b in "$@"; do
    a=$(rate "$b" "${THREADS:-1}" "$WORK/t1.xyz" 0.1 0.1)
    c=$(rate "$b" "${THREADS:-1}" "$WORK/t10.xyz" 0.5 0.2)
    echo "round $r  $b  1e4 $a  1e5 $c" >&2
    best[$b,1]=$("$PY" -c "print(max($a, ${best[$b,1]:-0}))")
    best[$b,10]=$("$PY" -c "print(max($c, ${best[$b,10]:-0}))")
  done
done
printf '%-40s %14s %14s %8s\n' build "best 1e4" "best 1e5" ratio
for b in "$@"; do
  printf '%-40s %14.4g %14.4g %8.3f\n' "$b" "${best[$b,1]}" "${best[$b,10]}" \
    "$("$PY" -c "print(${best[$b,10]} / ${best[$b,1]})")"
done
