"""The driver of `pavedem sweep` (docs/sweep.md): `python3 -m pavedem.sweep DIR/sweep_plan.json`.

`pavedem sweep` reads and checks the study file, writes the plan (every run: case, seed, overrides, scene hash, and
the options) and starts this module, which runs the plan on Dask distributed: a local cluster of worker processes,
or the scheduler named by --scheduler. Each run is a task, run_case(), that calls `pavedem run` on a worker and
sends back the row of sweep.csv (and, without a shared file system, the run's small files). The driver writes
DIR/sweep.csv atomically after each finished run, so a stop loses nothing written; a run the table already holds
as done, with the same scene hash and pavedem version, is not run again.

Exit codes (those of the pavedem command): 0 every run done, 3 some failed (the table says why), 4 stopped by
SIGINT/SIGTERM (runs in flight cancelled, the table holds those finished), 2 the folder holds results of another
scene or pavedem version (or another sweep is running in it), 1 anything else (Dask missing, the scheduler lost).
"""
import ctypes
import fcntl
import logging
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import uuid

from . import sweep_table
from .runs import read_json

# Files of a run sent back to the driver when the workers do not see the sweep folder (no --store).
SMALL_FILES = ("summary.json", "analysis.json", "scene_used.toml", "gyrations.csv", "relative_rotation.csv",
               "pavedem.log")
SMALL_FILE_LIMIT = 16 << 20  # bytes; a larger one stays behind (it is deleted with the worker's scratch folder)

_libc = ctypes.CDLL(None, use_errno=True)
_PR_SET_PDEATHSIG = 1


def _die_with_parent():
    """In the child, before exec: SIGKILL when the worker that started it dies (a killed worker leaves no run)."""
    _libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def run_name(case, seed):
    """A run's folder under DIR/cases/."""
    return f"{case}-s{seed}"


def failure_line(log, rc):
    """The first line of pavedem's error message in its output, else its last line, else the exit code."""
    lines = [line for line in log.splitlines() if line.strip()]
    for line in lines:
        for lead in ("pavedem: error: ", "pavedem: simulation failed: ", "pavedem: stopped"):
            if line.startswith(lead):
                return line[len("pavedem: "):]
    return lines[-1] if lines else f"pavedem exited with code {rc}"


def run_version(summary):
    """The version line of the pavedem that wrote this summary.json, as `pavedem --version` gives it."""
    v = summary.get("pavedem_version", "?")
    return f"{v} (commit {summary.get('git_commit', 'unknown')}{', modified' if summary.get('git_modified') else ''})"


_binary_versions = {}


def binary_version(pavedem):
    if pavedem not in _binary_versions:
        try:
            r = subprocess.run([pavedem, "--version"], capture_output=True, text=True, timeout=60)
            _binary_versions[pavedem] = r.stdout.strip().removeprefix("pavedem ")
        except OSError as e:
            _binary_versions[pavedem] = f"not runnable ({e})"
    return _binary_versions[pavedem]


def _stop_requested(event, worker, key):
    """Whether the run should end: the sweep was stopped (its event set), or the scheduler released the task (the
    driver's client is gone or cancelled it: the worker marks a task it is running "cancelled")."""
    try:
        ts = worker.state.tasks.get(key)
        if ts is not None and ts.state == "cancelled":
            return True
    except Exception:  # noqa: BLE001 - a worker without that state: the event alone
        pass
    try:
        return event.is_set()
    except Exception:  # noqa: BLE001 - the scheduler out of reach: go on; a worker that loses it ends, and the run too
        return False


def run_case(spec):
    """A Dask task: one run of the sweep, on the worker that runs it. Returns the run's result: status ("done",
    "failed", or "cancelled" when the sweep was stopped), exit_code, message, wall_seconds, values (the outputs),
    worker, and files (with no shared folder) or None. Raises, so that Dask runs it again, when pavedem was stopped by
    a signal that was not the sweep's (the worker is being shut down) or killed."""
    import distributed

    worker = distributed.get_worker()
    key = worker.get_current_task()
    stop = distributed.Event(spec["stop_event"], client=worker.client)
    result = {"case": spec["case"], "seed": spec["seed"], "worker": worker.address, "values": {}, "files": None,
              "exit_code": None, "message": "", "wall_seconds": None}
    if _stop_requested(stop, worker, key):
        return {**result, "status": "cancelled"}
    pavedem = spec["pavedem"]
    have = binary_version(pavedem)
    if have != spec["pavedem_version"]:
        return {**result, "status": "failed",
                "message": f"the worker's pavedem ({pavedem}) is {have}, the study's {spec['pavedem_version']}"}
    name = run_name(spec["case"], spec["seed"])
    scratch = tempfile.mkdtemp(prefix=f"pavedem-sweep-{name}-", dir=getattr(worker, "local_directory", None))
    try:
        # The run's folder: under DIR/cases/ where this worker sees DIR, else in its scratch folder.
        folder = os.path.join(spec["out"], "cases", name) if spec["store"] else os.path.join(scratch, name)
        os.makedirs(folder, exist_ok=True)
        scene = spec["scene"]
        try:
            with open(scene) as f:
                same = f.read() == spec["scene_text"]
        except OSError:
            same = False
        if not same:  # this host does not see the scene file: its text travelled with the task
            scene = os.path.join(scratch, os.path.basename(spec["scene"]))
            with open(scene, "w") as f:
                f.write(spec["scene_text"])
        cmd = [pavedem, "run", scene, "--out", folder, "--overwrite", "--threads", str(spec["threads"])]
        for o in spec["overrides"]:
            cmd += ["--set", o]
        log_path = os.path.join(folder, "pavedem.log")
        t0 = time.monotonic()
        with open(log_path, "w") as log:
            proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                    preexec_fn=_die_with_parent, start_new_session=True)
            while True:
                try:
                    proc.wait(timeout=0.5)
                    break
                except subprocess.TimeoutExpired:
                    pass
                if _stop_requested(stop, worker, key):
                    os.killpg(proc.pid, signal.SIGKILL)  # pavedem and its plotting child (its own session)
                    proc.wait()
                    shutil.rmtree(folder, ignore_errors=True)
                    return {**result, "status": "cancelled"}
        wall = time.monotonic() - t0
        rc = proc.returncode
        with open(log_path, errors="replace") as f:
            log_text = f.read()
        if rc < 0 or rc == 4:
            shutil.rmtree(folder, ignore_errors=True)
            raise RuntimeError(f"pavedem run of {name} on {worker.address} was stopped by a signal "
                               f"({'signal ' + str(-rc) if rc < 0 else 'exit code 4'}): {failure_line(log_text, rc)}")
        result.update(exit_code=rc, wall_seconds=wall)
        if rc == 0:
            summary = read_json(os.path.join(folder, "summary.json"))
            made_by = run_version(summary)
            if made_by != spec["pavedem_version"]:
                result.update(status="failed", message=f"run by pavedem {made_by}, not the study's "
                                                        f"{spec['pavedem_version']}")
            else:
                result.update(status="done", values=sweep_table.run_values(
                    summary, read_json(os.path.join(folder, "analysis.json"))))
        else:
            result.update(status="failed", message=failure_line(log_text, rc))
        if not spec["store"]:
            files = {}
            for f in SMALL_FILES:
                p = os.path.join(folder, f)
                if os.path.isfile(p) and os.path.getsize(p) <= SMALL_FILE_LIMIT:
                    with open(p, "rb") as fh:
                        files[f] = fh.read()
            result["files"] = files
        return result
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def lock_folder(out, name, what):
    """An exclusive lock on OUT/NAME, held while the returned file stays open; None, after saying so, when another
    WHAT holds it."""
    lock = open(os.path.join(out, name), "w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        lock.close()
        print(f"pavedem: error: another {what} is running in {out}", file=sys.stderr)
        return None
    return lock


def say(text):
    print(f"pavedem: sweep: {text}", file=sys.stderr, flush=True)


class Driver:
    def __init__(self, plan):
        self.plan = plan
        self.out = plan["out"]
        self.keys = plan["keys"]
        self.version = plan["pavedem_version"]
        self.table_path = os.path.join(self.out, "sweep.csv")
        self.rows = {}  # (case, seed) -> row (dict)
        self.stop_signal = 0

    def on_signal(self, sig, _frame):
        if not self.stop_signal:
            self.stop_signal = sig
            say(f"stopping (signal {sig}): the runs in flight are cancelled, the table keeps those finished")

    def write_table(self):
        sweep_table.write_table(self.table_path, self.keys, list(self.rows.values()))

    def reconcile(self):
        """Takes the rows of an earlier session's sweep.csv; returns the runs still to do, or None after a conflict
        (a row from another scene or pavedem version, refused unless rerun_changed)."""
        planned = {(r["case"], int(r["seed"])): r for r in self.plan["runs"]}
        conflicts = []
        for row in sweep_table.read_rows(self.table_path):
            key = (row.get("case", ""), int(row.get("seed") or 0))
            p = planned.get(key)
            if p is None or row.get("scene_hash") != p["hash"] or row.get("pavedem_version") != self.version:
                conflicts.append((row, p))
            elif row.get("status") in ("done", "failed"):
                self.rows[key] = row
        if conflicts and not self.plan["rerun_changed"]:
            lines = []
            for row, p in conflicts[:5]:
                what = (f"{row.get('case')} seed {row.get('seed')}: not a run of this study" if p is None else
                        f"{row.get('case')} seed {row.get('seed')}: scene hash {row.get('scene_hash')} by pavedem "
                        f"{row.get('pavedem_version')}, this study's is {p['hash']} by pavedem {self.version}")
                lines.append("  " + what)
            more = f"\n  ... and {len(conflicts) - 5} more" if len(conflicts) > 5 else ""
            print(f"pavedem: error: {self.table_path} holds {len(conflicts)} rows of another scene, study or pavedem "
                  f"version:\n" + "\n".join(lines) + more + "\nrun it again with --rerun-changed to run those "
                  "cases again with this one (their rows and folders are replaced), or give another --out",
                  file=sys.stderr)
            return None
        if conflicts:
            say(f"{len(conflicts)} rows of another scene, study or pavedem version dropped; their cases run again")
        return [p for key, p in planned.items() if self.rows.get(key, {}).get("status") != "done"]

    def record(self, p, res):
        row = {"case": p["case"], "seed": p["seed"], **p["values"],
               "status": res["status"], "exit_code": res["exit_code"], "message": res["message"],
               "wall_seconds": res["wall_seconds"], **res["values"], "worker": res.get("worker"),
               "scene_hash": p["hash"], "pavedem_version": self.version}
        self.rows[(p["case"], p["seed"])] = row
        if res.get("files") is not None:
            write_run_files(self.out, run_name(p["case"], p["seed"]), res["files"])
        self.write_table()

    def counts(self):
        done = sum(1 for r in self.rows.values() if r.get("status") == "done")
        failed = sum(1 for r in self.rows.values() if r.get("status") == "failed")
        return done, failed

    def run(self):
        plan = self.plan
        try:
            import dask
            import distributed
        except ImportError as e:
            print(f"pavedem: error: pavedem sweep needs Dask distributed (Debian: apt-get install python3-distributed "
                  f"python3-pandas): {e}", file=sys.stderr)
            return 1
        lock = lock_folder(self.out, "sweep.lock", "pavedem sweep")
        if lock is None:
            return 2
        signal.signal(signal.SIGINT, self.on_signal)
        signal.signal(signal.SIGTERM, self.on_signal)
        pending = self.reconcile()
        if pending is None:
            return 2
        self.write_table()
        total = len(plan["runs"])
        n_cases = len({r["case"] for r in plan["runs"]})
        skipped = total - len(pending)
        where = (f"the Dask scheduler at {plan['scheduler']}" if plan["scheduler"] else
                 f"a local cluster of {min(plan['workers'], max(len(pending), 1))} workers")
        say(f"{total} runs ({n_cases} cases x {plan['replicates']} seeds)"
            + (f", {skipped} done already (skipped)" if skipped else "")
            + f"; on {where}, {plan['threads_per_case']} thread(s) per run; table {self.table_path}")
        t0 = time.monotonic()
        code = self.run_on_dask(dask, distributed, pending) if pending else 0
        done, failed = self.counts()
        if code == 0 and self.stop_signal:
            code = 4
        if code == 0 and plan["plots"] and done:
            try:
                from .sweep_plots import plot_sweep
                made = plot_sweep(self.out, self.keys, sorted(self.rows.values(), key=sweep_table.sort_key))
                if made:
                    say(f"plots in {os.path.join(self.out, 'plots')}")
            except ImportError as e:
                say(f"no plots (needs python3-matplotlib): {e}")
        if done:
            from .cir import write_cir
            for path in write_cir(self.out, self.keys, list(self.rows.values())):
                say(f"compaction increase ratio in {path}")
        say(f"{done} of {total} runs done, {failed} failed, in {time.monotonic() - t0:.1f} s; table in "
            f"{self.table_path}")
        if code == 4:
            say("stopped: the same command again runs the rest")
        if code == 0 and failed:
            code = 3
        return code

    def run_on_dask(self, dask, distributed, pending):
        plan = self.plan
        runner = DaskRunner(plan, say)
        code = runner.open(dask, distributed, len(pending))
        if code:
            return code
        try:
            return runner.run(pending, self.on_result, lambda: bool(self.stop_signal))
        finally:
            runner.close()

    def on_result(self, p, res):
        self.record(p, res)
        done, failed = self.counts()
        wall = f" in {res['wall_seconds']:.1f} s" if res.get("wall_seconds") is not None else ""
        say(f"{run_name(p['case'], p['seed'])} {res['status']}{wall}"
            + (f": {res['message']}" if res["message"] else "")
            + f" [{done + failed} of {len(self.plan['runs'])}]")


class DaskRunner:
    """Runs lists of runs (dicts with case, seed, overrides, hash) as run_case() tasks on a Dask cluster: a local one
    of plan["workers"] processes bound to 127.0.0.1, or the scheduler plan["scheduler"]. `pavedem sweep` runs its
    whole plan in one list; `pavedem calibrate compaction` (pavedem.calibrate) one batch of candidates after another
    on the same cluster. plan holds scheduler, workers, retries, worker_pavedem, pavedem_version, threads_per_case,
    store, out, scene and scene_text, as sweep_plan.json has them."""

    def __init__(self, plan, say_fn):
        self.plan = plan
        self.say = say_fn
        self.cluster = self.client = self.stop = None
        self.token = uuid.uuid4().hex[:12]
        self.distributed = None

    def open(self, dask, distributed, n_runs):
        """Starts the local cluster (at most n_runs workers) or connects to the scheduler; 0, or 1 when there is
        none."""
        plan = self.plan
        self.distributed = distributed
        logging.getLogger("distributed").setLevel(logging.ERROR)
        try:
            if plan["scheduler"]:
                self.client = distributed.Client(plan["scheduler"], timeout="30s")
            else:
                dask.config.set({"distributed.scheduler.allowed-failures": plan["retries"]})
                self.cluster = distributed.LocalCluster(
                    n_workers=max(1, min(plan["workers"], n_runs)), threads_per_worker=1, processes=True,
                    host="127.0.0.1", memory_limit=0, silence_logs=logging.ERROR,
                    # every server on the loopback only (Dask's dashboards bind all interfaces unless told)
                    dashboard_address="127.0.0.1:0", worker_dashboard_address="127.0.0.1:0")
                self.client = distributed.Client(self.cluster)
        except (OSError, TimeoutError) as e:
            print(f"pavedem: error: no Dask scheduler at {plan['scheduler'] or 'the local cluster'}: {e}",
                  file=sys.stderr)
            return 1
        self.stop = distributed.Event(f"pavedem-sweep-stop-{self.token}", client=self.client)
        return 0

    def run(self, pending, on_result, stopping):
        """Runs the runs of `pending` and calls on_result(p, res) for each that ended (done or failed; not those
        cancelled by a stop). stopping() says whether to stop: the runs in flight are then cancelled. Returns 0, or
        1 when the scheduler was lost."""
        plan = self.plan
        client, stop = self.client, self.stop
        futures = {}
        for p in pending:
            spec = {"case": p["case"], "seed": p["seed"], "overrides": p["overrides"], "scene": plan["scene"],
                    "scene_text": plan["scene_text"], "pavedem": plan["worker_pavedem"],
                    "pavedem_version": plan["pavedem_version"], "threads": plan["threads_per_case"],
                    "store": plan["store"], "out": plan["out"], "stop_event": stop.name}
            f = client.submit(run_case, spec,
                              key=f"pavedem-{run_name(p['case'], p['seed'])}-{p['hash']}-{self.token}",
                              retries=plan["retries"], pure=False)
            futures[f] = p
        pending = set(futures)
        code = 0
        stop_sent = None
        try:
            while pending:
                if stopping() and stop_sent is None:
                    stop.set()
                    stop_sent = time.monotonic()
                if stop_sent is not None and time.monotonic() - stop_sent > 30:
                    break  # the runs that did not see the stop in 30 s are left to the cluster's end
                ready = [f for f in pending if f.done()]
                if not ready:
                    time.sleep(0.05)
                    continue
                for f in ready:
                    pending.discard(f)
                    p = futures[f]
                    res = self.outcome(f)
                    if res is None:  # the scheduler is gone
                        if stop_sent is None:
                            code = 1
                            break
                        continue
                    if res["status"] == "cancelled":
                        continue
                    on_result(p, res)
                if code == 1:
                    logging.disable(logging.CRITICAL)  # Dask's reconnection tracebacks, as it closes the client
                    print(f"pavedem: error: lost the Dask scheduler {plan['scheduler']}: the table holds the runs "
                          f"finished; start the cluster again and run the same command (they are skipped)",
                          file=sys.stderr)
                    break
        finally:
            if pending and code != 1:
                try:
                    stop.set()
                    client.cancel(list(pending))
                except Exception as e:  # noqa: BLE001 - cancelling on a cluster that is gone
                    self.say(f"cancelling the runs in flight: {type(e).__name__}: {e}")
        return code

    def outcome(self, f):
        """What a future that is done says: run_case()'s result, a failed result for a task that raised (its
        exception's type and first line), or None when the scheduler is gone: the future cancelled without our
        asking, or the result's way back lost with it (Dask's CommClosedError, an OSError)."""
        try:
            if f.status == "finished":
                return f.result()
            if f.status != "error":
                return None
            e = f.exception()
        except OSError:
            return None
        msg = str(e).strip().splitlines()[0] if str(e).strip() else ""
        if isinstance(e, self.distributed.KilledWorker):
            msg = f"every worker that ran it died ({self.plan['retries']} retries; Dask's KilledWorker)"
        return {"status": "failed", "exit_code": None, "wall_seconds": None, "values": {},
                "message": f"{type(e).__name__}: {msg}" if msg else type(e).__name__}

    def close(self):
        try:
            if self.client is not None:
                self.client.close(timeout=10)
            if self.cluster is not None:
                self.cluster.close(timeout=10)
        except Exception as e:  # noqa: BLE001 - closing a cluster that is gone
            self.say(f"closing the cluster: {type(e).__name__}: {e}")


def write_run_files(out, name, files):
    """Writes the small files a worker sent back (no shared folder) to DIR/cases/<name>/, replacing what was there."""
    folder = os.path.join(out, "cases", name)
    if os.path.exists(folder):
        shutil.rmtree(folder)
    os.makedirs(folder)
    for fname, data in files.items():
        with open(os.path.join(folder, fname), "wb") as f:
            f.write(data)


def main(argv):
    return sweep_table.plan_main(argv, "python3 -m pavedem.sweep DIR/sweep_plan.json (written by pavedem sweep)",
                                 Driver)


if __name__ == "__main__":
    # The tasks must be pavedem.sweep.run_case, which the workers import, not this __main__'s copy.
    from pavedem import sweep as _module

    sys.exit(_module.main(sys.argv))
