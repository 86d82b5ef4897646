#!/usr/bin/env python3
"""The tension that creeping flow asks of a shear cell's membrane, for the
shape and treading the SPH run gives it.

The tension budget (`examples/tension.rs`) says what holds the SPH membrane
at its length. This script asks the continuum the same question: take the
membrane polygon of one of a run's ParaView frames, hold that shape still in
the scene's sheared box (periodic in x, walls at y = 0 and H moving at
-+kH/2), let its material tread round it, and solve Stokes flow inside and
outside with Taylor-Hood (P2-P1) finite elements on a mesh whose interface
vertices include the membrane nodes. The fluid's force on each node (the
finite-element reactions of both sides, handed to the segment's two nodes
by the hat functions, which keeps the force and the virial exact) must be
balanced by the springs and bending:

    T_k t_k - T_(k-1) t_(k-1) + F_bend,i + F_fluid,i + dp (l n)_i = 0,

with `T_k` the tension of segment k (unknown), `t_k` its unit vector,
`F_bend` the element bending groups' force of the model (the same formula as
`cpu::bending`, about the rest curvature of the frame at t = 0) and `dp` the
pressure inside over outside (unknown: creeping flow with the boundary's
velocity prescribed fixes each side's pressure only up to a constant). The
2N equations in N + 1 unknowns are solved by least squares; how well they
close says how near the SPH shape is to one the continuum could hold still.

The membrane's velocity, three ways. In steady tank-treading the shape
turns at most slowly and the nodes pass every point at one rate, so a node
moves along the contour at `Q l`, with `l` the local spacing and `Q` nodes
per unit time, on top of the shape's own turn (its major axis's rate between
the frames either side; `--still` leaves it out). `Q` is taken as the rate
that leaves the cell torque-free in the flow round it (the continuum's own),
and as the SPH nodes' mean. The third way takes the SPH nodes' velocities as
they are, normal motion and jitter included. Each field is made free of flux
through the polygon by a uniform normal part, as the fluid inside requires.

Units: k = a = 1 and the plasma viscosity mu; stresses scale with mu k, so
the tension in E_S is G (= mu k a / E_S) times the tension in mu k a.

Needs numpy, scipy, scikit-fem and gmsh (`pip install numpy scipy
scikit-fem gmsh`). Usage:

    python3 docs/scripts/membrane_stokes.py RUN_DIR FRAME... [--G 0.234]
        [--EB-hat 2.63e-3] [--C 2e4] [--viscosity-ratio 1]
        [--length 8] [--height 4] [--h-body 0.5] [--h-far 0.2] [--still] [--profile]
    python3 docs/scripts/membrane_stokes.py --check

FRAME is the number in `vtk/particles_NNNNNN.vtp`; `vtk/particles_000000.vtp`
gives the rest lengths and curvatures. `--h-body` is the mesh size at the
membrane as a fraction of the mean segment. With several frames it prints
their means, and the SPH springs' tension segment by segment against the
continuum's as a straight-line fit. `--check` solves a circle treading as a
rigid body in an 8 x 8 box, whose torque-free rate `stokes_box.py` gives
(docs/cell.md, "What the continuum asks of the membrane").
"""

import argparse
import functools
import math
import os
import re
import sys

import gmsh
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import Basis, BilinearForm, ElementTriP1, ElementTriP2, ElementVector, MeshTri, asm, bmat
from skfem.helpers import ddot, div, sym_grad

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stokes_box import periodic_map, size_field  # noqa: E402
from uniform_stretch import stretch, tension as skalak_over_es  # noqa: E402
from vtp import load  # noqa: E402


@functools.lru_cache(maxsize=None)
def _ring(run, frame):
    _, mem = load(f"{run}/vtk/particles_{frame:06d}.vtp")
    return mem["Points"][:, :2], mem["velocity"][:, :2]


def ring(run, frame):
    """Membrane nodes (counter-clockwise, node order) and their velocities; each file is
    read once, as a frame's neighbours give its turn."""
    x, v = _ring(run, frame)
    return x.copy(), v.copy()


def frame_times(run):
    """Simulated time of each ParaView frame, by frame number."""
    pvd = open(f"{run}/particles.pvd").read()
    return {int(f): float(t) for t, f in re.findall(r'timestep="([^"]+)" part="0" file="vtk/particles_(\d+).vtp"', pvd)}


def axis_angle(x):
    """Angle of the polygon's major axis (second moments of its nodes about their mean)."""
    d = x - x.mean(0)
    sxx, syy, sxy = np.mean(d[:, 0] ** 2), np.mean(d[:, 1] ** 2), np.mean(d[:, 0] * d[:, 1])
    return 0.5 * math.atan2(2 * sxy, sxx - syy)


def shape_rotation(run, frame, times):
    """The shape's rate of turn at a frame, from the major axis at the frames either side
    (the frame itself and its neighbour at the first and last)."""
    keys = sorted(times)
    i = keys.index(frame)
    a, b = keys[max(i - 1, 0)], keys[min(i + 1, len(keys) - 1)]
    turn = axis_angle(ring(run, b)[0]) - axis_angle(ring(run, a)[0])
    turn = (turn + math.pi / 2) % math.pi - math.pi / 2
    return turn / (times[b] - times[a])


def three_point_curvature(p0, p1, p2):
    """As `physics::three_point_curvature` (positive where concave)."""
    a, b, c = p1 - p0, p2 - p1, p2 - p0
    cross = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return -2.0 * cross / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1) * np.linalg.norm(c, axis=-1))


def curvatures(x):
    return three_point_curvature(np.roll(x, 1, 0), x, np.roll(x, -1, 0))


def bending_forces(x, kappa0, eb):
    """As `cpu::bending`: F_i = (M_(i+1) - M_i) n_i / l_i + (M_(i-1) - M_i) n_(i-1) / l_(i-1)."""
    m = eb * (curvatures(x) - kappa0)
    d = np.roll(x, -1, 0) - x
    l2 = np.sum(d * d, 1)
    n_over_l = np.stack([-d[:, 1] / l2, d[:, 0] / l2], 1)  # left normal over l, segment k -> k+1
    mp, mm = np.roll(m, -1), np.roll(m, 1)
    return (mp - m)[:, None] * n_over_l + (mm - m)[:, None] * np.roll(n_over_l, 1, 0)


def mesh(x, length, height, h_body, h_far):
    """Conforming meshes of the fluid outside (periodic in x) and inside the polygon."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    geo = gmsh.model.geo
    n = len(x)
    pts = [geo.addPoint(px, py, 0.0) for px, py in x]
    seg = [geo.addLine(pts[i], pts[(i + 1) % n]) for i in range(n)]
    corner = [geo.addPoint(*c, 0.0) for c in [(0, 0), (length, 0), (length, height), (0, height)]]
    bottom, right = geo.addLine(corner[0], corner[1]), geo.addLine(corner[1], corner[2])
    top, left = geo.addLine(corner[2], corner[3]), geo.addLine(corner[3], corner[0])
    hole = geo.addCurveLoop(seg)
    outer = geo.addPlaneSurface([geo.addCurveLoop([bottom, right, top, left]), hole])
    inner = geo.addPlaneSurface([hole])
    geo.synchronize()
    translate = [1, 0, 0, length, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    gmsh.model.mesh.setPeriodic(1, [right], [left], translate)
    size_field(seg, h_body, h_far, 0.05, 1.5, 50)
    gmsh.model.mesh.generate(2)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    xy = coords.reshape(-1, 3)[:, :2]
    index = {t: i for i, t in enumerate(tags)}
    out = []
    for surf in (outer, inner):
        etypes, _, enodes = gmsh.model.mesh.getElements(2, surf)
        tri = np.array([index[t] for t in enodes[list(etypes).index(2)]]).reshape(-1, 3)
        used = np.unique(tri)
        remap = -np.ones(len(xy), dtype=int)
        remap[used] = np.arange(len(used))
        out.append(MeshTri(np.ascontiguousarray(xy[used].T), np.ascontiguousarray(remap[tri].T)))
    gmsh.finalize()
    return out


def on_polygon(p, x):
    """Segment index k and parameter s in [0, 1) of points p lying on the polygon (k = -1 if not)."""
    a, b = x, np.roll(x, -1, 0)
    d = b - a
    l2 = np.sum(d * d, 1)
    rel = p[:, None, :] - a[None, :, :]
    s = np.clip(np.sum(rel * d[None], 2) / l2[None], 0.0, 1.0)
    gap = np.linalg.norm(rel - s[..., None] * d[None], axis=2)
    k = np.argmin(gap, 1)
    ok = gap[np.arange(len(p)), k] < 1e-9
    return np.where(ok, k, -1), s[np.arange(len(p)), k]


class Side:
    """One fluid region: its Stokes system, and the interface's dofs in it."""

    def __init__(self, m, x, mu, periodic_length=None, height=None):
        self.ub = Basis(m, ElementVector(ElementTriP2()))
        self.pb = self.ub.with_element(ElementTriP1())

        @BilinearForm
        def visc(u, v, w):
            return 2.0 * mu * ddot(sym_grad(u), sym_grad(v))

        @BilinearForm
        def divergence(p, v, w):
            return div(v) * p

        A = asm(visc, self.ub)
        B = asm(divergence, self.pb, self.ub)
        self.K = bmat([[A, -B], [-B.T, None]], "csr")
        nu, npr = self.ub.N, self.pb.N
        self.nu = nu
        ntot = nu + npr
        target = np.arange(ntot)
        if periodic_length is not None:
            tol = 1e-7 * periodic_length
            for comp in range(2):
                idx = np.arange(comp, nu, 2)
                target[idx] = idx[periodic_map(self.ub.doflocs[:, idx], periodic_length, tol)]
            target[nu:] = nu + periodic_map(self.pb.doflocs, periodic_length, tol)
        keep, self.inverse = np.unique(target, return_inverse=True)
        self.P = sp.csr_matrix((np.ones(ntot), (np.arange(ntot), self.inverse)), shape=(ntot, len(keep)))
        locs = self.ub.doflocs
        bnd = np.zeros(nu, dtype=bool)
        bnd[self.ub.get_dofs().flatten()] = True
        self.comp = np.arange(nu) % 2
        k, s = on_polygon(locs.T, x)
        self.iface = bnd & (k >= 0)
        self.seg, self.s = k, s
        self.wall = np.zeros(nu, dtype=bool)
        if height is not None:
            tol = 1e-7 * height
            self.wall = bnd & ((np.abs(locs[1]) < tol) | (np.abs(locs[1] - height) < tol))
        self.height = height
        fixed_full = np.zeros(ntot, dtype=bool)
        fixed_full[:nu] = self.iface | self.wall
        fixed_full[nu] = True  # the pressure's constant
        self.fixed_full = fixed_full
        self.fixed = (self.P.T @ fixed_full.astype(float)) > 0
        Kr = self.P.T @ self.K @ self.P
        self.Kfc = Kr[~self.fixed][:, self.fixed]
        self.lu = spla.splu(Kr[~self.fixed][:, ~self.fixed].tocsc())

    def solve(self, iface_velocity, wall_speed=0.0):
        """Reactions at the interface dofs (force of the boundary on the fluid), for
        interface velocities given as a function of (segment, s) and walls at -+wall_speed."""
        g = np.zeros(self.K.shape[0])
        u = np.zeros(self.nu)
        vel = iface_velocity(self.seg[self.iface], self.s[self.iface])
        u[self.iface] = np.where(self.comp[self.iface] == 0, vel[:, 0], vel[:, 1])
        if self.height is not None:
            y = self.ub.doflocs[1]
            uw = np.where(y > self.height / 2, wall_speed, -wall_speed)
            sel = self.wall & (self.comp == 0)
            u[sel] = uw[sel]
        g[: self.nu] = u
        gr = np.zeros(self.P.shape[1])
        gr[self.inverse[self.fixed_full]] = g[self.fixed_full]
        sol = gr.copy()
        sol[~self.fixed] = self.lu.solve(-(self.Kfc @ gr[self.fixed]))
        r = self.K @ (self.P @ sol)
        return r[: self.nu]

    def to_nodes(self, r, n):
        """The reactions handed to the nodes of their segment by the hat functions."""
        f = np.zeros((n, 2))
        j = np.where(self.iface)[0]
        k, s, c = self.seg[j], self.s[j], self.comp[j]
        np.add.at(f, (k, c), (1.0 - s) * r[j])
        np.add.at(f, ((k + 1) % n, c), s * r[j])
        return f


def analyse(x, v, x0, args, spin=0.0):
    n = len(x)
    mu = 1.0
    d = np.roll(x, -1, 0) - x
    l = np.linalg.norm(d, axis=1)
    t = d / l[:, None]
    out_n = np.stack([t[:, 1], -t[:, 0]], 1)  # counter-clockwise ring: the right normal points out
    l0 = np.linalg.norm(np.roll(x0, -1, 0) - x0, axis=1)
    kappa0 = curvatures(x0)
    perimeter, perimeter0 = l.sum(), l0.sum()
    area = 0.5 * np.sum(x[:, 0] * np.roll(x[:, 1], -1) - np.roll(x[:, 0], -1) * x[:, 1])
    rel = x - x.mean(0)
    unit_turn = np.stack([-rel[:, 1], rel[:, 0]], 1)  # a rigid turn about the nodes' mean, at unit rate
    # Tangent at a node and the local spacing; treading at unit Q.
    tn = np.roll(x, -1, 0) - np.roll(x, 1, 0)
    tn /= np.linalg.norm(tn, axis=1)[:, None]
    ln = 0.5 * (l + np.roll(l, 1))
    nn = np.stack([tn[:, 1], -tn[:, 0]], 1)

    def flux_free(u):
        """u less the uniform normal part that makes its flux through the polygon zero
        (u linear along each segment, as the elements carry it)."""
        flux = np.sum(l * np.sum(0.5 * (u + np.roll(u, -1, 0)) * out_n, 1))
        nflux = np.sum(l * np.sum(0.5 * (nn + np.roll(nn, -1, 0)) * out_n, 1))
        return u - (flux / nflux) * nn

    w = flux_free(tn * ln[:, None])
    turning = spin * unit_turn  # the shape's own turn
    q_sph = np.mean(np.sum((v - turning) * tn, 1) / ln)

    def field(nodal):
        return lambda k, s: (1.0 - s)[:, None] * nodal[k] + s[:, None] * nodal[(k + 1) % n]

    zero = np.zeros((n, 2))
    m_out, m_in = mesh(x, args.length, args.height, args.h_body * perimeter / n, args.h_far)
    outside = Side(m_out, x, mu, periodic_length=args.length, height=args.height)
    inside = Side(m_in, x, mu * args.viscosity_ratio)
    wall = 0.5 * args.height  # k H / 2
    # Fluid forces on the nodes: minus the reactions of both sides.
    f_shear = -outside.to_nodes(outside.solve(field(zero), wall), n)
    f_tread = -(outside.to_nodes(outside.solve(field(w)), n) + inside.to_nodes(inside.solve(field(w)), n))
    # A rigid turn strains neither side's fluid inside; outside it drives a flow.
    f_shear += -outside.to_nodes(outside.solve(field(turning)), n)
    # The third way: the SPH nodes' own velocities, normal motion and jitter included.
    u_nodes = field(flux_free(v))
    f_nodes = -(outside.to_nodes(outside.solve(u_nodes, wall), n) + inside.to_nodes(inside.solve(u_nodes), n))

    def torque(f):
        return np.sum(rel[:, 0] * f[:, 1] - rel[:, 1] * f[:, 0])

    q_free = -torque(f_shear) / torque(f_tread)
    # How far the SPH nodes' own motion is from torque-free in this flow: the net torque,
    # as the rigid turn of the shape that would cancel it.
    spin_error = -torque(f_nodes) / torque(-outside.to_nodes(outside.solve(field(unit_turn)), n))
    eb = args.EB_hat * mu / args.G  # E_B = Ê_B E_S a², E_S = mu k a / G
    es = mu / args.G
    f_bend = bending_forces(x, kappa0, eb)
    t_sph = es * np.array([skalak_over_es(lam, args.C) for lam in l / l0])
    # Least squares for T_k and dp.
    M = np.zeros((2 * n, n + 1))
    for k in range(n):
        M[2 * k : 2 * k + 2, k] += t[k]
        M[2 * ((k + 1) % n) : 2 * ((k + 1) % n) + 2, k] -= t[k]
    pn = 0.5 * (l[:, None] * out_n + np.roll(l[:, None] * out_n, 1, 0))
    M[:, n] = pn.reshape(-1)
    rows = []
    for name, q, f_fluid in [("torque-free", q_free, f_shear + q_free * f_tread),
                             ("SPH's", q_sph, f_shear + q_sph * f_tread),
                             ("SPH nodes'", q_sph, f_nodes)]:
        rhs = -(f_bend + f_fluid).reshape(-1)
        sol, *_ = np.linalg.lstsq(M, rhs, rcond=None)
        T, dp = sol[:n], sol[n]
        resid = M @ sol - rhs
        # How much of the misfit is node-scale: the normal residual's power at wavelengths under 4 segments.
        power = np.abs(np.fft.rfft(np.sum(resid.reshape(-1, 2) * nn, 1))) ** 2
        short = power[len(power) // 2:].sum() / power.sum()
        mean_t = np.sum(T * l) / perimeter
        virial = (np.sum(rel * f_fluid) + 2 * area * dp) / perimeter
        # The perimeter the continuum's tensions give, segment by segment through eq. 2.4.
        stretched = np.sum(l0 * np.array([stretch(tk / es, args.C) for tk in T])) / perimeter0 - 1
        rows.append((name, q, mean_t / es, virial / es, dp / es, T / es,
                     (np.linalg.norm(resid) / np.linalg.norm(f_fluid.reshape(-1)), short), stretched))
    mean_sph = np.sum(t_sph * l) / perimeter / es
    return dict(n=n, dP=perimeter / perimeter0 - 1, area=area, rows=rows, mean_sph=mean_sph,
                t_sph=t_sph / es, torque_rate=(q_free, q_sph), spin_error=spin_error)


def shape_nodes(kind, aspect, angle_deg, perimeter, n, centre):
    """n nodes at equal arc length, counter-clockwise from the end of the major axis, on an
    ellipse or a stadium (a rectangle with round ends) of the given L/B and perimeter."""
    if kind == "stadium":
        r = perimeter / (4 * (aspect - 1) + 2 * math.pi)
        half = (aspect - 1) * r  # half the straight side
        s = np.arange(n) * perimeter / n
        # Arc length from the right end's middle: quarter arc, top side, left arc, bottom side, quarter arc.
        pieces = [math.pi * r / 2, 2 * half, math.pi * r, 2 * half, math.pi * r / 2]
        ends = np.cumsum(pieces)
        pts = []
        for si in s:
            if si < ends[0]:
                a = si / r
                pts.append((half + r * math.cos(a), r * math.sin(a)))
            elif si < ends[1]:
                pts.append((half - (si - ends[0]), r))
            elif si < ends[2]:
                a = math.pi / 2 + (si - ends[1]) / r
                pts.append((-half + r * math.cos(a), r * math.sin(a)))
            elif si < ends[3]:
                pts.append((-half + (si - ends[2]), -r))
            else:
                a = -math.pi / 2 + (si - ends[3]) / r
                pts.append((half + r * math.cos(a), r * math.sin(a)))
        p = np.array(pts)
    else:
        # Ellipse: semi-axes (aspect b, b); equal arc length by inverting a fine table.
        phi = np.linspace(0.0, 2 * math.pi, 200001)
        e = np.stack([aspect * np.cos(phi), np.sin(phi)], 1)
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(e, axis=0), axis=1))])
        p = e * (perimeter / arc[-1])
        arc *= perimeter / arc[-1]
        at = np.interp(np.arange(n) * perimeter / n, arc, phi)
        p = np.stack([np.interp(at, phi, p[:, 0]), np.interp(at, phi, p[:, 1])], 1)
    a = math.radians(angle_deg)
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return p @ rot.T + np.asarray(centre)


def ideal(args):
    """A shape of the user's L/B, inclination and perimeter, treading torque-free; no bending
    (no rest shape to bend about), so the tension balances the fluid alone."""
    p0 = 4.9285  # Evans-Fung perimeter (docs/physics.md §5), a = 1
    x = shape_nodes(args.shape, args.aspect, args.angle, p0 * (1 + args.perimeter_change), args.nodes,
                    (args.length / 2, args.height / 2))
    args.EB_hat = 0.0
    x0 = x / (1 + args.perimeter_change)  # rest lengths l/(1 + change); bending is off
    r = analyse(x, np.zeros_like(x), x0, args)
    name, q, mean_t, virial, dp, T, res, stretched = r["rows"][0]
    print(f"{args.shape}, L/B {args.aspect:g}, inclination {args.angle:g} deg, perimeter {100 * args.perimeter_change:+.2f} %,"
          f" area {r['area']:.4f} a² ({100 * (r['area'] / 0.8910 - 1):+.1f} % against the cell's 0.8910),"
          f" {args.nodes} nodes: torque-free Q {q:.4f}, continuum T̄ {mean_t:.4f} E_S (virial {virial:.4f}),"
          f" perimeter change at its tensions {100 * stretched:+.2f} %"
          f" (uniform stretch {100 * (stretch(mean_t, args.C) - 1):+.2f} %)")


def check(args):
    """A torque-free circle treading as a rigid body: omega/k = 0.4856 in the 8 x 8 box
    (stokes_box.py), zero mean tension, and no pressure jump."""
    n = 63
    phi = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    x = np.stack([4 + np.cos(phi), 4 + np.sin(phi)], 1)
    args.length, args.height, args.EB_hat = 8.0, 8.0, 0.0
    r = analyse(x, np.zeros_like(x), x, args)
    omega = -r["torque_rate"][0] * 2 * math.sin(math.pi / n)
    _, _, mean_t, virial, dp, T, _, _ = r["rows"][0]
    print(f"circle, 63 nodes, 8 x 8 box: omega/k {omega:.5f} (stokes_box.py: 0.48557), "
          f"mean tension {mean_t:+.1e} E_S (virial {virial:+.1e}), dp {dp:+.1e} E_S/a, "
          f"T from {T.min():+.4f} to {T.max():+.4f} (the shear's strain, mean zero)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", nargs="?")
    ap.add_argument("frames", type=int, nargs="*")
    ap.add_argument("--G", type=float, default=0.234)
    ap.add_argument("--EB-hat", dest="EB_hat", type=float, default=2.63e-3)
    ap.add_argument("--C", type=float, default=2e4)
    ap.add_argument("--viscosity-ratio", type=float, default=1.0)
    ap.add_argument("--length", type=float, default=8.0)
    ap.add_argument("--height", type=float, default=4.0)
    ap.add_argument("--h-body", type=float, default=0.5, help="mesh size at the membrane, in segments")
    ap.add_argument("--h-far", type=float, default=0.2, help="mesh size far from it, in a")
    ap.add_argument("--profile", action="store_true", help="print the tension along the membrane")
    ap.add_argument("--still", action="store_true", help="hold the shape still (not turning as between its frames)")
    ap.add_argument("--check", action="store_true",
                    help="a circle of 63 nodes in an 8 x 8 box instead: it must turn at stokes_box.py's rate")
    ap.add_argument("--shape", choices=["ellipse", "stadium"],
                    help="an ideal shape instead of a run's frame (with --aspect, --angle, --perimeter-change)")
    ap.add_argument("--aspect", type=float, default=6.22, help="L/B of --shape")
    ap.add_argument("--angle", type=float, default=13.0, help="inclination of --shape, degrees")
    ap.add_argument("--perimeter-change", dest="perimeter_change", type=float, default=0.036,
                    help="perimeter of --shape over the Evans-Fung 4.9285 a, less one")
    ap.add_argument("--nodes", type=int, default=96, help="nodes of --shape")
    args = ap.parse_args()
    if args.shape:
        ideal(args)
        return
    if args.check:
        check(args)
        return
    if args.run is None or not args.frames:
        ap.error("give RUN_DIR and FRAME..., or --check")
    x0, _ = ring(args.run, 0)
    times = frame_times(args.run)
    table, pairs = [], []
    for frame in args.frames:
        x, v = ring(args.run, frame)
        spin = 0.0 if args.still else shape_rotation(args.run, frame, times)
        r = analyse(x, v, x0, args, spin)
        print(f"frame {frame} (kt = {times[frame]:.2f}): {r['n']} nodes, perimeter change {100 * r['dP']:+.2f} %, "
              f"shape turning at {spin:+.4f} k, SPH springs' mean tension {r['mean_sph']:.4f} E_S; "
              f"the SPH nodes' motion is torque-free to a turn of {r['spin_error']:+.4f} k")
        line = [100 * r["dP"], r["mean_sph"], abs(r["spin_error"])]
        for name, q, mean_t, virial, dp, T, res, stretched in r["rows"]:
            print(f"  {name:11s} Q = {q:8.4f} nodes/(1/k): continuum T̄ {mean_t:.4f} E_S "
                  f"(virial {virial:.4f}), dp {dp:+.3f} E_S/a, T from {T.min():+.3f} to {T.max():+.3f}, "
                  f"perimeter change at these tensions {100 * stretched:+.2f} % (uniform stretch "
                  f"{100 * (stretch(mean_t, args.C) - 1):+.2f} %), balance residual {100 * res[0]:.1f} % of the fluid force "
                  f"({100 * res[1]:.0f} % of its normal part's power at wavelengths under 4 segments)")
            line += [q, mean_t, virial, 100 * stretched]
            if args.profile:
                for k in range(r["n"]):
                    print(f"    segment {k:3d}: continuum {T[k]:+.4f}, SPH {r['t_sph'][k]:+.4f}")
        table.append(line)
        pairs.append(np.stack([r["rows"][1][5], r["t_sph"]], 1))
    if len(table) > 1:
        m = np.mean(table, 0)
        print(f"mean of {len(table)} frames: perimeter change {m[0]:+.2f} %, SPH springs {m[1]:.4f} E_S; "
              f"the SPH nodes' motion torque-free to a turn of {m[2]:.4f} k (mean size)")
        for name, k in [("torque-free Q", 3), ("SPH's Q", 7), ("SPH nodes' velocities", 11)]:
            print(f"  {name:22s} Q {m[k]:8.4f}: continuum T̄ {m[k + 1]:.4f} E_S (virial {m[k + 2]:.4f}), "
                  f"perimeter change at its tensions {m[k + 3]:+.2f} % (uniform stretch "
                  f"{100 * (stretch(m[k + 1], args.C) - 1):+.2f} %)")
        # The SPH springs' tension segment by segment against the continuum's (SPH's Q).
        both = np.concatenate(pairs)
        slope, offset = np.polyfit(both[:, 0], both[:, 1], 1)
        corr = np.corrcoef(both[:, 0], both[:, 1])[0, 1]
        print(f"segment by segment over the frames: SPH T = {slope:.3f} x continuum T {offset:+.4f} E_S "
              f"(correlation {corr:.3f}; continuum T from {both[:, 0].min():+.3f} to {both[:, 0].max():+.3f} E_S)")

if __name__ == "__main__":
    main()
