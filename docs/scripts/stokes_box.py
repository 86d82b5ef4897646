#!/usr/bin/env python3
"""Stokes-flow reference for the two exact-answer scenes, in their own box.

The circular ring's `omega = k/2` and the stiff ellipse's Jeffery period are
answers for one rigid body in unbounded shear. The scenes put the body in a
box that is periodic in x (its images lie `length` apart) between walls that
move at +-k*height/2. This script solves creeping (Stokes) flow round a rigid,
torque-free circle or ellipse in that same box with Taylor-Hood (P2-P1)
finite elements on a body-fitted mesh, so the SPH figures can be set against
the answer of the geometry they actually simulate.

For each orientation two problems are solved: (A) the body held still in the
sheared box, (B) the body turning at unit rate between still walls. Stokes
flow is linear, so the torque-free rate is omega = -T_A / T_B. The torque is
the finite-element reaction at the body's nodes (exact for the rigid-rotation
test function, which P2 represents). By symmetry under a half-turn about the
box centre the body does not translate.

Needs numpy, scipy, scikit-fem and gmsh (`pip install numpy scipy
scikit-fem gmsh`). Usage:

    python3 docs/scripts/stokes_box.py circle  --length 8 --height 8
    python3 docs/scripts/stokes_box.py ellipse --length 8 --height 8 --aspect 0.5

It prints the torque-free rotation rate (circle), or the rate at each
orientation and the tumbling period (ellipse). A box far larger than the body
(`--length 40 --height 40 --h-far 1`) checks the solver against k/2 and
Jeffery's period.
"""

import argparse
import math

import gmsh
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import (
    Basis,
    BilinearForm,
    ElementTriP1,
    ElementTriP2,
    ElementVector,
    MeshTri,
    asm,
    bmat,
)
from skfem.helpers import ddot, div, dot, grad, mul, sym_grad


def size_field(curves, h_near, h_far, dist_min, dist_max, sampling):
    """Mesh size h_near within dist_min of the curves, growing to h_far at dist_max, and
    nothing else setting it."""
    field = gmsh.model.mesh.field
    dist = field.add("Distance")
    field.setNumbers(dist, "CurvesList", curves)
    field.setNumber(dist, "Sampling", sampling)
    thr = field.add("Threshold")
    field.setNumber(thr, "InField", dist)
    field.setNumber(thr, "SizeMin", h_near)
    field.setNumber(thr, "SizeMax", h_far)
    field.setNumber(thr, "DistMin", dist_min)
    field.setNumber(thr, "DistMax", dist_max)
    field.setAsBackgroundMesh(thr)
    for opt in ["Mesh.MeshSizeExtendFromBoundary", "Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature"]:
        gmsh.option.setNumber(opt, 0)


def mesh_box(length, height, a, b, theta, h_body, h_far):
    """Triangles filling the box minus the body; nodes on x = 0 and x = length match."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    occ = gmsh.model.occ
    box = occ.addRectangle(0.0, 0.0, 0.0, length, height)
    body = occ.addDisk(length / 2, height / 2, 0.0, a, b)
    occ.rotate([(2, body)], length / 2, height / 2, 0.0, 0.0, 0.0, 1.0, theta)
    occ.cut([(2, box)], [(2, body)])
    occ.synchronize()
    left, right = [], []
    body_curves = []
    for dim, tag in gmsh.model.getEntities(1):
        x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(dim, tag)
        if abs(x0) < 1e-9 and abs(x1) < 1e-9:
            left.append(tag)
        elif abs(x0 - length) < 1e-9 and abs(x1 - length) < 1e-9:
            right.append(tag)
        elif y0 > 1e-9 and y1 < height - 1e-9:
            body_curves.append(tag)
    translate = [1, 0, 0, length, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    gmsh.model.mesh.setPeriodic(1, right, left, translate)
    # Fine at the body, where the torque is decided; coarse far away.
    size_field(body_curves, h_body, h_far, 0.1 * a, 2.0 * a, 400)
    gmsh.model.mesh.generate(2)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    xy = coords.reshape(-1, 3)[:, :2]
    index = {t: i for i, t in enumerate(tags)}
    etypes, _, enodes = gmsh.model.mesh.getElements(2)
    tri = np.array([index[t] for t in enodes[list(etypes).index(2)]]).reshape(-1, 3)
    gmsh.finalize()
    # Keep only nodes that triangles use (gmsh may list geometry points).
    used = np.unique(tri)
    remap = -np.ones(len(xy), dtype=int)
    remap[used] = np.arange(len(used))
    return MeshTri(np.ascontiguousarray(xy[used].T), np.ascontiguousarray(remap[tri].T))


def periodic_map(locs, length, tol):
    """Index of each degree of freedom after identifying x = length with x = 0."""
    n = locs.shape[1]
    target = np.arange(n)
    left = np.where(np.abs(locs[0]) < tol)[0]
    right = np.where(np.abs(locs[0] - length) < tol)[0]
    by_y = {round(locs[1, i] / tol): i for i in left}
    for j in right:
        key = round(locs[1, j] / tol)
        match = by_y.get(key)
        if match is None:
            raise RuntimeError(f"no periodic partner for a dof at y = {locs[1, j]}")
        target[j] = match
    return target


def rotation_rate(length, height, a, b, theta, h_body, h_far, reynolds=0.0):
    """Torque-free rotation rate of the rigid body at orientation theta, for k = 1.

    With reynolds > 0 (k a^2 / nu; the circle only, whose flow is steady) the
    steady Navier-Stokes flow is solved instead, by Picard iteration on the
    convection term, and the torque-free rate by the secant method."""
    m = mesh_box(length, height, a, b, theta, h_body, h_far)
    ub = Basis(m, ElementVector(ElementTriP2()))
    pb = ub.with_element(ElementTriP1())

    # The symmetric-gradient form, 2 e(u):e(v), so that the reactions at the
    # body are its true traction (the Laplacian form gives a pseudo-traction
    # whose torque is wrong).
    @BilinearForm
    def visc(u, v, w):
        return 2.0 * ddot(sym_grad(u), sym_grad(v))

    @BilinearForm
    def divergence(p, v, w):
        return div(v) * p

    # Convection (w . grad) u . v, with w the previous iterate (Picard).
    @BilinearForm
    def convection(u, v, w):
        return dot(mul(grad(u), w["w"]), v)

    A = asm(visc, ub)
    B = asm(divergence, pb, ub)
    K = bmat([[A, -B], [-B.T, None]], "csr")
    nu, npr = ub.N, pb.N
    locs = np.hstack([ub.doflocs, pb.doflocs])
    tol = 1e-7 * max(length, height)
    # Periodic in x: fold the right edge's dofs onto the left's, per field
    # and per velocity component (the two components share their locations).
    target = np.arange(nu + npr)
    for comp in range(2):
        idx = np.arange(comp, nu, 2)
        t = periodic_map(ub.doflocs[:, idx], length, tol)
        target[idx] = idx[t]
    tp = periodic_map(pb.doflocs, length, tol)
    target[nu:] = nu + tp
    keep, inverse = np.unique(target, return_inverse=True)
    P = sp.csr_matrix((np.ones(nu + npr), (np.arange(nu + npr), inverse)), shape=(nu + npr, len(keep)))

    x, y = locs
    xc, yc = length / 2, height / 2
    on_wall = (np.abs(y) < tol) | (np.abs(y - height) < tol)
    r_from_centre = np.hypot(x - xc, y - yc)
    # The body's dofs: boundary dofs (walls, the two periodic edges and the
    # body) that are neither on a wall nor on a periodic edge, which lie at
    # least length/2 > 1.5 a from the centre.
    on_boundary = np.isin(np.arange(nu + npr), ub.get_dofs().flatten())
    on_body = on_boundary & (~on_wall) & (r_from_centre < 1.5 * max(a, b))
    is_u = np.arange(nu + npr) < nu
    comp = np.zeros(nu + npr, dtype=int)
    comp[:nu] = np.arange(nu) % 2
    dirichlet = is_u & (on_wall | on_body)

    def torque(wall_speed, spin, rho):
        """Torque on the body (the reaction at its dofs) in the flow it drives."""
        g = np.zeros(nu + npr)
        wall_u = np.where(y > yc, wall_speed * height / 2, -wall_speed * height / 2)
        g[is_u & on_wall & (comp == 0)] = wall_u[is_u & on_wall & (comp == 0)]
        bu = -spin * (y - yc)
        bv = spin * (x - xc)
        sel = is_u & on_body
        g[sel & (comp == 0)] = bu[sel & (comp == 0)]
        g[sel & (comp == 1)] = bv[sel & (comp == 1)]
        # Pressure is fixed at one node (it is defined up to a constant).
        pin = np.zeros(nu + npr, dtype=bool)
        pin[nu] = True
        fixed_full = dirichlet | pin
        fixed = (P.T @ fixed_full.astype(float)) > 0
        gr = np.zeros(len(keep))
        gr[inverse[fixed_full]] = g[fixed_full]
        free = ~fixed

        def solve_with(Kfull):
            Kr = P.T @ Kfull @ P
            rhs = -(Kr[free][:, fixed] @ gr[fixed])
            sol = gr.copy()
            sol[free] = spla.spsolve(Kr[free][:, free].tocsc(), rhs)
            return P @ sol

        Kfull = K
        full = solve_with(Kfull)
        if rho > 0.0:
            for _ in range(100):
                C = asm(convection, ub, w=ub.interpolate(full[:nu]))
                Kfull = K + bmat([[rho * C, None], [None, sp.csr_matrix((npr, npr))]], "csr")
                new = solve_with(Kfull)
                change = np.max(np.abs(new[:nu] - full[:nu]))
                full = new
                if change < 1e-11 * max(height, 1.0):
                    break
            else:
                raise RuntimeError("Picard iteration did not converge")
        reaction = Kfull @ full
        sel_x = sel & (comp == 0)
        sel_y = sel & (comp == 1)
        return np.sum((x[sel_y] - xc) * reaction[sel_y]) - np.sum((y[sel_x] - yc) * reaction[sel_x])

    # Creeping flow is linear: the torque-free rate from two solves.
    stokes = -torque(1.0, 0.0, 0.0) / torque(0.0, 1.0, 0.0)
    if reynolds <= 0.0:
        return stokes
    # With inertia (density rho = Re for mu = k = a = 1) the torque is not
    # linear in the rate: secant iterations from the creeping-flow rate.
    w0, w1 = stokes, 1.01 * stokes
    t0 = torque(1.0, w0, reynolds)
    for _ in range(30):
        t1 = torque(1.0, w1, reynolds)
        w0, w1, t0 = w1, w1 - t1 * (w1 - w0) / (t1 - t0), t1
        if abs(w1 - w0) < 1e-8:
            return w1
    raise RuntimeError("secant iteration did not converge")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("shape", choices=["circle", "ellipse"])
    ap.add_argument("--length", type=float, default=8.0)
    ap.add_argument("--height", type=float, default=8.0)
    ap.add_argument("--radius", type=float, default=1.0, help="semi-major axis a")
    ap.add_argument("--aspect", type=float, default=0.5, help="b/a for the ellipse")
    ap.add_argument("--h-body", type=float, default=0.025, help="mesh size at the body, in a")
    ap.add_argument("--h-far", type=float, default=0.25, help="mesh size far away, in a")
    ap.add_argument("--angles", type=int, default=24, help="orientations over a half-turn")
    ap.add_argument(
        "--reynolds",
        type=float,
        default=0.0,
        help="k a^2 / nu for steady Navier-Stokes flow round the circle (0: creeping flow)",
    )
    args = ap.parse_args()
    a = args.radius
    hb, hf = args.h_body * a, args.h_far * a
    if args.shape == "circle":
        w = rotation_rate(args.length, args.height, a, a, 0.0, hb, hf, args.reynolds)
        flow = f"Re = {args.reynolds:g}" if args.reynolds > 0 else "creeping flow"
        print(f"circle in {args.length:g} x {args.height:g}, {flow}: omega/k = {-w:.5f} (unbounded Stokes: 0.5)")
        return
    if args.reynolds > 0:
        ap.error("--reynolds is for the circle: a turning ellipse's flow is not steady")
    b = args.aspect * a
    # Period of a full turn: T = integral of dtheta / |omega(theta)| over 2 pi,
    # twice the half-turn; omega is smooth and pi-periodic, so the trapezoid
    # rule on equal angles converges fast.
    angles = np.linspace(0.0, math.pi, args.angles, endpoint=False)
    rates = np.array([rotation_rate(args.length, args.height, a, b, t, hb, hf) for t in angles])
    half_turn = math.pi * np.mean(1.0 / np.abs(rates))
    jeffery = 2 * math.pi * (a * a + b * b) / (a * b)
    for t, w in zip(angles, rates):
        exact = (a * a * math.sin(t) ** 2 + b * b * math.cos(t) ** 2) / (a * a + b * b)
        print(f"  theta {math.degrees(t):6.1f} deg: omega/k = {-w:.5f} (Jeffery {exact:.5f})")
    print(
        f"ellipse b/a = {args.aspect:g} in {args.length:g} x {args.height:g}: period {2 * half_turn:.4f}/k,"
        f" half-turn {half_turn:.4f}/k (Jeffery {jeffery:.4f}, half {jeffery / 2:.4f}):"
        f" {100 * (2 * half_turn / jeffery - 1):+.2f} %"
    )


if __name__ == "__main__":
    main()
