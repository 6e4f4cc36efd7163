"""The table of `pavedem sweep`, DIR/sweep.csv (docs/sweep.md): one row per case and seed.

    case, <one column per varied key>, seed, status, exit_code, message, wall_seconds, <outputs>, worker,
    scene_hash, pavedem_version

The outputs of a gyratory run are those of run_values(); of any other scene, the numbers of its summary.json.
read_sweep() gives the table as a DataFrame; the rest is what the sweep driver (pavedem.sweep) writes it with.
"""
import csv
import io
import json
import math
import os
import sys

from . import runs
from .runs import read_table

FIRST = ("case",)
AFTER_KEYS = ("seed", "status", "exit_code", "message", "wall_seconds")
LAST = ("worker", "scene_hash", "pavedem_version")
STRING_COLUMNS = ("case", "status", "message", "worker", "scene_hash", "pavedem_version")

# summary.json keys that say how a run was made, not what it gave: not outputs.
BOOKKEEPING = {"pavedem_version", "git_commit", "git_modified", "seed", "threads", "wall_seconds",
               "particle_steps_per_second", "resumed", "scene", "scenario", "dt_auto"}


def _number(v):
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def run_values(summary, analysis):
    """The outputs of one run for its row, in column order, from its summary.json and analysis.json (dicts).

    A gyratory run: height_final_mm, gmm_percent_final, gmm_percent_at_N_ini, gmm_percent_at_N_des,
    gmm_percent_at_N_max (summary.json's gmm_percent_at: at the last gyration when the run has fewer),
    air_voids_percent_final, gyrations (completed), and for each sensor of analysis.json transition_cycle.NAME and
    stabilised_relative_rotation_deg.NAME. Any other scene: every number of summary.json (nested keys joined by
    dots, e.g. energy_final.kinetic) but those that say how the run was made (BOOKKEEPING). None where a value is
    missing or null."""
    out = {}
    g = summary.get("gyratory")
    if isinstance(g, dict):
        out["height_final_mm"] = _number(g.get("height_final_mm"))
        out["gmm_percent_final"] = _number(g.get("gmm_percent_final"))
        at = g.get("gmm_percent_at") or {}
        for n in ("N_ini", "N_des", "N_max"):
            out[f"gmm_percent_at_{n}"] = _number((at.get(n) or {}).get("gmm_percent"))
        out["air_voids_percent_final"] = _number(g.get("air_voids_percent_final"))
        out["gyrations"] = _number(g.get("gyrations"))
        for name, s in (analysis.get("sensors") or {}).items():
            out[f"transition_cycle.{name}"] = _number(s.get("transition_cycle"))
            out[f"stabilised_relative_rotation_deg.{name}"] = _number(s.get("stabilised_relative_rotation_deg"))
        return out

    def walk(d, prefix):
        for k, v in d.items():
            name = f"{prefix}{k}"
            if isinstance(v, dict):
                walk(v, name + ".")
            elif _number(v) is not None and (prefix or k not in BOOKKEEPING):
                out[name] = v

    walk(summary, "")
    return out


def columns(keys, rows):
    """The table's columns: case, the varied keys, seed ... wall_seconds, the outputs in the order they first appear
    over the rows (in table order), worker, scene_hash, pavedem_version."""
    fixed = set(FIRST) | set(keys) | set(AFTER_KEYS) | set(LAST)
    outputs = []
    for r in rows:
        for c in r:
            if c not in fixed and c not in outputs:
                outputs.append(c)
    return [*FIRST, *keys, *AFTER_KEYS, *outputs, *LAST]


def cell(v):
    """A value as sweep.csv writes it: '' for None or NaN, true/false, floats as Python's repr (they read back
    equal), anything else as str."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def sort_key(row):
    return (str(row.get("case", "")), int(row.get("seed") or 0))


def csv_text(lines):
    """CSV text of LINES (lists of cells as text), cells quoted where they must be."""
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(lines)
    return buf.getvalue()


def format_table(keys, rows):
    """The text of sweep.csv for these rows (dicts of column -> value), sorted by case and seed."""
    rows = sorted(rows, key=sort_key)
    cols = columns(keys, rows)
    return csv_text([cols] + [[cell(r.get(c)) for c in cols] for r in rows])


def write_atomic(path, text):
    """Writes `text` to `path` so that a reader sees the old file or the new one, never part of one (a temporary
    file beside it, flushed to disk, then renamed over it)."""
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def write_table(path, keys, rows):
    write_atomic(path, format_table(keys, rows))


def read_rows(path):
    """The rows of a sweep.csv as dicts of strings ([] when the file is not there)."""
    return runs.read_rows(path) if os.path.exists(path) else []


def read_sweep(path):
    """DIR/sweep.csv of `pavedem sweep` (path: the sweep folder or the file) as a pandas DataFrame, one row per case
    and seed; numbers as numbers, an empty cell as NaN, except `message`, '' where there is none."""
    file = os.path.join(path, "sweep.csv") if os.path.isdir(path) else path
    df = read_table(file, strings=STRING_COLUMNS)
    if "message" in df:
        df["message"] = df["message"].fillna("")
    return df


def plan_main(argv, usage, driver):
    """The entry point of a driver that `pavedem` starts with its plan file (sweep_plan.json, calibration_plan.json):
    runs driver(plan).run() and returns its exit code, or prints `usage` and returns 2 without one plan file."""
    if len(argv) != 2:
        print(f"usage: {usage}", file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        plan = json.load(f)
    return driver(plan).run()
