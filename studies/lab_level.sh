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
/usr/bin/python3 - examples/default.toml "$out" <<'PY'
import re, sys
src, out = sys.argv[1], sys.argv[2]
text = open(src).read()
def sub(pattern, new):
    global text
    text, n = re.subn(pattern, new, text, count=1, flags=re.M)
    assert n == 1, pattern
sub(r"^mass = 1\.7 .*$", "mass = 0.6")
sub(r"^mastic_volume_percent = 10 .*$", 'mastic_volume_percent = 50\nvolumetric_method = "coarse_estimate"')
sub(r"^speed_up = 8 .*$", "speed_up = 16")
sub(r"^gyrations = 16$", "gyrations = 32")
sub(r"^layers_at = .*$", "layers_at = [0]")
sub(r"^vtk_at = .*$", "vtk_at = []")
sub(r'(name = "mastic"\n(?:.*\n)*?)youngs_modulus = 1\.0e8', r"\1youngs_modulus = 2.0e8")
head = f"# {src} made smaller and quicker by studies/lab_level.sh\n"
open(f"{out}/hertz.toml", "w").write(head + text)
for a, f in (("aggregate", 0.4), ("mastic", 0.3)):
    old = f'[[interaction]]\nmaterials = ["{a}", "mastic"]\nmodel = "hertz_mindlin"\nrestitution = 0.2\nfriction = {f}\n'
    assert text.count(old) == 1, a
    text = text.replace(old, f'[[interaction]]\nmaterials = ["{a}", "mastic"]\nmodel = "burgers"\n'
                        "maxwell_modulus = 5e7\nmaxwell_viscosity = 2e8\nkelvin_modulus = 5e7\nkelvin_viscosity = 2e7\n"
                        f"mastic_poisson_ratio = 0.35\nfriction = {f}\n")
open(f"{out}/burgers.toml", "w").write(head.replace("quicker", "quicker, Burger's law in the mastic,") + text)
open(f"{out}/hertz_study.toml", "w").write(
    '[study]\nscene = "hertz.toml"\n[[study.vary]]\nkey = "interaction[0].friction"\nvalues = [0.5, 0.9]\n'
    '[[study.vary]]\nkey = "interaction[0].rolling_friction"\nvalues = [0.3, 0.8]\n')
open(f"{out}/burgers_study.toml", "w").write(
    '[study]\nscene = "burgers.toml"\n'
    + "".join(f'[[study.case]]\n"interaction[1].maxwell_viscosity" = {v}\n"interaction[2].maxwell_viscosity" = {v}\n'
              for v in ("2e8", "5e7")))
PY
names=("$@")
((${#names[@]})) || names=(hertz burgers)
for n in "${names[@]}"; do
  case $n in hertz | burgers) ;; *) echo "a sweep is hertz or burgers, not '$n'" >&2; exit 2 ;; esac
  ./build/pavedem sweep "$out/${n}_study.toml" --out "$out/$n" --workers 2 --no-plots
done
