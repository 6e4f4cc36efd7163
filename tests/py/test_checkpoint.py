#!/usr/bin/env python3
"""Checkpoints, resume, signals and unstable runs of the pavedem command.

Run by CTest with Debian's /usr/bin/python3. Environment: PAVEDEM = the built binary. Ends with "N passed, M failed".
"""
import filecmp
import json
import os
import signal
import struct
import subprocess
import sys
import tempfile
import time

from harness import (complete_rows, pavedem, run_once, run_tests, scene_path, scene_text,  # tests/py/harness.py
                     signal_at, stop_when)

PAVEDEM = os.environ.get("PAVEDEM", "")
TMP = tempfile.mkdtemp(prefix="pavedem_ckpt_")
FILES = ["particles.csv", "energy.csv", "walls.csv", "particles.pvd", "walls.pvd"]

# 1500 polydisperse spheres poured into a mould under a servo-controlled lid: contact history, a servo state,
# Morton renumbering and VTK series all have to survive a checkpoint.
SCENE = "spheres_poured_under_a_servo_lid"


def scene_file():
    return scene_path(SCENE)


run = pavedem  # tests/py/harness.py


def reference():
    return run_once(os.path.join(TMP, "ref"), scene_file())


def assert_same(a, b):
    for f in FILES:
        assert filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False), f"{f} differs"


ROWS = 25  # samples of energy.csv in the whole run: t = 0 to 0.12 s every 0.005 s


def interrupt_after(args, rows, *signals, checkpoint=False, threads="2"):
    """Runs pavedem with `args`, freezes it once energy.csv has `rows` samples (and a periodic checkpoint is on disk,
    if asked), sends it `signals` there and returns its exit code and standard error. The check is made while the
    run is frozen (harness.stop_when), so the signals meet a run that is known to be well before its end (at most
    20 of its 25 samples written), however fast or slow the machine. Also returns the seconds from the signals to the
    exit."""
    env = dict(os.environ, OMP_NUM_THREADS=threads, OMP_WAIT_POLICY="passive")
    p = subprocess.Popen([PAVEDEM, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    out = args[args.index("--out") + 1]
    stop_when(p, lambda: complete_rows(os.path.join(out, "energy.csv")) >= rows
              and (not checkpoint or os.path.exists(os.path.join(out, "checkpoint.bin"))))
    at = complete_rows(os.path.join(out, "energy.csv"))
    assert at <= ROWS - 5, f"frozen at {at} of {ROWS} samples, not well before the end"
    t0 = time.time()
    signal_at(p, *signals)
    _, err = p.communicate(timeout=600)
    return p.returncode, err, time.time() - t0


def test_sigint_writes_checkpoint_exits_4_and_resume_is_bit_identical():
    ref = reference()
    out = os.path.join(TMP, "int")
    code, err, _ = interrupt_after(["run", scene_file(), "--out", out, "--threads", "2"], 8, signal.SIGINT)
    assert code == 4, (code, err)
    assert "checkpoint written" in err and "pavedem resume" in err, err
    assert os.path.exists(os.path.join(out, "checkpoint.bin"))
    r = run("resume", out, "--threads", "1")  # resumed on another thread count
    assert r.returncode == 0, r.stderr
    assert_same(ref, out)


def test_sigterm_too():
    out = os.path.join(TMP, "term")
    code, err, _ = interrupt_after(["run", scene_file(), "--out", out], 5, signal.SIGTERM)
    assert code == 4, (code, err)
    assert run("resume", out).returncode == 0
    assert_same(reference(), out)


def test_a_second_signal_waits_for_the_checkpoint_and_the_run_still_exits_4_soon():
    # SIGINT and SIGTERM (one handler serves both) sent together to the frozen run, as `timeout` or a batch scheduler
    # sends to a process group: the run handles both before another step; the second changes nothing, so the run
    # still ends after that step with a whole checkpoint (never a .tmp alone) and resumes bit for bit. Two SIGINTs
    # would merge into one while pending, hence two kinds.
    ref = reference()
    out = os.path.join(TMP, "twice")
    code, err, seconds = interrupt_after(["run", scene_file(), "--out", out, "--threads", "1"], 5, signal.SIGINT,
                                         signal.SIGTERM, threads="1")
    assert code == 4, (code, err)
    assert seconds < 5.0, seconds
    assert "checkpoint written" in err and os.path.exists(os.path.join(out, "checkpoint.bin")), err
    assert not os.path.exists(os.path.join(out, "checkpoint.bin.tmp"))
    r = run("resume", out)
    assert r.returncode == 0, r.stderr
    assert_same(ref, out)


def test_killed_run_resumes_from_its_last_periodic_checkpoint_without_duplicate_rows():
    ref = reference()
    out = os.path.join(TMP, "kill")
    code, err, _ = interrupt_after(["run", scene_file(), "--out", out, "--checkpoint-every", "0.01"], 10, signal.SIGKILL,
                                checkpoint=True)
    assert code == -signal.SIGKILL, (code, err)
    # Every row written before the kill is complete (files are flushed at each sample).
    with open(os.path.join(out, "energy.csv")) as f:
        text = f.read()
    assert text.endswith("\n") and all(len(l.split(",")) == 5 for l in text.splitlines()), "a half-written row"
    assert os.path.exists(os.path.join(out, "checkpoint.bin")), "no periodic checkpoint was written"
    r = run("resume", out)
    assert r.returncode == 0, r.stderr
    assert_same(ref, out)


def test_resume_with_set_goes_on_with_the_new_values_and_says_so():
    # A run stopped at 0.06 s with a checkpoint at 0.05 s, resumed twice: with the duration put back (the files
    # equal an uninterrupted run's), and with the friction changed as well (the run goes on with it, and
    # scene_used.toml and summary.json say from when).
    ref = reference()
    short = os.path.join(TMP, "short")
    r = run("run", scene_file(), "--out", short, "--set", "simulation.duration=0.06", "--checkpoint-every", "0.05")
    assert r.returncode == 0, r.stderr
    same, other = os.path.join(TMP, "resumed_same"), os.path.join(TMP, "resumed_other")
    for d in (same, other):
        subprocess.run(["cp", "-r", short, d], check=True)
    r = run("resume", same, "--set", "simulation.duration=0.12")
    assert r.returncode == 0, r.stderr
    assert_same(ref, same)
    r = run("resume", other, "--set", "simulation.duration=0.12", "--set", "interaction[0].friction=0.1")
    assert r.returncode == 0, r.stderr
    assert not filecmp.cmp(os.path.join(ref, "particles.csv"), os.path.join(other, "particles.csv"), shallow=False)
    with open(os.path.join(other, "summary.json")) as f:
        summary = json.load(f)
    assert summary["resumed"] and summary["resumed_with"] == ["simulation.duration=0.12", "interaction[0].friction=0.1"]
    (first,) = summary["resumes"]
    assert abs(first["time_s"] - 0.05) < 1e-6 and first["step"] > 0, first
    assert first["set"] == ["simulation.duration=0.12", "interaction[0].friction=0.1"], first
    with open(os.path.join(other, "scene_used.toml")) as f:
        head = f.read().splitlines()[:5]
    assert head[1] == "# with --set simulation.duration=0.06", head
    assert head[2].startswith("# resumed at t = 0.05") and head[3].endswith("with --set interaction[0].friction=0.1"), head
    # Resumed again from the same checkpoint (the resume above wrote none): the run is redone from 0.05 s, so the
    # first resume's notes give way to this one's.
    r = run("resume", other, "--set", "simulation.duration=0.12", "--set", "interaction[0].friction=0.2",
            "--checkpoint-every", "0.05")
    assert r.returncode == 0, r.stderr
    with open(os.path.join(other, "summary.json")) as f:
        summary = json.load(f)
    (again,) = summary["resumes"]
    assert again["step"] == first["step"] and again["set"] == ["simulation.duration=0.12", "interaction[0].friction=0.2"]
    with open(os.path.join(other, "scene_used.toml")) as f:
        text = f.read()
    assert "friction=0.1" not in text and text.count("# resumed at") == 2, text[:400]
    # And once more, from the checkpoint at 0.1 s that this resume wrote: both resumes are listed, in order.
    r = run("resume", other, "--set", "interaction[0].friction=0.3")
    assert r.returncode == 0, r.stderr
    with open(os.path.join(other, "summary.json")) as f:
        summary = json.load(f)
    assert summary["resumed_with"] == ["interaction[0].friction=0.3"], summary
    assert [e["set"] for e in summary["resumes"]] == [again["set"], ["interaction[0].friction=0.3"]], summary
    assert abs(summary["resumes"][1]["time_s"] - 0.1) < 1e-3 and summary["resumes"][1]["step"] > again["step"]
    r = run("resume", other, "--set", "interaction[0].frictoin=0.1")
    assert r.returncode == 2 and "frictoin" in r.stderr and "friction" in r.stderr, (r.returncode, r.stderr)


def test_wall_clock_checkpoint_interval_is_accepted():
    out = os.path.join(TMP, "wallck")
    # 6 ms of wall clock: a run of 0.05 s simulated lasts far longer on any machine.
    r = run("run", scene_file(), "--out", out, "--checkpoint-every", "0.0001min", "--set", "simulation.duration=0.05")
    assert r.returncode == 0, r.stderr
    assert os.path.exists(os.path.join(out, "checkpoint.bin"))
    r = run("run", scene_file(), "--out", out, "--checkpoint-every", "often")
    assert r.returncode == 2 and "checkpoint-every" in r.stderr, r.stderr


def make_interrupted(name):
    out = os.path.join(TMP, name)
    code, err, _ = interrupt_after(["run", scene_file(), "--out", out], 5, signal.SIGINT)
    assert code == 4, (code, err)
    return out, os.path.join(out, "checkpoint.bin")


def fnv1a(data):
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def test_corrupt_checkpoint_is_refused():
    out, ck = make_interrupted("corrupt")
    data = bytearray(open(ck, "rb").read())
    data[len(data) // 2] ^= 0xFF
    open(ck, "wb").write(data)
    r = run("resume", out)
    assert r.returncode == 2 and "corrupt" in r.stderr, r.stderr


def test_truncated_checkpoint_is_refused():
    out, ck = make_interrupted("trunc")
    data = open(ck, "rb").read()
    open(ck, "wb").write(data[: len(data) - 100])
    r = run("resume", out)
    assert r.returncode == 2 and "truncated" in r.stderr, r.stderr


def test_checkpoint_of_another_version_is_refused():
    out, ck = make_interrupted("version")
    data = open(ck, "rb").read()
    header, payload = data[:32], bytearray(data[32:])
    n = struct.unpack_from("<Q", payload, 0)[0]
    version = payload[8 : 8 + n].decode()
    new = b"9" * len(version)
    payload[8 : 8 + n] = new
    header = header[:24] + struct.pack("<Q", fnv1a(payload))
    open(ck, "wb").write(header + payload)
    r = run("resume", out)
    assert r.returncode == 2 and "written by pavedem 999" in r.stderr, r.stderr
    r = run("resume", os.path.join(TMP, "nothing-here"))
    assert r.returncode == 2 and "no checkpoint" in r.stderr, r.stderr


def test_unstable_run_stops_with_a_message_and_keeps_the_last_good_state():
    # A lid driven down at 50 m/s through the bed: particles are crushed into it far beyond any sane overlap.
    out = os.path.join(TMP, "unstable")
    text = scene_text(SCENE, ('motion = { type = "servo", force = 2.0, max_velocity = 0.1 }',
                         'motion = { type = "velocity", velocity = [0, 0, -50], start = 0.02 }'))
    path = os.path.join(TMP, "unstable.toml")
    open(path, "w").write(text)
    r = run("run", path, "--out", out)
    assert r.returncode == 3, (r.returncode, r.stderr)
    assert ("overlap" in r.stderr or "left all walls" in r.stderr) and "particle" in r.stderr, r.stderr
    assert "t = " in r.stderr and "position" in r.stderr and "likely" in r.stderr, r.stderr
    assert "last good state is kept" in r.stderr, r.stderr
    assert os.path.exists(os.path.join(out, "checkpoint.bin"))
    # The files written before the failure are intact.
    with open(os.path.join(out, "energy.csv")) as f:
        lines = f.read().splitlines()
    assert len(lines) > 2 and all(len(l.split(",")) == 5 for l in lines)


def test_a_full_disk_is_reported_before_the_run():
    # A 64 KiB file system (tmpfs, needs root; skipped otherwise) cannot take this run's files.
    mnt = os.path.join(TMP, "tiny")
    os.makedirs(mnt)
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", mnt]).returncode != 0:
        print("  (skipped: cannot mount a small tmpfs here)")
        return
    try:
        r = run("run", scene_file(), "--out", os.path.join(mnt, "run"))
        assert r.returncode == 2 and "MB free" in r.stderr and "will write about" in r.stderr, r.stderr
        assert not os.path.exists(os.path.join(mnt, "run", "particles.csv")), "refused runs write nothing"
    finally:
        subprocess.run(["umount", mnt])


if __name__ == "__main__":
    sys.exit(run_tests(globals(), TMP, PAVEDEM))
