#!/usr/bin/env bash
# Study: can the built-in default's specimen reach a lab's compaction curve (docs/validation.md, "Towards the lab's
# level")? The level comes from the volumetric method: Chen, Huang and Shu's coarse estimate with the mastic balls as
# the simulated part of the fines and binder (`mix.volumetric_method = "coarse_estimate"`), their share of the
# particle volume (`mix.mastic_volume_percent`) setting how far apart the stones stand. The shape is what the
# contacts make of the gyrations. Two sweeps of the default made smaller and quicker (0.6 kg, mastic balls 50 % of
# the particle volume and as stiff as the stone, E = 2e8 Pa, speed-up 16, 32 gyrations, no snapshots):
#   hertz    the default's Hertz-Mindlin contacts, stone friction 0.5 or 0.9 x rolling resistance 0.3 or 0.8;
#   burgers  Burger's law in every contact of the mastic (stone-mastic, mastic-mastic; E1 = E2 = 5e7 Pa,
#            eta2 = 2e7 Pa s, the Maxwell viscosity eta1 2e8 or 5e7 Pa s), the stones' own contacts as the default's.
# Each sweep runs on a local Dask cluster of 2 workers (one thread each) into runs/lab_level/<name>/ (started again,
# it skips the runs done); then `/usr/bin/python3 studies/lab_level.py` writes docs/data/lab_level_curves.csv and
# docs/img/lab_level_curves.png. About 6 minutes a Hertz-Mindlin run and 12 a Burger's run on one core: 25 minutes
# in all on 2 cores.
#   bash studies/lab_level.sh [hertz|burgers ...]
set -euo pipefail
cd "$(dirname "$0")/.."
out=runs/lab_level
mkdir -p "$out"
/usr/bin/python3 studies/lib/lab_level_scenes.py examples/default.toml "$out"
names=("$@")
((${#names[@]})) || names=(hertz burgers)
for n in "${names[@]}"; do
  case $n in hertz | burgers) ;; *) echo "a sweep is hertz or burgers, not '$n'" >&2; exit 2 ;; esac
  ./build/pavedem sweep "$out/${n}_study.toml" --out "$out/$n" --workers 2 --no-plots
done
