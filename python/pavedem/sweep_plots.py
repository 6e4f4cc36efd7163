"""The plots of `pavedem sweep`: DIR/plots/<key>.png for each varied key, one panel per output of sweep.csv against
that key's values. Each run that is done is a point; the line joins the mean over the seeds at each value. With
several varied keys, the runs are coloured by the values of the other keys. Drawn with matplotlib (Agg)."""
import math
import os
import re

from .sweep_table import AFTER_KEYS, FIRST, LAST


def _float(v):
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def plot_sweep(out, keys, rows):
    """Draws the plots of these rows (dicts, as sweep.csv holds them) into out/plots/; returns the files made."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    done = [r for r in rows if r.get("status") == "done"]
    fixed = set(FIRST) | set(keys) | set(AFTER_KEYS) | set(LAST)
    outputs = []
    for r in done:
        for c in r:
            if c not in fixed and c not in outputs and _float(r.get(c)) is not None:
                outputs.append(c)
    if not done or not outputs or not keys:
        return []
    folder = os.path.join(out, "plots")
    os.makedirs(folder, exist_ok=True)
    made = []
    for key in keys:
        values = [str(r.get(key, "")) for r in done]
        numeric = all(_float(v) is not None for v in values)
        order = sorted(set(values), key=(lambda v: float(v)) if numeric else str)
        pos = {v: (float(v) if numeric else i) for i, v in enumerate(order)}
        others = [k for k in keys if k != key]
        groups = {}
        for r in done:
            label = ", ".join(f"{k} = {r.get(k, '')}" for k in others)
            groups.setdefault(label, []).append(r)
        ncol = min(3, len(outputs))
        nrow = math.ceil(len(outputs) / ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.2 * nrow), squeeze=False)
        for ax, col in zip(axes.flat, outputs):
            for gi, (label, rs) in enumerate(sorted(groups.items())):
                colour = f"C{gi % 10}"
                pts = [(pos[str(r.get(key, ''))], _float(r.get(col))) for r in rs]
                pts = [(x, y) for x, y in pts if y is not None]
                ax.plot([x for x, _ in pts], [y for _, y in pts], "o", color=colour, alpha=0.6, ms=4,
                        label=label or None)
                means = {}
                for x, y in pts:
                    means.setdefault(x, []).append(y)
                xs = sorted(means)
                ax.plot(xs, [sum(means[x]) / len(means[x]) for x in xs], "-", color=colour, lw=1)
            ax.set_xlabel(key)
            ax.set_title(col, fontsize=9)
            if not numeric:
                ax.set_xticks(range(len(order)), order)
        for ax in list(axes.flat)[len(outputs):]:
            ax.axis("off")
        if others:
            handles, labels = axes.flat[0].get_legend_handles_labels()
            fig.legend(handles, labels, loc="lower center", ncol=min(4, len(labels)), fontsize=8, frameon=False)
            fig.tight_layout(rect=(0, 0.06, 1, 1))
        else:
            fig.tight_layout()
        path = os.path.join(folder, re.sub(r"[^A-Za-z0-9._-]", "_", key) + ".png")
        fig.savefig(path, dpi=90)
        plt.close(fig)
        made.append(path)
    return made
