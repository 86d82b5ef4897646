#!/usr/bin/env python3
"""The perimeter change at which a membrane stretched uniformly carries a mean
tension T (in E_S): the Skalak law of eq. 2.4 (as `physics::skalak_tension`)
solved for lambda by bisection, C = 2e4 unless given.

Usage: python3 docs/scripts/uniform_stretch.py T... [--C 2e4]
(docs/cell.md, "What stretches the membrane"). Needs only Python 3.
"""
import math
import sys


def tension(lam, c):
    """Eq. 2.4 over E_S."""
    return (0.5 * lam * (lam * lam - 1) * math.sqrt((1 + c * lam**4) / (1 + c * lam * lam))
            * (1 + c * (1 + c * lam * lam) / (1 + c * lam**4) ** 2))


def stretch(t, c):
    """lambda with tension(lambda) = t, for t in (T(0.5), T(1.5)); the law rises monotonically there."""
    lo, hi = 0.5, 1.5
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if tension(mid, c) < t else (lo, mid)
    return lo


def main():
    args = sys.argv[1:]
    c = 2e4
    if "--C" in args:
        k = args.index("--C")
        c = float(args[k + 1])
        del args[k:k + 2]
    for t in map(float, args):
        print(f"T = {t:.4f} E_S: perimeter change {100 * (stretch(t, c) - 1):+.2f} %")


if __name__ == "__main__":
    main()
