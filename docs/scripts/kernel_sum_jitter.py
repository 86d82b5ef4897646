#!/usr/bin/env python3
"""The cubic spline's summed density over a periodic square lattice of unit
spacing, exact and jittered (Gaussian, sigma in units of dx), at h/dx =
1.2, the scenes' (docs/schemes.md, "δ-SPH"), or the h/dx given: nothing is
compressed, so every departure from rho0 = 1 is the arrangement's. Needs
numpy and scipy.
    python3 docs/scripts/kernel_sum_jitter.py [H_OVER_DX]
"""
import sys

import numpy as np
from scipy.spatial import cKDTree

N, H = 60, float(sys.argv[1]) if len(sys.argv) > 1 else 1.2


def w(r, h):
    q = r / h
    s = 10 / (7 * np.pi * h * h)
    return s * np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3,
                        np.where(q < 2, 0.25 * (2 - q) ** 3, 0))


def summed(p, box, h):
    tree = cKDTree(p, boxsize=box)
    out = []
    for i, js in enumerate(tree.query_ball_point(p, 2 * h)):
        d = (p[js] - p[i] + box / 2) % box - box / 2
        out.append(w(np.linalg.norm(d, axis=1), h).sum())
    return np.array(out)


rng = np.random.default_rng(1)
x, y = np.meshgrid(np.arange(N), np.arange(N))
lattice = np.c_[x.ravel(), y.ravel()].astype(float)
box = np.array([N, N], float)
print("| jitter / dx | mean error | rms error | largest error |")
print("|---|---|---|---|")
for sigma in (0.0, 0.05, 0.1, 0.2):
    p = (lattice + sigma * rng.standard_normal(lattice.shape)) % box
    e = summed(p, box, H) - 1
    print(f"| {sigma} | {100 * e.mean():+.2f} % | {100 * np.sqrt((e**2).mean()):.2f} % "
          f"| {100 * np.abs(e).max():.2f} % |")
