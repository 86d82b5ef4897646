#!/usr/bin/env python3
"""The table of docs/schemes.md's "The push's volumes" from the runs of
docs/scripts/push-volume.sh:
    python3 docs/scripts/push_volume_table.py [runs/push-volume | results/schemes/push-volume]
Each run: its velocity error at its end (and for Taylor-Green the decay
error), its largest density error over the run and the root mean square of
the density error at its last observation, from NAME/summary.json and
NAME/metrics.csv, or copies NAME-summary.json and NAME-metrics.csv."""
import csv
import json
import os
import sys

ROOT = sys.argv[1] if len(sys.argv) > 1 else "runs/push-volume"
RUNS = ["taylor-green-50", "taylor-green-100"] + [
    f"{flow}-{n}" for flow in ["poiseuille", "couette"] for n in ["20", "40", "80"]
]


def found(name, leaf, flat):
    for path in [os.path.join(ROOT, name, leaf), os.path.join(ROOT, f"{name}-{flat}")]:
        if os.path.exists(path):
            return path
    return None


def cells(name):
    s = found(name, "summary.json", "summary.json")
    rows = found(name, "metrics.csv", "metrics.csv")
    if s is None or rows is None:
        return ["-"] * 4
    m = json.load(open(s))["metrics"]
    last = list(csv.DictReader(open(rows)))[-1]
    pct = lambda x: "-" if x is None else f"{100 * x:.3f} %"
    return [pct(m.get("decay_error")), pct(m["linf_error"]), pct(m["max_density_error"]),
            pct(float(last["rms_density_error"]))]


def main():
    print("| run | volumes | decay error | velocity error at the end | largest density error | rms density error at the end |")
    print("|---|---|---|---|---|---|")
    for run in RUNS:
        for v in ["rest", "summed"]:
            print(f"| {run} | {v} | " + " | ".join(cells(f"{run}-{v}")) + " |")


if __name__ == "__main__":
    main()
