#!/usr/bin/env python3
"""Two properties of the element bending groups (paper §2.5, as
`src/cpu/bending.rs`).

Their scale: a circle about its own rest curvature pushed out by
`eps cos(m phi)` is pushed back by a load per length, printed over
`E_B m^2 (m^2 - 1) eps / R^4` (`tests/membrane.rs` bounds it at 2 %).

How far they are from a conservative force: their work around a closed loop
of ring shapes, against the sum of its magnitudes (0 for any force with an
energy).

The ring is the 96-node Evans-Fung rest shape; the loop is
`rest + α A + β B` round the unit square in (α, β), with A and B two smooth
displacement fields of up to 0.03 a. The work is summed by the midpoint
rule at 50, 100 and 200 steps a side, to show it is converged.

Usage: python3 docs/scripts/bending_work.py
(docs/cell.md, "The membrane's laws and the seeding"). Needs numpy.
"""
import numpy as np

C0, C1, C2 = 0.207, 2.002, -1.122  # Evans-Fung, c2 negative (PHYSICS.md §5)


def rest_nodes(n, samples=20000):
    """n nodes at equal arc length on the Evans-Fung contour, radius 1."""
    phi = np.linspace(0.0, 2.0 * np.pi, samples + 1)
    x = np.cos(phi)
    p = np.stack([x, 0.5 * np.sin(phi) * (C0 + C1 * x**2 + C2 * x**4)], 1)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    at = np.arange(n) * s[-1] / n
    return np.stack([np.interp(at, s, p[:, 0]), np.interp(at, s, p[:, 1])], 1)


def curvature(p0, p1, p2):
    """The three-point curvature of `physics::three_point_curvature`."""
    a, b, c = p1 - p0, p2 - p1, p2 - p0
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return -2.0 * cross / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
                           * np.linalg.norm(c, axis=1))


def bending_forces(pos, kappa0, eb):
    """F_i = (M_{i+1} - M_i) n_i / l_i + (M_{i-1} - M_i) n_{i-1} / l_{i-1}."""
    m = eb * (curvature(np.roll(pos, 1, 0), pos, np.roll(pos, -1, 0)) - kappa0)
    d = np.roll(pos, -1, 0) - pos
    n_over_l = np.stack([-d[:, 1], d[:, 0]], 1) / (d**2).sum(1)[:, None]
    return ((np.roll(m, -1) - m)[:, None] * n_over_l
            + (np.roll(m, 1) - m)[:, None] * np.roll(n_over_l, 1, 0))


def mode_stiffness(n, modes=(2, 3, 4), eps=1e-6):
    phi = 2.0 * np.pi * np.arange(n) / n
    radial = np.stack([np.cos(phi), np.sin(phi)], 1)
    kappa0 = curvature(np.roll(radial, 1, 0), radial, np.roll(radial, -1, 0))
    print(f"{n} nodes, mode m: load over E_B m^2 (m^2 - 1) eps / R^4")
    for m in modes:
        pos = radial * (1.0 + eps * np.cos(m * phi))[:, None]
        outward = (bending_forces(pos, kappa0, 1.0) * radial).sum(1)
        amp = 2.0 / n * (outward * np.cos(m * phi)).sum() / (2.0 * np.pi / n)
        print(f"  {m}: {-amp / (m * m * (m * m - 1) * eps):.4f}")


def main():
    n = 96
    mode_stiffness(n)
    rest = rest_nodes(n)
    kappa0 = curvature(np.roll(rest, 1, 0), rest, np.roll(rest, -1, 0))
    t = np.arange(n)
    a = np.stack([0.03 * np.sin(0.3 * t) + 0.01 * np.cos(1.7 * t), 0.02 * np.cos(0.2 * t)], 1)
    b = np.stack([0.02 * np.cos(0.5 * t), 0.03 * np.sin(0.4 * t) + 0.005 * np.sin(2.3 * t)], 1)
    corners = [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)]
    print("steps a side, work, sum of |work|, ratio (E_B = 1)")
    for steps in (50, 100, 200):
        work = total = 0.0
        for (a0, b0), (a1, b1) in zip(corners[:-1], corners[1:]):
            at = lambda u: rest + (a0 + (a1 - a0) * u) * a + (b0 + (b1 - b0) * u) * b
            for i in range(steps):
                u0, u1 = i / steps, (i + 1) / steps
                w = (bending_forces(at(0.5 * (u0 + u1)), kappa0, 1.0) * (at(u1) - at(u0))).sum()
                work += w
                total += abs(w)
        print(f"{steps}, {work:.6f}, {total:.4f}, {work / total:+.5f}")


if __name__ == "__main__":
    main()
