//! Seeding: the lattice of fluid and wall particles, the membrane rings, and
//! the initial velocity field (docs/physics.md §2, §4, §5).

use super::{CellSpec, Flow, Scene, Shape};
use crate::cpu::Scratch;
use crate::error::Result;
use crate::physics::{evans_fung_point, three_point_curvature};
use crate::state::{dvec2, DVec2};
use crate::state::{Geometry, Kind, Ring, State};
use std::f64::consts::PI;

/// Minimum clearance (in `dx`) kept between a cell and a wall or another cell
/// when a scene is checked.
const CLEARANCE_DX: f64 = 0.5;

/// Lattice sites closer than this (in `dx`) to a contour are always removed.
const MIN_GAP_DX: f64 = 0.3;

/// The box of a scene (walls included).
pub fn geometry(scene: &Scene) -> Geometry {
    let d = &scene.file.domain;
    let wall = scene.wall_layers as f64 * scene.dx();
    let (xlo, xhi) = if d.periodic_x {
        (0.0, d.length)
    } else {
        (-wall, d.length + wall)
    };
    let (ylo, yhi) = if d.periodic_y {
        (0.0, d.height)
    } else {
        (-wall, d.height + wall)
    };
    Geometry {
        length: d.length,
        height: d.height,
        periodic_x: d.periodic_x,
        periodic_y: d.periodic_y,
        lo: [xlo, ylo],
        hi: [xhi, yhi],
    }
}

/// The contour of a cell, unit size, `m` points counter-clockwise from the rim tip at `+x`.
fn unit_contour(spec: &CellSpec, m: usize) -> Vec<DVec2> {
    (0..m)
        .map(|k| {
            let phi = 2.0 * PI * k as f64 / m as f64;
            match spec.shape {
                Shape::Biconcave => evans_fung_point(phi),
                Shape::Circle => dvec2(phi.cos(), phi.sin()),
                Shape::Ellipse => dvec2(phi.cos(), spec.aspect * phi.sin()),
            }
        })
        .collect()
}

/// The `N` membrane nodes of a cell at equal arc length, placed and rotated
/// (positions not wrapped: the ring is continuous around its centre).
pub fn ring_nodes(spec: &CellSpec) -> Vec<DVec2> {
    let m = 20_000;
    let dense = unit_contour(spec, m);
    let mut cum = vec![0.0; m + 1];
    for k in 0..m {
        let a = dense[k];
        let b = dense[(k + 1) % m];
        cum[k + 1] = cum[k] + ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    }
    let total = cum[m];
    let n = spec.nodes as usize;
    let (s, c) = spec.angle_deg.to_radians().sin_cos();
    let mut seg = 0;
    (0..n)
        .map(|i| {
            let target = total * i as f64 / n as f64;
            while cum[seg + 1] < target {
                seg += 1;
            }
            let t = (target - cum[seg]) / (cum[seg + 1] - cum[seg]);
            let a = dense[seg];
            let b = dense[(seg + 1) % m];
            let p = dvec2(
                spec.radius * (a[0] + t * (b[0] - a[0])),
                spec.radius * (a[1] + t * (b[1] - a[1])),
            );
            dvec2(
                spec.center[0] + c * p[0] - s * p[1],
                spec.center[1] + s * p[0] + c * p[1],
            )
        })
        .collect()
}

/// Polygon perimeter and signed (shoelace) area.
pub fn perimeter_area(nodes: &[DVec2]) -> (f64, f64) {
    let n = nodes.len();
    let (mut per, mut area) = (0.0, 0.0);
    for i in 0..n {
        let a = nodes[i];
        let b = nodes[(i + 1) % n];
        per += ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        area += 0.5 * (a[0] * b[1] - b[0] * a[1]);
    }
    (per, area)
}

/// Even-odd point-in-polygon test.
pub fn inside(poly: &[DVec2], p: DVec2) -> bool {
    let n = poly.len();
    let mut c = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            c = !c;
        }
        j = i;
    }
    c
}

/// Distance from `p` to the closed polygon.
pub fn distance_to_polygon(poly: &[DVec2], p: DVec2) -> f64 {
    let n = poly.len();
    let mut best = f64::INFINITY;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        let ab = [b[0] - a[0], b[1] - a[1]];
        let ap = [p[0] - a[0], p[1] - a[1]];
        let t = ((ap[0] * ab[0] + ap[1] * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1])).clamp(0.0, 1.0);
        let d = ((ap[0] - t * ab[0]).powi(2) + (ap[1] - t * ab[1]).powi(2)).sqrt();
        best = best.min(d);
    }
    best
}

/// Check that cells fit: inside the fluid, clear of walls, blocks and each other,
/// and that the membrane spacing `l0` is within the kernel support.
pub fn check_cells(scene: &Scene) -> Result<()> {
    let geo = geometry(scene);
    let dx = scene.dx();
    let margin = CLEARANCE_DX * dx;
    let rings: Vec<Vec<DVec2>> = scene.file.cell.iter().map(ring_nodes).collect();
    for (ci, (spec, nodes)) in scene.file.cell.iter().zip(&rings).enumerate() {
        let key = |k: &str| format!("cell[{ci}].{k}");
        if spec.nodes < 12 {
            return Err(scene.error(
                &key("nodes"),
                format!("{} nodes are too few (need >= 12)", spec.nodes),
            ));
        }
        if !(spec.radius.is_finite() && spec.radius > 0.0) {
            return Err(scene.error(&key("radius"), format!("{} must be positive", spec.radius)));
        }
        if spec.shape == Shape::Ellipse && !(spec.aspect > 0.0 && spec.aspect <= 1.0) {
            return Err(scene.error(&key("aspect"), format!("{} is outside (0, 1]", spec.aspect)));
        }
        if !(spec.stiffness_scale.is_finite() && spec.stiffness_scale >= 0.0) {
            return Err(scene.error(&key("stiffness_scale"), "must be >= 0".into()));
        }
        if !(spec.shear_scale.is_finite() && spec.shear_scale > 0.0) {
            return Err(scene.error(&key("shear_scale"), "must be positive".into()));
        }
        // The centre inside the box, periodic axes included: seeding decides
        // inside from the ring as placed, so a centre one period over would
        // not seed the same cell (and is most likely a slip).
        let [x, y] = spec.center;
        if !((0.0..=geo.length).contains(&x) && (0.0..=geo.height).contains(&y)) {
            return Err(scene.error(
                &key("center"),
                format!(
                    "({x}, {y}) is outside the domain [0, {}] x [0, {}]",
                    geo.length, geo.height
                ),
            ));
        }
        let (per, _) = perimeter_area(nodes);
        let l0 = per / spec.nodes as f64;
        if l0 > 2.0 * scene.h {
            return Err(scene.error(
                &key("nodes"),
                format!("membrane spacing l0 = {l0:.4} exceeds the kernel support 2h = {:.4}: fluid would leak", 2.0 * scene.h),
            ));
        }
        for p in nodes {
            let out_y = !geo.periodic_y && (p[1] < margin || p[1] > geo.height - margin);
            let out_x = !geo.periodic_x && (p[0] < margin || p[0] > geo.length - margin);
            if out_y || out_x {
                return Err(scene.error(
                    &key("center"),
                    format!(
                        "the cell reaches ({:.3}, {:.3}), into a wall (fluid is [0, {}] x [0, {}])",
                        p[0], p[1], geo.length, geo.height
                    ),
                ));
            }
            let q = geo.wrap(*p);
            if scene.solid.near(q, margin) {
                return Err(scene.error(
                    &key("center"),
                    format!("the cell overlaps a wall at ({:.3}, {:.3})", q[0], q[1]),
                ));
            }
        }
        for (cj, other) in rings.iter().enumerate().take(ci) {
            let centre = DVec2::from(spec.center);
            let local = |p: DVec2| centre + geo.delta(p, centre);
            let mine: Vec<DVec2> = nodes.iter().map(|&p| local(p)).collect();
            let overlap = other.iter().any(|&p| {
                let q = local(p);
                inside(&mine, q) || distance_to_polygon(&mine, q) < dx
            });
            if overlap {
                return Err(scene.error(&key("center"), format!("the cell overlaps cell[{cj}]")));
            }
        }
    }
    Ok(())
}

/// The ring whose rest state is `nodes` (in order, node 0 with id
/// `first_id`): rest lengths of its segments, rest curvatures by the bending
/// stage's own three-point formula (so the rest shape is force-free, §2.5),
/// and its rest perimeter and area.
pub fn rest_ring(nodes: &[DVec2], eb: f64, first_id: u32) -> Ring {
    let n = nodes.len();
    let l0 = (0..n)
        .map(|k| {
            let (a, b) = (nodes[k], nodes[(k + 1) % n]);
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
        })
        .collect();
    let kappa0 = (0..n)
        .map(|k| three_point_curvature(nodes[(k + n - 1) % n], nodes[k], nodes[(k + 1) % n]))
        .collect();
    let (perimeter0, area0) = perimeter_area(nodes);
    Ring {
        first_id,
        l0,
        kappa0,
        eb,
        shear_scale: 1.0,
        perimeter0,
        area0,
    }
}

/// Build the initial state and the membrane rings of a scene.
pub fn seed(scene: &Scene) -> (State, Vec<Ring>) {
    let geo = geometry(scene);
    let dx = scene.dx();
    // Rings first, so their nodes get the low ids and the marker is id `first_id`.
    let mut pos = Vec::new();
    let mut kind = Vec::new();
    let mut rings = Vec::new();
    let mut polys = Vec::new();
    for spec in &scene.file.cell {
        let nodes = ring_nodes(spec);
        let eb = scene.moduli.map(|m| m.eb).unwrap_or(0.0) * spec.stiffness_scale;
        let mut ring = rest_ring(&nodes, eb, pos.len() as u32);
        ring.shear_scale = spec.shear_scale;
        rings.push(ring);
        for p in &nodes {
            pos.push(geo.wrap(*p));
            kind.push(Kind::Membrane as u32);
        }
        polys.push((DVec2::from(spec.center), nodes));
    }
    let (walls, sites) = lattice(scene, &geo, &polys);
    for p in walls {
        pos.push(p);
        kind.push(Kind::Wall as u32);
    }
    let removed = make_room(&sites, &rings, dx);
    for (s, gone) in sites.iter().zip(&removed) {
        if !gone {
            pos.push(s.p);
            kind.push(if s.inside.is_some() {
                Kind::Cytoplasm as u32
            } else {
                Kind::Plasma as u32
            });
        }
    }
    let relax_steps = scene.file.resolution.relax_steps;
    if relax_steps > 0 {
        relax(scene, &geo, &rings, &mut pos, &kind, relax_steps);
    }
    let n = pos.len();
    let vel = (0..n)
        .map(|i| initial_velocity(scene, pos[i], kind[i]))
        .collect();
    let p: Vec<f64> = (0..n).map(|i| initial_pressure(scene, pos[i])).collect();
    let rho = initial_density(scene, &p);
    let state = State {
        pos,
        vel,
        rho,
        p,
        kind,
        id: (0..n as u32).collect(),
        time: 0.0,
        step: 0,
    };
    (state, rings)
}

/// A fluid lattice site: where it is, the cell it is inside (if any) and its
/// distance to the nearest contour within 2 dx.
struct Site {
    p: DVec2,
    inside: Option<usize>,
    near: Option<(usize, f64)>,
}

/// The lattice of the box and its wall layers: the wall sites (outside the
/// fluid box or in a block), in lattice order, and the fluid sites with
/// their cells. Walls are listed before the fluid in the state, as ever.
fn lattice(
    scene: &Scene,
    geo: &Geometry,
    polys: &[(DVec2, Vec<DVec2>)],
) -> (Vec<DVec2>, Vec<Site>) {
    let d = &scene.file.domain;
    let dx = scene.dx();
    let nx = (d.length / dx).round() as i64;
    let ny = (d.height / dx).round() as i64;
    let layers = scene.wall_layers as i64;
    let span = |n: i64, periodic: bool| {
        if periodic {
            (0, n)
        } else {
            (-layers, n + layers)
        }
    };
    let ((ix0, ix1), (iy0, iy1)) = (span(nx, d.periodic_x), span(ny, d.periodic_y));
    let (mut walls, mut sites) = (Vec::new(), Vec::new());
    for j in iy0..iy1 {
        for i in ix0..ix1 {
            let p = dvec2((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
            let in_fluid_box = (0..nx).contains(&i) && (0..ny).contains(&j);
            if !in_fluid_box || scene.solid.contains(p) {
                // Drawn walls keep the sites within the kernel's reach of the fluid.
                let reach = 2.0 * scene.h;
                if scene
                    .raster
                    .as_ref()
                    .is_none_or(|r| r.near_fluid(i, j, reach))
                {
                    walls.push(p);
                }
                continue;
            }
            let mut site = Site {
                p,
                inside: None,
                near: None,
            };
            for (c, (centre, nodes)) in polys.iter().enumerate() {
                let dl = geo.delta(p, *centre);
                let q = *centre + dl;
                if inside(nodes, q) {
                    site.inside = Some(c);
                }
                let d = distance_to_polygon(nodes, q);
                if d < 2.0 * dx && site.near.is_none_or(|(_, dn)| d < dn) {
                    site.near = Some((c, d));
                }
            }
            sites.push(site);
        }
    }
    (walls, sites)
}

/// Each ring replaces lattice sites next to it so that mass balances
/// exactly: the cytoplasm plus half the nodes carry ρ0 A0, and the ring
/// takes as many sites as it has nodes. The sites removed are those
/// closest to the contour, on each side. Returns which sites go.
fn make_room(sites: &[Site], rings: &[Ring], dx: f64) -> Vec<bool> {
    let mut removed = vec![false; sites.len()];
    for (c, ring) in rings.iter().enumerate() {
        let inside_sites = sites.iter().filter(|s| s.inside == Some(c)).count() as i64;
        // The ring's mass in lattice sites: N ρ0 dx l0 / (ρ0 dx²) = P / dx.
        let ring_sites = (ring.perimeter0 / dx).round() as i64;
        let target_inside = (ring.area0 / (dx * dx) - 0.5 * ring_sites as f64).round() as i64;
        // Never keep a site closer than MIN_GAP_DX to the contour: it would sit
        // on a node and spike the density.
        let too_close = |want_inside: bool| {
            sites
                .iter()
                .filter(|s| (s.inside == Some(c)) == want_inside)
                .filter(|s| s.near.is_some_and(|n| n.0 == c && n.1 < MIN_GAP_DX * dx))
                .count() as i64
        };
        let k_in = (inside_sites - target_inside)
            .clamp(0, ring_sites)
            .max(too_close(true));
        let k_out = (ring_sites - k_in).max(too_close(false));
        for (want_inside, k) in [(true, k_in), (false, k_out)] {
            let mut cand: Vec<(f64, usize)> = sites
                .iter()
                .enumerate()
                .filter(|(_, s)| (s.inside == Some(c)) == want_inside)
                .filter_map(|(i, s)| s.near.filter(|n| n.0 == c).map(|n| (n.1, i)))
                .collect();
            cand.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(_, i) in cand.iter().take(k as usize) {
                removed[i] = true;
            }
        }
    }
    removed
}

/// The starting velocity of a particle of `kind` at `p`: walls at their
/// own speed (blocks and side walls at rest), the fluid in the flow's
/// initial profile.
fn initial_velocity(scene: &Scene, p: DVec2, kind: u32) -> DVec2 {
    let d = &scene.file.domain;
    let [ub, ut] = scene.wall_velocity;
    let (DVec2 { x, y }, h) = (p, d.height);
    if kind == Kind::Wall as u32 {
        return if scene.solid.contains(p) || (y > 0.0 && y < h) {
            DVec2::ZERO
        } else if y < 0.0 {
            dvec2(ub, 0.0)
        } else {
            dvec2(ut, 0.0)
        };
    }
    match &scene.file.flow {
        Flow::Shear { .. } => dvec2(ub + (ut - ub) * y / h, 0.0),
        Flow::Channel { mean_velocity } => match &scene.raster {
            Some(r) => dvec2(r.lubrication_velocity(p, *mean_velocity), 0.0),
            None => dvec2(6.0 * mean_velocity * y * (h - y) / (h * h), 0.0),
        },
        Flow::TaylorGreen { amplitude } => {
            let (sx, cx) = (2.0 * PI * x / d.length).sin_cos();
            let (sy, cy) = (2.0 * PI * y / d.height).sin_cos();
            dvec2(-amplitude * cx * sy, amplitude * sx * cy)
        }
        Flow::Poiseuille { .. } | Flow::Couette { .. } | Flow::Rest { .. } => DVec2::ZERO,
    }
}

/// The pressure a particle starts with: the exact field where the flow has
/// one (Taylor-Green, `p = -ρ0 U²/4 (cos 4πx/L + cos 4πy/H)`), else 0. Only
/// a scheme that evolves the pressure (EDAC) keeps it; the EOS recomputes it
/// from the density at the first evaluation.
fn initial_pressure(scene: &Scene, p: DVec2) -> f64 {
    let d = &scene.file.domain;
    match &scene.file.flow {
        Flow::TaylorGreen { amplitude } => {
            let rho0 = scene.file.fluid.density;
            let (cx, cy) = (
                (4.0 * PI * p.x / d.length).cos(),
                (4.0 * PI * p.y / d.height).cos(),
            );
            -0.25 * rho0 * amplitude * amplitude * (cx + cy)
        }
        _ => 0.0,
    }
}

/// The density a particle starts with: `ρ0`, except where the scheme evolves
/// the density (δ-SPH) and the flow starts with a pressure (Taylor-Green),
/// where it is the EOS's density for that pressure, so that the first
/// evaluation finds the exact pressure instead of a uniform one that would
/// launch sound waves.
fn initial_density(scene: &Scene, p: &[f64]) -> Vec<f64> {
    let f = &scene.file.fluid;
    if f.scheme != super::Scheme::DeltaSph {
        return vec![f.density; p.len()];
    }
    p.iter()
        .map(|&p| {
            crate::physics::eos_density(p, f.density, scene.sound_speed, f.background_pressure)
        })
        .collect()
}

/// `resolution.relax_steps`: the seeded plasma and cytoplasm moved toward
/// uniform density before t = 0, with the membrane nodes and walls held
/// where they were seeded. Each iteration evaluates the scheme's own
/// density, EOS, wall pressure and pressure stages (CPU twin) and moves each
/// fluid particle from rest along its pressure acceleration `a` by
/// `0.5 (h/c)² a` (a damped pseudo-time step: nothing carries over), so
/// the lattice sites kept next to a contour, seeded as close as 0.3 dx to
/// it, spread out. Not the paper's scheme.
fn relax(
    scene: &Scene,
    geo: &Geometry,
    rings: &[Ring],
    pos: &mut [DVec2],
    kind: &[u32],
    steps: u32,
) {
    use crate::cpu::{bonds_of, density, eos, grid, pressure, wall};
    let prm = crate::params::Params::new(scene);
    let g = grid::Grid::new(geo, 2.0 * prm.h);
    let bonds = bonds_of(rings, prm.bond_exclusion);
    let walls = kind.contains(&(Kind::Wall as u32));
    let n = pos.len();
    let step = 0.5 * (prm.h / prm.c).powi(2);
    let mut s = State {
        pos: pos.to_vec(),
        vel: vec![DVec2::ZERO; n],
        rho: vec![prm.rho0; n],
        p: vec![0.0; n],
        kind: kind.to_vec(),
        id: (0..n as u32).collect(),
        time: 0.0,
        step: 0,
    };
    let mut nb = grid::Neighbors::default();
    let mut acc = vec![DVec2::ZERO; n];
    let mut scratch = Scratch::default();
    for _ in 0..steps {
        // Sorted from id order each time, so that each cell's particles are
        // summed in id order (the order the seeding gives them).
        s = s.by_id();
        let ranges = grid::sort_state(&g, &mut s);
        nb.rebuild(&g, &ranges, &s.pos, Some(&s.kind), prm.h);
        density::density(&nb, &s.pos, &s.kind, &prm, &mut s.rho);
        eos::eos(&s.rho, &s.kind, &prm, &mut s.p);
        if walls {
            wall::wall_pressure(
                &nb,
                &s.pos,
                &s.kind,
                &prm,
                &mut scratch,
                &mut s.rho,
                &mut s.p,
            );
        }
        pressure::pressure(
            &nb,
            &s.pos,
            &s.rho,
            &s.p,
            &s.kind,
            &s.id,
            &bonds,
            &prm,
            None,
            &mut scratch,
            &mut acc,
        );
        for ((q, a), &k) in s.pos.iter_mut().zip(&acc).zip(&s.kind) {
            if k == Kind::Plasma as u32 || k == Kind::Cytoplasm as u32 {
                *q = geo.wrap(*q + step * *a);
            }
        }
    }
    for (q, &id) in s.pos.iter().zip(&s.id) {
        pos[id as usize] = *q;
    }
}
