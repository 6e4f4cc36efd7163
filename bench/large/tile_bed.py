#!/usr/bin/python3
"""Tiles a settled bed into a wider one, for the 10^5 and 10^6 dense beds of bench/run_cases.sh.

    tile_bed.py SETTLED.xyz NX NY OUT.xyz [--tile 0.1] [--gap 0]

SETTLED.xyz ("x y z r" per line, written by pavedem_bench --dump) is a bed settled in a TILE x TILE box with walls
at x = 0, TILE and y = 0, TILE. It is copied NX x NY times side by side, every other tile mirrored (in x for odd
columns, in y for odd rows), so that across each seam a sphere that leant on a side wall now meets its own mirror
image, or another sphere that leant on the same wall, at the overlap it had with the wall or a little more (at most
twice the largest wall overlap, 13 um in the 10^4 bed): the lateral stress that the walls carried is carried across
the seams from the first step, and nothing overlaps more than it did. GAP (default 0) widens the seams. Prints
"N X1 Y1": the number of spheres and where the far side walls go (x = X1, y = Y1). Velocities and tangential springs
are not carried: the tiled bed starts at rest and readjusts within a few hundred steps (run_cases.sh settles it
before timing); the seams, unlike the walls they replace, give no wall friction.
"""
import sys

args, opts, k = [], {}, 1
while k < len(sys.argv):
    if sys.argv[k].startswith("--") and k + 1 < len(sys.argv):
        opts[sys.argv[k]] = sys.argv[k + 1]
        k += 2
    else:
        args.append(sys.argv[k])
        k += 1
if len(args) != 4:
    sys.exit(__doc__)
src, nx, ny, out = args[0], int(args[1]), int(args[2]), args[3]
tile = float(opts.get("--tile", 0.1))
gap = float(opts.get("--gap", 0.0))
bed = [tuple(map(float, l.split())) for l in open(src) if l.strip() and not l.startswith("#")]
pitch = tile + gap
with open(out, "w") as f:
    for ty in range(ny):
        for tx in range(nx):
            ox, oy = tx * pitch, ty * pitch
            sx, sy = tx % 2 == 1, ty % 2 == 1  # mirrored in x, in y
            f.writelines("%.9f %.9f %.9f %.9g\n" % (ox + (tile - x if sx else x), oy + (tile - y if sy else y), z, r)
                         for x, y, z, r in bed)
print(len(bed) * nx * ny, repr((nx - 1) * pitch + tile), repr((ny - 1) * pitch + tile))
