"""The mat behind the paver's screed along the paved length, over seeds (studies/paver_first_mat.sh).

Reads each run's mat.csv, paver.csv and summary.json through the pavedem package's run reader (pavedem.read_run), and writes
docs/data/paver_first_mat.csv (per box: mean and spread over the seeds of thickness and packing fraction) and
docs/img/paver_first_mat.png; prints the screed's height and the mean vertical forces on the tools while paving.
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "python"))
from pavedem import read_run  # noqa: E402


def main(out, seeds):
    mats, tools = [], []
    for s in seeds:
        run = read_run(Path(out) / f"s{s}")
        m = run.mat.copy()
        m["seed"] = s
        mats.append(m)
        p = run.paver
        p = p[p.phase == "paving"]
        tools.append({"seed": s, "screed_n": p.screed_vertical_n.mean(), "tamper_n": p.tamper_vertical_n.mean(),
                      "auger_n": p.auger_vertical_n.mean(), "screed_height_m": p.screed_height_m.mean(),
                      "inserted": run.summary["paver"]["inserted"]})
    m = pd.concat(mats)
    g = m.groupby("x_start_m").agg(x_end_m=("x_end_m", "first"), thickness_mm=("thickness_m", "mean"),
                                   thickness_sd_mm=("thickness_m", "std"), packing=("packing_fraction", "mean"),
                                   packing_sd=("packing_fraction", "std")).reset_index()
    g["thickness_mm"] *= 1e3
    g["thickness_sd_mm"] *= 1e3
    root = Path(__file__).resolve().parent.parent
    g.to_csv(root / "docs/data/paver_first_mat.csv", index=False, float_format="%.4g")
    t = pd.DataFrame(tools)
    print(g.to_string(index=False))
    print(t.to_string(index=False))
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
    x = 0.5 * (g.x_start_m + g.x_end_m) * 1e3
    ax[0].errorbar(x, g.thickness_mm, yerr=g.thickness_sd_mm, marker="o", capsize=3)
    ax[0].axhline(15.0, color="grey", ls="--", label="screed's trailing edge at rest")
    ax[0].set_xlabel("distance from the start block (mm)")
    ax[0].set_ylabel("mat thickness (mm)")
    ax[0].legend(fontsize=8)
    ax[1].errorbar(x, g.packing, yerr=g.packing_sd, marker="o", capsize=3)
    ax[1].set_xlabel("distance from the start block (mm)")
    ax[1].set_ylabel("packing fraction")
    fig.suptitle(f"The paver's mat behind the screed ({len(seeds)} seeds)")
    fig.tight_layout()
    fig.savefig(root / "docs/img/paver_first_mat.png", dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], [int(s) for s in sys.argv[2:]])
