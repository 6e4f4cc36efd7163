#!/usr/bin/env bash
# Installs, builds and runs pavedem's main job on its built-in default scene.
# Until the gyratory compactor exists (issue 6) the main job is the random packing of aggregate-sized spheres poured
# into a 100 mm mould (seed 004, section 4). Results: runs/packing/ (open runs/packing/particles.pvd in ParaView).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh
./build/pavedem run examples/packing.toml --out runs/packing "$@"
echo "pavedem: results in runs/packing (summary.json, particles.csv, energy.csv, walls.csv, particles.pvd)"
