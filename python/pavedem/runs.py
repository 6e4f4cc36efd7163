"""Reading a pavedem run folder: its CSV tables as pandas DataFrames, summary.json and analysis.json as dicts.

    run = pavedem.read_run("runs/default")
    run.gyrations            # DataFrame of gyrations.csv (None when the run has no such file)
    run.summary["gyratory"]["height_final_mm"]
    run.analysis["sensors"]  # {} when the run has no analysis.json

Tables are read when first asked for (particles.csv can be large) and kept. Columns that hold names (sensor, wall,
network, material) are strings even where every name looks like a number. The columns are those of docs/config.md
and docs/analysis.md.
"""
import csv
import functools
import json
import os

# Attribute name -> file of a run folder.
TABLES = {
    "gyrations": "gyrations.csv",
    "layers": "layers.csv",
    "sensors": "sensors.csv",
    "relative_rotation": "relative_rotation.csv",
    "walls": "walls.csv",
    "energy": "energy.csv",
    "particles": "particles.csv",
    "tracked": "tracked.csv",
    "fusion": "fusion.csv",
    "force_pdf": "force_pdf.csv",
    "directional_force": "directional_force.csv",
    "particle_stress": "particle_stress.csv",
    "paver": "paver.csv",
    "mat": "mat.csv",
}

# Columns read as strings whatever they hold.
NAME_COLUMNS = ("sensor", "wall", "network", "material", "name", "source", "phase")


def leading_comments(path):
    """How many lines at the top of a file start with '#' (a synthetic lab file's first line says what made it)."""
    n = 0
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                break
            n += 1
    return n


def read_rows(path):
    """The rows of a CSV file as dicts of strings, as Python's csv module reads them ('#' lines at its top skipped);
    no pandas. The values are the file's text itself (a number as written, to be converted by the caller)."""
    with open(path, newline="") as f:
        for _ in range(leading_comments(path)):
            f.readline()
        return list(csv.DictReader(f))


def read_table(path, strings=NAME_COLUMNS):
    """A CSV file of pavedem's as a DataFrame: '#' lines at its top skipped, the columns named in `strings` (if
    present) as str, numbers read to the double their text names (float_precision="round_trip"). A file with a header and no rows gives an empty DataFrame with those columns."""
    import pandas as pd

    skip = leading_comments(path)
    with open(path) as f:
        for _ in range(skip):
            f.readline()
        header = f.readline().rstrip("\r\n").split(",")
    dtype = {c: str for c in strings if c in header}
    return pd.read_csv(path, skiprows=skip, dtype=dtype, keep_default_na=False, na_values=[""],
                       float_precision="round_trip")


def read_json(path):
    """A JSON file as a dict, or {} when the file is not there."""
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return json.load(f)


class Run:
    """A run folder of `pavedem run` (or `pavedem analyze`). Attributes:

    path        the folder
    summary     summary.json as a dict ({} when absent: a run that failed or was stopped writes none)
    analysis    analysis.json as a dict ({} when absent)
    gyrations, layers, sensors, relative_rotation, walls, energy, particles, tracked, fusion, force_pdf,
    directional_force, particle_stress
                that file's DataFrame, or None when the run has no such file
    table(name) any CSV file of the folder by name, with or without .csv (None when absent)
    files       the names of the files in the folder
    """

    def __init__(self, path):
        if not os.path.isdir(path):
            raise FileNotFoundError(f"{path}: no such run folder")
        self.path = path

    def __repr__(self):
        return f"pavedem.Run({self.path!r})"

    @functools.cached_property
    def summary(self):
        return read_json(os.path.join(self.path, "summary.json"))

    @functools.cached_property
    def analysis(self):
        return read_json(os.path.join(self.path, "analysis.json"))

    @property
    def files(self):
        return sorted(os.listdir(self.path))

    def table(self, name):
        file = name if name.endswith(".csv") else name + ".csv"
        path = os.path.join(self.path, file)
        return read_table(path) if os.path.exists(path) else None


def _table_property(file):
    def get(self):
        cache = self.__dict__.setdefault("_tables", {})
        if file not in cache:
            cache[file] = self.table(file)
        return cache[file]

    get.__doc__ = f"{file} as a DataFrame, or None when the run has no {file}"
    return property(get)


for _name, _file in TABLES.items():
    setattr(Run, _name, _table_property(_file))


def read_run(path):
    """The run folder at `path` as a Run (its tables, summary and analysis)."""
    return Run(path)
