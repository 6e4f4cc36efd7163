#!/usr/bin/env python3
"""The gyratory compactor through the pavedem command: the built-in default, the files of a gyratory run,
a run stopped by a signal and resumed (bit-identical to one left alone), bad mix input.

Run by CTest with Debian's /usr/bin/python3 (numpy, python3-vtk9). Environment: PAVEDEM = the built binary. Ends with
"N passed, M failed".
"""
import csv
import filecmp
import json
import os
import sys
import tempfile

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

from harness import (pavedem, run_once, run_tests, scene_path, scene_text,  # tests/py/harness.py
                     stop_mid_gyrations_and_resume)

PAVEDEM = os.environ.get("PAVEDEM", "")
TMP = tempfile.mkdtemp(prefix="pavedem_gyr_")

# A small coarse-only specimen (about 120 stones and a sensor) in a 40 mm mould, gyrated 10 times.
SCENE = "small_gyratory_specimen"

FILES = ["gyrations.csv", "layers.csv", "sensors.csv", "walls.csv", "energy.csv", "gyrations.pvd",
         "gyration_000010.vtp"]


def scene_file():
    return scene_path(SCENE)


run = pavedem  # tests/py/harness.py


def reference():
    return run_once(os.path.join(TMP, "ref"), scene_file())


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_check_without_a_scene_describes_the_builtin_default():
    r = run("check")
    assert r.returncode == 0, r.stderr
    assert "built-in:default.toml" in r.stdout and "compactor" in r.stdout and "sensor" in r.stdout, r.stdout
    assert "mastic" in r.stdout and r.stdout.strip().endswith("ok"), r.stdout


def test_run_without_a_scene_runs_the_default_and_says_where():
    # The default itself takes minutes; shrunk here to one gyration of a lighter specimen.
    out = os.path.join(TMP, "default")
    r = run("run", "--out", out, "--threads", "2", "--set", "mix.mass=1.2", "gyratory.gyrations=1",
            threads="2")
    assert r.returncode == 0, r.stderr
    assert "built-in default" in r.stderr and f"results in {out}" in r.stderr, r.stderr
    g = rows(os.path.join(out, "gyrations.csv"))
    assert [int(x["gyration"]) for x in g] == [0, 1], g
    s = json.load(open(os.path.join(out, "summary.json")))["gyratory"]
    assert s["volumetric_method"] == "mass_height" and s["gyrations"] == 1, s
    assert s["particles_per_class"]["sensor"] == 2 and s["particles_per_class"]["mastic 4 mm"] > 0, s
    sensors = rows(os.path.join(out, "sensors.csv"))
    assert {x["sensor"] for x in sensors} == {"upper", "lower"}


def test_gyratory_files():
    out = reference()
    g = rows(os.path.join(out, "gyrations.csv"))
    assert list(g[0].keys())[:4] == ["gyration", "height_mm", "gmm_percent", "air_voids_percent"], g[0].keys()
    assert [int(x["gyration"]) for x in g] == list(range(11))
    h = [float(x["height_mm"]) for x in g]
    assert h[-1] < h[0], h
    for x in g[1:]:
        assert abs(float(x["pressure_kpa"]) - 600.0) < 90.0, x
        assert abs(float(x["ram_force_n"]) / (3.141592653589793 * 0.02 ** 2) / 1e3 - float(x["pressure_kpa"])) < 1e-3
    # Lab time is simulated time x speed-up, from the start of loading.
    # (to within a time step: about 2e-4 s of lab time here)
    assert abs((float(g[2]["lab_time"]) - float(g[1]["lab_time"])) - 2.0) < 1e-3, "30 rpm: 2 s per gyration"
    layers = rows(os.path.join(out, "layers.csv"))
    assert list(layers[0].keys()) == ["gyration", "layer", "z_mid_mm", "packing_fraction"]
    assert sorted({int(x["gyration"]) for x in layers}) == [0, 8, 10], "default layers_at: 0, N_ini, N_des = N_max"
    s = rows(os.path.join(out, "sensors.csv"))
    assert list(s[0].keys()) == ["time", "sensor", "angle_x_deg", "angle_y_deg", "angle_z_deg", "omega_x", "omega_y",
                                 "omega_z", "acc_x", "acc_y", "acc_z", "stress_x_kpa", "stress_y_kpa", "stress_z_kpa"]
    t = [float(x["time"]) for x in s]
    assert all(abs((b - a) - 0.02) < 1e-3 for a, b in zip(t, t[1:])), "50 Hz of lab time"
    summary = json.load(open(os.path.join(out, "summary.json")))["gyratory"]
    assert summary["volumetric_method"] == "coarse_estimate"
    assert summary["gmm_percent_at"]["N_ini"]["gyration"] == 8
    assert abs(summary["gmm_percent_at"]["N_max"]["gmm_percent"] - float(g[-1]["gmm_percent"])) < 1e-6
    assert abs(summary["height_final_mm"] - h[-1]) < 1e-6
    # The snapshot carries the size class and the sensor flag.
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(os.path.join(out, "gyration_000010.vtp"))
    reader.Update()
    pd = reader.GetOutput().GetPointData()
    sensor = vtk_to_numpy(pd.GetArray("sensor"))
    cls = vtk_to_numpy(pd.GetArray("size_class"))
    assert sensor.sum() == 1 and sensor[0] == 1, "one sensor, particle id 0"
    assert cls.min() >= 0 and len(set(cls.tolist())) >= 3


def test_stopped_and_resumed_gyratory_run_equals_one_left_alone():
    ref = reference()
    out = os.path.join(TMP, "int")
    # Stopped while it gyrates, at most 7 of its 11 rows in.
    stop_mid_gyrations_and_resume(scene_file(), out, 7, 11)
    for f in FILES:
        assert filecmp.cmp(os.path.join(ref, f), os.path.join(out, f), shallow=False), f"{f} differs"
    a = json.load(open(os.path.join(ref, "summary.json")))["gyratory"]
    b = json.load(open(os.path.join(out, "summary.json")))["gyratory"]
    for k in ["height_final_mm", "gmm_percent_at", "particles_per_class", "gyrations", "settled_at_s"]:
        assert a[k] == b[k], k


def test_a_finished_run_resumed_with_more_gyrations_equals_the_longer_run():
    # Six gyrations with periodic checkpoints, then resumed from the last one with the count raised to the
    # reference's ten: the files equal those of the ten-gyration run left alone, and summary.json says so.
    ref = reference()
    out = os.path.join(TMP, "extended")
    r = run("run", scene_file(), "--out", out, "--set", "gyratory.gyrations=6", "--checkpoint-every", "0.05")
    assert r.returncode == 0, r.stderr
    assert len(rows(os.path.join(out, "gyrations.csv"))) == 7
    r = run("resume", out, "--set", "gyratory.gyrations=10")
    assert r.returncode == 0, r.stderr
    for f in FILES:
        assert filecmp.cmp(os.path.join(ref, f), os.path.join(out, f), shallow=False), f"{f} differs"
    summary = json.load(open(os.path.join(out, "summary.json")))
    assert summary["gyratory"]["gyrations"] == 10 and summary["resumed_with"] == ["gyratory.gyrations=10"]


def test_bad_mix_is_refused_with_key_and_reason():
    bad = scene_text(SCENE, ("passing_percent = [100, 80, 40, 15, 5]", "passing_percent = [100, 80, 40, 15, 25]"))
    path = os.path.join(TMP, "bad.toml")
    with open(path, "w") as f:
        f.write(bad)
    r = run("check", path)
    assert r.returncode == 2, r.stderr
    assert "key 'mix.passing_percent'" in r.stderr and "passing rises" in r.stderr, r.stderr
    line = [l for l in r.stderr.splitlines() if "mix.passing_percent" in l][0]
    assert f"{path}:" in line, line


if __name__ == "__main__":
    sys.exit(run_tests(globals(), TMP, PAVEDEM))
