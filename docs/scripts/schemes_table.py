#!/usr/bin/env python3
"""The tables of docs/schemes.md from the runs of docs/scripts/schemes.sh:
    python3 docs/scripts/schemes_table.py [runs/schemes | results/schemes]
Each row: a run's summary.json (its figures, steps, wall seconds), from a
run folder NAME/summary.json or a copy NAME-summary.json."""
import json
import os
import sys

ROOT = sys.argv[1] if len(sys.argv) > 1 else "runs/schemes"


def summary(name):
    for path in [os.path.join(ROOT, name, "summary.json"), os.path.join(ROOT, name + "-summary.json")]:
        if os.path.exists(path):
            return json.load(open(path))
    return None


def names():
    out = set()
    for f in os.listdir(ROOT):
        out.add(f[: -len("-summary.json")] if f.endswith("-summary.json") else f)
    return sorted(out)


def pct(x):
    return "-" if x is None else f"{100 * x:.3f} %"


def scheme(d):
    for o in d.get("overrides", []):
        if o.startswith("fluid.scheme="):
            return o.split("=", 1)[1].strip('"')
    return "paper"


def per_step(d):
    return 1e6 * d["wall_seconds"] / d["steps_timed"] / d["particles"]


def flows():
    print("| run | scheme | backend | decay error | largest velocity error | largest density error | steps | µs per particle-step |")
    print("|---|---|---|---|---|---|---|---|")
    for name in names():
        d = summary(name)
        if d is None or d["metrics"].get("linf_error") is None:
            continue
        m = d["metrics"]
        print(f"| {name} | {scheme(d)} | {d['backend']} | {pct(m.get('decay_error'))} | "
              f"{pct(m['linf_error'])} | {pct(m['max_density_error'])} | {d['steps']} | {per_step(d):.3f} |")


def cells():
    print("| run | scheme | L/B | θ | ω/k | ΔP/P0 | largest density error (rms) | leakage | µs per particle-step |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in names():
        d = summary(name)
        if d is None or not d["metrics"].get("cells"):
            continue
        m, c = d["metrics"], d["metrics"]["cells"][0]
        w = c.get("tank_treading_omega_over_k")
        print(f"| {name} | {scheme(d)} | {c['aspect_ratio']:.2f} | {c['inclination_deg']:.1f}° | "
              f"{'-' if w is None else f'{w:.3f}'} | {100 * c['perimeter_change']:+.2f} % | "
              f"{pct(m['max_density_error'])} ({pct(m['rms_density_error'])}) | {c['max_leakage']} | {per_step(d):.3f} |")


flows()
print()
cells()
