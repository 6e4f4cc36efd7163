#!/usr/bin/env python3
"""`pavedem sweep` on Dask distributed, and the Python package `pavedem` (python/pavedem/, imported from the source
tree): a 2 x 2 study on a Dask cluster that the test starts on 127.0.0.1, its table checked against each run's own
summary.json and analysis.json; a worker killed with SIGKILL in the middle of a run; a study stopped by SIGINT and
started again (finished runs skipped, rows of another pavedem version refused or run again); the scheduler killed
and the study started again on a new cluster; bad study files;
read_run and read_sweep on real folders.

Run by CTest with Debian's /usr/bin/python3; skipped (exit 77) only where python3-distributed is not installed.
Environment: PAVEDEM = the built binary, PAVEDEM_SOURCE_DIR = the source tree. Ends with "N passed, M failed".
"""
import csv
import json
import logging
import os
import signal
import subprocess
import sys
import tempfile
import time

from harness import complete_rows, run_tests, scene_path, skip_without, study_text  # tests/py/harness.py
from harness import dask_cluster as harness_dask_cluster

PAVEDEM = os.environ.get("PAVEDEM", "")
SOURCE = os.environ.get("PAVEDEM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "python"))
skip_without(["distributed"], "pavedem sweep runs on Dask distributed (Debian: python3-distributed python3-pandas)")
import pavedem  # noqa: E402 (python/pavedem of this source tree)

TMP = tempfile.mkdtemp(prefix="pavedem_sweep_")
ENV = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="passive",
           PYTHONPATH=os.path.join(SOURCE, "python") + os.pathsep + os.environ.get("PYTHONPATH", ""))
OUTPUTS = ("height_final_mm", "gmm_percent_final", "gmm_percent_at_N_ini", "gmm_percent_at_N_des",
           "gmm_percent_at_N_max", "air_voids_percent_final", "transition_cycle.s",
           "stabilised_relative_rotation_deg.s")


def write(name, text):
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        f.write(text)
    return path


GRID = write("grid.toml", study_text("sweep_grid"))  # 4 cases, 1 seed
GRID8 = write("grid8.toml", study_text("sweep_grid", ("replicates = 1", "replicates = 2")))  # 4 cases x 2 seeds


def sweep(*args, timeout=300):
    return subprocess.run([PAVEDEM, "sweep", *args], capture_output=True, text=True, env=ENV, timeout=timeout)


def table(out):
    with open(os.path.join(out, "sweep.csv"), newline="") as f:
        return list(csv.DictReader(f))


def processes():
    """pid -> (parent pid, state letter, argv) of every process now."""
    out = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                rest = f.read().rsplit(")", 1)[1].split()
            with open(f"/proc/{d}/cmdline", "rb") as f:
                argv = [a.decode(errors="replace") for a in f.read().split(b"\0") if a]
        except OSError:
            continue
        out[int(d)] = (int(rest[1]), rest[0], argv)
    return out


def pavedem_runs(marker):
    """The `pavedem run` processes alive (not zombies) whose command line mentions `marker`: pid -> argv."""
    exe = os.path.realpath(PAVEDEM)
    return {pid: argv for pid, (_, state, argv) in processes().items()
            if state != "Z" and len(argv) > 1 and argv[0] == exe and argv[1] == "run" and any(marker in a for a in argv)}


def ended(pid, timeout=10):
    t0 = time.time()
    while time.time() - t0 < timeout:
        p = processes().get(pid)
        if p is None or p[1] == "Z":
            return True
        time.sleep(0.05)
    return False


def dask_cluster(workers=2):
    """A Dask scheduler and `workers` workers on 127.0.0.1 (harness.dask_cluster)."""
    return harness_dask_cluster(TMP, ENV, workers)


def check_rows_against_runs(out, rows):
    """Every row is done and holds its run's own values: summary.json and analysis.json of DIR/cases/CASE-sSEED/ read
    here with json, its seed in summary.json, each varied key that the row gives (and only those) a --set line of
    the run's scene_used.toml, the speed-up the run's own (the scene's 12 where the row gives none)."""
    for r in rows:
        assert r["status"] == "done" and r["exit_code"] == "0" and r["message"] == "", r
        run = os.path.join(out, "cases", f"{r['case']}-s{r['seed']}")
        s = json.load(open(os.path.join(run, "summary.json")))
        a = json.load(open(os.path.join(run, "analysis.json")))
        g = s["gyratory"]
        want = {"height_final_mm": g["height_final_mm"], "gmm_percent_final": g["gmm_percent_final"],
                "air_voids_percent_final": g["air_voids_percent_final"],
                "gmm_percent_at_N_ini": g["gmm_percent_at"]["N_ini"]["gmm_percent"],
                "gmm_percent_at_N_des": g["gmm_percent_at"]["N_des"]["gmm_percent"],
                "gmm_percent_at_N_max": g["gmm_percent_at"]["N_max"]["gmm_percent"],
                "transition_cycle.s": a["sensors"]["s"]["transition_cycle"],
                "stabilised_relative_rotation_deg.s": a["sensors"]["s"]["stabilised_relative_rotation_deg"]}
        for k, v in want.items():
            assert float(r[k]) == v, (r["case"], k, r[k], v)  # the table's text reads back to the same double
        assert s["seed"] == int(r["seed"]) and g["speed_up"] == float(r["gyratory.speed_up"] or 12), (r, s["seed"])
        used = open(os.path.join(run, "scene_used.toml")).read()
        keys = list(r)[1:list(r).index("seed")]  # the varied keys: the columns between case and seed
        for k in keys:
            assert (f"--set {k}={r[k]}\n" in used) == (r[k] != ""), (k, r[k], used[-300:])
        assert float(r["wall_seconds"]) > 0


def test_a_2x2_study_on_a_dask_cluster_gives_the_runs_own_values():
    out = os.path.join(TMP, "grid")
    with dask_cluster() as (address, _):
        r = sweep(GRID, "--out", out, "--scheduler", address, "--store")
    assert r.returncode == 0, r.stderr
    rows = table(out)
    assert [(x["case"], x["seed"]) for x in rows] == [(f"c00{i}", "1") for i in (1, 2, 3, 4)], rows
    # The grid: the last vary table's values change fastest.
    assert [(x["gyratory.speed_up"], x["gyratory.pressure"]) for x in rows] == [
        ("12", "400000.0"), ("12", "600000.0"), ("16", "400000.0"), ("16", "600000.0")]
    header = list(rows[0])
    assert header[:8] == ["case", "gyratory.speed_up", "gyratory.pressure", "seed", "status", "exit_code", "message",
                          "wall_seconds"], header
    assert all(c in header for c in OUTPUTS), header
    check_rows_against_runs(out, rows)
    # The hashes are those `pavedem sweep --list` gives, one per run, all different; the version is this pavedem's.
    listed = sweep(GRID, "--list")
    assert listed.returncode == 0 and listed.stdout.rstrip().endswith("ok"), listed.stderr
    for x in rows:
        assert f"{x['case']} seed {x['seed']}  hash {x['scene_hash']} " in listed.stdout, listed.stdout
    assert len({x["scene_hash"] for x in rows}) == 4
    version = subprocess.run([PAVEDEM, "--version"], capture_output=True, text=True).stdout.strip()
    assert all("pavedem " + x["pavedem_version"] == version for x in rows), (version, rows[0]["pavedem_version"])
    for key in ("gyratory.speed_up", "gyratory.pressure"):
        png = os.path.join(out, "plots", f"{key}.png")
        assert open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n", png
    # read_sweep: the same table as a DataFrame.
    df = pavedem.read_sweep(out)
    assert list(df.columns) == header and len(df) == 4
    assert list(df["case"]) == ["c001", "c002", "c003", "c004"] and list(df["message"]) == [""] * 4
    for i, x in enumerate(rows):
        for k in OUTPUTS + ("gyratory.pressure", "wall_seconds"):
            assert df[k][i] == float(x[k]), (k, df[k][i], x[k])


def test_a_worker_killed_in_the_middle_of_a_run_has_the_run_done_elsewhere():
    out = os.path.join(TMP, "killed")
    with dask_cluster() as (address, client):
        pid_to_worker = {pid: a for a, pid in client.run(os.getpid).items()}
        p = subprocess.Popen([PAVEDEM, "sweep", GRID, "--out", out, "--scheduler", address, "--no-plots"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
        try:
            t0 = time.time()
            runs = {}
            while not runs:  # without --store, each run's folder is in its worker's scratch folder
                assert time.time() - t0 < 120 and p.poll() is None, "no run started"
                runs = pavedem_runs("pavedem-sweep-c00")
                time.sleep(0.02)
            run_pid, argv = next(iter(runs.items()))
            os.kill(run_pid, signal.SIGSTOP)  # frozen, so that it cannot finish between the check and the kill
            run_out = argv[argv.index("--out") + 1]
            assert not os.path.exists(os.path.join(run_out, "summary.json")), "the run had finished"
            worker_pid = processes()[run_pid][0]
            killed = pid_to_worker[worker_pid]
            os.kill(worker_pid, signal.SIGKILL)
            assert ended(run_pid), "the killed worker's pavedem run goes on"
            _, err = p.communicate(timeout=240)
        finally:
            if p.poll() is None:
                p.kill()
    assert p.returncode == 0, err
    rows = table(out)
    assert len(rows) == 4, rows
    check_rows_against_runs(out, rows)  # the runs' files travelled back through Dask into DIR/cases/
    name = os.path.basename(run_out)
    again = [x for x in rows if f"{x['case']}-s{x['seed']}" == name]
    assert len(again) == 1 and again[0]["worker"] != killed, (name, killed, again)
    for x in rows:
        assert os.path.exists(os.path.join(out, "cases", f"{x['case']}-s{x['seed']}", "pavedem.log"))


def test_a_study_stopped_and_started_again_skips_the_finished_runs_and_never_mixes_versions():
    out = os.path.join(TMP, "stopped")
    args = [GRID8, "--out", out, "--workers", "2", "--no-plots"]
    p = subprocess.Popen([PAVEDEM, "sweep", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=ENV)
    csv_path = os.path.join(out, "sweep.csv")
    t0 = time.time()
    while complete_rows(csv_path) < 1:
        assert time.time() - t0 < 120 and p.poll() is None, "no run finished"
        time.sleep(0.02)
    os.kill(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 4, (p.returncode, err)
    first = table(out)
    assert 1 <= len(first) < 8 and all(x["status"] == "done" for x in first), (len(first), err)
    assert not pavedem_runs(out), "runs of the stopped study go on"
    # The folders of the runs cancelled are removed: those left are the finished runs'.
    assert sorted(os.listdir(os.path.join(out, "cases"))) == sorted(f"{x['case']}-s{x['seed']}" for x in first)
    mtime = {f"{x['case']}-s{x['seed']}": os.stat(os.path.join(out, "cases", f"{x['case']}-s{x['seed']}",
                                                                  "summary.json")).st_mtime_ns for x in first}
    # Started again: the finished runs are skipped (their folders untouched, their rows as they were).
    r = sweep(*args)
    assert r.returncode == 0, r.stderr
    assert f"{len(first)} done already (skipped)" in r.stderr, r.stderr
    rows = table(out)
    assert len(rows) == 8
    check_rows_against_runs(out, rows)
    for x in first:
        assert x in rows, x
        run = f"{x['case']}-s{x['seed']}"
        assert os.stat(os.path.join(out, "cases", run, "summary.json")).st_mtime_ns == mtime[run], run
    # A row of another pavedem version is never mixed in: refused (exit 2, the table unchanged), or with
    # --rerun-changed run again with this one (the other rows skipped).
    text = open(csv_path).read()
    fake = text.replace(rows[0]["pavedem_version"], "0.1.0 (commit 0000000)", 1)
    open(csv_path, "w").write(fake)
    r = sweep(*args)
    assert r.returncode == 2 and "0.1.0 (commit 0000000)" in r.stderr and "--rerun-changed" in r.stderr, r.stderr
    assert open(csv_path).read() == fake
    changed = f"{rows[0]['case']}-s{rows[0]['seed']}"  # the first row's version is the one replaced
    before = {n: os.stat(os.path.join(out, "cases", n, "summary.json")).st_mtime_ns
              for n in (f"{x['case']}-s{x['seed']}" for x in rows)}
    r = sweep(*args, "--rerun-changed")
    assert r.returncode == 0 and "7 done already (skipped)" in r.stderr, r.stderr
    again = table(out)
    assert len(again) == 8 and all(x["pavedem_version"] == rows[1]["pavedem_version"] for x in again)
    for n, t in before.items():
        now = os.stat(os.path.join(out, "cases", n, "summary.json")).st_mtime_ns
        assert (now != t) == (n == changed), (n, changed)


def test_a_study_whose_scheduler_is_killed_stops_and_goes_on_with_a_new_cluster():
    out = os.path.join(TMP, "scheduler_killed")
    args = [GRID8, "--out", out, "--no-plots"]
    logging.disable(logging.CRITICAL)  # the test's own client loses the scheduler too: its tracebacks
    with dask_cluster() as (address, _):
        port = address.rsplit(":", 1)[1]
        scheduler = [pid for pid, (_, state, argv) in processes().items() if state != "Z"
                     and "distributed.cli.dask_scheduler" in argv and port in argv]
        assert len(scheduler) == 1, scheduler
        p = subprocess.Popen([PAVEDEM, "sweep", *args, "--scheduler", address], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=ENV)
        try:
            csv_path = os.path.join(out, "sweep.csv")
            t0 = time.time()
            while complete_rows(csv_path) < 1:
                assert time.time() - t0 < 120 and p.poll() is None, "no run finished"
                time.sleep(0.02)
            os.kill(scheduler[0], signal.SIGKILL)
            _, err = p.communicate(timeout=120)
        finally:
            if p.poll() is None:
                p.kill()
    logging.disable(logging.NOTSET)
    # The sweep says it lost the scheduler (exit 1) and keeps the runs finished; the cluster's workers, stopped by
    # their PIDs, leave no run behind.
    assert p.returncode == 1 and "lost the Dask scheduler" in err and "run the same command" in err, (p.returncode,
                                                                                                        err)
    assert "Traceback" not in err, err
    first = table(out)
    assert 1 <= len(first) < 8 and all(x["status"] == "done" for x in first), (len(first), err)
    check_rows_against_runs(out, first)
    t0 = time.time()
    while pavedem_runs("pavedem-sweep-c00") and time.time() - t0 < 20:
        time.sleep(0.1)
    assert not pavedem_runs("pavedem-sweep-c00"), "runs of the lost cluster go on"
    # The same command on a new cluster runs the rest only.
    with dask_cluster() as (address, _):
        r = sweep(*args, "--scheduler", address)
    assert r.returncode == 0 and f"{len(first)} done already (skipped)" in r.stderr, r.stderr
    rows = table(out)
    assert len(rows) == 8
    check_rows_against_runs(out, rows)
    for x in first:
        assert x in rows, x


def test_a_run_that_fails_is_recorded_and_the_study_goes_on():
    # The third case stops at its first sample with contacts: an overlap above max_overlap (pavedem's exit code 3).
    study = write("failing.toml", study_text("sweep_cases", ('"gyratory.pressure" = 5e5', '"gyratory.pressure" = 5e5'
                                                            '\n[[study.case]]\n"simulation.max_overlap" = 1e-6')))
    out = os.path.join(TMP, "failing")
    r = sweep(study, "--out", out, "--workers", "1", "--no-plots")
    assert r.returncode == 3, (r.returncode, r.stderr)
    rows = table(out)
    assert [x["status"] for x in rows] == ["done", "done", "failed"], rows
    check_rows_against_runs(out, rows[:2])
    bad = rows[2]
    log = open(os.path.join(out, "cases", "c003-s1", "pavedem.log")).read()
    first = next(x for x in log.splitlines() if x.startswith("pavedem: simulation failed: "))
    assert bad["exit_code"] == "3" and bad["message"] == first[len("pavedem: "):], (bad, first)
    assert bad["simulation.max_overlap"] == "1e-06" and bad["gyratory.speed_up"] == "", bad
    assert all(bad[k] == "" for k in OUTPUTS), bad
    assert not os.path.exists(os.path.join(out, "cases", "c003-s1", "summary.json"))


def test_bad_study_files_are_reported_with_file_line_and_key():
    cases = [
        (("replicates = 1", "replicate = 1"), "study.replicate", "unknown key (did you mean 'replicates'?)"),
        (('key = "gyratory.speed_up"', 'key = "gyratory.sped_up"'), "study.vary[0].key",
         "unknown key (did you mean 'speed_up'?)"),
        (("values = [12, 16]", "values = 12"), "study.vary[0].values", "expected a list of values"),
        (("values = [12, 16]", "values = [12, -16]"), "study.vary[0].values[1]", "expected a number in [1, 10000]"),
        (('sweep_specimen.toml"', 'no_such_scene.toml"'), "study.scene", "no scene file"),
        (('key = "gyratory.pressure"', 'key = "simulation.seed"'), "study.vary[1].key",
         "simulation.seed is set by study.replicates"),
    ]
    for i, ((old, new), key, says) in enumerate(cases):
        text = study_text("sweep_grid", (old, new))
        path = write(f"bad_{i}.toml", text)
        line = text[:text.index(new)].count("\n") + 1
        out = os.path.join(TMP, f"bad_{i}")
        r = sweep(path, "--out", out)
        assert r.returncode == 2, (key, r.returncode, r.stderr)
        assert f"{path}:{line}: key '{key}': " in r.stderr and says in r.stderr, (key, line, r.stderr)
        assert not os.path.exists(out), "a bad study made its folder"
    # Explicit cases instead of a grid: each its own set of keys; a key that a case does not give is not set.
    r = sweep(write("cases.toml", study_text("sweep_cases")), "--list")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert [x.split("  hash ")[0] for x in lines[:2]] == ["c001 seed 1", "c002 seed 1"] and lines[-1] == "ok", lines
    assert [x.split(" --set ")[1:] for x in lines[:2]] == [
        ["gyratory.speed_up=16", "simulation.seed=1"],
        ["gyratory.speed_up=12", "gyratory.pressure=500000.0", "simulation.seed=1"]], lines


def listening_addresses(pids):
    """The local addresses of the TCP sockets that the processes PIDS listen on (from /proc: IPv4 and IPv6)."""
    inodes = set()
    for pid in pids:
        try:
            for fd in os.listdir(f"/proc/{pid}/fd"):
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
                if link.startswith("socket:["):
                    inodes.add(link[8:-1])
        except OSError:
            continue  # a process that ended meanwhile
    out = []
    for table, width in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        with open(table) as f:
            for line in f.readlines()[1:]:
                cells = line.split()
                if cells[3] == "0A" and cells[9] in inodes:  # state LISTEN
                    out.append(cells[1].split(":")[0][:width])
    return out


def descendants(pid):
    """PID and every process below it."""
    children = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open(f"/proc/{name}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
                children.setdefault(ppid, []).append(int(name))
            except (OSError, IndexError, ValueError):
                continue
    stack, seen = [pid], []
    while stack:
        p = stack.pop()
        seen.append(p)
        stack.extend(children.get(p, []))
    return seen


def test_the_local_cluster_listens_on_the_loopback_only():
    import dask
    import distributed
    from pavedem.sweep import DaskRunner
    plan = {"scheduler": "", "workers": 2, "retries": 0}
    runner = DaskRunner(plan, lambda m: None)
    assert runner.open(dask, distributed, 2) == 0
    try:
        runner.client.wait_for_workers(2, timeout=60)
        addresses = listening_addresses(descendants(os.getpid()))
        assert len(addresses) >= 3, addresses  # the scheduler and two workers at least
        loopback = {"0100007F", "00000000000000000000000001000000"}  # 127.0.0.1 and ::1 as /proc writes them
        assert set(addresses) <= loopback, f"listening beyond the loopback: {addresses}"
    finally:
        runner.close()


def test_read_run_gives_a_run_folders_tables_and_dicts():
    out = os.path.join(TMP, "run")
    r = subprocess.run([PAVEDEM, "run", scene_path("sweep_specimen"), "--out", out, "--threads", "1"],
                       capture_output=True, text=True, env=ENV)
    assert r.returncode == 0, r.stderr
    run = pavedem.read_run(out)
    assert pavedem.__file__.startswith(os.path.join(os.path.abspath(SOURCE), "python")), pavedem.__file__
    assert run.summary == json.load(open(os.path.join(out, "summary.json")))
    assert run.analysis == json.load(open(os.path.join(out, "analysis.json")))
    for name, file in (("gyrations", "gyrations.csv"), ("layers", "layers.csv"), ("sensors", "sensors.csv"),
                       ("relative_rotation", "relative_rotation.csv"), ("walls", "walls.csv"),
                       ("energy", "energy.csv")):
        df = getattr(run, name)
        with open(os.path.join(out, file), newline="") as f:
            want = list(csv.DictReader(f))
        assert list(df.columns) == list(want[0]) and len(df) == len(want) > 0, (name, len(df), len(want))
        for c in df.columns:
            for got, w in zip(df[c], (x[c] for x in want)):
                if c in ("sensor", "wall", "source"):
                    assert got == w, (name, c, got, w)  # names stay strings
                else:
                    assert got == float(w), (name, c, got, w)
    assert run.particles is None and run.table("no_such_table") is None  # particles = false in the scene
    # A lab file's leading '#' line is skipped.
    lab = os.path.join(TMP, "lab.csv")
    r = subprocess.run([PAVEDEM, "make-lab-file", out, "--out", lab], capture_output=True, text=True, env=ENV)
    assert r.returncode == 0 and open(lab).readline().startswith("#"), r.stderr
    df = pavedem.read_table(lab)
    assert df.columns[0] == "time" and len(df) == len(run.sensors)


if __name__ == "__main__":
    sys.exit(run_tests(globals(), TMP, PAVEDEM))
