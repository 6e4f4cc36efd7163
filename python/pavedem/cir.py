"""The compaction increase ratio of a paver sweep (Wang et al. 2021, eq. 5), from the rows of its sweep.csv.

    CIR_i = (rho_i - rho_0) / rho_0 x 100 %

rho_i is the mat's density (summary.json's paver.mat_density_kg_m3, the mean over the runs' replicate seeds) at
paving angle i, rho_0 at angle 0, of the cases that agree in every other varied key (the speed, the thickness).
`pavedem sweep` writes DIR/cir.csv (one row per case) and, where paver.speed is varied, DIR/cir_table.csv in Wang et
al.'s Table 3 layout (one row per speed and other keys, a column of CIR per angle).
"""
import os

from . import sweep_table

ANGLE = "paver.angle_deg"
SPEED = "paver.speed"
DENSITY = "paver.mat_density_kg_m3"


def _float(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def cir_rows(keys, rows):
    """One dict per case of the done rows: the varied keys, density_kg_m3 (mean over seeds), replicates and
    cir_percent (None at angle 0, or where the group has no angle 0). [] when the study does not vary the angle."""
    if ANGLE not in keys:
        return []
    others = [k for k in keys if k != ANGLE]
    cases = {}
    for r in rows:
        d = _float(r.get(DENSITY))
        if r.get("status") != "done" or d is None:
            continue
        key = tuple(str(r.get(k)) for k in others) + (str(r.get(ANGLE)),)
        cases.setdefault(key, []).append(d)
    out = []
    for key, ds in cases.items():
        row = dict(zip(others, key[:-1]))
        row[ANGLE] = key[-1]
        row["density_kg_m3"] = sum(ds) / len(ds)
        row["replicates"] = len(ds)
        out.append(row)
    base = {tuple(r[k] for k in others): r["density_kg_m3"] for r in out if _float(r[ANGLE]) == 0.0}
    for r in out:
        rho0 = base.get(tuple(r[k] for k in others))
        r["cir_percent"] = (None if rho0 is None or _float(r[ANGLE]) == 0.0 else
                            (r["density_kg_m3"] - rho0) / rho0 * 100.0)
    out.sort(key=lambda r: tuple(_float(r[k]) if _float(r[k]) is not None else r[k] for k in others + [ANGLE]))
    return out


def write_cir(out_dir, keys, rows):
    """Writes cir.csv (and cir_table.csv where the speed is varied too) into out_dir; the paths written."""
    table = cir_rows(keys, rows)
    if not table:
        return []
    others = [k for k in keys if k != ANGLE]
    cols = others + [ANGLE, "density_kg_m3", "replicates", "cir_percent"]
    lines = [cols] + [[sweep_table.cell(r[c]) for c in cols] for r in table]
    paths = [os.path.join(out_dir, "cir.csv")]
    sweep_table.write_atomic(paths[0], sweep_table.csv_text(lines))
    if SPEED in keys:
        angles = sorted({r[ANGLE] for r in table if _float(r[ANGLE]) != 0.0}, key=_float)
        groups = {}
        for r in table:
            groups.setdefault(tuple(r[k] for k in others), {})[r[ANGLE]] = r["cir_percent"]
        head = others + [f"cir_percent_at_{a}_deg" for a in angles]
        body = [list(g) + [sweep_table.cell(v.get(a)) for a in angles] for g, v in groups.items()]
        paths.append(os.path.join(out_dir, "cir_table.csv"))
        sweep_table.write_atomic(paths[1], sweep_table.csv_text([head] + body))
    return paths
