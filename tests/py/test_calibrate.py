#!/usr/bin/env python3
"""`pavedem calibrate modulus` end to end (docs/calibration.md): the example file (synthetic, made by
examples/modulus/make_synthetic.py from Chen, Huang and Shu's mid-value constants, an independent computation of
Burger's modulus) fitted back, burgers.json and its keys, burgers.toml pasted into a scene and accepted by
`pavedem check`, the plots, and the exit codes of a bad file (2), a fit that does not converge (5) and a missing
matplotlib (a warning).

Run by CTest with Debian's /usr/bin/python3. Environment: PAVEDEM = the built binary, PAVEDEM_SOURCE_DIR = the
repository root.
"""
import importlib.util
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import tomllib

from harness import run_tests, scene_path, scene_text  # tests/py/harness.py: the shared runner

PAVEDEM = os.environ.get("PAVEDEM", "")
SOURCE_DIR = os.environ.get("PAVEDEM_SOURCE_DIR", "")
TMP = tempfile.mkdtemp(prefix="pavedem_calibrate_")

EXAMPLE = os.path.join(SOURCE_DIR, "examples", "modulus", "chen_huang_shu_mid.csv")
BAD = os.path.join(SOURCE_DIR, "tests", "data", "modulus")
KEYS = ("maxwell_modulus", "maxwell_viscosity", "kelvin_modulus", "kelvin_viscosity")


def generator():
    """examples/modulus/make_synthetic.py as a module: the constants and shift factors the example was made from."""
    spec = importlib.util.spec_from_file_location("make_synthetic",
                                                  os.path.join(SOURCE_DIR, "examples", "modulus", "make_synthetic.py"))
    mod = importlib.util.module_from_spec(spec)
    sys.dont_write_bytecode = True  # no __pycache__ left in the source tree
    spec.loader.exec_module(mod)
    return mod


def pavedem(*args, env=None, timeout=120):
    return subprocess.run([PAVEDEM, *args], capture_output=True, text=True, timeout=timeout,
                          env=None if env is None else {**os.environ, **env})


def expect(cond, what):
    if not cond:
        raise AssertionError(what)


def expect_rc(res, rc):
    expect(res.returncode == rc, f"exit code {res.returncode}, expected {rc}\nstdout:\n{res.stdout}\nstderr:\n{res.stderr}")


_example = {}


def example_run():
    """The example calibrated once at 20 C into TMP/example (shared by several checks)."""
    if not _example:
        out = os.path.join(TMP, "example")
        res = pavedem("calibrate", "modulus", EXAMPLE, "--temperature", "20", "--out", out)
        expect_rc(res, 0)
        _example.update(out=out, res=res, json=json.load(open(os.path.join(out, "burgers.json"))))
    return _example


def test_example_is_fitted_back_to_its_constants():
    ex = example_run()
    j = ex["json"]
    gen = generator()
    truth = [1e6 * v for v in gen.MIXES["mid"]]  # MPa, MPa s -> Pa, Pa s
    for key, true in zip(KEYS, truth):
        lo, hi = j["ci95"][key]
        # The example's noise is fixed (seed 1): its intervals hold the constants it was made from.
        expect(lo <= true <= hi, f"{key}: {true} outside its 95 % interval [{lo}, {hi}]")
        expect(lo < j[key] < hi and 0 < j["standard_errors"][key] < 0.1 * j[key], (key, j[key], j["standard_errors"]))
        expect(j["units"][key] == ("Pa" if key.endswith("modulus") else "Pa s"), j["units"])
    # The shift factors it was made through, within their intervals, and a_T = 1 at the calibration temperature.
    sf = j["shift_factors"]
    expect(sf["reference_c"] == 20.0, sf)
    for name, true in (("a1", gen.A1), ("a2", gen.A2)):
        lo, hi = sf[name]["ci95"]
        expect(lo <= true <= hi, f"shift {name}: {true} outside [{lo}, {hi}]")
    expect(j["points"] == 30 and j["temperatures_c"] == [5.0, 20.0, 30.0], (j["points"], j["temperatures_c"]))
    expect(len(j["residuals"]) == 30 and j["departures"]["bands"] == [], j["departures"])
    # Residuals sorted by reduced frequency, each its fitted value against the file's.
    fr = [r["reduced_frequency_hz"] for r in j["residuals"]]
    expect(fr == sorted(fr), "residuals not in order of reduced frequency")
    for r in j["residuals"]:
        expect(math.isclose(r["modulus_error"], r["fitted_modulus_mpa"] / r["modulus_mpa"] - 1, rel_tol=1e-9,
                            abs_tol=1e-12), r)
        expect(math.isclose(r["reduced_frequency_hz"], r["frequency_hz"] * 10 ** r["log10_a_T"], rel_tol=1e-9), r)
    for key in ("master_curve", "fit", "correlations", "log_standard_errors"):
        expect(key in j, f"burgers.json has no {key}")
    # What it prints: the four constants with their intervals.
    for key in KEYS:
        expect(re.search(rf"^  {key} += \S+ Pa", ex["res"].stdout, re.M), ex["res"].stdout)


def test_plots_are_drawn():
    out = example_run()["out"]
    for name in ("master_curve.png", "burgers_fit.png"):
        with open(os.path.join(out, name), "rb") as f:
            expect(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{name} is not a PNG")
    expect(not os.path.exists(os.path.join(out, ".modulus_plots.py")), "the plot script was left behind")


def test_toml_fragment_is_accepted_by_check_in_a_burgers_scene():
    ex = example_run()
    fragment = open(os.path.join(ex["out"], "burgers.toml")).read()
    keys = tomllib.loads(fragment)
    expect(sorted(keys) == sorted(KEYS), keys)
    for key in KEYS:
        expect(math.isclose(keys[key], ex["json"][key], rel_tol=1e-6), (key, keys[key], ex["json"][key]))
    # The fixture's four constants replaced by the fragment, pasted as it is.
    old = ("maxwell_modulus = 19.960e6\nmaxwell_viscosity = 1030.856e6\nkelvin_modulus = 19.255e6\n"
           "kelvin_viscosity = 3.717e6\n")
    scene = os.path.join(TMP, "paste", "scene.toml")
    os.makedirs(os.path.dirname(scene))
    with open(scene, "w") as f:
        f.write(scene_text("mastic_spheres_burgers", (old, fragment)))
    base = pavedem("check", scene_path("mastic_spheres_burgers"))
    res = pavedem("check", scene)
    expect_rc(base, 0)
    expect_rc(res, 0)
    # The critical time step is sqrt(m / K_m) with K_m = E1 L: it scales as 1 / sqrt(E1), so the pasted E1 is the
    # one in use.
    crit = [float(re.search(r"critical ([0-9.e+-]+) s", r.stdout).group(1)) for r in (base, res)]
    expect(math.isclose(crit[1], crit[0] * math.sqrt(19.960e6 / keys["maxwell_modulus"]), rel_tol=1e-4),
           (crit, keys["maxwell_modulus"]))


def test_a_mix_that_burgers_cannot_follow_is_reported():
    # examples/modulus/sigmoid_mix.csv: a sigmoidal master curve over three decades, which Burger's model (one time
    # per element) cannot follow. The master curve it was made from lies within the fit's intervals; Burger's
    # departures are reported as bands of reduced frequency, in burgers.json and on standard output.
    gen = generator()
    out = os.path.join(TMP, "mix")
    res = pavedem("calibrate", "modulus", os.path.join(SOURCE_DIR, "examples", "modulus", "sigmoid_mix.csv"),
                  "--temperature", "20", "--out", out, "--no-plots")
    expect_rc(res, 0)
    j = json.load(open(os.path.join(out, "burgers.json")))
    m = j["master_curve"]
    for name, true in zip(("delta", "alpha", "beta", "gamma"), gen.SIGMOID):
        lo, hi = m["estimates"][name]["ci95"]
        expect(lo <= true <= hi and math.isclose(m[name], m["estimates"][name]["value"]), (name, true, lo, hi))
    bands = j["departures"]["bands"]
    expect(bands, "no departure band for a curve Burger's model cannot follow")
    departing = [r for r in j["residuals"] if r["departs"]]
    expect(sum(b["points"] for b in bands) == len(departing), (bands, len(departing)))
    for r in j["residuals"]:
        beyond = abs(r["modulus_error"]) > 0.1 or abs(r["phase_error_deg"]) > 5
        expect(r["departs"] == beyond, r)
    expect("Burger's model departs from the data" in res.stdout, res.stdout)


def test_master_shifts_are_held_when_asked():
    out = os.path.join(TMP, "held")
    res = pavedem("calibrate", "modulus", EXAMPLE, "--temperature", "20", "--out", out, "--master-shifts",
                  "--no-plots")
    expect_rc(res, 0)
    j = json.load(open(os.path.join(out, "burgers.json")))
    expect(j["fit"]["shift_factors"] == "held at the master curve's", j["fit"])
    expect(j["shift_factors"]["a1"]["value"] == j["master_curve"]["shift_factors"]["a1"]["value"], j["shift_factors"])
    expect(j["fit"]["dof"] == 60 - 4, j["fit"])
    expect(not os.path.exists(os.path.join(out, "master_curve.png")), "--no-plots drew plots")


def test_bad_file_exits_2_naming_file_line_and_column():
    path = os.path.join(BAD, "negative_modulus.csv")
    res = pavedem("calibrate", "modulus", path, "--temperature", "20", "--out", os.path.join(TMP, "bad"))
    expect_rc(res, 2)
    line = next(k for k, text in enumerate(open(path).read().splitlines(), 1) if text.startswith("5,20,-12.5"))
    expect(f"{path}:{line}: column 'modulus_mpa' (column 3): -12.5 MPa" in res.stderr, res.stderr)
    expect(not os.path.exists(os.path.join(TMP, "bad", "burgers.json")), "a bad file wrote burgers.json")
    one = os.path.join(BAD, "one_temperature.csv")
    res = pavedem("calibrate", "modulus", one, "--temperature", "20", "--out", os.path.join(TMP, "bad"))
    expect_rc(res, 2)
    expect("column 'temperature_c' (column 1): every row" in res.stderr, res.stderr)
    res = pavedem("calibrate", "modulus", os.path.join(TMP, "nope.csv"), "--temperature", "20", "--out", TMP)
    expect_rc(res, 2)
    expect("cannot open" in res.stderr, res.stderr)
    res = pavedem("calibrate", "modulus", EXAMPLE, "--out", TMP)  # no --temperature
    expect_rc(res, 2)
    res = pavedem("calibrate")  # no kind of calibration
    expect_rc(res, 2)


def test_fit_that_does_not_converge_exits_5():
    out = os.path.join(TMP, "noconv")
    res = pavedem("calibrate", "modulus", EXAMPLE, "--temperature", "20", "--out", out, "--max-iterations", "1")
    expect_rc(res, 5)
    expect("fit failed" in res.stderr and "did not converge" in res.stderr, res.stderr)
    expect(not os.path.exists(os.path.join(out, "burgers.json")), "a failed fit wrote burgers.json")


def test_missing_matplotlib_is_a_warning():
    out = os.path.join(TMP, "noplots")
    res = pavedem("calibrate", "modulus", EXAMPLE, "--temperature", "20", "--out", out,
                  env={"PAVEDEM_PYTHON": "/bin/false"})
    expect_rc(res, 0)
    expect("warning: the plots could not be made (needs /bin/false" in res.stderr, res.stderr)
    expect(os.path.exists(os.path.join(out, "burgers.json")) and os.path.exists(os.path.join(out, "burgers.toml")),
           os.listdir(out))
    expect(not os.path.exists(os.path.join(out, "burgers_fit.png")), os.listdir(out))


if __name__ == "__main__":
    sys.exit(run_tests(globals(), TMP, PAVEDEM))
