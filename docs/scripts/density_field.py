#!/usr/bin/env python3
"""Whether a periodic run's density error is particles crowding in pairs or a
smooth compression (docs/schemes.md, "The push's volumes"):
    python3 docs/scripts/density_field.py RUN [BINS]
RUN: a run of a doubly periodic scene written with `--vtk N`. For each frame:
the nearest neighbour's distance over dx (smallest, 1st percentile,
median), the root-mean-square density error, and the mean density error
over BINS x BINS squares of the box (10 by default), smallest and largest:
pairs show as a small nearest distance, a smooth compression as squares
whose mean error is as large as the particles'. Needs numpy."""
import json, os, sys
import numpy as np
sys.path.insert(0, os.path.dirname(__file__))
import vtp

run = sys.argv[1]
bins = int(sys.argv[2]) if len(sys.argv) > 2 else 10
s = json.load(open(os.path.join(run, "summary.json")))
dx, rho0 = s["resolved"]["dx"], 1.0
print("| t | nearest / dx: smallest | 1st percentile | median | rms density error | square means: smallest | largest |")
print("|---|---|---|---|---|---|---|")
for t, f in vtp.frames(run):
    p, _ = vtp.load(os.path.join(run, f))
    xy = p["Points"][:, :2]
    lo, size = xy.min(0), np.ptp(xy, 0) + dx  # the box: the lattice spans it less one spacing
    d = xy[:, None, :] - xy[None, :, :]
    d -= np.round(d / size) * size
    r = np.sqrt((d ** 2).sum(-1))
    np.fill_diagonal(r, np.inf)
    nn = r.min(1) / dx
    e = p["density"] / rho0 - 1
    sq = np.floor((xy - lo) / size * bins).astype(int).clip(0, bins - 1)
    k = sq[:, 0] * bins + sq[:, 1]
    mean = np.bincount(k, e, bins * bins) / np.bincount(k, None, bins * bins)
    print(f"| {t:.2f} | {nn.min():.3f} | {np.percentile(nn, 1):.3f} | {np.median(nn):.3f} | "
          f"{100 * np.sqrt((e ** 2).mean()):.2f} % | {100 * mean.min():+.2f} % | {100 * mean.max():+.2f} % |")
