"""How much of the plasma's pressure is particle-scale noise, from a run's
ParaView files.

Usage: python docs/scripts/pressure_noise.py RUN_DIR LENGTH [--every N]   (a run made with --vtk N)
Needs numpy. LENGTH is the box's periodic length. For every N-th frame
(default 4), over the plasma farther than 1.6 a from the membrane's centroid:
the standard deviation of the particles' pressures about their mean (`raw`),
and that of the means over square cells of side a (`1a cells`), beside what
uncorrelated particle noise alone would leave in such means (raw over the
square root of the particles per cell). A cell-mean spread near that last
figure says the raw spread is particle-scale noise; the cell means
themselves carry the flow's own pressure field. In the scenes' units the
viscous stress is mu k (10 in the circular ring's scene).
"""
import argparse, numpy as np

from vtp import frames, load, wrap

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument('run')
ap.add_argument('length', type=float)
ap.add_argument('--every', type=int, default=4)
args = ap.parse_args()
run, length, every = args.run, args.length, args.every
for t, f in frames(run)[::every]:
    d, _ = load(run + '/' + f)
    kind, xy, p = d['kind'], d['Points'][:, :2], d['pressure']
    ring = xy[kind == 2]
    # The ring's centroid, its nodes unwrapped about the first across the seam.
    c = np.array([ring[0, 0] + wrap(ring[:, 0] - ring[0, 0], length).mean(), ring[:, 1].mean()])
    rx = wrap(xy[:, 0] - c[0], length)
    far = (kind == 0) & (np.hypot(rx, xy[:, 1] - c[1]) > 1.6)
    q = p[far] - p[far].mean()
    ix = np.floor((xy[far, 0] % length)).astype(int)
    iy = np.floor(xy[far, 1]).astype(int)
    _, inv, cnt = np.unique(ix * 100000 + iy, return_inverse=True, return_counts=True)
    means = np.bincount(inv, q) / cnt
    noise = q.std() / np.sqrt(cnt.mean()) if len(q) else 0.0
    print(f't {t:6.2f}: raw {q.std():7.2f}, 1a cells {means.std():6.2f} '
          f'(uncorrelated noise alone {noise:5.2f}; {cnt.mean():.0f} particles a cell)')
