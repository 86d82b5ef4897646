#!/usr/bin/env python3
"""A suspension run's H_T/H_D, η_rel and cell-free layers over windows of
simulated time, from its metrics.csv (docs/suspension.md, the runs to
t = 160): means over each window's observations, H_T/H_D as the ratio of
the window's mean H_T and mean H_D.
    python3 docs/scripts/suspension_windows.py RUN [WINDOW]   (WINDOW: 20)"""
import csv, sys

run = sys.argv[1]
window = float(sys.argv[2]) if len(sys.argv) > 2 else 20.0
rows = list(csv.DictReader(open(f"{run}/metrics.csv")))
# Observation times carry round-off (160.0001): bin them to 1e-3.
for r in rows:
    r["time"] = round(float(r["time"]), 3)
cols = ["tube_hematocrit", "discharge_hematocrit", "relative_viscosity",
        "cell_free_layer_bottom", "cell_free_layer_top"]
end = max(r["time"] for r in rows)
print("| t | H_T/H_D | η_rel | cell-free layer (a), bottom / top |")
print("|---|---|---|---|")
t0 = 0.0
while t0 < end - 1e-9:
    w = [r for r in rows if t0 < r["time"] <= t0 + window]
    if w:
        m = {c: sum(float(r[c]) for r in w) / len(w) for c in cols}
        print(f"| {t0:g}-{t0 + window:g} | {m['tube_hematocrit'] / m['discharge_hematocrit']:.3f} "
              f"| {m['relative_viscosity']:.3f} "
              f"| {m['cell_free_layer_bottom']:.3f} / {m['cell_free_layer_top']:.3f} |")
    t0 += window
