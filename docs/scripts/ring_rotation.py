"""Membrane rotation of a single-cell run, averaged over every node, from its
ParaView files.

Usage: python docs/scripts/ring_rotation.py RUN_DIR [T0 T1] [--length L]   (a run made with --vtk N)
Needs numpy. With --length L (the box's periodic length) the ring's nodes are
unwrapped across the periodic seam first; without it a ring that crosses the
seam is refused, since its centroid would be wrong. For each interval between ParaView frames: the mean over all
membrane nodes of the change of their polar angle about the ring's centroid
(unwrapped, counter-clockwise positive), divided by the interval, and over the
later half of the run the same from its first to its last frame; with T0 T1,
also over the frames from the first at or after T0 to the last at or before
T1, so that runs of different lengths are compared over one window. The
.pvd index grows with each frame, so a run still going is read to its last. In shear at
k = 1 a freely turning circle gives -0.5. `summary.json`'s `rotation_over_k`
is the same mean taken over the nodes' elliptic phases (relative to the
major axis, plus the axis's turn), and `marker_rotation_over_k` follows one
marker node alone.
"""
import sys, numpy as np

from vtp import frames, load, wrap

args = sys.argv[1:]
length = None
if '--length' in args:
    k = args.index('--length')
    length = float(args[k + 1])
    del args[k:k + 2]
run = args[0]
times, angles = [], []
for t, f in frames(run):
    d, _ = load(run + '/' + f)
    mem = np.where(d['kind'] == 2)[0]
    mem = mem[np.argsort(d['id'][mem])]
    xy = d['Points'][mem, :2].copy()
    if length is not None:
        # Each node's x taken to within half a box of the first node's.
        xy[:, 0] = xy[0, 0] + wrap(xy[:, 0] - xy[0, 0], length)
    elif np.abs(np.diff(xy[:, 0])).max() > 0.25 * np.ptp(d['Points'][:, 0]):
        sys.exit(f"the ring crosses the periodic seam at t = {t}: pass --length L")
    c = xy.mean(0)
    a = np.arctan2(xy[:, 1] - c[1], xy[:, 0] - c[0])
    if angles:
        prev = angles[-1]
        a = prev + (a - prev + np.pi) % (2 * np.pi) - np.pi
    times.append(t); angles.append(a)
for k in range(1, len(times)):
    rate = (angles[k] - angles[k - 1]).mean() / (times[k] - times[k - 1])
    print(f"t {times[k-1]:.3f}-{times[k]:.3f}: node-mean rotation {rate:+.4f}")
half = [k for k in range(len(times)) if times[k] >= 0.5 * times[-1] - 1e-9][0]
rate = (angles[-1] - angles[half]).mean() / (times[-1] - times[half])
print(f"later half, t {times[half]:.3f}-{times[-1]:.3f}: node-mean rotation {rate:+.4f}")
if len(args) == 3:
    t0, t1 = float(args[1]), float(args[2])
    tol = 0.25 * (times[1] - times[0])  # frames land within a step of their time
    ks = [k for k in range(len(times)) if t0 - tol <= times[k] <= t1 + tol]
    if len(ks) < 2:
        sys.exit(f"fewer than two frames in t {t0}-{t1} (the last is at {times[-1]:.3f})")
    a, b = ks[0], ks[-1]
    rate = (angles[b] - angles[a]).mean() / (times[b] - times[a])
    print(f"window, t {times[a]:.3f}-{times[b]:.3f}: node-mean rotation {rate:+.4f}")
