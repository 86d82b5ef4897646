#!/usr/bin/env python3
"""The tables of docs/schemes.md's "The push's kernel" from the runs of
docs/scripts/push-kernel.sh:
    python3 docs/scripts/push_kernel_table.py [runs/push-kernel | results/schemes/push-kernel]
Each cell: a run's largest velocity error at its end (and for Taylor-Green
the decay error), from NAME/summary.json or a copy NAME-summary.json."""
import json
import os
import sys

ROOT = sys.argv[1] if len(sys.argv) > 1 else "runs/push-kernel"
FRACTIONS = ["0.5", "0.6", "0.7", "0.75", "0.8", "0.9", "1"]


def metrics(name):
    for path in [os.path.join(ROOT, name, "summary.json"), os.path.join(ROOT, name + "-summary.json")]:
        if os.path.exists(path):
            return json.load(open(path))["metrics"]
    return None


def pct(m, key):
    return "-" if m is None else f"{100 * m[key]:.3f} %"


def by_kernel():
    print("| h_b / h | Taylor-Green 100 × 100: decay error | largest velocity error | Poiseuille, 40 across | Couette, 40 across |")
    print("|---|---|---|---|---|")
    for f in FRACTIONS:
        tg = metrics(f"taylor-green-{f}")
        cells = [pct(tg, "decay_error"), pct(tg, "linf_error")]
        cells += [pct(metrics(f"{flow}-40-{f}"), "linf_error") for flow in ["poiseuille", "couette"]]
        print(f"| {f} | " + " | ".join(cells) + " |")


def by_resolution():
    print("| flow | across | paper's scheme | EDAC, h_b = 0.5 h | 0.75 h | h |")
    print("|---|---|---|---|---|---|")
    for flow in ["poiseuille", "couette"]:
        for n in ["20", "40", "80"]:
            cells = [pct(metrics(f"{flow}-{n}-{v}"), "linf_error") for v in ["paper", "0.5", "0.75", "1"]]
            print(f"| {flow} | {n} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    by_kernel()
    print()
    by_resolution()
