"""The plots of `pavedem calibrate compaction` (docs/calibration.md#compaction), in DIR/plots/: the lab curve against
the best candidate's, the objective against the evaluation, and the sensitivity study."""
import math
import os


def plot_calibration(out, cal, best, sens):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = os.path.join(out, "plots")
    os.makedirs(folder, exist_ok=True)
    label = {"gmm_percent": "%Gmm", "height_mm": "height, mm"}[cal.quantity]
    g = cal.gyrations

    fig, ax = plt.subplots(figsize=(6, 4))
    for i, c in enumerate(best["curves"]):
        ax.plot(g, c, color="0.7", lw=0.8, label="best, each replicate" if i == 0 else None)
    ax.plot(g, best["mean_curve"], "-", color="C0", lw=2, label=f"best ({best['id']}), mean of {cal.R}")
    ax.plot(g, cal.lab["values"], "o", color="C3", label="lab")
    ax.set_xlabel("gyration")
    ax.set_ylabel(label)
    ax.set_title(f"objective {best['objective']:.3g} ({label} RMS)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "lab_vs_best.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    xs, ys, best_so_far, run_best = [], [], [], math.inf
    for n, e in enumerate(cal.evaluations, 1):
        if e["status"] == "done":
            xs.append(n)
            ys.append(e["objective"])
            run_best = min(run_best, e["objective"])
        best_so_far.append(run_best)
    colours = ["C1" if e["phase"] == "sensitivity" else "C0" for e in cal.evaluations if e["status"] == "done"]
    ax.scatter(xs, ys, c=colours, s=18, label="evaluations (orange: sensitivity study)")
    ax.step(range(1, len(best_so_far) + 1), best_so_far, where="post", color="k", lw=1, label="best so far")
    noise = cal.noise()
    if not math.isnan(noise):
        ax.axhline(best["objective"] + 2 * noise, color="0.5", ls="--", lw=0.8, label="best + 2 x noise")
    ax.set_xlabel("evaluation")
    ax.set_ylabel(f"objective ({label} RMS)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "objective.png"), dpi=110)
    plt.close(fig)

    rows = [r for r in sens if "effect_curve_rms" in r]
    if rows:
        fig, axes = plt.subplots(1, 2, figsize=(8, 0.6 * len(rows) + 2))
        names = [r["parameter"] for r in rows]
        y = range(len(rows))
        axes[0].barh(y, [r["effect_objective"] for r in rows],
                     xerr=[2 * r["effect_objective_sd"] / math.sqrt(cal.R) for r in rows], color="C0")
        axes[0].set_yticks(list(y), names, fontsize=8)
        axes[0].set_xlabel("objective at HI - at LO (+- 2 SE)")
        axes[1].barh(y, [r["effect_curve_rms"] for r in rows], color=[
            "C2" if r["identifiable"] == "yes" else "C3" for r in rows])
        axes[1].errorbar([2 * r["effect_curve_se"] for r in rows], list(y), fmt="k|", ms=14,
                         label="2 SE: noise of the effect")
        axes[1].set_yticks(list(y), [""] * len(rows))
        axes[1].set_xlabel(f"RMS change of the {label} curve, LO to HI")
        axes[1].legend(fontsize=7)
        fig.suptitle("one-at-a-time sensitivity (red: not identifiable)", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(folder, "sensitivity.png"), dpi=110)
        plt.close(fig)
