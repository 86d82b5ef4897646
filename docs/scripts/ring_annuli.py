"""Angular rate of the plasma round a single cell, by annulus, from a run's
ParaView files: is the cell torque-free?

Usage: python docs/scripts/ring_annuli.py RUN_DIR LENGTH T0 T1   (a run made with --vtk N)
Needs numpy. LENGTH is the box's periodic length (x offsets are taken modulo
it). Over the frames from T0 to T1, for plasma particles in annuli about the
membrane's centroid (velocities relative to the membrane's mean velocity), the
mean of u_theta / r, printed with the membrane nodes' same mean. Round a
torque-free body in creeping flow this is the same at every radius (the
disturbance of a freely turning circle has no rotlet, and the rest averages to
zero over a circle); a rate that rises outward says a torque holds the body
back. Sign: clockwise positive, so a circle in shear at k = 1 reads about 0.5.
"""
import sys, numpy as np

from vtp import frames, load, wrap

run, length, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
edges = [1.1, 1.5, 2.0, 2.5, 3.0, 3.5]
every = frames(run)
tol = 0.25 * (every[1][0] - every[0][0])  # frames land within a step of their time
window = [(t, f) for t, f in every if t0 - tol <= t <= t1 + tol]
if not window:
    sys.exit(f"no frames in t {t0}-{t1}")
total, count, membrane = np.zeros(len(edges) - 1), np.zeros(len(edges) - 1), []
for t, f in window:
    d, _ = load(run + '/' + f)
    kind, xy, v = d['kind'], d['Points'][:, :2], d['velocity'][:, :2]
    ring = kind == 2
    # The ring's nodes unwrapped about its first node (it may cross the seam).
    nodes = xy[ring].copy()
    nodes[:, 0] = nodes[0, 0] + wrap(nodes[:, 0] - nodes[0, 0], length)
    c, vc = nodes.mean(0), v[ring].mean(0)
    r = xy - c
    r[:, 0] = wrap(r[:, 0], length)
    dv = v - vc
    rad = np.hypot(r[:, 0], r[:, 1])
    clockwise = -(r[:, 0] * dv[:, 1] - r[:, 1] * dv[:, 0]) / rad ** 2
    membrane.append(clockwise[ring].mean())
    for i in range(len(edges) - 1):
        sel = (kind == 0) & (rad >= edges[i]) & (rad < edges[i + 1])
        total[i] += clockwise[sel].sum()
        count[i] += sel.sum()
print(f"{len(window)} frames, t {window[0][0]:.3f}-{window[-1][0]:.3f}: membrane {np.mean(membrane):.4f}")
for i in range(len(edges) - 1):
    print(f"  plasma at r = {edges[i]}-{edges[i + 1]} a: {total[i] / count[i]:.4f}")
