"""When a cell's axis turns through -90° (each flip of a tumbling cell), from
metrics.csv, with the ranges of L/B and ΔP/P0, the largest density error and
the largest leakage over the run.

Usage: python docs/scripts/axis_turns.py RUN_DIR...
`cell0_inclination_deg` lies in (-90°, 90°]; the axis is unwrapped by taking
each step between observations as the turn of under 90° that it can be (the
observations are close enough for that), and a flip is where the unwrapped
axis passes -90°, -270°, ... (linear interpolation between observations).
"""
import csv
import sys

for run in sys.argv[1:]:
    rows = list(csv.DictReader(open(run + '/metrics.csv')))
    t = [float(r['time']) for r in rows]
    th = [float(r['cell0_inclination_deg']) for r in rows]
    axis = [th[0]]
    for a, b in zip(th, th[1:]):
        d = (b - a + 90.0) % 180.0 - 90.0
        axis.append(axis[-1] + d)
    flips = []
    for k in range(len(axis) - 1):
        for level in (-90.0 - 180.0 * m for m in range(8)):
            if (axis[k] - level) * (axis[k + 1] - level) < 0:
                f = (level - axis[k]) / (axis[k + 1] - axis[k])
                flips.append(t[k] + f * (t[k + 1] - t[k]))
    lb = [float(r['cell0_aspect_ratio']) for r in rows]
    dp = [100 * float(r['cell0_perimeter_change']) for r in rows]
    dens = max(100 * float(r['max_density_error']) for r in rows)
    leak = max(int(r['leakage']) for r in rows)
    print(f"{run}: to t = {t[-1]:.2f} the axis turned {axis[-1] - axis[0]:+.1f}°; "
          f"flips at t = {', '.join(f'{x:.2f}' for x in flips) or 'none'}; "
          f"L/B {min(lb):.2f} to {max(lb):.2f}; ΔP/P0 {min(dp):+.1f} to {max(dp):+.1f} %; "
          f"largest density error {dens:.2f} %; largest leakage {leak}")
