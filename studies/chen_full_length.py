#!/usr/bin/python3
"""Study: one of Chen, Huang and Shu's specimens run to its full 100 gyrations: does it pack as their Table 2 says,
is its curve linear in log N, and which half of it compacts first (their Fig. 6)? (docs/validation.md, "The
gradations of Chen, Huang and Shu".)

Usage: /usr/bin/python3 studies/chen_full_length.py RUN NAME
  RUN   a run folder of an examples/chen_huang_shu_*.toml run to its 100 gyrations, e.g.
        `pavedem run examples/chen_huang_shu_upper.toml --out runs/chen_upper_full --threads 2` (about an hour on 2
        threads)
  NAME  the name the outputs carry, e.g. upper
From the run's own outputs: the height and estimated %Gmm per gyration (gyrations.csv), pavedem's log-N line over
gyrations 1 to the last (`pavedem analyze --nini 1 --ndes LAST`), the coarse packing and air voids (summary.json);
computed here, the line's R^2 and the mean packing of the lower and the upper half of the layers, outer layers left
out. Writes docs/data/chen_NAME_full.csv (per layer gyration: the height, the estimated %Gmm and the two halves'
packing) and docs/img/chen_NAME_full.png, and prints the numbers quoted in docs/validation.md. A few seconds.
"""
import os
import sys

import numpy as np

from lib.run_outputs import DATA, IMG, gyrations, half_means, log_line, packing_by_gyration, pyplot, summary

if len(sys.argv) != 3:
    print(__doc__)
    sys.exit(2)
run, name = sys.argv[1], sys.argv[2]
n, h, gmm = (np.array(x) for x in gyrations(run))
a, b, r2 = log_line(run, 1, int(n[-1]))
s = summary(run)["gyratory"]
print(f"{name}: {n[-1]} gyrations, height {h[0]:.2f} -> {h[-1]:.2f} mm, estimated %Gmm {gmm[0]:.2f} -> {gmm[-1]:.2f}, "
      f"pavedem's line %Gmm = {a:.3f} + {b:.3f} log10 N (R^2 {r2:.3f}); coarse packing "
      f"{s['coarse_packing_percent_final']:.2f} %, air voids {s['air_voids_percent_final']:.2f} % "
      f"({s['volumetric_method']}); {s['wall_seconds_per_gyration']:.1f} s per gyration")
at = {int(k): (hh, gg) for k, hh, gg in zip(n, h, gmm)}
out = os.path.join(DATA, f"chen_{name}_full.csv")
gs, lo, up = [], [], []
with open(out, "w") as f:
    f.write("gyration,height_mm,gmm_percent,lower_half,upper_half\n")
    for gy, pf in sorted(packing_by_gyration(run).items()):
        bot, top = half_means(pf)
        gs.append(gy), lo.append(bot), up.append(top)
        f.write(f"{gy},{at[gy][0]:.4f},{at[gy][1]:.4f},{bot:.6f},{top:.6f}\n")
        gain = f"  gain since N = {gs[-2]}: lower {bot - lo[-2]:+.4f}, upper {top - up[-2]:+.4f}" if len(gs) > 1 else ""
        print(f"  N = {gy:3d}: lower half {bot:.4f}, upper half {top:.4f}{gain}")
plt = pyplot()
if plt is None:
    sys.exit(0)
fig, axs = plt.subplots(1, 2, figsize=(10, 4))
m = n >= 1
axs[0].semilogx(n[m], gmm[m], "o", ms=3, label="pavedem")
axs[0].semilogx(n[m], a + b * np.log10(n[m]), "-", label=f"{a:.1f} + {b:.2f} log10 N")
axs[0].set_xlabel("gyrations N")
axs[0].set_ylabel("%Gmm (Chen, Huang and Shu's estimate)")
axs[0].set_title(f"{name}: compaction curve")
axs[0].legend()
x = [max(g, 0.5) for g in gs]
axs[1].semilogx(x, lo, "o-", label="lower half")
axs[1].semilogx(x, up, "s-", label="upper half")
axs[1].set_xlabel("gyrations N (0 drawn at 0.5)")
axs[1].set_ylabel("mean packing fraction of the half")
axs[1].set_title("lower and upper half of the layers")
axs[1].legend()
fig.tight_layout()
fig.savefig(os.path.join(IMG, f"chen_{name}_full.png"), dpi=110)
print("wrote", out, "and", os.path.join(IMG, f"chen_{name}_full.png"))
