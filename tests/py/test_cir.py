#!/usr/bin/env python3
"""The compaction increase ratio of a paver sweep (python/pavedem/cir.py, Wang et al. 2021 eq. 5) on sweep rows
made by hand: the ratio per speed and angle against angle 0 of the same speed, the mean over seeds, failed rows
left out, cases without an angle 0 left without a ratio, Table 3's layout; a sweep that does not vary the angle
writes nothing.

Run by CTest with Debian's /usr/bin/python3. Ends with "N passed, M failed".
"""
import csv
import os
import sys
import tempfile

from harness import run_tests  # tests/py/harness.py

PAVEDEM = os.environ.get("PAVEDEM", "")
SOURCE = os.environ.get("PAVEDEM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "python"))
from pavedem.cir import cir_rows, write_cir  # noqa: E402

TMP = tempfile.mkdtemp(prefix="pavedem_cir_")
KEYS = ["paver.speed", "paver.angle_deg"]


def row(speed, angle, seed, density, status="done"):
    return {"case": f"s{speed}a{angle}", "seed": seed, "paver.speed": str(speed), "paver.angle_deg": str(angle),
            "status": status, "paver.mat_density_kg_m3": repr(density) if density is not None else ""}


def rows():
    # Speed 4: rho_0 = 2000 (mean of 1990 and 2010), rho_1 = 2096 -> 4.8 %, rho_2 = 2044.4 -> 2.22 %.
    # Speed 5: rho_0 = 2100, rho_1 = 2148.93 -> 2.33 %; a failed row at angle 2 is left out.
    # Speed 6: no angle 0: no ratio.
    return [row(4, 0, 1, 1990.0), row(4, 0, 2, 2010.0), row(4, 1, 1, 2096.0), row(4, 2, 1, 2044.4),
            row(5, 0, 1, 2100.0), row(5, 1, 1, 2148.93), row(5, 2, 1, None, "failed"),
            row(6, 1, 1, 2200.0)]


def test_the_ratio_is_against_angle_zero_at_the_same_speed_over_the_seeds():
    t = {(r["paver.speed"], r["paver.angle_deg"]): r for r in cir_rows(KEYS, rows())}
    assert t[("4", "0")]["density_kg_m3"] == 2000.0 and t[("4", "0")]["replicates"] == 2
    assert t[("4", "0")]["cir_percent"] is None
    assert abs(t[("4", "1")]["cir_percent"] - 4.8) < 1e-12, t[("4", "1")]
    assert abs(t[("4", "2")]["cir_percent"] - 2.22) < 1e-12, t[("4", "2")]
    assert abs(t[("5", "1")]["cir_percent"] - 2.33) < 1e-9, t[("5", "1")]
    assert ("5", "2") not in t, "a failed run gives no row"
    assert t[("6", "1")]["cir_percent"] is None, "no angle 0 at speed 6"


def test_the_files_hold_the_cases_and_table_3s_layout():
    paths = write_cir(TMP, KEYS, rows())
    assert [os.path.basename(p) for p in paths] == ["cir.csv", "cir_table.csv"], paths
    with open(paths[0]) as f:
        long = list(csv.DictReader(f))
    assert list(long[0].keys()) == ["paver.speed", "paver.angle_deg", "density_kg_m3", "replicates", "cir_percent"]
    assert len(long) == 6, long  # three at speed 4, two at 5, one at 6
    with open(paths[1]) as f:
        wide = list(csv.DictReader(f))
    assert list(wide[0].keys()) == ["paver.speed", "cir_percent_at_1_deg", "cir_percent_at_2_deg"], wide[0]
    by_speed = {r["paver.speed"]: r for r in wide}
    assert abs(float(by_speed["4"]["cir_percent_at_1_deg"]) - 4.8) < 1e-12
    assert abs(float(by_speed["4"]["cir_percent_at_2_deg"]) - 2.22) < 1e-12
    assert by_speed["5"]["cir_percent_at_2_deg"] == "" and by_speed["6"]["cir_percent_at_1_deg"] == ""


def test_a_sweep_that_does_not_vary_the_angle_writes_nothing():
    assert cir_rows(["paver.speed"], rows()) == []
    assert write_cir(TMP, ["paver.speed"], rows()) == []


if __name__ == "__main__":
    sys.exit(run_tests(globals(), TMP, PAVEDEM))
