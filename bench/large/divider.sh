#!/usr/bin/env bash
# Builds bench/large/divider.cpp into bench/work/ and runs it: the throughput of 512-bit divisions and square
# roots on one core. See the comment at the top of divider.cpp.
#
#   bench/large/divider.sh
set -euo pipefail
ROOT=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
mkdir -p "$ROOT/bench/work"
BIN=$ROOT/bench/work/divider
SRC=$ROOT/bench/large/divider.cpp
[ "$BIN" -nt "$SRC" ] || g++ -O2 "$SRC" -o "$BIN"
"$BIN" "$@"
