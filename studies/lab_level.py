#!/usr/bin/env python3
"""Analysis of studies/lab_level.sh (docs/validation.md, "Towards the lab's level"): for each run of the two sweeps
in runs/lab_level/, %Gmm at gyrations 0, 1, 8 and 32 and pavedem's densification line over gyrations 4-32 (slope per
decade of N, `pavedem analyze --nini 4 --ndes 32`), against the lab-like curve of
examples/compaction/dense_ac_lab_like.csv (87.5 %Gmm at N = 8, 96.0 at N = 100, 7.75 %Gmm per decade). Writes
docs/data/lab_level_curves.csv (every run's curve) and docs/img/lab_level_curves.png, and prints the table.
  /usr/bin/python3 studies/lab_level.py
"""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "lib"))
import run_outputs as ro  # noqa: E402

RUNS = os.path.join(ro.ROOT, "runs", "lab_level")
LAB = os.path.join(ro.ROOT, "examples", "compaction", "dense_ac_lab_like.csv")


def lab_curve():
    with open(LAB) as f:
        lines = [x for x in f if not x.startswith("#")]
    return [(int(r["gyration"]), float(r["gmm_percent"])) for r in csv.DictReader(lines)]


def main():
    table, curves, legend = [], [], {}
    for law in ("hertz", "burgers"):
        folder = os.path.join(RUNS, law)
        if not os.path.exists(os.path.join(folder, "sweep.csv")):
            print(f"{folder}: no sweep (bash studies/lab_level.sh {law})")
            continue
        sweep = ro.pavedem.read_sweep(folder)
        keys = list(sweep.columns[1:list(sweep.columns).index("seed")])
        for _, r in sweep.iterrows():
            label = f"{law}: " + ", ".join(f"{k} = {r[k]:g}" for k in keys)
            legend[(law, r["case"])] = (("Hertz-Mindlin: stones' friction {:g}, rolling {:g}" if law == "hertz" else
                                         "Burger's mastic: eta1 {:g} Pa s").format(*(r[k] for k in keys)))
            run = os.path.join(folder, "cases", f"{r['case']}-s{r['seed']}")
            gmm = ro.gmm_by_gyration(run)  # a run that stopped keeps the gyrations it finished
            last = max(gmm, default=-1)
            stopped = "" if r["status"] == "done" else f"; stopped: {str(r['message']).split(';')[0]}"
            if last < 8:
                table.append((label, gmm.get(0), gmm.get(1), None, None, None, None, stopped))
                continue
            _, slope, r2 = ro.log_line(run, 4, min(32, last))
            table.append((label, gmm[0], gmm[1], gmm[8], gmm[last], last, slope, f"R^2 {r2:.2f}{stopped}"))
            curves += [(law, r["case"], *(r[k] for k in keys), n, g) for n, g in sorted(gmm.items())]
    # Single runs to 100 gyrations (runs/lab_level_n100/NAME/, the commands in docs/validation.md), as far as they
    # went.
    single = os.path.join(ro.ROOT, "runs", "lab_level_n100")
    for name in sorted(os.listdir(single)) if os.path.isdir(single) else []:
        run = os.path.join(single, name)
        gmm = ro.gmm_by_gyration(run)
        if max(gmm, default=-1) < 8:
            continue
        last = max(gmm)
        _, slope, r2 = ro.log_line(run, 4, min(100, last))
        with open(os.path.join(run, "scene_used.toml")) as f:
            head = [x[len("# with --set "):].strip() for x in f if x.startswith("# with --set ")]
        label = f"single run {name}: " + ", ".join(h for h in head if "viscosity" in h)
        table.append((label, gmm[0], gmm[1], gmm[8], gmm[last], last, slope, f"R^2 {r2:.2f}"))
        curves += [("single", name, "", "", n, g) for n, g in sorted(gmm.items())]
        legend[("single", name)] = f"Burger's, single run {name} (to N = {last})"
    lab = dict(lab_curve())
    b_lab = (lab[100] - lab[8]) / math.log10(100 / 8)
    print(f"lab-like: %Gmm {lab[1]:.2f} at N = 1, {lab[8]:.2f} at 8, {lab[32]:.2f} at 32; {b_lab:.2f} per decade")
    print("| run | N = 0 | 1 | 8 | last | at N | slope, %Gmm per decade (N = 4 to the last, at most 32) | |")
    print("|---|---|---|---|---|---|---|---|")
    for label, *v, note in table:
        cells = " | ".join("-" if x is None else f"{x:.0f}" if i == 4 else f"{x:.2f}" for i, x in enumerate(v))
        print(f"| {label} | {cells} | {note or ''} |")
    with open(os.path.join(ro.DATA, "lab_level_curves.csv"), "w") as f:
        f.write("law,case,key1,key2,gyration,gmm_percent\n")
        for c in curves:
            law, case, *rest = c
            ks = rest[:-2] + [""] * (2 - len(rest[:-2]))
            f.write(f"{law},{case},{ks[0]},{ks[1]},{rest[-2]},{rest[-1]:.6f}\n")
    plt = ro.pyplot()
    if plt is None:
        return
    fig, ax = plt.subplots(figsize=(7, 4.5))
    n_lab = [n for n in lab if n <= max([c[-2] for c in curves] + [32])]
    ax.plot(n_lab, [lab[n] for n in n_lab], "k--", lw=2, label="lab-like curve (synthetic)")
    for law, style in (("hertz", "-"), ("burgers", ":"), ("single", "-.")):
        for case in sorted({c[1] for c in curves if c[0] == law}):
            pts = [(c[-2], c[-1]) for c in curves if c[0] == law and c[1] == case and c[-2] >= 1]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], style, label=legend[(law, case)])
    ax.set_xscale("log")
    ax.set_xlabel("gyration N")
    ax.set_ylabel("%Gmm (coarse estimate)")
    ax.set_title("The default's mix, mastic balls 50 % of the particle volume", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(ro.IMG, "lab_level_curves.png"), dpi=110)
    print("docs/data/lab_level_curves.csv, docs/img/lab_level_curves.png")


if __name__ == "__main__":
    main()
