//! What the program reports (docs/physics.md §6-7): exact solutions of the
//! validation flows, flow errors against them, and the cell metrics.

use crate::physics::three_point_curvature;
use crate::scene::seed::{inside, perimeter_area};
use crate::scene::{Flow, Scene};
use crate::state::{dvec2, DVec2};
use crate::state::{Geometry, Kind, Ring, State};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Plane Poiseuille start-up between walls at `y = 0, L` (Morris et al. 1997).
pub fn poiseuille_exact(y: f64, t: f64, f: f64, l: f64, nu: f64) -> f64 {
    let mut v = f * y * (l - y) / (2.0 * nu);
    for n in 0..200 {
        let k = (2 * n + 1) as f64;
        v -= 4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3))
            * (k * PI * y / l).sin()
            * (-k * k * PI * PI * nu * t / (l * l)).exp();
    }
    v
}

/// Couette start-up, upper wall at `V0` from `t = 0` (Morris et al. 1997).
pub fn couette_exact(y: f64, t: f64, v0: f64, l: f64, nu: f64) -> f64 {
    let mut v = v0 * y / l;
    for n in 1..400 {
        let k = n as f64;
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        v += 2.0 * v0 / (k * PI)
            * sign
            * (k * PI * y / l).sin()
            * (-k * k * PI * PI * nu * t / (l * l)).exp();
    }
    v
}

/// The exact velocity of a validation flow at `(x, y, t)`, with its reference speed;
/// `None` for flows without one.
pub fn exact_velocity(scene: &Scene, p: DVec2, t: f64) -> Option<(DVec2, f64)> {
    let nu = scene.nu();
    // The channel's walls: y = 0 and the height, or a drawn straight channel's.
    let gap = scene.gap;
    let (y0, l) = gap.map_or((0.0, 0.0), |[a, b]| (a, b - a));
    match scene.file.flow {
        Flow::Poiseuille { body_force } if gap.is_some() => Some((
            dvec2(poiseuille_exact(p[1] - y0, t, body_force, l, nu), 0.0),
            body_force * l * l / (8.0 * nu),
        )),
        Flow::Couette { wall_velocity } if gap.is_some() => Some((
            dvec2(couette_exact(p[1] - y0, t, wall_velocity, l, nu), 0.0),
            wall_velocity,
        )),
        Flow::TaylorGreen { amplitude } => {
            let lx = scene.file.domain.length;
            let u = amplitude * (-8.0 * PI * PI * nu * t / (lx * lx)).exp();
            let (sx, cx) = (2.0 * PI * p[0] / lx).sin_cos();
            let (sy, cy) = (2.0 * PI * p[1] / lx).sin_cos();
            Some((dvec2(-u * cx * sy, u * sx * cy), u))
        }
        _ => None,
    }
}

/// The viscous time `L²/ν` of a channel flow (the start-up profiles are sampled in it).
pub fn viscous_time(scene: &Scene) -> f64 {
    let l = scene.gap.map_or(scene.file.domain.height, |[a, b]| b - a);
    l * l / scene.nu()
}

/// How far past a wall surface (in `dx`) a moving particle must be to count
/// as through the wall: into the first row of wall particles.
pub const WALL_PENETRATION_DX: f64 = 0.5;

/// Fluid-wide measures of one observation.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct FlowMetrics {
    /// `max |ρ/ρ0 - 1|` over fluid and membrane particles.
    pub max_density_error: f64,
    /// The root mean square of `ρ/ρ0 - 1` over the same particles: the
    /// typical particle's density error beside the worst one's (0 in rows
    /// of checkpoints written without it).
    #[serde(default)]
    pub rms_density_error: f64,
    /// Largest speed of a moving particle.
    pub max_speed: f64,
    /// Kinetic energy per unit depth.
    pub kinetic_energy: f64,
    /// L∞ velocity error against the exact flow, over the reference speed.
    pub linf_error: Option<f64>,
    /// Taylor-Green: `|max speed / (U e^{bt}) - 1|`.
    pub decay_error: Option<f64>,
    /// Moving particles found outside the fluid region (through a wall).
    pub wall_crossings: usize,
    /// First non-finite particle id, if any.
    pub non_finite: Option<u32>,
    /// Id of the fastest particle.
    pub fastest: u32,
    /// Id of the particle with the largest density error.
    pub densest: u32,
}

/// Measure the fluid.
pub fn flow_metrics(scene: &Scene, geo: &Geometry, s: &State) -> FlowMetrics {
    let rho0 = scene.file.fluid.density;
    let mut m = FlowMetrics {
        max_density_error: 0.0,
        rms_density_error: 0.0,
        max_speed: 0.0,
        kinetic_energy: 0.0,
        linf_error: None,
        decay_error: None,
        wall_crossings: 0,
        non_finite: None,
        fastest: 0,
        densest: 0,
    };
    let mut linf: Option<(f64, f64)> = None;
    let (mut sq, mut counted) = (0.0, 0usize);
    for i in 0..s.len() {
        let k = Kind::from_u32(s.kind[i]);
        if !k.is_moving() {
            continue;
        }
        let (p, v) = (s.pos[i], s.vel[i]);
        if !(p[0].is_finite()
            && p[1].is_finite()
            && v[0].is_finite()
            && v[1].is_finite()
            && s.rho[i].is_finite())
        {
            m.non_finite.get_or_insert(s.id[i]);
            continue;
        }
        let de = (s.rho[i] / rho0 - 1.0).abs();
        sq += de * de;
        counted += 1;
        if de > m.max_density_error {
            m.max_density_error = de;
            m.densest = s.id[i];
        }
        let sp = (v[0] * v[0] + v[1] * v[1]).sqrt();
        if sp > m.max_speed {
            m.max_speed = sp;
            m.fastest = s.id[i];
        }
        m.kinetic_energy += 0.5 * scene.mass_of(s.kind[i]) * sp * sp;
        // Through a wall: more than half a spacing past a wall surface, i.e. into
        // the first row of wall particles (a weakly compressible fluid presses
        // a little into the wall's smoothing zone, most at corners).
        let tol = WALL_PENETRATION_DX * scene.dx();
        let outside_y = !geo.periodic_y && (p[1] < -tol || p[1] > geo.height + tol);
        let outside_x = !geo.periodic_x && (p[0] < -tol || p[0] > geo.length + tol);
        if outside_x || outside_y || scene.solid.deep(p, tol) {
            m.wall_crossings += 1;
        }
        if let Some((ve, vref)) = exact_velocity(scene, p, s.time) {
            let e = ((v[0] - ve[0]).powi(2) + (v[1] - ve[1]).powi(2)).sqrt();
            let cur = linf.get_or_insert((0.0, vref));
            cur.0 = cur.0.max(e);
        }
    }
    if counted > 0 {
        m.rms_density_error = (sq / counted as f64).sqrt();
    }
    if let Some((e, vref)) = linf {
        m.linf_error = Some(e / vref);
        if let Flow::TaylorGreen { .. } = scene.file.flow {
            m.decay_error = Some((m.max_speed / vref - 1.0).abs());
        }
    }
    m
}

/// Shape and motion of one cell at one observation (docs/physics.md §6).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CellShape {
    /// Polygon area.
    pub area: f64,
    /// Polygon perimeter.
    pub perimeter: f64,
    /// `ΔA / A0`.
    pub area_change: f64,
    /// `ΔP / P0`.
    pub perimeter_change: f64,
    /// Centroid (unwrapped near the marker node).
    pub centroid: DVec2,
    /// Major-axis angle to `x`, degrees in `(-90, 90]`.
    pub inclination_deg: f64,
    /// `L / B` from node extents along the principal axes.
    pub aspect_ratio: f64,
    /// `(L - B) / (L + B)`.
    pub taylor_deformation: f64,
    /// Angle of the marker node about the centroid, radians.
    pub marker_angle: f64,
    /// Offsets of the nodes from the centroid, in ring order (node 0 is the marker).
    pub node_offsets: Vec<DVec2>,
    /// Longest segment over its rest length.
    pub max_stretch: f64,
    /// Node index (in the ring) where that segment starts.
    pub max_stretch_node: usize,
    /// Parachute depth: the membrane on the cell's axis (rear surface) ahead of the
    /// rearmost node, in `a` (positive: the axis leads the rim).
    pub parachute_depth: f64,
    /// The cell's length along the flow on the horizontal line through its
    /// centroid (front crossing minus rear crossing), in `a`: the centre's
    /// thickness of a parachute (paper Fig. 8b).
    pub axial_thickness: f64,
    /// The largest `|κ|` over the nodes (three-point circles, as the bending
    /// stage computes them), in `1/a`: how pointed the rim is (Fig. 8b).
    pub rim_curvature: f64,
}

/// The nodes of a ring, unwrapped into one continuous polygon starting at node 0.
pub fn ring_polygon(geo: &Geometry, ring: &Ring, slots: &[u32], s: &State) -> Vec<DVec2> {
    let n = ring.len();
    let mut out = Vec::with_capacity(n);
    let mut prev = s.pos[slots[ring.first_id as usize] as usize];
    out.push(prev);
    for k in 1..n {
        let p = s.pos[slots[ring.first_id as usize + k] as usize];
        let d = geo.delta(p, prev);
        prev += d;
        out.push(prev);
    }
    out
}

/// Measure a cell's shape.
pub fn cell_shape(ring: &Ring, poly: &[DVec2]) -> CellShape {
    let n = poly.len();
    let (perimeter, area) = perimeter_area(poly);
    // Centroid and second moments of the polygon (Green's theorem).
    let (mut cx, mut cy) = (0.0, 0.0);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let cr = a[0] * b[1] - b[0] * a[1];
        cx += (a[0] + b[0]) * cr;
        cy += (a[1] + b[1]) * cr;
    }
    cx /= 6.0 * area;
    cy /= 6.0 * area;
    let (mut ixx, mut iyy, mut ixy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let a = [poly[i][0] - cx, poly[i][1] - cy];
        let b = [poly[(i + 1) % n][0] - cx, poly[(i + 1) % n][1] - cy];
        let cr = a[0] * b[1] - b[0] * a[1];
        ixx += (a[0] * a[0] + a[0] * b[0] + b[0] * b[0]) * cr / 12.0; // ∫x² dA
        iyy += (a[1] * a[1] + a[1] * b[1] + b[1] * b[1]) * cr / 12.0; // ∫y² dA
        ixy += (a[0] * b[1] + 2.0 * a[0] * a[1] + 2.0 * b[0] * b[1] + b[0] * a[1]) * cr / 24.0;
    }
    let theta = 0.5 * (2.0 * ixy).atan2(ixx - iyy);
    let (st, ct) = theta.sin_cos();
    let (mut lmin, mut lmax, mut bmin, mut bmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in poly {
        let d = [p[0] - cx, p[1] - cy];
        let u = d[0] * ct + d[1] * st;
        let w = -d[0] * st + d[1] * ct;
        lmin = lmin.min(u);
        lmax = lmax.max(u);
        bmin = bmin.min(w);
        bmax = bmax.max(w);
    }
    let (l, b) = (lmax - lmin, bmax - bmin);
    let (mut max_stretch, mut max_stretch_node) = (0.0f64, 0usize);
    for k in 0..n {
        let (a, c) = (poly[k], poly[(k + 1) % n]);
        let len = ((c[0] - a[0]).powi(2) + (c[1] - a[1]).powi(2)).sqrt();
        if len / ring.l0[k] > max_stretch {
            max_stretch = len / ring.l0[k];
            max_stretch_node = k;
        }
    }
    // Parachute: crossings of the horizontal line through the centroid.
    let xmin = poly.iter().map(|p| p[0]).fold(f64::MAX, f64::min);
    let (mut rear_axis, mut front_axis) = (f64::MAX, f64::MIN);
    for k in 0..n {
        let (a, c) = (poly[k], poly[(k + 1) % n]);
        if (a[1] - cy) * (c[1] - cy) <= 0.0 && a[1] != c[1] {
            let x = a[0] + (cy - a[1]) * (c[0] - a[0]) / (c[1] - a[1]);
            rear_axis = rear_axis.min(x);
            front_axis = front_axis.max(x);
        }
    }
    let rim_curvature = (0..n)
        .map(|k| three_point_curvature(poly[(k + n - 1) % n], poly[k], poly[(k + 1) % n]).abs())
        .fold(0.0, f64::max);
    let m = poly[0];
    let mut theta_deg = theta.to_degrees();
    if theta_deg <= -90.0 {
        theta_deg += 180.0;
    }
    CellShape {
        area,
        perimeter,
        area_change: area / ring.area0 - 1.0,
        perimeter_change: perimeter / ring.perimeter0 - 1.0,
        centroid: dvec2(cx, cy),
        inclination_deg: theta_deg,
        aspect_ratio: l / b,
        taylor_deformation: (l - b) / (l + b),
        marker_angle: (m[1] - cy).atan2(m[0] - cx),
        node_offsets: poly.iter().map(|q| dvec2(q.x - cx, q.y - cy)).collect(),
        max_stretch,
        max_stretch_node,
        parachute_depth: if rear_axis < f64::MAX {
            rear_axis - xmin
        } else {
            0.0
        },
        axial_thickness: if rear_axis < f64::MAX {
            front_axis - rear_axis
        } else {
            0.0
        },
        rim_curvature,
    }
}

/// The largest density error `|ρ/ρ0 - 1|` by where it sits, in a scene with
/// cells: on the membrane nodes, in the plasma and cytoplasm within the
/// kernel support `2h` of a node (whose sums see the membrane), and in the
/// fluid farther away. It says whether a run's `max_density_error` is the
/// membrane's (a tip narrower than the kernel, a pressure jump across the
/// membrane) or the bulk fluid's (particle disorder, compressibility).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct DensityErrorRegions {
    /// Over membrane nodes.
    pub membrane: f64,
    /// Over fluid particles closer than `2h` to a membrane node.
    pub near_membrane: f64,
    /// Over fluid particles at least `2h` from every membrane node.
    pub away: f64,
}

impl DensityErrorRegions {
    /// The three figures in words, in percent with `decimals` decimals.
    pub fn describe(&self, decimals: usize) -> String {
        let pct = |x: f64| format!("{:.*} %", decimals, 100.0 * x);
        format!(
            "on the membrane {}, in the fluid within 2h of it {}, farther away {}",
            pct(self.membrane),
            pct(self.near_membrane),
            pct(self.away)
        )
    }

    /// Region by region, the larger of two.
    pub fn max(self, o: DensityErrorRegions) -> DensityErrorRegions {
        DensityErrorRegions {
            membrane: self.membrane.max(o.membrane),
            near_membrane: self.near_membrane.max(o.near_membrane),
            away: self.away.max(o.away),
        }
    }
}

/// [`DensityErrorRegions`] of one state; `None` without membrane nodes.
/// The nodes are binned in the neighbour grid (cells of side `2h`), so a
/// particle looks at the nodes of its 3×3 cells only.
pub fn density_error_regions(
    scene: &Scene,
    geo: &Geometry,
    s: &State,
) -> Option<DensityErrorRegions> {
    use crate::cpu::grid::{cell_ranges, gather, sort, Grid};
    let nodes: Vec<DVec2> = (0..s.len())
        .filter(|&i| s.kind[i] == Kind::Membrane as u32)
        .map(|i| s.pos[i])
        .collect();
    if nodes.is_empty() {
        return None;
    }
    let support = 2.0 * scene.h;
    let grid = Grid::new(geo, support);
    let (keys, order) = sort(&grid, &nodes);
    let sorted = gather(&order, &nodes);
    let ranges = cell_ranges(&grid, &keys);
    let rho0 = scene.file.fluid.density;
    let mut out = DensityErrorRegions::default();
    for i in 0..s.len() {
        let e = (s.rho[i] / rho0 - 1.0).abs();
        if !e.is_finite() {
            continue;
        }
        let slot = match Kind::from_u32(s.kind[i]) {
            Kind::Membrane => &mut out.membrane,
            Kind::Plasma | Kind::Cytoplasm => {
                let mut near = false;
                grid.for_each_neighbor(s.pos[i], &sorted, &ranges, support * support, |_, _, _| {
                    near = true
                });
                if near {
                    &mut out.near_membrane
                } else {
                    &mut out.away
                }
            }
            _ => continue,
        };
        *slot = slot.max(e);
    }
    Some(out)
}

/// The cells' polygons with their bounding boxes: which cell holds a point.
pub struct Locator<'a> {
    geo: &'a Geometry,
    polys: &'a [Vec<DVec2>],
    /// Each polygon's lower and upper corners and the box's centre.
    boxes: Vec<(DVec2, DVec2, DVec2)>,
}

impl<'a> Locator<'a> {
    /// A locator over the (unwrapped) polygons.
    pub fn new(geo: &'a Geometry, polys: &'a [Vec<DVec2>]) -> Locator<'a> {
        let boxes = polys
            .iter()
            .map(|p| {
                let lo = p.iter().fold(DVec2::splat(f64::MAX), |a, q| a.min(*q));
                let hi = p.iter().fold(DVec2::splat(f64::MIN), |a, q| a.max(*q));
                (lo, hi, (lo + hi) / 2.0)
            })
            .collect();
        Locator { geo, polys, boxes }
    }

    /// Whether `p` (taken to its periodic image nearest the cell) lies in cell `c`.
    pub fn holds(&self, c: usize, p: DVec2) -> bool {
        let (lo, hi, mid) = self.boxes[c];
        let q = mid + self.geo.delta(p, mid);
        q.x >= lo.x && q.x <= hi.x && q.y >= lo.y && q.y <= hi.y && inside(&self.polys[c], q)
    }

    /// The first cell that holds `p`.
    pub fn cell_of(&self, p: DVec2) -> Option<usize> {
        (0..self.polys.len()).find(|&c| self.holds(c, p))
    }
}

/// Fluid particles on the wrong side of a membrane: cytoplasm outside every
/// cell plus plasma inside one.
pub fn leakage(geo: &Geometry, polys: &[Vec<DVec2>], s: &State) -> usize {
    let cells = Locator::new(geo, polys);
    let mut count = 0;
    for i in 0..s.len() {
        let k = Kind::from_u32(s.kind[i]);
        if k != Kind::Plasma && k != Kind::Cytoplasm {
            continue;
        }
        let is_in = cells.cell_of(s.pos[i]).is_some();
        if is_in != (k == Kind::Cytoplasm) {
            count += 1;
        }
    }
    count
}

/// A membrane node inside another cell: membranes that crossed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Crossing {
    /// The cell whose node is inside the other.
    pub cell: usize,
    /// The node's index in its ring.
    pub node: usize,
    /// The cell it is inside.
    pub inside: usize,
}

/// The first membrane node found inside another cell's polygon, if any
/// (scenes with two cells or more).
pub fn membrane_crossing(geo: &Geometry, polys: &[Vec<DVec2>]) -> Option<Crossing> {
    if polys.len() < 2 {
        return None;
    }
    let cells = Locator::new(geo, polys);
    polys.iter().enumerate().find_map(|(a, poly)| {
        poly.iter().enumerate().find_map(|(node, &p)| {
            (0..polys.len())
                .find(|&b| b != a && cells.holds(b, p))
                .map(|inside| Crossing {
                    cell: a,
                    node,
                    inside,
                })
        })
    })
}

/// Each cell's mean velocity along `x`: its cytoplasm particles (those its
/// polygon holds) and its membrane nodes, each weighted by its volume `m/ρ`;
/// and the whole fluid's (plasma, cytoplasm and membrane) volume-weighted
/// flux `Σ (m/ρ) u_x` with its volume `Σ m/ρ`.
pub fn cell_velocities(
    scene: &Scene,
    (geo, rings, polys): (&Geometry, &[Ring], &[Vec<DVec2>]),
    s: &State,
) -> (Vec<f64>, [f64; 2]) {
    let cells = Locator::new(geo, polys);
    let mut per = vec![[0.0f64; 2]; rings.len()];
    let mut total = [0.0f64; 2];
    let first: Vec<u32> = rings.iter().map(|r| r.first_id).collect();
    for i in 0..s.len() {
        let k = Kind::from_u32(s.kind[i]);
        if !k.is_moving() {
            continue;
        }
        let v = scene.mass_of(s.kind[i]) / s.rho[i];
        total[0] += v * s.vel[i].x;
        total[1] += v;
        let owner = match k {
            Kind::Cytoplasm => cells.cell_of(s.pos[i]),
            // The ring whose ids hold this node: the last first id at or below it.
            Kind::Membrane => first.iter().rposition(|&f| f <= s.id[i]),
            _ => None,
        };
        if let Some(c) = owner {
            per[c][0] += v * s.vel[i].x;
            per[c][1] += v;
        }
    }
    (per.iter().map(|[q, v]| q / v).collect(), total)
}

/// Follows a cell through time: unwrapped inclination and membrane phase, for
/// the tank-treading frequency and the tumbling verdict.
///
/// A node's phase is its *elliptic* phase `φ = atan2(w L/B, u)` in the body
/// frame `(u, w)` of the principal axes: a material point of a
/// tank-treading ellipse moves as `(L/2 cos φ, B/2 sin φ)` with `φ̇` constant
/// (Keller & Skalak 1982), whereas its polar angle about the centroid races
/// along the flat sides and crawls round the tips, which biases any rate fitted
/// over less than a whole turn (an `L/B = 6` cell turns a quarter of the way
/// round by `kt = 10`).
///
/// A real membrane is not Keller and Skalak's: its nodes nearly keep their
/// spacing, so they move at nearly one tangential speed and their phase rates
/// differ from node to node (by 7 % round the circular ring, docs/cell.md). One
/// marker over a partial turn then reads the rate of where it happens to be.
/// Every node is therefore followed as a marker and the rates are those of the
/// mean of their unwrapped phases. In steady treading the same number of nodes
/// per unit time passes every point of the contour (node density times speed
/// is constant), so the sum of the nodes' phase rates is that flux times the
/// `2π` the phase gains round the contour: the mean advances at exactly `2π`
/// per revolution, whatever the shape and the spacing. The marker (node 0)
/// alone is kept as well.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CellTracker {
    theta: Option<f64>,
    phases: Vec<f64>,
    /// One entry per observation.
    pub history: Vec<Observation>,
}

/// One observation of a [`CellTracker`]: angles in rad, unwrapped.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct Observation {
    /// Time.
    pub t: f64,
    /// Inclination of the major axis.
    pub theta: f64,
    /// The marker's (node 0) elliptic phase relative to the axis.
    pub marker: f64,
    /// Mean over all nodes of their elliptic phases relative to the axis.
    pub phase: f64,
    /// Centroid, unwrapped across the periodic seam.
    pub centroid: DVec2,
    /// `L/B`.
    pub aspect: f64,
    /// `ΔP / P0`.
    pub perimeter_change: f64,
}

/// Time means of a cell's shape over the membrane's last half-turn
/// ([`CellTracker::half_turn_mean`]).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct HalfTurnMean {
    /// Start and end of the window (simulated time).
    pub window: [f64; 2],
    /// Time mean of `θ`, degrees.
    pub inclination_deg: f64,
    /// Smallest and largest `θ` seen in the window, degrees.
    pub inclination_range_deg: [f64; 2],
    /// Time mean of `L/B`.
    pub aspect_ratio: f64,
    /// Smallest and largest `L/B` seen in the window.
    pub aspect_ratio_range: [f64; 2],
    /// Time mean of `ΔP / P0` (a fraction).
    pub perimeter_change: f64,
    /// Smallest and largest `ΔP / P0` seen in the window.
    pub perimeter_change_range: [f64; 2],
}

impl HalfTurnMean {
    /// One line: the window, and each mean with its range.
    pub fn describe(&self) -> String {
        format!(
            "(t = {:.2} to {:.2}): θ mean {:.2}° ({:.2} to {:.2}), L/B mean {:.3} ({:.3} to {:.3}), ΔP/P0 mean {:+.3} % ({:+.3} to {:+.3} %)",
            self.window[0],
            self.window[1],
            self.inclination_deg,
            self.inclination_range_deg[0],
            self.inclination_range_deg[1],
            self.aspect_ratio,
            self.aspect_ratio_range[0],
            self.aspect_ratio_range[1],
            100.0 * self.perimeter_change,
            100.0 * self.perimeter_change_range[0],
            100.0 * self.perimeter_change_range[1]
        )
    }
}

impl CellTracker {
    /// Add an observation.
    pub fn observe(&mut self, t: f64, shape: &CellShape, geo: &Geometry) {
        let th = shape.inclination_deg.to_radians();
        let theta = match self.theta {
            None => th,
            Some(prev) => prev + wrap_to(th - prev, PI),
        };
        let (st, ct) = theta.sin_cos();
        let rel = shape.node_offsets.iter().map(|&DVec2 { x: dx, y: dy }| {
            let (u, w) = (dx * ct + dy * st, -dx * st + dy * ct);
            (w * shape.aspect_ratio).atan2(u)
        });
        if self.phases.len() == shape.node_offsets.len() {
            for (ph, r) in self.phases.iter_mut().zip(rel) {
                *ph += wrap_to(r - *ph, 2.0 * PI);
            }
        } else {
            self.phases = rel.collect();
        }
        self.theta = Some(theta);
        let centroid = match self.history.last() {
            None => shape.centroid,
            Some(prev) => {
                let d = geo.delta(shape.centroid, prev.centroid);
                prev.centroid + d
            }
        };
        let n = self.phases.len().max(1) as f64;
        self.history.push(Observation {
            t,
            theta,
            marker: self.phases.first().copied().unwrap_or(0.0),
            phase: self.phases.iter().sum::<f64>() / n,
            centroid,
            aspect: shape.aspect_ratio,
            perimeter_change: shape.perimeter_change,
        });
    }

    /// Time means of `θ`, `L/B` and `ΔP/P0` over the last stretch of the run in which
    /// the membrane's mean elliptic phase advanced by π: half a revolution of
    /// the membrane round the cell. The Evans-Fung rest shape is symmetric
    /// under a half-turn, so the membrane's rest curvature returns to where
    /// it was after half a revolution. Where bending makes the treading
    /// periodic (paper §3.1: "the high curvature at the edge of the undeformed
    /// RBC convects around the membrane") that window is one whole period of
    /// the swing, and one instant's `θ` may lie anywhere in it; for steady
    /// treading the mean is the steady value. Trapezoid rule between
    /// observations, the window's start interpolated. `None` until the phase
    /// has advanced by π (a tumbling cell's barely does).
    pub fn half_turn_mean(&self) -> Option<HalfTurnMean> {
        self.half_turn_mean_to(self.history.len().checked_sub(1)?)
    }

    /// The same over the half-turn before the last one: the window that ends
    /// at the last observation at or before the start of
    /// [`CellTracker::half_turn_mean`]'s window (at most one observation
    /// interval earlier). How far the two means differ is how far the
    /// half-turn mean is from settled. `None` until the membrane has gone a
    /// whole turn.
    pub fn previous_half_turn_mean(&self) -> Option<HalfTurnMean> {
        let start = self.half_turn_mean()?.window[0];
        let end = self.history.iter().rposition(|o| o.t <= start)?;
        self.half_turn_mean_to(end)
    }

    /// Means over the half-turn that ends at observation `end`.
    fn half_turn_mean_to(&self, end: usize) -> Option<HalfTurnMean> {
        let h = &self.history[..=end];
        let last = *h.last()?;
        let gone = |o: &Observation| (last.phase - o.phase).abs();
        // The latest observation at least π of phase back.
        let s = h.iter().rposition(|o| gone(o) >= PI)?;
        let (a, b) = (h[s], h[s + 1]);
        let f = (gone(&a) - PI) / (gone(&a) - gone(&b));
        let lerp = |x: f64, y: f64| x + f * (y - x);
        let start = Observation {
            t: lerp(a.t, b.t),
            theta: lerp(a.theta, b.theta),
            aspect: lerp(a.aspect, b.aspect),
            perimeter_change: lerp(a.perimeter_change, b.perimeter_change),
            ..b
        };
        let window: Vec<Observation> = std::iter::once(start)
            .chain(h[s + 1..].iter().copied())
            .collect();
        // `gone(b) < π <= gone(a)`, so the start lies before `b` and the span is positive.
        let span = last.t - start.t;
        let mean = |col: fn(&Observation) -> f64| {
            window
                .windows(2)
                .map(|w| 0.5 * (col(&w[0]) + col(&w[1])) * (w[1].t - w[0].t))
                .sum::<f64>()
                / span
        };
        let range = |col: fn(&Observation) -> f64| {
            window
                .iter()
                .map(col)
                .fold([f64::INFINITY, f64::NEG_INFINITY], |r, v| {
                    [r[0].min(v), r[1].max(v)]
                })
        };
        let deg = |o: &Observation| o.theta.to_degrees();
        let asp = |o: &Observation| o.aspect;
        let per = |o: &Observation| o.perimeter_change;
        Some(HalfTurnMean {
            window: [start.t, last.t],
            inclination_deg: mean(deg),
            inclination_range_deg: range(deg),
            aspect_ratio: mean(asp),
            aspect_ratio_range: range(asp),
            perimeter_change: mean(per),
            perimeter_change_range: range(per),
        })
    }

    /// Slope of a column over the later half of the history (least squares).
    fn late_slope(&self, col: impl Fn(&Observation) -> f64) -> f64 {
        let n = self.history.len();
        if n < 3 {
            return 0.0;
        }
        let h = &self.history[n / 2..];
        let m = h.len() as f64;
        let tm = h.iter().map(|r| r.t).sum::<f64>() / m;
        let ym = h.iter().map(&col).sum::<f64>() / m;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for r in h {
            sxy += (r.t - tm) * (col(r) - ym);
            sxx += (r.t - tm) * (r.t - tm);
        }
        if sxx > 0.0 {
            sxy / sxx
        } else {
            0.0
        }
    }

    /// Tank-treading angular rate `|dφ/dt|` of the membrane's mean elliptic
    /// phase relative to the major axis (rad per time), over the later half.
    pub fn tank_treading_rate(&self) -> f64 {
        self.late_slope(|r| r.phase).abs()
    }

    /// The same from the marker node alone (docs/physics.md §6's literal definition).
    pub fn marker_tank_treading_rate(&self) -> f64 {
        self.late_slope(|r| r.marker).abs()
    }

    /// Tank-treading frequency, the inverse of the period: `|dφ/dt| / 2π`.
    pub fn frequency(&self) -> f64 {
        self.tank_treading_rate() / (2.0 * PI)
    }

    /// Full Jeffery period of a tumbling cell: twice the mean time the axis takes
    /// to turn through π, measured between the first and last multiples of π the
    /// unwrapped inclination crosses (linear interpolation between
    /// observations). Each level counts once, at its last crossing: a cell
    /// started along the flow (θ = 0) jitters about that level before it turns,
    /// and every jitter would otherwise count as half a turn. The first
    /// observation comes one interval after the start, so a cell seeded along
    /// the flow may already lie past θ = 0 and only fall from there; then it
    /// never crosses 0, and its first half-turn would go uncounted. So a level
    /// the first two observations move away from, and which the line through
    /// them reaches at most one and a half intervals before the first, counts
    /// as crossed where that line reaches it (not before t = 0).
    /// `None` until two levels have been crossed.
    pub fn tumbling_period(&self) -> Option<f64> {
        let mut crossings: Vec<(f64, f64)> = Vec::new();
        if let [a, b, ..] = self.history.as_slice() {
            let level = (a.theta / PI).round();
            let (off, step) = (a.theta - level * PI, b.theta - a.theta);
            if off * step >= 0.0 && off.abs() <= 1.5 * step.abs() && step != 0.0 {
                let at = a.t - off / step * (b.t - a.t);
                crossings.push((level, at.max(0.0)));
            }
        }
        for w in self.history.windows(2) {
            let (a, b) = ((w[0].theta / PI).floor(), (w[1].theta / PI).floor());
            if a != b {
                let level = a.max(b);
                let f = (level * PI - w[0].theta) / (w[1].theta - w[0].theta);
                let at = w[0].t + f * (w[1].t - w[0].t);
                match crossings.iter_mut().find(|c| c.0 == level) {
                    Some(c) => c.1 = at,
                    None => crossings.push((level, at)),
                }
            }
        }
        if crossings.len() < 2 {
            return None;
        }
        let turns = (crossings.len() - 1) as f64;
        Some(2.0 * (crossings[crossings.len() - 1].1 - crossings[0].1) / turns)
    }

    /// Angular velocity of the membrane about the centroid (rad per time,
    /// counter-clockwise positive; the axis's rate plus the mean phase's) over
    /// the later half: a rigid ring in shear turns at -k/2.
    pub fn rotation_rate(&self) -> f64 {
        self.late_slope(|r| r.theta + r.phase)
    }

    /// The same from the marker node alone.
    pub fn marker_rotation_rate(&self) -> f64 {
        self.late_slope(|r| r.theta + r.marker)
    }

    /// Rate of change of the inclination (rad per time) over the later half.
    pub fn tumbling_rate(&self) -> f64 {
        self.late_slope(|r| r.theta)
    }

    /// Centroid velocity over the later half.
    pub fn velocity(&self) -> DVec2 {
        dvec2(
            self.late_slope(|r| r.centroid[0]),
            self.late_slope(|r| r.centroid[1]),
        )
    }

    /// `"tumbling"` when the axis turned through 180°, `"tank-treading"` when the
    /// marker's elliptic phase advanced by at least π/4 relative to the axis
    /// (an eighth of a turn: at the paper's `ω/k ≈ 0.16` that takes `kt ≈ 5`,
    /// while a steady, non-treading shape drifts by a few hundredths), else
    /// `"steady"`.
    pub fn motion(&self) -> &'static str {
        let (Some(first), Some(last)) = (self.history.first(), self.history.last()) else {
            return "steady";
        };
        if (last.theta - first.theta).abs() >= PI {
            "tumbling"
        } else if (last.phase - first.phase).abs() >= 0.25 * PI {
            "tank-treading"
        } else {
            "steady"
        }
    }
}

fn wrap_to(d: f64, period: f64) -> f64 {
    d - period * (d / period).round()
}
