#!/usr/bin/env python3
"""Each kind's mean density and pressure in each ParaView frame of a run
written with `--vtk N` (docs/schemes.md, the shear cell's area in EDAC):
    python3 docs/scripts/kind_means.py RUN
Needs numpy."""
import os, sys
sys.path.insert(0, os.path.dirname(__file__))
import vtp

KINDS = [(0, "plasma"), (1, "cytoplasm"), (2, "membrane")]
run = sys.argv[1]
print("| t | " + " | ".join(f"{n}: mean ρ/ρ0 | mean p" for _, n in KINDS) + " |")
print("|---|" + "---|---|" * len(KINDS))
for t, f in vtp.frames(run)[1:]:  # the t = 0 frame holds the seeded values
    p, _ = vtp.load(os.path.join(run, f))
    cells = []
    for k, _ in KINDS:
        m = p["kind"] == k
        cells += [f"{p['density'][m].mean():.4f}", f"{p['pressure'][m].mean():.2f}"]
    print(f"| {t:.2f} | " + " | ".join(cells) + " |")
