"""What the studies read from a pavedem run folder, through the pavedem package's reader (python/pavedem, this
checkout's), and the few measures that pavedem itself does not compute.

Every measure that `pavedem run` or `pavedem analyze` writes is read from its file by pavedem.read_run, never
recomputed here:
  gyrations.csv          height and %Gmm per gyration                               gyrations()
  layers.csv             packing fraction per layer at the gyrations of layers_at   packing_by_gyration()
  relative_rotation.csv  relative rotation per sensor and gyration cycle            relative_rotation()
  analysis.json          per sensor: transition cycle, stabilised and first         sensors(), analysis()
                         relative rotation, final height; volumetrics
  summary.json           the run's summary (coarse packing, air voids, inertial     summary()
                         number, sensor heights, wall time)
The densification slope over other gyration levels than the run's own analysis used (N_ini = 8, N_des = 100) is
pavedem's too: log_line() runs `pavedem analyze --nini A --ndes B` once on the run's gyrations.csv, in
RUN/analysis_nA-B/, and reads it.

Computed here, because pavedem does not: the mean packing of the lower and the upper half of a specimen's layers
(half_means), the R^2 of pavedem's log-N line against the gyrations it was fitted to (log_line), and the relative
rotation of tracked particles, which pavedem analyses when their record is given to `pavedem analyze` as sensors
(tracked_relative_rotation).

The pavedem command is $PAVEDEM, else build/pavedem of this checkout. Debian's /usr/bin/python3 (numpy, pandas).
"""
import math
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "docs", "data")
IMG = os.path.join(ROOT, "docs", "img")
sys.path.insert(0, os.path.join(ROOT, "python"))  # this checkout's package, before an installed one
import pavedem  # noqa: E402


def pavedem_command():
    """The pavedem command: $PAVEDEM, else build/pavedem of this checkout."""
    return os.environ.get("PAVEDEM", os.path.join(ROOT, "build", "pavedem"))


def rows(path):
    """The rows of a CSV file as dicts of strings ('#' lines at its top skipped)."""
    return pavedem.read_rows(path)


def _table(run, name):
    df = getattr(pavedem.read_run(run), name)
    if df is None:
        raise FileNotFoundError(os.path.join(run, pavedem.runs.TABLES[name]))
    return df


def gyrations(run):
    """gyrations.csv: (gyration numbers, height in mm, %Gmm), as lists in file order."""
    g = _table(run, "gyrations")
    return [int(n) for n in g["gyration"]], [float(h) for h in g["height_mm"]], [float(x) for x in g["gmm_percent"]]


def gmm_by_gyration(run):
    """gyration -> %Gmm from gyrations.csv ({} when the file is missing)."""
    try:
        n, _, gmm = gyrations(run)
    except FileNotFoundError:
        return {}
    return dict(zip(n, gmm))


def packing_by_gyration(run):
    """gyration -> the packing fraction of each layer of layers.csv, bottom layer first."""
    by_g = {}
    for g, layer, p in _table(run, "layers")[["gyration", "layer", "packing_fraction"]].itertuples(index=False):
        by_g.setdefault(int(g), []).append((int(layer), float(p)))
    return {g: [p for _, p in sorted(v)] for g, v in by_g.items()}


def half_means(packing):
    """Mean packing of the lower and the upper half of a specimen's layers (bottom first), the two outermost layers
    (the one on the bottom plate and the one under the ram) left out. Not a pavedem output."""
    inner = list(packing[1:-1])
    half = len(inner) // 2
    return sum(inner[:half]) / half, sum(inner[half:]) / (len(inner) - half)


def half_gains(run, g0, g1):
    """Packing gained from gyration g0 to g1 by the lower and the upper half (half_means), or None when layers.csv
    lacks either gyration."""
    by_g = packing_by_gyration(run)
    if g0 not in by_g or g1 not in by_g:
        return None
    (b0, t0), (b1, t1) = half_means(by_g[g0]), half_means(by_g[g1])
    return b1 - b0, t1 - t0


def summary(run):
    """summary.json of a run folder (FileNotFoundError when there is none: a run that failed or stopped)."""
    if not os.path.exists(os.path.join(run, "summary.json")):
        raise FileNotFoundError(os.path.join(run, "summary.json"))
    return pavedem.read_run(run).summary


def analysis(run):
    """analysis.json of a run folder ({} when there is none: a run that stopped writes none)."""
    return pavedem.read_run(run).analysis


def sensors(run):
    """The sensors of a run's analysis.json: name -> transition_cycle, stabilised_relative_rotation_deg,
    first_relative_rotation_deg, cycles_analysed, height_final_mm, ... ({} when it has none)."""
    return analysis(run).get("sensors", {})


def relative_rotation(run):
    """relative_rotation.csv: sensor -> [(gyration cycle, relative rotation rr_deg)], in cycle order."""
    out = {}
    for sensor, g, rr in _table(run, "relative_rotation")[["sensor", "gyration", "rr_deg"]].itertuples(index=False):
        out.setdefault(sensor, []).append((int(g), float(rr)))
    return {k: sorted(v) for k, v in out.items()}


def analyze(run, out, *args):
    """Runs `pavedem analyze RUN --out OUT --no-plots ARGS` unless OUT/analysis.json is there; returns OUT's
    analysis.json."""
    if not os.path.exists(os.path.join(out, "analysis.json")):
        r = subprocess.run([pavedem_command(), "analyze", run, "--out", out, "--no-plots", *args], capture_output=True,
                           text=True)
        if r.returncode != 0:
            raise RuntimeError(f"pavedem analyze {run} failed:\n{r.stderr}")
    return analysis(out)


def log_line(run, n_ini, n_des):
    """pavedem's densification line over gyrations n_ini..n_des: (%Gmm at N = 1 on the line, slope per decade of N,
    R^2 of the line against the gyrations.csv points it was fitted to; R^2 is computed here, pavedem does not write
    it). `pavedem analyze --nini --ndes` runs on a copy of the run's gyrations.csv alone, in
    RUN/analysis_n<ini>-<des>/ (so that the run's other files, e.g. a header-only sensors.csv, play no part)."""
    out = os.path.join(run, f"analysis_n{n_ini}-{n_des}")
    os.makedirs(out, exist_ok=True)
    if not os.path.exists(os.path.join(out, "gyrations.csv")):
        shutil.copy(os.path.join(run, "gyrations.csv"), os.path.join(out, "gyrations.csv"))
    v = analyze(out, out, "--nini", str(n_ini), "--ndes", str(n_des))["volumetrics"]
    a, b = v["gmm_percent_at_n1_on_the_line"], v["densification_slope_percent_per_decade"]
    n, _, gmm = gyrations(run)
    pts = [(math.log10(k), y) for k, y in zip(n, gmm) if max(1, n_ini) <= k <= n_des]
    mean = sum(y for _, y in pts) / len(pts)
    ss = sum((y - mean) ** 2 for _, y in pts)
    res = sum((y - (a + b * x)) ** 2 for x, y in pts)
    return a, b, 1.0 - res / ss if ss > 0 else float("nan")


def tracked_relative_rotation(run):
    """Relative rotation per gyration cycle of each particle in RUN/tracked.csv, by `pavedem analyze`: the record is
    given to it as the sensors of a run folder (RUN/tracked_analysis/: sensors.csv with the particle id as the
    sensor's name, and the run's gyrations.csv for the cycles). Returns particle id -> {cycle: rr_deg}."""
    out = os.path.join(run, "tracked_analysis")
    if not os.path.exists(os.path.join(out, "relative_rotation.csv")):
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "sensors.csv"), "w") as f:
            f.write("time,sensor,angle_x_deg,angle_y_deg,angle_z_deg\n")
            for r in rows(os.path.join(run, "tracked.csv")):
                f.write(f"{r['time']},{r['particle']},{r['angle_x_deg']},{r['angle_y_deg']},{r['angle_z_deg']}\n")
        shutil.copy(os.path.join(run, "gyrations.csv"), os.path.join(out, "gyrations.csv"))
        analyze(out, out)
    return {p: dict(c) for p, c in relative_rotation(out).items()}


def pyplot():
    """matplotlib.pyplot on the Agg backend, or None (printed) where matplotlib is missing."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("no matplotlib: plot skipped")
        return None
    return plt
