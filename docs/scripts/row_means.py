#!/usr/bin/env python3
"""The plasma's mean density, x-velocity and pressure in each row of
particles (by y) in the last ParaView frame of a run written with `--vtk N`
(docs/schemes.md, δ-SPH's Poiseuille error):
    python3 docs/scripts/row_means.py RUN
Needs numpy."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import vtp

run = sys.argv[1]
t, f = vtp.frames(run)[-1]
p, _ = vtp.load(os.path.join(run, f))
m = p["kind"] == 0
y = np.round(p["Points"][m][:, 1], 6)
print(f"t = {t:.4f}")
print("| y | mean ρ/ρ0 | mean v_x | mean p |")
print("|---|---|---|---|")
for row in sorted(set(y)):
    s = y == row
    print(f"| {row:.4f} | {p['density'][m][s].mean():.6f} | "
          f"{p['velocity'][m][s][:, 0].mean():.5f} | {p['pressure'][m][s].mean():.4f} |")
