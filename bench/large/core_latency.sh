#!/usr/bin/env bash
# Builds bench/large/core_latency.cpp into bench/work/ and runs it: the round trip of one cache line between two
# cores (default cpus 0 and 1). See the comment at the top of core_latency.cpp.
#
#   bench/large/core_latency.sh [A B [ROUND_TRIPS]]
set -euo pipefail
ROOT=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
mkdir -p "$ROOT/bench/work"
BIN=$ROOT/bench/work/core_latency
SRC=$ROOT/bench/large/core_latency.cpp
[ "$BIN" -nt "$SRC" ] || g++ -O2 -pthread "$SRC" -o "$BIN"
"$BIN" "$@"
