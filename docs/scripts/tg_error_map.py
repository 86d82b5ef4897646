#!/usr/bin/env python3
"""Where Taylor-Green's velocity error sits (docs/schemes.md, "δ-SPH in
Taylor-Green: the kernel's width"), from a run written with `--vtk N`:
    python3 docs/scripts/tg_error_map.py RUN [FRAME]
For each frame: the largest error |v - v_exact|/U, where it is, that
particle's density and pressure, its nearest neighbour in dx, and how many
particles are off by more than 5 %; then FRAME's (default: the last) mean
error over a 20 × 20 grid of the unit box, in thousandths, y up. Needs numpy."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import vtp

run = sys.argv[1]
frames = vtp.frames(run)
pick = int(sys.argv[2]) if len(sys.argv) > 2 else len(frames) - 1
nu, dx = 0.01, 0.01  # cases/taylor-green.toml: Re = 100, U = L = 1; 100 across


def errors(t, p):
    x, y = p["Points"][:, 0], p["Points"][:, 1]
    d = np.exp(-8 * np.pi**2 * nu * t)
    u = -np.cos(2 * np.pi * x) * np.sin(2 * np.pi * y) * d
    v = np.sin(2 * np.pi * x) * np.cos(2 * np.pi * y) * d
    return x, y, np.hypot(p["velocity"][:, 0] - u, p["velocity"][:, 1] - v)


for k, (t, f) in enumerate(frames):
    p, _ = vtp.load(os.path.join(run, f))
    x, y, e = errors(t, p)
    i = int(np.argmax(e))
    r = np.hypot(vtp.wrap(x - x[i], 1.0), vtp.wrap(y - y[i], 1.0))
    r[i] = np.inf
    print(f"t = {t:.3f}: largest {e[i]:.4f} at ({x[i]:.3f}, {y[i]:.3f}), ρ = {p['density'][i]:.4f}, "
          f"p = {p['pressure'][i]:.3f}, nearest {r.min() / dx:.2f} dx; {(e > 0.05).sum()} above 0.05")
    if k == pick:
        grid = (x, y, e)
x, y, e = grid
box = [[0, 1], [0, 1]]
s, _, _ = np.histogram2d(x, y, bins=20, range=box, weights=e)
n, _, _ = np.histogram2d(x, y, bins=20, range=box)
np.set_printoptions(linewidth=200)
print(f"mean error by 0.05 × 0.05 square at t = {frames[pick][0]:.3f} (thousandths, y up):")
print((1000 * s / np.maximum(n, 1)).T[::-1].astype(int))
