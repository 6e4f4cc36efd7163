"""The scenes and studies of studies/lab_level.sh, made from examples/default.toml: OUT/hertz.toml (the default made
smaller and quicker, mastic balls 50 % of the particle volume and as stiff as the stone, the coarse estimate),
OUT/burgers.toml (the same with Burger's law in the mastic's contacts), OUT/burgers_mastic_mastic.toml (Burger's
law between mastic balls only) and the two sweeps' study files.
  /usr/bin/python3 studies/lib/lab_level_scenes.py examples/default.toml OUT
"""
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
def burgers(text, a, f):
    """`text` with the Hertz-Mindlin contact of `a` and mastic (friction f) made Burger's."""
    old = f'[[interaction]]\nmaterials = ["{a}", "mastic"]\nmodel = "hertz_mindlin"\nrestitution = 0.2\nfriction = {f}\n'
    assert text.count(old) == 1, a
    return text.replace(old, f'[[interaction]]\nmaterials = ["{a}", "mastic"]\nmodel = "burgers"\n'
                        "maxwell_modulus = 5e7\nmaxwell_viscosity = 2e8\nkelvin_modulus = 5e7\nkelvin_viscosity = 2e7\n"
                        f"mastic_poisson_ratio = 0.35\nfriction = {f}\n")
open(f"{out}/burgers_mastic_mastic.toml", "w").write(
    head.replace("quicker", "quicker, Burger's law between mastic balls only,") + burgers(text, "mastic", 0.3))
text = burgers(burgers(text, "aggregate", 0.4), "mastic", 0.3)
open(f"{out}/burgers.toml", "w").write(head.replace("quicker", "quicker, Burger's law in the mastic,") + text)
open(f"{out}/hertz_study.toml", "w").write(
    '[study]\nscene = "hertz.toml"\n[[study.vary]]\nkey = "interaction[0].friction"\nvalues = [0.5, 0.9]\n'
    '[[study.vary]]\nkey = "interaction[0].rolling_friction"\nvalues = [0.3, 0.8]\n')
open(f"{out}/burgers_study.toml", "w").write(
    '[study]\nscene = "burgers.toml"\n'
    + "".join(f'[[study.case]]\n"interaction[1].maxwell_viscosity" = {v}\n"interaction[2].maxwell_viscosity" = {v}\n'
              for v in ("2e8", "5e7")))
