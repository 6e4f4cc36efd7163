# The plots of `pavedem calibrate modulus`, run with Debian's /usr/bin/python3 (python3-matplotlib).
# usage: modulus_plots.py OUT_DIR
# Reads burgers.json (the data, the fits, the residuals) and modulus_curves.csv (the fitted curves) that pavedem
# wrote in OUT_DIR; writes master_curve.png (the data per temperature, the sigmoidal master curve with the data
# shifted by its shift factors, the shift factors against temperature) and burgers_fit.png (Burger's |E*| and phase
# angle against the shifted data, the residuals with the tolerances, the bands where Burger's model departs).
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_curves(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def by_temperature(points):
    groups = {}
    for p in points:
        groups.setdefault(round(p["temperature_c"], 2), []).append(p)
    return sorted(groups.items())


def shade_bands(ax, bands):
    for b in bands:
        lo, hi = b["from_hz"], b["to_hz"]
        ax.axvspan(lo / 1.15, hi * 1.15, color="tab:red", alpha=0.12, lw=0)


def main():
    out = sys.argv[1]
    j = json.load(open(os.path.join(out, "burgers.json")))
    curves = read_curves(os.path.join(out, "modulus_curves.csv"))
    points = j["residuals"]
    groups = by_temperature(points)
    # Cold to warm: blue, green, orange, red, then the rest of matplotlib's default cycle.
    cycle = ["tab:blue", "tab:green", "tab:orange", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive",
             "tab:cyan", "tab:gray"]
    colours = [cycle[i % len(cycle)] for i in range(len(groups))]
    T = j["temperature_c"]
    m = j["master_curve"]

    # master_curve.png
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.3))
    for (t, ps), c in zip(groups, colours):
        ps = sorted(ps, key=lambda p: p["frequency_hz"])
        ax[0].loglog([p["frequency_hz"] for p in ps], [p["modulus_mpa"] for p in ps], "o-", color=c, ms=4,
                     label=f"{t:g} C")
        shifted = sorted(ps, key=lambda p: p["frequency_hz"] * 10 ** p["master_log10_a_T"])
        ax[1].loglog([p["frequency_hz"] * 10 ** p["master_log10_a_T"] for p in shifted],
                     [p["modulus_mpa"] for p in shifted], "o", color=c, ms=4, label=f"{t:g} C")
    ax[0].set(xlabel="frequency (Hz)", ylabel="|E*| (MPa)", title="dynamic modulus as measured")
    ax[0].legend(fontsize=8)
    ax[1].loglog(curves["reduced_frequency_hz"], curves["master_modulus_mpa"], "k-", lw=1.2,
                 label=f"sigmoid (rms {m['rms_log10_residual']:.3f} in log10)")
    ax[1].set(xlabel=f"reduced frequency at {T:g} C (Hz)", ylabel="|E*| (MPa)", title=f"master curve at {T:g} C")
    ax[1].legend(fontsize=8)
    ts = [g["temperature_c"] for g in m["shift_factors"]["temperatures"]]
    lo, hi = min(ts + [T]), max(ts + [T])
    grid = [lo + (hi - lo) * i / 100 for i in range(101)]
    for sf, line, marker, label in ((m["shift_factors"], "k-", "ko", "master curve"),
                                    (j["shift_factors"], "C1--", "C1s", "Burger's fit")):
        a1, a2, ref = sf["a1"]["value"], sf["a2"]["value"], sf["reference_c"]
        ax[2].plot(grid, [a1 * (t - ref) + a2 * (t - ref) ** 2 for t in grid], line, label=label)
        ax[2].plot([g["temperature_c"] for g in sf["temperatures"]], [g["log10_a_T"] for g in sf["temperatures"]],
                   marker, ms=5)
    ax[2].axvline(T, color="0.6", lw=0.8)
    ax[2].set(xlabel="temperature (C)", ylabel="log10 a_T", title=f"shift factors (a_T = 1 at {T:g} C)")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "master_curve.png"), dpi=110)
    plt.close(fig)

    # burgers_fit.png
    bands = j["departures"]["bands"]
    fig, ax = plt.subplots(2, 2, figsize=(12, 7.5), sharex=True)
    for (t, ps), c in zip(groups, colours):
        fr = [p["reduced_frequency_hz"] for p in ps]
        ax[0][0].loglog(fr, [p["modulus_mpa"] for p in ps], "o", color=c, ms=4, label=f"{t:g} C")
        ax[0][1].semilogx(fr, [p["phase_angle_deg"] for p in ps], "o", color=c, ms=4, label=f"{t:g} C")
        ax[1][0].semilogx(fr, [100 * p["modulus_error"] for p in ps], "o", color=c, ms=4)
        ax[1][1].semilogx(fr, [p["phase_error_deg"] for p in ps], "o", color=c, ms=4)
    f = curves["reduced_frequency_hz"]
    ax[0][0].loglog(f, curves["burgers_modulus_mpa"], "k-", lw=1.2, label="Burger's fit")
    ax[0][0].loglog(f, curves["master_modulus_mpa"], "--", color="0.5", lw=1, label="master curve")
    ax[0][1].semilogx(f, curves["burgers_phase_deg"], "k-", lw=1.2, label="Burger's fit")
    fit = j["fit"]
    e = [j[k] for k in ("maxwell_modulus", "maxwell_viscosity", "kelvin_modulus", "kelvin_viscosity")]
    ax[0][0].set(ylabel="|E*| (MPa)",
                 title=f"E1 {e[0] / 1e6:.4g} MPa, eta1 {e[1] / 1e6:.4g} MPa s, E2 {e[2] / 1e6:.4g} MPa, "
                       f"eta2 {e[3] / 1e6:.4g} MPa s")
    ax[0][1].set(ylabel="phase angle (deg)", title=f"Burger's model at {T:g} C against the shifted data")
    tol_e = 100 * j["departures"]["modulus_tolerance"]
    tol_p = j["departures"]["phase_tolerance_deg"]
    for a, tol, lab in ((ax[1][0], tol_e, "|E*| fit / data - 1 (%)"), (ax[1][1], tol_p, "phase fit - data (deg)")):
        a.axhline(0, color="0.5", lw=0.8)
        a.axhline(tol, color="tab:red", lw=0.8, ls=":")
        a.axhline(-tol, color="tab:red", lw=0.8, ls=":")
        a.set(xlabel=f"reduced frequency at {T:g} C (Hz)", ylabel=lab)
    ax[1][0].set_title(f"rms {100 * fit['rms_modulus_error']:.2g} % in |E*|; tolerance {tol_e:g} %")
    ax[1][1].set_title(f"rms {fit['rms_phase_deg']:.2g} deg in phase; tolerance {tol_p:g} deg")
    if bands:
        fig.suptitle(f"shaded: {len(bands)} band(s) of reduced frequency where Burger's model departs from the data "
                     f"(beyond {tol_e:g} % or {tol_p:g} deg)", fontsize=10, color="tab:red")
    for a in (ax[0][0], ax[0][1], ax[1][0], ax[1][1]):
        shade_bands(a, bands)
    ax[0][0].legend(fontsize=8)
    ax[0][1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "burgers_fit.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
