"""pavedem's Python package: reading what pavedem writes, and the driver of `pavedem sweep` (docs/sweep.md).

    import pavedem
    run = pavedem.read_run("runs/default")     # a run folder: tables as DataFrames, summary and analysis as dicts
    table = pavedem.read_sweep("runs/study")   # a sweep's table, DIR/sweep.csv, as a DataFrame

pandas is imported when a table is first read; pavedem.sweep (the driver) needs Dask distributed.
"""
from .runs import Run, read_json, read_rows, read_run, read_table
from .sweep_table import read_sweep, run_values

__all__ = ["Run", "read_json", "read_rows", "read_run", "read_sweep", "read_table", "run_values"]
