#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz_scene, fuzz_spheres, fuzz_set) with clang, ASan and UBSan into build-fuzz/.
# Usage: fuzz/build.sh            (CXX=clang++-14 by default; JOBS=2)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cxx="${CXX:-$(command -v clang++-14 || command -v clang++)}"
cmake -S "$root/fuzz" -B "$root/build-fuzz" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=None >/dev/null
cmake --build "$root/build-fuzz" -j "${JOBS:-2}"
