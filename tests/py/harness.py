"""What the tests/py/test_*.py scripts share. The runner: every function named test_* in the calling module is one
check; one line per check, then "N passed, M failed"; the exit status is non-zero when any failed. The temporary
folder is removed when all passed and kept (and named) otherwise. The one reader of the scene fixtures of
tests/data/scenes/ (scene_text, scene_path) and the study fixtures of tests/data/studies/ (study_text). And the signal
tests' way of stopping a run at a known point (stop_when, signal_at). How a test runs the binary (pavedem, run_once).
A Dask cluster on 127.0.0.1 for the tests of `pavedem sweep` and `pavedem calibrate compaction` (dask_cluster).
"""
import contextlib
import os
import shutil
import socket
import signal
import subprocess
import sys
import time
import traceback


SCENES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "scenes")


def scene_path(name):
    """The path of the scene fixture tests/data/scenes/NAME.toml, for pavedem to read as it is."""
    path = os.path.normpath(os.path.join(SCENES, name + ".toml"))
    if not os.path.isfile(path):
        raise FileNotFoundError(path)
    return path


def scene_text(name, *replacements):
    """The text of the scene fixture tests/data/scenes/NAME.toml, with each (old, new) of `replacements` applied in
    turn. Each old text must occur exactly once: one that does not (a fixture edited under a test) raises, rather than
    leaving the test checking something else. Values can also be changed when pavedem reads the scene, with
    `--set KEY=VALUE` on its command line."""
    with open(scene_path(name)) as f:
        return replaced(name, f.read(), replacements)


def replaced(name, text, replacements):
    """TEXT (of the fixture NAME.toml) with each (old, new) of `replacements` applied in turn, each old text occurring
    exactly once (else ValueError)."""
    for old, new in replacements:
        n = text.count(old)
        if n != 1:
            raise ValueError(f"{name}.toml: {old!r} occurs {n} times, not once")
        text = text.replace(old, new)
    return text


STUDIES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "studies")


def study_text(name, *replacements):
    """The text of the study fixture tests/data/studies/NAME.toml (`pavedem sweep`), with its `scene` made an absolute
    path (so that the text can be written anywhere) and then each (old, new) of `replacements` applied as
    scene_text does."""
    path = os.path.normpath(os.path.join(STUDIES, name + ".toml"))
    with open(path) as f:
        text = f.read()
    scene = 'scene = "../scenes/'
    if text.count(scene) != 1:
        raise ValueError(f"{name}.toml: {scene!r} occurs {text.count(scene)} times, not once")
    return replaced(name, text.replace(scene, f'scene = "{os.path.normpath(SCENES)}/'), replacements)


def complete_rows(path):
    """The data rows of a CSV file that are complete (ended by a newline; the header not counted); 0 if it is absent."""
    try:
        with open(path, "rb") as f:
            return max(f.read().count(b"\n") - 1, 0)
    except FileNotFoundError:
        return 0


def stop_when(p, ready, timeout=120):
    """Freezes the running process p (SIGSTOP) at the first moment ready() holds, ready() being checked while p is
    frozen, and returns with p still frozen: send it the signals under test, then resume it with SIGCONT (signal_at).

    This is how the signal tests stop a run at a known point on a machine of any speed. A poll followed by a signal
    lets the run go on between the two, on a fast machine even to its end; here the run cannot move between the check
    and the signal, so the signal meets exactly the state that ready() saw (the rows written, a checkpoint on disk),
    and the test can assert that this state is well before the run's end. Raises if p ends before ready() holds or if
    it does not hold within `timeout` seconds."""
    t0 = time.time()
    while True:
        os.kill(p.pid, signal.SIGSTOP)
        _, status = os.waitpid(p.pid, os.WUNTRACED)
        if not os.WIFSTOPPED(status):
            p.returncode = os.waitstatus_to_exitcode(status)  # reaped here: Popen must not wait for it again
            raise AssertionError(f"the run ended (exit {p.returncode}) before it reached the point to stop it at")
        if ready():
            return
        os.kill(p.pid, signal.SIGCONT)
        assert time.time() - t0 < timeout, f"the run did not reach the point to stop it at in {timeout} s"
        time.sleep(0.01)


def signal_at(p, *signals):
    """Sends the signals to the process p frozen by stop_when, then lets it go on (SIGCONT): they are all pending
    when it resumes, so it handles them before it takes another step."""
    for sig in signals:
        os.kill(p.pid, sig)
    os.kill(p.pid, signal.SIGCONT)


def skip_without(modules, needs):
    """Exits with 77 (CTest: skipped), saying why, unless every module of MODULES imports; NEEDS says what needs them
    and which Debian packages bring them."""
    for m in modules:
        try:
            __import__(m)
        except ImportError as e:
            print(f"skipped: {needs}; not installed ({e}) (scripts/test.sh installs it)")
            print("0 passed, 0 failed, 1 skipped")
            sys.exit(77)


def pavedem(*args, threads="1", timeout=600, **kw):
    """Runs the binary named by $PAVEDEM with ARGS on THREADS OpenMP threads (passive waits); the finished process
    (text output captured)."""
    env = dict(os.environ, OMP_NUM_THREADS=threads, OMP_WAIT_POLICY="passive")
    return subprocess.run([os.environ.get("PAVEDEM", ""), *args], capture_output=True, text=True, env=env,
                          timeout=timeout, **kw)


def run_once(out, scene, *extra):
    """Runs SCENE into the folder OUT on one thread unless a finished run is already there; OUT."""
    if not os.path.exists(os.path.join(out, "summary.json")):
        r = pavedem("run", scene, "--out", out, "--threads", "1", *extra)
        assert r.returncode == 0, r.stderr
    return out


def stop_mid_gyrations_and_resume(scene, out, at_most, total):
    """Runs the gyratory SCENE into OUT on two threads, freezes it once gyrations 0-2 are in gyrations.csv
    (stop_when checks while the run cannot move), checks that it is at most AT_MOST of its TOTAL rows in (the middle
    of the run, on a machine of any speed), stops it there with SIGINT (exit 4, before its end) and resumes it on one
    thread to the end."""
    env = dict(os.environ, OMP_NUM_THREADS="2", OMP_WAIT_POLICY="passive")
    p = subprocess.Popen([os.environ.get("PAVEDEM", ""), "run", scene, "--out", out, "--threads", "2"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    path = os.path.join(out, "gyrations.csv")
    stop_when(p, lambda: complete_rows(path) >= 3)
    n = complete_rows(path)
    assert 3 <= n <= at_most, f"frozen after {n} rows of gyrations.csv, not in the middle"
    signal_at(p, signal.SIGINT)
    _, err = p.communicate(timeout=600)
    assert p.returncode == 4, (p.returncode, err)
    assert complete_rows(path) < total, "the run went on to its end"
    r = pavedem("resume", out, "--threads", "1")
    assert r.returncode == 0, r.stderr


def run_tests(namespace, tmp, binary):
    if not binary or not os.access(binary, os.X_OK):
        print(f"PAVEDEM is not an executable: {binary!r}")
        print("0 passed, 1 failed")
        return 1
    tests = [(n, f) for n, f in namespace.items() if n.startswith("test_") and callable(f)]
    passed = failed = 0
    t0 = time.time()
    for name, fn in tests:
        t = time.time()
        try:
            fn()
        except Exception:  # noqa: BLE001 - every failure is reported, then the next check runs
            failed += 1
            print(f"FAIL {name} ({time.time() - t:.2f} s)")
            traceback.print_exc(file=sys.stdout)
        else:
            passed += 1
            print(f"ok   {name} ({time.time() - t:.2f} s)")
    print(f"({time.time() - t0:.1f} s, files in {tmp})" if failed else f"({time.time() - t0:.1f} s)")
    if not failed:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def dask_cluster(tmp, env, workers=2):
    """A Dask scheduler and `workers` workers (one thread each, with a nanny) on 127.0.0.1, as `dask scheduler` and
    `dask worker` start them on a cluster's hosts; each ends within 300 s by itself and is stopped by its PID at the
    end. `tmp`: the test's temporary folder (logs, the workers' space); `env`: their environment. Yields (address, a
    client of the test's own)."""
    import distributed
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = []
    log = open(os.path.join(tmp, f"dask_{port}.log"), "w")
    client = None
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(port),
             "--no-dashboard", "--idle-timeout", "300"], stdout=log, stderr=log, env=env, start_new_session=True))
        for i in range(workers):
            space = os.path.join(tmp, f"worker_space_{port}_{i}")
            os.makedirs(space)
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address, "--host", "127.0.0.1", "--nthreads",
                 "1", "--no-dashboard", "--memory-limit", "0", "--lifetime", "300s", "--local-directory", space],
                stdout=log, stderr=log, env=env, start_new_session=True))
        client = distributed.Client(address, timeout="60s")
        client.wait_for_workers(workers, timeout=60)
        yield address, client
    finally:
        if client is not None:
            client.close()
        for p in reversed(procs):
            if p.poll() is None:
                os.kill(p.pid, signal.SIGTERM)
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.kill(p.pid, signal.SIGKILL)
                p.wait()
        log.close()
