#!/usr/bin/env bash
# Installs what pavedem needs from Debian 12's archive (only what is missing) and builds it in build/.
# Idempotent: a second run installs nothing and rebuilds only what changed. Run as root.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(g++ cmake make pkg-config libeigen3-dev libfmt-dev nlohmann-json3-dev libtomlplusplus-dev libcli11-dev
          libgtest-dev python3 python3-numpy python3-vtk9 python3-matplotlib python3-distributed python3-pandas)
packages+=(libceres-dev)  # Ceres Solver: the nonlinear least squares of `pavedem calibrate` (calibration/)
packages+=(python3-optuna)  # Optuna: the optimiser of `pavedem calibrate compaction` (python/pavedem/calibrate.py)
# scripts/test.sh adds what only the tests need (chromium, to open report.html in a real headless browser;
# clang-format, for the formatting check).
read -r -a extra <<<"${PAVEDEM_EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "pavedem: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
# The Python package pavedem (python/pavedem: pavedem.read_run, read_sweep, the drivers of `pavedem sweep` and
# `pavedem calibrate compaction`), where Debian's /usr/bin/python3 imports from
# (/usr/local/lib/python3.11/dist-packages).
site=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')
install -d "$site/pavedem"
rm -f "$site/pavedem"/*.py
install -m 644 python/pavedem/*.py "$site/pavedem/"
