#!/usr/bin/env python3
"""`pavedem calibrate compaction`: a two-parameter twin experiment, a stop and a restart, bad lab files and bad
--param values.

The twin: the "lab" curve is the mean %Gmm, over seeds 101 and 102, of the small specimen of
tests/data/scenes/sweep_specimen.toml (stone Young's modulus 2e8 Pa, stone-stone friction 0.5, 3 gyrations) run by
pavedem here; the calibration (seeds 1 and 2, so that the lab's noise is independent of the candidates') searches
E in [1e8, 4e8] and friction in [0.2, 0.8] from the box's centre (2.5e8, 0.5), 5 sensitivity evaluations and 4 of
the optimiser, 18 runs. Checked: the best objective, recomputed here from the best candidate's own gyrations.csv
files and the lab file, is what calibration.json says and lies within two standard errors of the difference of two
replicate means of the truth (2 x sqrt(2) x the objective noise: the lab mean and the candidate mean each have that
standard error); each true value lies inside the reported within-noise range or the sensitivity study flags that
parameter as not identifiable; the modulus, which moves %Gmm by about 15 points over its range, is flagged
identifiable; calibrated.toml passes `pavedem check` with the best values in it. The calibration is stopped by
SIGINT after its first evaluations (exit 4) on a Dask cluster that the test starts on 127.0.0.1 (no shared folder:
the runs' files come back), and started again with the same command on the local cluster: the evaluations done are
not rerun (their run folders untouched, the runs made counted).

Run by CTest with Debian's /usr/bin/python3; skipped (exit 77) only where python3-distributed or python3-optuna is
not installed. Environment: PAVEDEM = the built binary, PAVEDEM_SOURCE_DIR = the source tree.
"""
import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import tomllib

from harness import dask_cluster, pavedem, run_tests, scene_path, skip_without  # tests/py/harness.py

PAVEDEM = os.environ.get("PAVEDEM", "")
SOURCE = os.environ.get("PAVEDEM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
skip_without(["distributed", "optuna"], "pavedem calibrate compaction needs Dask distributed and Optuna (Debian: "
             "python3-distributed python3-optuna)")

TMP = tempfile.mkdtemp(prefix="pavedem_calibrate_compaction_")
ENV = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="passive",
           PYTHONPATH=os.path.join(SOURCE, "python") + os.pathsep + os.environ.get("PYTHONPATH", ""))
SCENE = scene_path("sweep_specimen")
TRUTH = {"material[0].youngs_modulus": 2e8, "interaction[0].friction": 0.5}  # the fixture's own values
PARAMS = ["--param", "material[0].youngs_modulus=1e8:4e8", "--param", "interaction[0].friction=0.2:0.8"]
LAB_SEEDS = (101, 102)


def write(name, text):
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def gmm_curve(folder):
    with open(os.path.join(folder, "gyrations.csv"), newline="") as f:
        return {int(r["gyration"]): float(r["gmm_percent"]) for r in csv.DictReader(f)}


def make_lab():
    """The twin's lab file: the mean %Gmm over LAB_SEEDS at gyrations 0-3, the two runs made side by side."""
    procs = [subprocess.Popen([PAVEDEM, "run", SCENE, "--out", os.path.join(TMP, f"lab-s{s}"), "--threads", "1",
                               "--set", f"simulation.seed={s}"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, env=ENV) for s in LAB_SEEDS]
    assert all(p.wait(timeout=300) == 0 for p in procs)
    curves = [gmm_curve(os.path.join(TMP, f"lab-s{s}")) for s in LAB_SEEDS]
    lines = ["# twin lab curve: sweep_specimen.toml at its own values, mean of seeds 101 and 102",
             "gyration,gmm_percent"]
    lines += [f"{g},{sum(c[g] for c in curves) / len(curves)!r}" for g in range(4)]
    return write("lab.csv", "\n".join(lines) + "\n")


def calibrate(*args, timeout=300):
    return subprocess.run([PAVEDEM, "calibrate", "compaction", *args], capture_output=True, text=True, env=ENV,
                          timeout=timeout)


def evaluations_done(out):
    try:
        with open(os.path.join(out, "evaluations.json")) as f:
            return len(json.load(f)["evaluations"])
    except (OSError, ValueError, KeyError):
        return 0


def test_a_twin_stopped_and_started_again_finds_the_truth():
    lab = make_lab()
    out = os.path.join(TMP, "twin")
    common = ["--lab", lab, "--scene", SCENE, *PARAMS, "--out", out, "--replicates", "2", "--budget", "4",
              "--batch", "2", "--no-plots"]
    t0 = time.time()
    with dask_cluster(TMP, ENV, workers=2) as (address, _):
        p = subprocess.Popen([PAVEDEM, "calibrate", "compaction", *common, "--scheduler", address],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
        while evaluations_done(out) < 2 and p.poll() is None and time.time() - t0 < 200:
            time.sleep(0.05)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
    assert p.returncode == 4, err
    with open(os.path.join(out, "evaluations.json")) as f:
        first = json.load(f)
    kept = {e["id"]: e for e in first["evaluations"]}
    assert len(kept) >= 2, err
    stamps = {name: os.stat(os.path.join(out, "cases", name, "gyrations.csv")).st_mtime_ns
              for name in os.listdir(os.path.join(out, "cases"))
              if os.path.isfile(os.path.join(out, "cases", name, "gyrations.csv"))}
    runs_before = len([r for r in first["runs"].values() if r["status"] == "done"])

    r = calibrate(*common, "--workers", "2")
    assert r.returncode == 0, r.stderr
    minutes = (time.time() - t0) / 60
    assert f"{len(kept)} evaluations done already (kept)" in r.stderr, r.stderr
    made = int(re.search(r"(\d+) runs made in this session", r.stderr).group(1))
    res = json.load(open(os.path.join(out, "calibration.json")))
    assert res["evaluations"] == 9 and res["runs"] == 18, (res["evaluations"], res["runs"])
    assert made == 18 - runs_before, (made, runs_before)  # no run of the first session made again
    for name, stamp in stamps.items():
        assert os.stat(os.path.join(out, "cases", name, "gyrations.csv")).st_mtime_ns == stamp, name
    rows = {row["id"]: row for row in csv.DictReader(open(os.path.join(out, "calibration.csv"), newline=""))}
    for cid, e in kept.items():
        assert rows[cid]["status"] == e["status"] and float(rows[cid]["objective"]) == e["objective"], cid

    # The best objective recomputed from its runs' own files and the lab file.
    best = res["best"]
    with open(lab, newline="") as f:
        lab_curve = {int(row["gyration"]): float(row["gmm_percent"])
                     for row in csv.DictReader(line for line in f if not line.startswith("#"))}
    curves = [gmm_curve(os.path.join(out, "cases", f"{best['id']}-s{s}")) for s in (1, 2)]
    rms = math.sqrt(sum((sum(c[g] for c in curves) / 2 - v) ** 2 for g, v in lab_curve.items()) / len(lab_curve))
    assert abs(rms - best["objective"]) <= 1e-9 * rms, (rms, best["objective"])
    noise = res["objective_noise"]
    assert 0 < noise < 5, noise
    assert best["objective"] <= 2 * math.sqrt(2) * noise, (best, noise)
    sens = {s["parameter"]: s for s in res["sensitivity"]}
    assert sens["material[0].youngs_modulus"]["identifiable"] == "yes", sens
    for key, truth in TRUTH.items():
        lo, hi = res["within_noise"]["ranges"][key]
        assert lo <= truth <= hi or sens[key]["identifiable"] == "no", (key, truth, lo, hi, sens[key])
    with open(os.path.join(out, "sensitivity.csv"), newline="") as f:
        assert {row["parameter"] for row in csv.DictReader(f)} == set(TRUTH)

    calibrated = os.path.join(out, "calibrated.toml")
    c = pavedem("check", calibrated)
    assert c.returncode == 0 and c.stdout.endswith("ok\n"), c.stderr
    scene = tomllib.load(open(calibrated, "rb"))
    assert scene["material"][0]["youngs_modulus"] == best["parameters"]["material[0].youngs_modulus"]
    assert scene["interaction"][0]["friction"] == best["parameters"]["interaction[0].friction"]
    assert scene["gyratory"]["gyrations"] == 3
    print(f"    twin: {res['runs']} runs (+2 lab runs), {minutes:.2f} min in all; best {best['parameters']}, "
          f"objective {best['objective']:.3g}, objective noise {noise:.3g} %Gmm; within-noise ranges "
          f"{res['within_noise']['ranges']}; identifiable: "
          f"{ {k: s['identifiable'] for k, s in sens.items()} }")

    again = calibrate(*common, "--workers", "2")  # everything done: nothing is run
    assert again.returncode == 0 and "0 runs made in this session" in again.stderr, again.stderr


def test_bad_lab_files_are_refused_with_file_line_and_column():
    cases = [
        ("gyration,height\n1,30\n", ":1: missing column 'gmm_percent' or 'height_mm'"),
        ("# lab\ngyration,gmm_percent\n1,85\n2,abc\n", ":4:2: column 'gmm_percent': 'abc' is not a number"),
        ("gyration,gmm_percent\n1,85\n1,86\n", ":3:1: column 'gyration': 1 after 1 (line 2): the gyrations must"),
        ("gmm_percent,gyration\n101,3\n", ":2:1: column 'gmm_percent': 101 %: a %Gmm must lie in (0, 100]"),
        ("gyration,height_mm,weight\n1.5,30,1\n2,29,-1\n", ":2:1: column 'gyration': '1.5' is not a whole number"),
        ("gyration,gmm_percent\n", ": no data rows after the header"),
    ]
    for i, (text, want) in enumerate(cases):
        lab = write(f"bad{i}.csv", text)
        r = calibrate("--lab", lab, "--scene", SCENE, *PARAMS, "--out", os.path.join(TMP, f"bad{i}"))
        assert r.returncode == 2 and f"{lab}{want}" in r.stderr, (text, r.stderr)
        assert not os.path.exists(os.path.join(TMP, f"bad{i}")), "nothing made for a bad input"
    text = "gyration,height_mm,weight\n1.5,30,1\n2,29,-1\n"
    r = calibrate("--lab", write("bad_w.csv", text), "--scene", SCENE, *PARAMS, "--out", os.path.join(TMP, "bad"))
    assert ":3:3: column 'weight': '-1' is not a number >= 0" in r.stderr, r.stderr  # every problem listed


def test_bad_params_are_refused_naming_the_param():
    lab = write("ok.csv", "gyration,gmm_percent\n1,85\n3,86\n")
    cases = [
        ("material[0].youngs_modulu=1e8:4e8", "--param material[0].youngs_modulu=1e8:4e8: the scene refuses "
                                              "material[0].youngs_modulu=100000000.0: "),
        ("interaction[0].friction=-1:0.5", "--param interaction[0].friction=-1:0.5: the scene refuses "
                                           "interaction[0].friction=-1.0: "),
        ("interaction[0].friction=0.5:0.2", "--param interaction[0].friction=0.5:0.2: LO must be < HI"),
        ("interaction[0].friction=0.5", "--param interaction[0].friction=0.5: no ':' in LO:HI"),
        ("simulation.seed=1:5", "--param simulation.seed=1:5: simulation.seed is set by the calibration itself"),
    ]
    for arg, want in cases:
        r = calibrate("--lab", lab, "--scene", SCENE, "--param", arg, "--out", os.path.join(TMP, "badp"))
        assert r.returncode == 2 and want in r.stderr, (arg, r.stderr)
    assert "did you mean 'youngs_modulus'" in calibrate(
        "--lab", lab, "--scene", SCENE, "--param", cases[0][0], "--out", os.path.join(TMP, "badp")).stderr
    assert not os.path.exists(os.path.join(TMP, "badp"))
    r = calibrate("--lab", lab, "--scene", scene_path("glass_spheres_under_a_lid"), *PARAMS, "--out",
                  os.path.join(TMP, "badp"))
    assert r.returncode == 2 and "not a gyratory scene" in r.stderr, r.stderr


if __name__ == "__main__":
    sys.exit(run_tests(dict(globals()), TMP, PAVEDEM))
