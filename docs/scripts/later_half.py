"""Cell 0's metrics (L/B, perimeter and area change, parachute depth,
inclination θ) averaged over the later half of each run, from metrics.csv,
and when the cell first left its starting height by more than 1e-4 a.

Usage: python docs/scripts/later_half.py RUN_DIR...
The later half is every row at or after half the last row's time, as in
`rbc-sph validate --cells --group backends` ("means over the later half").
The height is the centroid's y (`cell0_centroid_y`, written to 7 digits), so
the time at which a cell started on a channel's axis breaks its symmetry.
"""
import csv, sys

print("run | L/B | ΔP/P0 | ΔA/A0 | parachute depth | final depth | off the axis by 1e-4 a at | θ")
for run in sys.argv[1:]:
    rows = list(csv.DictReader(open(run + '/metrics.csv')))
    end = float(rows[-1]['time'])
    late = [r for r in rows if float(r['time']) >= 0.5 * end]

    def mean(k):
        return sum(float(r[k]) for r in late) / len(late)

    y0 = float(rows[0]['cell0_centroid_y'])
    off = next((r['time'] for r in rows if abs(float(r['cell0_centroid_y']) - y0) >= 1e-4), 'never')
    print(f"{run} | {mean('cell0_aspect_ratio'):.4f} | {100 * mean('cell0_perimeter_change'):+.2f} % | "
          f"{100 * mean('cell0_area_change'):+.2f} % | {mean('cell0_parachute_depth'):.4f} | "
          f"{float(rows[-1]['cell0_parachute_depth']):.4f} | {off} | {mean('cell0_inclination_deg'):.2f}°")
