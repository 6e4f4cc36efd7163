"""The driver of `pavedem calibrate compaction` (docs/calibration.md#compaction):
`python3 -m pavedem.calibrate DIR/calibration_plan.json`.

`pavedem calibrate compaction` reads and checks the lab file and the parameters, writes the plan and starts this
module. The candidates (sets of parameter values) are run as `pavedem sweep` runs its cases: each replicate is one
run_case() task of pavedem.sweep on the same Dask cluster (sweep.DaskRunner), in DIR/cases/<candidate>-s<seed>/.
First a one-at-a-time sensitivity study (the centre of the box, and each parameter at its LO and HI with the others
at the centre), then Optuna's TPE sampler proposes candidates batch by batch from every evaluation so far.

Everything evaluated is kept in DIR/evaluations.json (replaced atomically after each finished run), so a stop loses
nothing finished: started again, the runs and evaluations done (same scene hash, which includes pavedem's version)
are taken from it, the batch that was cut short is finished first, and the optimiser goes on from the history.

Exit codes: 0 done (a best candidate; failed candidates are in the table), 3 no candidate was done, 4 stopped by
SIGINT/SIGTERM, 2 the folder holds another calibration (or one is running in it), 1 anything else.
"""
import csv
import json
import math
import os
import signal
import sys
import time
import warnings

from . import sweep
from .sweep_table import csv_text, plan_main, write_atomic

NOT_IDENTIFIABLE_SE = 2.0  # a parameter whose effect on the curve is under this many standard errors
WITHIN_NOISE_SE = 2.0  # candidates within this many objective noise estimates of the best form the reported range


def say(text):
    print(f"pavedem: calibrate: {text}", file=sys.stderr, flush=True)


def fnv1a64(text):
    h = 14695981039346656037
    for c in text.encode():
        h ^= c
        h = (h * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def rounded(x):
    """A candidate's value, to 6 significant digits (its --set text, and its identity, are then stable)."""
    return float(f"{float(x):.6g}")


def value_text(x):
    """A float as TOML text: repr always has '.' or 'e' (200000000.0, 1e-05)."""
    return repr(float(x))


def mean(xs):
    return sum(xs) / len(xs)


def sd(xs):
    if len(xs) < 2:
        return float("nan")
    m = mean(xs)
    return math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))


def read_curve(folder, quantity, gyrations):
    """The run's `quantity` at the lab's gyrations from its gyrations.csv; None where it has none (a gyration the
    run did not reach), or None for the whole curve when the file is missing."""
    path = os.path.join(folder, "gyrations.csv")
    try:
        with open(path, newline="") as f:
            rows = {int(float(r["gyration"])): float(r[quantity]) for r in csv.DictReader(f)
                    if r.get("gyration") not in (None, "") and r.get(quantity) not in (None, "")}
    except (OSError, ValueError, KeyError):
        return None
    return [rows.get(g) for g in gyrations]


class Calibration:
    def __init__(self, plan):
        self.plan = plan
        self.out = plan["out"]
        self.keys = [p["key"] for p in plan["params"]]
        self.lab = plan["lab"]
        self.gyrations = self.lab["gyrations"]
        self.weights = self.lab["weights"]
        self.quantity = self.lab["quantity"]
        self.R = plan["replicates"]
        self.state_path = os.path.join(self.out, "evaluations.json")
        self.setup = {"base_hash": plan["base_hash"], "pavedem_version": plan["pavedem_version"],
                      "params": plan["params"], "lab": self.lab, "replicates": self.R, "method": plan["method"],
                      "optimiser_seed": plan["optimiser_seed"]}
        self.evaluations = []  # in order: id, phase, values, hash, status, objective, replicates, curves, message
        self.runs = {}  # "<hash>-s<seed>" -> {status, curve, message, wall_seconds}
        self.pending = []  # the batch in progress: candidates
        self.stop_signal = 0
        self.runs_made = 0

    # ---- state -------------------------------------------------------------------------------------------------

    def load(self):
        """Takes an earlier session's state; False when it is of another calibration."""
        try:
            with open(self.state_path) as f:
                state = json.load(f)
        except FileNotFoundError:
            return True
        if state.get("setup") != self.setup:
            old = state.get("setup", {})
            what = [k for k in self.setup if old.get(k) != self.setup[k]]
            print(f"pavedem: error: {self.state_path} holds a calibration with another {', '.join(what)} (another "
                  f"scene, lab file, parameters, replicates, method or pavedem version): give another --out",
                  file=sys.stderr)
            return False
        self.evaluations = state["evaluations"]
        self.runs = state["runs"]
        self.pending = state.get("pending", [])
        return True

    def save(self):
        write_atomic(self.state_path, json.dumps({"setup": self.setup, "evaluations": self.evaluations,
                                                  "runs": self.runs, "pending": self.pending}, indent=1) + "\n")

    # ---- candidates --------------------------------------------------------------------------------------------

    def candidate(self, values, phase):
        values = {k: rounded(values[k]) for k in self.keys}
        sets = [f"{k}={value_text(values[k])}" for k in self.keys]
        h = fnv1a64(self.plan["base_hash"] + "\n" + "\n".join(sets))
        known = next((e for e in self.evaluations if e["hash"] == h), None)
        cid = known["id"] if known else f"e{len(self.evaluations) + len(self.pending) + 1:03d}"
        return {"id": cid, "phase": phase, "values": values, "overrides": self.plan["fixed_overrides"] + sets,
                "hash": h}

    def sensitivity_design(self):
        """One at a time: the centre, then each parameter at LO and at HI, the others at the centre."""
        centre = {p["key"]: (p["lo"] + p["hi"]) / 2 for p in self.plan["params"]}
        design = [self.candidate(centre, "sensitivity")]
        for p in self.plan["params"]:
            for v in (p["lo"], p["hi"]):
                design.append(self.candidate({**centre, p["key"]: v}, "sensitivity"))
        return design

    def done_by_hash(self):
        return {e["hash"]: e for e in self.evaluations}

    # ---- the objective -----------------------------------------------------------------------------------------

    def objective_of(self, curve):
        wsum = sum(self.weights)
        return math.sqrt(sum(w * (c - v) ** 2 for w, c, v in zip(self.weights, curve, self.lab["values"])) / wsum)

    def penalty(self):
        """The objective the optimiser is told for a failed candidate: twice the largest of those done (10 when
        none is), so that it avoids the region without taking it for a minimum."""
        done = [e["objective"] for e in self.evaluations if e["status"] == "done"]
        return 2.0 * max(done) if done else 10.0

    def evaluate(self, cand):
        """The evaluation of a candidate whose runs are all in self.runs."""
        runs = [self.runs[f"{cand['hash']}-s{s}"] for s in range(1, self.R + 1)]
        ev = {**{k: cand[k] for k in ("id", "phase", "values", "hash")}, "curves": [r.get("curve") for r in runs],
              "message": ""}
        bad = [(s + 1, r) for s, r in enumerate(runs)
               if r["status"] != "done" or r.get("curve") is None or None in r["curve"]]
        if bad:
            s, r = bad[0]
            why = r["message"] if r["status"] != "done" else (
                f"reached gyration {self.reached(r.get('curve'))} of the lab's {self.gyrations[-1]}")
            ev.update(status="failed", objective=None, replicate_objectives=[None] * self.R,
                      message=f"seed {s}: {why}", mean_curve=None)
            return ev
        curves = ev["curves"]
        m = [mean([c[i] for c in curves]) for i in range(len(self.gyrations))]
        # Standard error of the mean curve: RMS over the lab's gyrations (weighted) of sd over replicates / sqrt(R).
        wsum = sum(self.weights)
        var = sum(w * sd([c[i] for c in curves]) ** 2 / self.R for i, w in enumerate(self.weights)) / wsum
        ev.update(status="done", objective=self.objective_of(m), mean_curve=m,
                  replicate_objectives=[self.objective_of(c) for c in curves], curve_se=math.sqrt(var))
        return ev

    def reached(self, curve):
        if curve is None:
            return "none"
        got = [g for g, c in zip(self.gyrations, curve) if c is not None]
        return got[-1] if got else "none"

    # ---- running -----------------------------------------------------------------------------------------------

    def on_signal(self, sig, _frame):
        if not self.stop_signal:
            self.stop_signal = sig
            say(f"stopping (signal {sig}): the runs in flight are cancelled, the evaluations done are kept")

    def run_batch(self, runner, batch):
        """Runs the candidates of `batch` (their runs not yet done); returns 0, 1 (scheduler lost) or 4."""
        self.pending = batch
        self.save()
        pending = []
        for c in batch:
            for s in range(1, self.R + 1):
                if f"{c['hash']}-s{s}" not in self.runs:
                    pending.append({"case": c["id"], "seed": s, "overrides": c["overrides"] + [f"simulation.seed={s}"],
                                 "hash": c["hash"]})

        def on_result(p, res):
            name = sweep.run_name(p["case"], p["seed"])
            if res.get("files") is not None:
                sweep.write_run_files(self.out, name, res["files"])
            curve = read_curve(os.path.join(self.out, "cases", name), self.quantity, self.gyrations) \
                if res["status"] == "done" else None
            self.runs[f"{p['hash']}-s{p['seed']}"] = {"status": res["status"], "message": res["message"],
                                                      "curve": curve, "wall_seconds": res["wall_seconds"]}
            self.runs_made += 1
            self.save()
            wall = f" in {res['wall_seconds']:.1f} s" if res.get("wall_seconds") is not None else ""
            say(f"{name} {res['status']}{wall}" + (f": {res['message']}" if res["message"] else ""))

        code = runner.run(pending, on_result, lambda: bool(self.stop_signal)) if pending else 0
        if code or self.stop_signal:
            return code or 4
        for c in batch:
            ev = self.evaluate(c)
            self.evaluations.append(ev)
            vals = ", ".join(f"{k}={c['values'][k]:.6g}" for k in self.keys)
            say(f"{c['id']} ({c['phase']}) {vals}: " + (f"objective {ev['objective']:.4g}" if ev["status"] == "done"
                                                         else f"failed ({ev['message']})"))
        self.pending = []
        self.save()
        self.write_outputs(final=False)
        return 0

    def propose(self, n):
        """n candidates from Optuna's sampler, given every evaluation so far (a new study each time, the history
        added as finished trials, so that the same history gives the same candidates after a restart)."""
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
        dist = {p["key"]: optuna.distributions.FloatDistribution(p["lo"], p["hi"]) for p in self.plan["params"]}
        seed = self.plan["optimiser_seed"] * 100003 + len(self.evaluations)
        if self.plan["method"] == "tpe":
            sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=2 * len(self.keys) + 1,
                                                 constant_liar=True, multivariate=True)
        else:
            sampler = optuna.samplers.RandomSampler(seed=seed)
        study = optuna.create_study(direction="minimize", sampler=sampler)
        penalty = self.penalty()
        for e in self.evaluations:
            study.add_trial(optuna.trial.create_trial(
                params=e["values"], distributions=dist,
                value=e["objective"] if e["status"] == "done" else penalty))
        out, seen = [], set(self.done_by_hash())
        for _ in range(n):
            trial = study.ask(dist)
            c = self.candidate(trial.params, "optimiser")
            if c["hash"] in seen:  # the sampler proposed a point already evaluated: a random one instead
                import random
                rng = random.Random(seed + len(out))
                c = self.candidate({p["key"]: rng.uniform(p["lo"], p["hi"]) for p in self.plan["params"]},
                                   "optimiser")
            seen.add(c["hash"])
            c["id"] = f"e{len(self.evaluations) + len(out) + 1:03d}"
            out.append(c)
        return out

    def run(self):
        plan = self.plan
        try:
            import dask
            import distributed
            import optuna  # noqa: F401
        except ImportError as e:
            print(f"pavedem: error: pavedem calibrate compaction needs Dask distributed and Optuna (Debian: apt-get "
                  f"install python3-distributed python3-optuna): {e}", file=sys.stderr)
            return 1
        lock = sweep.lock_folder(self.out, "calibration.lock", "pavedem calibrate")
        if lock is None:
            return 2
        if not self.load():
            return 2
        signal.signal(signal.SIGINT, self.on_signal)
        signal.signal(signal.SIGTERM, self.on_signal)
        k = len(self.keys)
        n_sens = 2 * k + 1
        total = n_sens + plan["budget"]
        before = len(self.evaluations)
        say(f"{total} evaluations ({n_sens} of the sensitivity study, {plan['budget']} of the optimiser, "
            f"{plan['method']}) x {self.R} replicates = {total * self.R} runs"
            + (f"; {before} evaluations done already (kept)" if before else "")
            + f"; {self.quantity} at {len(self.gyrations)} gyrations of {self.lab['source']}")
        t0 = time.monotonic()
        runner = sweep.DaskRunner(plan, say)
        code = runner.open(dask, distributed, plan["batch"] * self.R)
        if code:
            return code
        try:
            code = self.loop(runner, n_sens, total)
        finally:
            runner.close()
        if code == 0 and self.stop_signal:
            code = 4
        done = [e for e in self.evaluations if e["status"] == "done"]
        self.write_outputs(final=code == 0)
        say(f"{len(self.evaluations)} evaluations ({len(done)} done), {self.runs_made} runs made in this session, "
            f"in {time.monotonic() - t0:.1f} s; results in {os.path.join(self.out, 'calibration.json')}")
        if code == 4:
            say("stopped: the same command again goes on from here")
        if code == 0 and not done:
            code = 3
        return code

    def loop(self, runner, n_sens, total):
        if self.pending:  # the batch a stop cut short: finished first, its runs done kept
            say(f"finishing the batch cut short ({len(self.pending)} candidates)")
            code = self.run_batch(runner, self.pending)
            if code:
                return code
        have = self.done_by_hash()
        design = [c for c in self.sensitivity_design() if c["hash"] not in have]
        for i, c in enumerate(design):
            c["id"] = f"e{len(self.evaluations) + i + 1:03d}"
        batch = max(1, self.plan["batch"])
        for i in range(0, len(design), batch):
            code = self.run_batch(runner, design[i:i + batch])
            if code:
                return code
        while len(self.evaluations) < total:
            code = self.run_batch(runner, self.propose(min(batch, total - len(self.evaluations))))
            if code:
                return code
        return 0

    # ---- results -----------------------------------------------------------------------------------------------

    def noise(self):
        """The objective's noise: the standard error of a candidate's mean curve (RMS over the lab's gyrations of
        the replicates' sd / sqrt(R)), pooled (RMS) over the evaluations done."""
        se = [e["curve_se"] for e in self.evaluations if e["status"] == "done" and not math.isnan(e["curve_se"])]
        return math.sqrt(mean([s * s for s in se])) if se else float("nan")

    def chosen_gyrations(self):
        g = self.gyrations
        return sorted({g[0], g[len(g) // 2], g[-1]})

    def sensitivity(self):
        have = self.done_by_hash()
        design = self.sensitivity_design()
        rows = []
        wsum = sum(self.weights)
        chosen = self.chosen_gyrations()
        for j, p in enumerate(self.plan["params"]):
            lo, hi = have.get(design[1 + 2 * j]["hash"]), have.get(design[2 + 2 * j]["hash"])
            row = {"parameter": p["key"], "lo": p["lo"], "hi": p["hi"]}
            if not lo or not hi or lo["status"] != "done" or hi["status"] != "done":
                row.update(identifiable="unknown (a run failed)" if lo and hi else "unknown (not run)")
                rows.append(row)
                continue
            d_obj = [b - a for a, b in zip(lo["replicate_objectives"], hi["replicate_objectives"])]
            # Paired differences per seed (the same seed at LO and HI: common random numbers).
            diff = [[cb - ca for ca, cb in zip(a, b)] for a, b in zip(lo["curves"], hi["curves"])]
            n = len(self.gyrations)
            d_mean = [mean([d[i] for d in diff]) for i in range(n)]
            d_se = [sd([d[i] for d in diff]) / math.sqrt(self.R) for i in range(n)]
            rms = math.sqrt(sum(w * x * x for w, x in zip(self.weights, d_mean)) / wsum)
            rms_se = math.sqrt(sum(w * x * x for w, x in zip(self.weights, d_se)) / wsum)
            row.update(effect_objective=hi["objective"] - lo["objective"], effect_objective_sd=sd(d_obj),
                       effect_curve_rms=rms, effect_curve_se=rms_se)
            for g in chosen:
                i = self.gyrations.index(g)
                row[f"effect_{self.quantity}_at_{g}"] = d_mean[i]
                row[f"effect_{self.quantity}_at_{g}_sd"] = sd([d[i] for d in diff])
            row["identifiable"] = "yes" if rms > NOT_IDENTIFIABLE_SE * rms_se else "no"
            rows.append(row)
        return rows

    def write_outputs(self, final):
        done = [e for e in self.evaluations if e["status"] == "done"]
        best = min(done, key=lambda e: e["objective"]) if done else None
        noise = self.noise()
        sens = self.sensitivity()
        within = {}
        if best is not None and not math.isnan(noise):
            threshold = best["objective"] + WITHIN_NOISE_SE * noise
            near = [e for e in done if e["objective"] <= threshold]
            within = {"threshold": threshold, "ids": [e["id"] for e in near],
                      "ranges": {k: [min(e["values"][k] for e in near), max(e["values"][k] for e in near)]
                                 for k in self.keys}}
        n_runs = sum(1 for r in self.runs.values() if r["status"] in ("done", "failed"))
        result = {
            "lab": self.lab["source"], "quantity": self.quantity, "scene": self.plan["scene"],
            "params": self.plan["params"], "replicates": self.R, "method": self.plan["method"],
            "pavedem_version": self.plan["pavedem_version"], "complete": final,
            "best": None if best is None else {"id": best["id"], "parameters": best["values"],
                                               "objective": best["objective"],
                                               "replicate_objectives": best["replicate_objectives"]},
            "objective_noise": noise,
            "objective_noise_is": "the standard error of a candidate's mean curve over its replicates (RMS over the "
                                  "lab's gyrations, weighted, of the replicates' sd / sqrt(replicates)), pooled "
                                  "(RMS) over the evaluations done",
            "within_noise": within,
            "within_noise_is": f"the evaluations whose objective is at most the best's + {WITHIN_NOISE_SE:g} x "
                               "objective_noise, and the range of each parameter over them",
            "evaluations": len(self.evaluations), "runs": n_runs,
            "sensitivity": sens,
            "history": [{"id": e["id"], "phase": e["phase"], "parameters": e["values"], "objective": e["objective"],
                         "status": e["status"], "message": e["message"]} for e in self.evaluations],
        }
        if best is not None:
            result["best"]["mean_curve"] = best["mean_curve"]
        write_atomic(os.path.join(self.out, "calibration.json"), json.dumps(result, indent=2) + "\n")
        cols = (["id", "phase"] + self.keys + ["objective"] + [f"objective_s{s}" for s in range(1, self.R + 1)]
                + ["status", "message", "scene_hash", "pavedem_version"])
        lines = [cols]
        for e in self.evaluations:
            lines.append([e["id"], e["phase"]] + [repr(e["values"][k]) for k in self.keys]
                         + ["" if e["objective"] is None else repr(e["objective"])]
                         + ["" if x is None else repr(x) for x in e["replicate_objectives"]]
                         + [e["status"], e["message"], e["hash"], self.plan["pavedem_version"]])
        write_atomic(os.path.join(self.out, "calibration.csv"), csv_text(lines))
        if sens:
            cols = []
            for r in sens:
                cols += [c for c in r if c not in cols]
            lines = [cols] + [["" if r.get(c) is None else repr(r[c]) if isinstance(r.get(c), float) else
                               str(r.get(c, "")) for c in cols] for r in sens]
            write_atomic(os.path.join(self.out, "sensitivity.csv"), csv_text(lines))
        if final and self.plan["plots"] and best is not None:
            try:
                from .calibrate_plots import plot_calibration
                plot_calibration(self.out, self, best, sens)
                say(f"plots in {os.path.join(self.out, 'plots')}")
            except ImportError as e:
                say(f"no plots (needs python3-matplotlib): {e}")


def main(argv):
    return plan_main(argv, "python3 -m pavedem.calibrate DIR/calibration_plan.json (written by pavedem calibrate "
                     "compaction)", Calibration)


if __name__ == "__main__":
    # The tasks must be pavedem.sweep.run_case, which the workers import, not a __main__ copy.
    from pavedem import calibrate as _module

    sys.exit(_module.main(sys.argv))
