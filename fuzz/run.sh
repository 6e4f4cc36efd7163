#!/usr/bin/env bash
# Runs each fuzz target for SECONDS (default 60) on one core, one after the other.
# Usage: fuzz/run.sh [SECONDS] [TARGET...]      TARGET: scene, spheres, set (default: all three)
# Build first with fuzz/build.sh. The growing corpus is kept in build-fuzz/corpus/TARGET (seeded from fuzz/seeds/,
# tests/data/bad_inputs/, examples/*.toml and bench/dense_bed/dense.toml); inputs that fail are written to
# build-fuzz/artifacts/TARGET/ and listed at the end. Fork mode goes on after a finding, so one run reports every
# kind of failure it meets.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
secs="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scene spheres set)
out="$root/build-fuzz"
status=0
for t in "${targets[@]}"; do
  bin="$out/fuzz_$t"
  [ -x "$bin" ] || { echo "no $bin: run fuzz/build.sh first" >&2; exit 2; }
  corpus="$out/corpus/$t"
  art="$out/artifacts/$t"
  mkdir -p "$corpus" "$art"
  cp -n "$root/fuzz/seeds/$t"/* "$corpus/" 2>/dev/null
  case "$t" in  # and the regression corpus of tests/data/bad_inputs/ (docs/fuzzing.md)
    scene) cp -n "$root"/examples/*.toml "$root/bench/dense_bed/dense.toml" "$root"/tests/data/bad_inputs/*.toml \
             "$root"/tests/data/bad_inputs/loads/*.toml "$corpus/" ;;
    spheres) cp -n "$root"/tests/data/bad_inputs/*.xyz "$corpus/" ;;
    set) cp -n "$root"/tests/data/bad_inputs/*.set "$corpus/" ;;
  esac
  echo "== fuzz_$t for ${secs} s (log: $out/fuzz_$t.log)"
  # stdin from /dev/null: a scene may name /dev/stdin as its sphere file.
  "$bin" "$corpus" -dict="$root/fuzz/scene.dict" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -max_len=4096 -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 -print_final_stats=1 \
    -artifact_prefix="$art/" </dev/null >"$out/fuzz_$t.log" 2>&1
  grep -E '^#[0-9]+' "$out/fuzz_$t.log" | tail -1
  grep -E 'stat::number_of_executed_units|stat::peak_rss_mb' "$out/fuzz_$t.log" | tail -2
  found=$(find "$art" -type f | sort)
  if [ -n "$found" ]; then
    echo "   FAILING INPUTS:"; echo "$found" | sed 's/^/     /'
    status=1
  fi
done
exit $status
