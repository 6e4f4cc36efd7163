#!/usr/bin/env python3
"""Sensor fusion through the pavedem command: a twin experiment at small size (a "truth" run with rolling
resistance writes its sensor rotations, noise is added by `pavedem make-lab-file`, a model without rolling resistance
runs without and with fusion of that file), fusion.csv and tracked.csv, the same fusion from a live stream (standard
input, a named pipe, TCP on 127.0.0.1) with malformed and out-of-order rows, a stream that closes early, bad
[fusion] input, and a fused run stopped and resumed.

Run by CTest with Debian's /usr/bin/python3. Environment: PAVEDEM = the built binary. Ends with "N passed, M failed".
"""
import filecmp
import json
import math
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

from harness import pavedem, run_tests, scene_text, stop_mid_gyrations_and_resume  # tests/py/harness.py

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "studies"))
from fusion_twin_experiment import angles, rms, rows  # noqa: E402 (the twin study's measures)
from lib.run_outputs import tracked_relative_rotation  # noqa: E402 (pavedem analyze on tracked.csv)

PAVEDEM = os.environ.get("PAVEDEM", "")
TMP = tempfile.mkdtemp(prefix="pavedem_fusion_")


def specimen(rolling_friction, gyrations):
    """The small gyratory specimen (about 120 stones and a 10 mm sensor in a 40 mm mould, 16 x lab speed) with a
    rolling friction between stones, gyrated `gyrations` times."""
    rolling = f'rolling_friction = {rolling_friction}\nrolling_model = "epsd"\n'
    return scene_text("small_gyratory_specimen", ("every = 0.02", "every = 0.05"),
                      ("friction = 0.5\n", "friction = 0.5\n" + rolling),
                      ("gyrations = 10", f"gyrations = {gyrations}"),
                      ("vtk_at = [0, 10]", "vtk_at = []\ntrack_near = 30"))


# The truth has a rolling friction of 0.3 between stones, the model 0.05. The truth runs one gyration more, so that
# its record covers the model's run although the two reach full pressure (lab time 0 + the ramp) at slightly
# different times.
TRUTH = specimen(0.3, 9)
MODEL = specimen(0.05, 8)

FUSION = """
[fusion]
lab_file = "lab.csv"
rate = 16
q_angle = 1.0
q_omega = 100.0
r_angle = 0.04
r_omega = 4.0
cutoff = 0.02
"""


def write(name, text):
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        f.write(text)
    return path


run = pavedem  # tests/py/harness.py


def once(name, scene_text, *extra):
    """Runs a scene into TMP/name once (later calls reuse it)."""
    out = os.path.join(TMP, name)
    if not os.path.exists(os.path.join(out, "summary.json")):
        r = run("run", write(name + ".toml", scene_text), "--out", out, "--threads", "1", *extra)
        assert r.returncode == 0, r.stderr
    return out


def truth():
    return once("truth", TRUTH)


def lab_file():
    path = os.path.join(TMP, "lab.csv")
    if not os.path.exists(path):
        r = run("make-lab-file", truth(), "--out", path, "--angle-noise", "0.2", "--omega-noise", "2", "--seed", "3")
        assert r.returncode == 0, r.stderr
    return path


def original():
    return once("original", MODEL)


def fused():
    lab_file()
    out = once("fused", MODEL + FUSION)
    return out


def test_make_lab_file_adds_the_stated_noise():
    t = angles(os.path.join(truth(), "sensors.csv"))
    lab = rows(lab_file())
    assert list(lab[0].keys()) == ["time", "sensor", "angle_x_deg", "angle_y_deg", "angle_z_deg", "omega_x", "omega_y",
                                   "omega_z"], lab[0].keys()
    d = [float(r["angle_x_deg"]) - t[round(float(r["time"]), 6)][0] for r in lab]
    sd = math.sqrt(sum(x * x for x in d) / len(d))
    assert 0.17 < sd < 0.23, sd  # 0.2 deg asked, ~500 samples
    again = os.path.join(TMP, "lab_again.csv")
    assert run("make-lab-file", truth(), "--out", again, "--angle-noise", "0.2", "--omega-noise", "2", "--seed",
               "3").returncode == 0
    assert filecmp.cmp(lab_file(), again, shallow=False), "the same seed gives the same file"


def test_twin_experiment_fusion_halves_the_sensor_error():
    tr = angles(os.path.join(truth(), "sensors.csv"))
    orig = angles(os.path.join(original(), "sensors.csv"))
    fu = angles(os.path.join(fused(), "sensors.csv"))
    e_orig, e_fused = rms(orig, tr), rms(fu, tr)
    print(f"    sensor angle RMS error against the truth: original {e_orig:.3f} deg, fused {e_fused:.3f} deg")
    assert e_orig > 1.0, f"the twin is too close to the truth to show anything ({e_orig} deg)"
    assert e_fused <= 0.5 * e_orig, (e_orig, e_fused)


def test_twin_experiment_particles_near_the_sensor_move_toward_the_truth():
    # The Shepard effect: the tracked particles (the 30 nearest to the sensor in the loose placement) of the fused
    # model are nearer the truth's same particles than the unfused model's are, in their angles over time and in
    # their relative rotation per cycle.
    tracked = os.path.join(truth(), "tracked.csv")
    ids = sorted({r["particle"] for r in rows(tracked)})
    assert len(ids) == 30, ids
    better = 0
    total_o = total_f = 0.0
    for pid in ids:
        tr = angles(tracked, "particle", pid)
        eo = rms(angles(os.path.join(original(), "tracked.csv"), "particle", pid), tr)
        ef = rms(angles(os.path.join(fused(), "tracked.csv"), "particle", pid), tr)
        better += ef < eo
        total_o += eo
        total_f += ef
    print(f"    tracked particles, mean RMS angle error against the truth: original {total_o / 30:.1f} deg, fused "
          f"{total_f / 30:.1f} deg; {better} of 30 nearer the truth")
    assert total_f < 0.7 * total_o and better >= 20, (total_o, total_f, better)

    def median_rr(run):  # pavedem's relative rotation per gyration cycle of each tracked particle
        rr = tracked_relative_rotation(run)
        per = [rr[pid] for pid in ids]
        return {k: sorted(c[k] for c in per)[len(per) // 2] for k in per[0]}

    t, o, f = median_rr(truth()), median_rr(original()), median_rr(fused())
    ks = sorted(set(t) & set(o) & set(f))  # the model's cycles (the truth has one more)
    assert len(ks) >= 7, (sorted(t), sorted(o), sorted(f))
    print("    median relative rotation per cycle (deg): truth", [round(t[k]) for k in ks], "original",
          [round(o[k]) for k in ks], "fused", [round(f[k]) for k in ks])
    assert sum(abs(f[k] - t[k]) for k in ks) < 0.5 * sum(abs(o[k] - t[k]) for k in ks)


def test_fusion_csv_and_summary():
    out = fused()
    f = rows(os.path.join(out, "fusion.csv"))
    assert list(f[0].keys()) == ["time", "sensor", "axis", "predicted_deg", "measured_deg", "fused_deg", "gain",
                                 "innovation_deg", "predicted_omega_deg_s", "measured_omega_deg_s",
                                 "fused_omega_deg_s"], f[0].keys()
    assert {r["axis"] for r in f} == {"x", "y", "z"} and {r["sensor"] for r in f} == {"s"}
    times = sorted({float(r["time"]) for r in f})
    steps = [b - a for a, b in zip(times, times[1:])]
    assert all(abs(s - 1 / 16) < 2e-3 for s in steps), "16 Hz of lab time"
    nearer = 0
    for r in f:
        p, m, x, k = (float(r[c]) for c in ("predicted_deg", "measured_deg", "fused_deg", "gain"))
        assert 0 < k < 1, r
        assert abs(float(r["innovation_deg"]) - (m - p)) < 1e-6 * max(1.0, abs(m)), r
        nearer += abs(x - m) <= abs(p - m) + 1e-9
    # The fused angle is nearer the measurement than the prediction was (K also couples angle and rate, so not on
    # every row).
    assert nearer >= 0.9 * len(f), (nearer, len(f))
    s = json.load(open(os.path.join(out, "summary.json")))["fusion"]
    assert s["updates"] >= 16 * 2 * 8 - 5 and s["source"] == "file" and s["sensors"] == ["s"], s
    assert s["rows_used"] > 0 and s["rows_skipped"] == 0 and s["stopped"] == "", s


def test_analysis_compares_original_fused_and_measured():
    out = fused()
    r = run("analyze", out, "--baseline", original())
    assert r.returncode == 0, r.stderr
    assert "warning" not in r.stderr, r.stderr
    for png in ("fusion_relative_rotation.png", "fusion_percent_rr.png", "fusion_angles.png"):
        assert os.path.getsize(os.path.join(out, png)) > 10000, png
    page = open(os.path.join(out, "report.html")).read()
    assert "Sensor fusion: original model, fused model, measurement" in page and original() in page
    a = json.load(open(os.path.join(out, "analysis.json")))["fusion"]
    e = a["sensors"]["s"]
    for k in ("measured", "fused", "original"):
        assert "transition_cycle" in e[k] and e[k]["cycles_analysed"] >= 6, (k, e[k])
    assert e["rms_angle_error_deg"]["fused"] < 0.5 * e["rms_angle_error_deg"]["original"], e
    # The stabilised relative rotation moves toward the measured one. The transition cycle of 8 cycles is poorly
    # determined (a measured curve that rises, then stays flat): here it must stay within a cycle of the measured one;
    # the twin on the main job's specimen in docs/validation.md shows N itself moving to the measured N.
    st = {k: e[k]["stabilised_relative_rotation_deg"] for k in ("measured", "fused", "original")}
    assert abs(st["fused"] - st["measured"]) < 0.5 * abs(st["original"] - st["measured"]), st
    assert abs(e["transition_cycle_error"]["fused"]) <= 1, e
    print(f"    N: measured {e['measured']['transition_cycle']}, fused {e['fused']['transition_cycle']}, original "
          f"{e['original']['transition_cycle']}; stabilised RR measured "
          f"{e['measured']['stabilised_relative_rotation_deg']:.2f}, fused "
          f"{e['fused']['stabilised_relative_rotation_deg']:.2f}, original "
          f"{e['original']['stabilised_relative_rotation_deg']:.2f} deg")
    c = rows(os.path.join(out, "fusion_comparison.csv"))
    assert list(c[0].keys()) == ["sensor", "gyration", "rr_measured_deg", "rr_fused_deg", "rr_original_deg",
                                 "percent_rr_measured", "percent_rr_fused", "percent_rr_original"]
    assert len(c) >= 6 and all(x["rr_original_deg"] != "" for x in c[1:6])


def test_r_estimated_from_the_lab_file_and_a_low_passed_file():
    # make-lab-file added 0.2 deg and 2 deg/s of white noise: estimate_r should find about 0.04 deg^2 and 4 (deg/s)^2
    # (the truth's own fast fluctuations add a little).
    lab_file()
    out = once("estimated", MODEL + FUSION + "estimate_r = true\n")
    s = json.load(open(os.path.join(out, "summary.json")))["fusion"]
    r = s["r"]["s"]
    assert r["estimated"] and all(0.03 < v < 0.07 for v in r["angle_deg2"]), r
    # The rates: at least the 4 (deg/s)^2 added; the truth's own rates fluctuate above the cut-off too (contacts
    # rattle faster than 4 Hz), which the residual method cannot tell from noise.
    assert all(3.0 < v < 100.0 for v in r["omega_deg2_s2"]), r
    assert s["updates"] > 200, s
    tr = angles(os.path.join(truth(), "sensors.csv"))
    e = rms(angles(os.path.join(out, "sensors.csv")), tr)
    print(f"    estimated R: angle {[round(v, 4) for v in r['angle_deg2']]} deg^2, rate "
          f"{[round(v, 2) for v in r['omega_deg2_s2']]} (deg/s)^2; sensor RMS error {e:.2f} deg")
    assert e < 0.5 * rms(angles(os.path.join(original(), "sensors.csv")), tr)
    # Low-passed measurements: R shrinks by the share of white noise the filter passes (about 0.4 at 10 Hz of 50).
    lp = once("lowpassed", MODEL + FUSION + "estimate_r = true\nlowpass_hz = 10\n")
    r2 = json.load(open(os.path.join(lp, "summary.json")))["fusion"]["r"]["s"]
    for a, b in zip(r2["angle_deg2"], r["angle_deg2"]):
        assert 0.2 * b < a < 0.7 * b, (a, b)
    assert rms(angles(os.path.join(lp, "sensors.csv")), tr) < 0.5 * rms(angles(os.path.join(original(), "sensors.csv")), tr)


def stream_rows(extra_bad=False):
    """The lab file's lines, with a malformed and an out-of-order row put in when asked."""
    lines = open(lab_file()).read().splitlines()
    if extra_bad:
        lines.insert(10, "0.1,s,abc,0,0,0,0,0")  # not a number
        lines.insert(20, lines[12])              # a repeated (out-of-order) row
        lines.insert(30, "garbage")
    return "\n".join(lines) + "\n"


def test_live_stream_on_standard_input_equals_the_file_and_skips_bad_rows():
    out = os.path.join(TMP, "stdin")
    scene = write("stream.toml", MODEL + FUSION.replace('lab_file = "lab.csv"\n', ""))
    r = run("run", scene, "--out", out, "--threads", "1", "--sensor-stream", "-", input=stream_rows(True))
    assert r.returncode == 0, r.stderr
    assert "out of order" in r.stderr and "not a number" in r.stderr, r.stderr
    s = json.load(open(os.path.join(out, "summary.json")))["fusion"]
    assert s["source"] == "stream" and s["rows_out_of_order"] == 1 and s["rows_malformed"] == 2, s
    # The same rows, so the same fusion as from the file.
    assert filecmp.cmp(os.path.join(fused(), "fusion.csv"), os.path.join(out, "fusion.csv"), shallow=False)
    assert filecmp.cmp(os.path.join(fused(), "sensors.csv"), os.path.join(out, "sensors.csv"), shallow=False)


def test_live_stream_from_a_named_pipe_that_closes_early_can_end_the_run():
    fifo = os.path.join(TMP, "pipe")
    os.mkfifo(fifo)
    scene = write("stop.toml", MODEL + FUSION.replace('lab_file = "lab.csv"\n', 'on_stream_end = "stop"\n'))
    out = os.path.join(TMP, "fifo")
    lines = stream_rows().splitlines()
    half = lines[: len(lines) // 2]  # about 4 of the 8 gyrations

    def writer():
        with open(fifo, "w") as f:
            for k, line in enumerate(half):
                f.write(line + "\n")
                if k % 100 == 0:
                    f.flush()
                    time.sleep(0.05)

    th = threading.Thread(target=writer)
    th.start()
    r = run("run", scene, "--out", out, "--threads", "1", "--sensor-stream", fifo)
    th.join()
    assert r.returncode == 0, r.stderr
    assert "fusion stops" in r.stderr and "the run ends" in r.stderr, r.stderr
    g = rows(os.path.join(out, "gyrations.csv"))
    assert 2 <= int(g[-1]["gyration"]) < 8, g[-1]
    s = json.load(open(os.path.join(out, "summary.json")))["fusion"]
    assert "no measurement after" in s["stopped"] and s["stream"].startswith("named pipe"), s


def test_a_run_waiting_for_a_silent_stream_stops_on_ctrl_c():
    fifo = os.path.join(TMP, "silent")
    os.mkfifo(fifo)
    scene = write("silent.toml", MODEL + FUSION.replace('lab_file = "lab.csv"\n', ""))
    out = os.path.join(TMP, "silent_run")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.Popen([PAVEDEM, "run", scene, "--out", out, "--threads", "1", "--sensor-stream", fifo],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    # Settling needs no rows; the first update (the start of loading) waits for them, and no row ever comes: the run
    # is blocked there for good, so its 5 s note "waiting for named pipe" marks a point it cannot leave, and the
    # signal sent after the note meets it there whatever the machine's speed.
    t0 = time.time()
    err = b""
    os.set_blocking(p.stderr.fileno(), False)
    while b"waiting for named pipe" not in err:
        assert time.time() - t0 < 120 and p.poll() is None, err
        time.sleep(0.2)
        err += p.stderr.read() or b""
    p.send_signal(signal.SIGINT)
    t1 = time.time()
    p.wait(timeout=30)
    assert p.returncode == 4 and time.time() - t1 < 5, p.returncode
    assert os.path.exists(os.path.join(out, "checkpoint.bin"))


def test_live_stream_over_tcp_on_the_loopback():
    with socket.socket() as probe:  # a free port
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    scene = write("tcp.toml", MODEL + FUSION.replace('lab_file = "lab.csv"\n', ""))
    out = os.path.join(TMP, "tcp")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.Popen([PAVEDEM, "run", scene, "--out", out, "--threads", "1", "--sensor-stream", f"tcp:{port}"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    t0 = time.time()
    while True:
        try:
            c = socket.create_connection(("127.0.0.1", port), timeout=5)
            break
        except OSError:
            assert time.time() - t0 < 30 and p.poll() is None, "pavedem did not listen"
            time.sleep(0.1)
    data = stream_rows().encode()
    for k in range(0, len(data), 4096):  # in chunks that split lines
        c.sendall(data[k:k + 4096])
    c.close()
    _, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    assert filecmp.cmp(os.path.join(fused(), "fusion.csv"), os.path.join(out, "fusion.csv"), shallow=False)
    s = json.load(open(os.path.join(out, "summary.json")))["fusion"]
    assert s["stream"] == f"tcp 127.0.0.1:{port}", s


def test_bad_fusion_input_names_the_key():
    lab_file()
    cases = [
        (FUSION.replace('lab_file = "lab.csv"', 'lab_file = "nope.csv"'), "fusion.lab_file", "nope.csv"),
        (FUSION.replace("rate = 16", "rate = -1"), "fusion.rate", "> 0"),
        (FUSION + "correct = \"some\"\n", "fusion.correct", "all"),
        (FUSION + "r_cov = 5\n", "fusion.r_cov", "positive definite"),
        (FUSION + "[fusion.map]\nnobody = \"s\"\n", "fusion.map.nobody", "no sensor"),
        (FUSION + "shepard_pow = 2\n", "shepard_pow", "shepard_power"),
    ]
    for k, (text, key, words) in enumerate(cases):
        r = run("check", write(f"bad{k}.toml", MODEL + text))
        assert r.returncode == 2, (key, r.stdout, r.stderr)
        assert key in r.stderr and words in r.stderr, (key, r.stderr)
    # A lab file without the model's sensor: said before the run starts.
    other = write("other.csv", "time,sensor,angle_x_deg,angle_y_deg,angle_z_deg\n0,a,0,0,0\n1,a,0,0,0\n"
                  "0,b,0,0,0\n1,b,0,0,0\n")
    r = run("run", write("nosensor.toml", MODEL + FUSION.replace("lab.csv", "other.csv")), "--out",
            os.path.join(TMP, "nosensor"))
    assert r.returncode == 2 and 'no record of sensor "s"' in r.stderr and "a, b" in r.stderr, r.stderr
    assert os.path.exists(other)


def test_regression_the_example_is_this_twin():
    # A regression test: examples/sensors/twin_truth_lab.csv is a file that pavedem made (make-lab-file of this
    # script's truth run, seed 3), so the check is that pavedem still makes what it made then, not that it is right.
    # examples/fusion_twin.toml with that shipped lab file must be the fused run above (same scene, same noisy
    # record, made here again). Any change that moves the truth run fails it: then remake the shipped file from
    # this script's lab_file() (make-lab-file with the options written there) and say why in the commit.
    src = os.environ.get("PAVEDEM_SOURCE_DIR", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    out = os.path.join(TMP, "example")
    r = run("run", os.path.join(src, "examples", "fusion_twin.toml"), "--out", out, "--threads", "1")
    assert r.returncode == 0, r.stderr
    for f in ("sensors.csv", "fusion.csv", "tracked.csv"):
        assert filecmp.cmp(os.path.join(fused(), f), os.path.join(out, f), shallow=False), f


def test_stopped_and_resumed_fused_run_equals_one_left_alone():
    ref = fused()
    out = os.path.join(TMP, "int")
    scene = write("int.toml", MODEL + FUSION)
    # Stopped while it gyrates and fuses, at most 6 of its 9 rows in.
    stop_mid_gyrations_and_resume(scene, out, 6, 9)
    for f in ["fusion.csv", "sensors.csv", "tracked.csv", "gyrations.csv"]:
        assert filecmp.cmp(os.path.join(ref, f), os.path.join(out, f), shallow=False), f"{f} differs"


if __name__ == "__main__":
    raise SystemExit(run_tests(globals(), TMP, PAVEDEM))
