//! `[suspension]`: many cells at a hematocrit. The cells are placed at
//! random (random sequential addition from a seeded ChaCha8 generator, so a
//! seed gives the same placement on every machine), each clear of the walls,
//! the blocks and every cell placed before it by `gap` particle spacings;
//! they become the scene's `[[cell]]`s, so seeding, the Plan and the
//! per-cell metrics treat them as any other cells.

use super::seed::{distance_to_polygon, inside, perimeter_area, ring_nodes};
use super::walls::{Raster, Solid};
use super::{one, CellSpec, SceneFile, Shape};
use crate::error::{Error, Result};
use crate::state::{dvec2, DVec2};
use rand::Rng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

/// The `[suspension]` table.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Suspension {
    /// The 2D area fraction of cells in the fluid, in (0, 0.6].
    pub hematocrit: f64,
    /// Seed of the placement.
    #[serde(default)]
    pub seed: u64,
    /// Membrane nodes per cell.
    #[serde(default = "nodes")]
    pub nodes: u32,
    /// Rest shape of every cell.
    #[serde(default = "shape")]
    pub shape: Shape,
    /// Semi-major axis, in `a`.
    #[serde(default = "one")]
    pub radius: f64,
    /// Minor over major semi-axis for `shape = "ellipse"`.
    #[serde(default = "aspect")]
    pub aspect: f64,
    /// Orientations are uniform in ± half this about the flow, degrees
    /// (180: any).
    #[serde(default = "spread")]
    pub angle_spread_deg: f64,
    /// Clearance between membranes, and from walls and blocks, in `dx`.
    #[serde(default = "gap")]
    pub gap: f64,
    /// Share of the cells (spread evenly over the distances to the walls)
    /// whose bending modulus is
    /// multiplied by `stiff_bending_scale` and shear modulus by
    /// `stiff_shear_scale`.
    #[serde(default)]
    pub stiff_fraction: f64,
    /// The stiffened cells' bending factor.
    #[serde(default = "one")]
    pub stiff_bending_scale: f64,
    /// The stiffened cells' shear-modulus factor.
    #[serde(default = "one")]
    pub stiff_shear_scale: f64,
    /// Random positions tried per cell before the packing is given up.
    #[serde(default = "tries")]
    pub tries: u32,
    /// `random`: random sequential addition, each cell at a random position
    /// and orientation (jams near H = 0.2 for biconcave cells in a narrow
    /// channel); `lattice`: the cells at `angle_deg` on a staggered lattice
    /// that fills the channel, `hematocrit`'s share of its sites chosen at
    /// random (to about H = 0.4 at 2 dx gaps); `nested`: the same lattice
    /// with its rows as close as the cells' shape allows, a row's rims in the
    /// next row's dimples (to about H = 0.5 at 1.5 dx gaps), then spread to
    /// the walls' clearances where they clear at that spacing.
    #[serde(default)]
    pub placement: Placement,
    /// The lattice's orientation of every cell, degrees from the flow.
    #[serde(default)]
    pub angle_deg: f64,
    /// Strips across the channel of the hematocrit profile.
    #[serde(default = "profile_bins")]
    pub profile_bins: u32,
}

/// How the cells are placed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Placement {
    /// Random sequential addition.
    #[default]
    Random,
    /// A staggered lattice, sites chosen at random.
    Lattice,
    /// The staggered lattice with its rows nested as close as the gap allows.
    Nested,
}

fn nodes() -> u32 {
    48
}
fn shape() -> Shape {
    Shape::Biconcave
}
fn aspect() -> f64 {
    0.5
}
fn spread() -> f64 {
    180.0
}
fn gap() -> f64 {
    2.0
}
fn profile_bins() -> u32 {
    20
}
fn tries() -> u32 {
    20_000
}

/// The highest hematocrit asked for: random placement of biconcave cells
/// jams well below it.
pub const MAX_HEMATOCRIT: f64 = 0.6;

/// Place the suspension's cells into `file.cell` (a scene without
/// `[suspension]` is returned as it is).
pub fn place(
    mut file: SceneFile,
    source: &str,
    solid: &Solid,
    raster: Option<&Raster>,
) -> Result<SceneFile> {
    let Some(s) = file.suspension.clone() else {
        return Ok(file);
    };
    let bad = |key: &str, reason: String| Error::Scene {
        file: source.to_string(),
        key: if key.is_empty() {
            "suspension".into()
        } else {
            format!("suspension.{key}")
        },
        reason,
    };
    check(&s, &file, &bad)?;
    let proto = CellSpec {
        center: [0.0, 0.0],
        angle_deg: 0.0,
        nodes: s.nodes,
        shape: s.shape,
        radius: s.radius,
        aspect: s.aspect,
        stiffness_scale: 1.0,
        shear_scale: 1.0,
    };
    let cell_area = perimeter_area(&ring_nodes(&proto)).1;
    let fluid_area = fluid_area(&file, raster);
    let count = (s.hematocrit * fluid_area / cell_area).round() as usize;
    if count == 0 {
        let one = cell_area / fluid_area;
        return Err(bad(
            "hematocrit",
            format!(
                "{} is less than one cell in this box ({one:.4})",
                s.hematocrit
            ),
        ));
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(s.seed);
    let box_ = Box2::of(&file, solid);
    let mut placed = match s.placement {
        Placement::Random => random(&s, &box_, (&proto, count), &mut rng)
            .map_err(|n| packing(&s, n, count, cell_area / fluid_area, &bad))?,
        Placement::Lattice | Placement::Nested => lattice(&s, &box_, (&proto, count), &mut rng)
            .map_err(|n| packing(&s, n, count, cell_area / fluid_area, &bad))?,
    };
    for k in stiffened(&placed, s.stiff_fraction, file.domain.height) {
        placed[k].0.stiffness_scale = s.stiff_bending_scale;
        placed[k].0.shear_scale = s.stiff_shear_scale;
    }
    file.cell = placed.into_iter().map(|c| c.0).collect();
    Ok(file)
}

type Placed = Vec<(CellSpec, Vec<DVec2>)>;

/// The cells to stiffen: `fraction` of them, spread evenly over the cells
/// ranked by their centre's distance to the nearer wall (the middle one of
/// each equal share), so that both groups start at the same distances and a
/// difference that grows is the flow's doing, not the placement's.
fn stiffened(placed: &Placed, fraction: f64, height: f64) -> Vec<usize> {
    let count = placed.len();
    let stiff = (fraction * count as f64).round() as usize;
    let mut rank: Vec<usize> = (0..count).collect();
    let wall = |k: usize| {
        let y = placed[k].0.center[1];
        y.min(height - y)
    };
    rank.sort_by(|&a, &b| wall(a).total_cmp(&wall(b)).then(a.cmp(&b)));
    (0..stiff)
        .map(|j| rank[((j as f64 + 0.5) * count as f64 / stiff as f64) as usize])
        .collect()
}

/// The packing error: `placed` of `count` cells, each `per_cell` of the fluid.
fn packing(
    s: &Suspension,
    placed: usize,
    count: usize,
    per_cell: f64,
    bad: &dyn Fn(&str, String) -> Error,
) -> Error {
    let how = match s.placement {
        Placement::Random => format!("in {} tries each", s.tries),
        Placement::Lattice | Placement::Nested => "on the lattice".to_string(),
    };
    bad(
        "hematocrit",
        format!(
            "{} could not be packed: {placed} of {count} cells placed (H = {:.3}) {how}; lower it, widen the box, lower suspension.gap or try placement = \"lattice\"",
            s.hematocrit,
            placed as f64 * per_cell
        ),
    )
}

/// Random sequential addition; `Err(placed)` when a cell finds no room.
fn random(
    s: &Suspension,
    box_: &Box2,
    (proto, count): (&CellSpec, usize),
    rng: &mut impl Rng,
) -> std::result::Result<Placed, usize> {
    let mut placed: Placed = Vec::with_capacity(count);
    while placed.len() < count {
        let found = (0..s.tries).find_map(|_| {
            let mut spec = proto.clone();
            spec.center = [
                rng.random::<f64>() * box_.length,
                rng.random::<f64>() * box_.height,
            ];
            spec.angle_deg = (rng.random::<f64>() - 0.5) * s.angle_spread_deg;
            let nodes = ring_nodes(&spec);
            box_.fits(&nodes, &placed, s.gap).then_some((spec, nodes))
        });
        placed.push(found.ok_or(placed.len())?);
    }
    Ok(placed)
}

/// The staggered lattice: rows across the channel, each row's cells a
/// cell's extent plus the gap apart, odd rows shifted by half a pitch; the
/// rows a cell's thickness plus the gap apart (`nested`: as close as
/// [`nested_rows`] finds), spread evenly between the walls' clearances
/// (nested rows only where they clear at that spacing, else centred).
/// `count` of its sites taken in a random order; `Err(sites)` when it has
/// too few.
fn lattice(
    s: &Suspension,
    box_: &Box2,
    (proto, count): (&CellSpec, usize),
    rng: &mut impl Rng,
) -> std::result::Result<Placed, usize> {
    let mut at = proto.clone();
    at.angle_deg = s.angle_deg;
    let nodes = ring_nodes(&at);
    let extent = |f: fn(&DVec2) -> f64| {
        let (lo, hi) = nodes
            .iter()
            .map(f)
            .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        hi - lo
    };
    // A hair more than the gap, so that rounding cannot put a cell on the bound.
    let (w, h, g) = (
        extent(|p| p.x),
        extent(|p| p.y),
        (1.0 + 1e-6) * s.gap * box_.dx,
    );
    let columns = ((box_.length / (w + g)).floor() as usize).max(1);
    let pitch = box_.length / columns as f64;
    let (row_shift, spacing) = match s.placement {
        Placement::Nested => nested_rows(&nodes, pitch, h, g),
        _ => (0.5 * pitch, h + g),
    };
    let span = box_.height - 2.0 * g - h;
    let rows = if span < 0.0 {
        0
    } else {
        (span / spacing).floor() as usize + 1
    };
    // Nested rows spread between the walls' clearances, as the plain
    // lattice's are, where they clear at that wider spacing (they need not),
    // else they keep the spacing they were found at, centred.
    let spread = rows > 1
        && (s.placement != Placement::Nested
            || rows_clear(&nodes, pitch, g, row_shift, span / (rows - 1) as f64));
    let mut sites: Vec<DVec2> = Vec::new();
    for r in 0..rows {
        let y = g
            + 0.5 * h
            + if spread {
                span * r as f64 / (rows - 1) as f64
            } else {
                // Centred (a single row at the middle).
                0.5 * (span - (rows - 1) as f64 * spacing) + r as f64 * spacing
            };
        let shift = match s.placement {
            Placement::Nested => (r as f64 * row_shift).rem_euclid(pitch),
            _ if r % 2 == 1 => 0.5 * pitch,
            _ => 0.0,
        };
        sites.extend((0..columns).map(|c| DVec2::new((c as f64 + 0.5) * pitch + shift, y)));
    }
    // A random order of the sites (Fisher-Yates from the seeded generator).
    for k in (1..sites.len()).rev() {
        sites.swap(k, rng.random_range(0..=k));
    }
    let mut placed: Placed = Vec::with_capacity(count);
    for p in sites {
        if placed.len() == count {
            break;
        }
        let mut spec = at.clone();
        spec.center = [p.x.rem_euclid(box_.length), p.y];
        let nodes = ring_nodes(&spec);
        if box_.fits(&nodes, &placed, s.gap) {
            placed.push((spec, nodes));
        }
    }
    if placed.len() < count {
        return Err(placed.len());
    }
    Ok(placed)
}

/// Nested rows for a cell of `nodes` (centred at the origin), `pitch`
/// apart along its row, thickness `h`: the shift of each row along the one
/// before and the least spacing of the rows, both found by search, at which
/// the cells of the rows one to three apart keep `g` from it. The shift is
/// tried at 24 steps up to half a pitch, the spacing found by bisection to
/// 1e-4 of `h` between `(h + g) / 3` and the plain lattice's `h + g`.
fn nested_rows(nodes: &[DVec2], pitch: f64, h: f64, g: f64) -> (f64, f64) {
    let clear = |shift: f64, d: f64| rows_clear(nodes, pitch, g, shift, d);
    let spacing = |shift: f64| {
        let (mut lo, mut hi) = ((h + g) / 3.0, h + g);
        while hi - lo > 1e-4 * h {
            let mid = 0.5 * (lo + hi);
            if clear(shift, mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    };
    (0..=24)
        .map(|k| {
            let shift = 0.5 * pitch * k as f64 / 24.0;
            (shift, spacing(shift))
        })
        .fold(
            (0.5 * pitch, h + g),
            |best, t| if t.1 < best.1 { t } else { best },
        )
}

/// Whether rows of cells of `nodes` (centred at the origin), `pitch` apart
/// along a row, each row shifted by `shift` along the last and `d` above
/// it, keep `g` from the cell at the origin in the rows one to three above
/// (the rows beyond, at least `(h + g) 4/3` above, clear it whatever their
/// shift).
fn rows_clear(nodes: &[DVec2], pitch: f64, g: f64, shift: f64, d: f64) -> bool {
    (1..=3).all(|k| {
        (-2..=2).all(|m| {
            let at = dvec2(k as f64 * shift + m as f64 * pitch, k as f64 * d);
            let moved: Vec<DVec2> = nodes.iter().map(|&p| p + at).collect();
            apart(nodes, &moved, g) && apart(&moved, nodes, g)
        })
    })
}

/// Whether no node of `a` is inside `b` or nearer its contour than `g`.
fn apart(a: &[DVec2], b: &[DVec2], g: f64) -> bool {
    a.iter()
        .all(|&p| !inside(b, p) && distance_to_polygon(b, p) >= g)
}

/// The keys' ranges, and no `[[cell]]` beside the suspension.
fn check(s: &Suspension, file: &SceneFile, bad: &dyn Fn(&str, String) -> Error) -> Result<()> {
    if !file.cell.is_empty() {
        return Err(bad("", "give [[cell]] or [suspension], not both".into()));
    }
    if !(s.hematocrit > 0.0 && s.hematocrit <= MAX_HEMATOCRIT) {
        return Err(bad(
            "hematocrit",
            format!("{} is outside (0, {MAX_HEMATOCRIT}]", s.hematocrit),
        ));
    }
    if !(s.radius.is_finite() && s.radius > 0.0) {
        return Err(bad("radius", format!("{} must be positive", s.radius)));
    }
    if !(s.gap.is_finite() && s.gap >= 0.5) {
        return Err(bad("gap", format!("{} is less than 0.5 dx", s.gap)));
    }
    if !(0.0..=1.0).contains(&s.stiff_fraction) {
        return Err(bad(
            "stiff_fraction",
            format!("{} is outside [0, 1]", s.stiff_fraction),
        ));
    }
    if !(s.stiff_bending_scale.is_finite() && s.stiff_bending_scale >= 0.0) {
        return Err(bad("stiff_bending_scale", "must be >= 0".into()));
    }
    if !(s.stiff_shear_scale.is_finite() && s.stiff_shear_scale > 0.0) {
        return Err(bad("stiff_shear_scale", "must be positive".into()));
    }
    if !(0.0..=360.0).contains(&s.angle_spread_deg) {
        return Err(bad(
            "angle_spread_deg",
            format!("{} is outside [0, 360]", s.angle_spread_deg),
        ));
    }
    if s.profile_bins == 0 {
        return Err(bad("profile_bins", "must be at least 1".into()));
    }
    if s.tries == 0 {
        return Err(bad("tries", "must be at least 1".into()));
    }
    Ok(())
}

/// The fluid's area: the box less its blocks, or where the walls are drawn
/// the open lattice sites' area.
pub fn fluid_area(file: &SceneFile, raster: Option<&Raster>) -> f64 {
    if let Some(r) = raster {
        return r.open_sites() as f64 * r.dx * r.dx;
    }
    let d = &file.domain;
    let blocks: f64 = file
        .walls
        .block
        .iter()
        .map(|b| {
            (b.x1.min(d.length) - b.x0.max(0.0)).max(0.0)
                * (b.y1.min(d.height) - b.y0.max(0.0)).max(0.0)
        })
        .sum();
    d.length * d.height - blocks
}

/// The fluid box, as the placement sees it.
struct Box2 {
    length: f64,
    height: f64,
    periodic_x: bool,
    periodic_y: bool,
    dx: f64,
    solid: Solid,
}

impl Box2 {
    fn of(file: &SceneFile, solid: &Solid) -> Box2 {
        let d = &file.domain;
        Box2 {
            solid: solid.clone(),
            length: d.length,
            height: d.height,
            periodic_x: d.periodic_x,
            periodic_y: d.periodic_y,
            dx: file.resolution.dx,
        }
    }

    /// `p - q` by the minimum image.
    fn delta(&self, p: DVec2, q: DVec2) -> DVec2 {
        let mut d = p - q;
        if self.periodic_x {
            d.x -= self.length * (d.x / self.length).round();
        }
        if self.periodic_y {
            d.y -= self.height * (d.y / self.height).round();
        }
        d
    }

    /// Whether a cell with these nodes keeps `gap` dx from the walls, the
    /// blocks and every placed cell (nodes against the other's contour,
    /// both ways, and neither inside the other).
    fn fits(&self, nodes: &[DVec2], placed: &[(CellSpec, Vec<DVec2>)], gap: f64) -> bool {
        let g = gap * self.dx;
        let clear_of_walls = nodes.iter().all(|p| {
            let ok_y = self.periodic_y || (p.y >= g && p.y <= self.height - g);
            let ok_x = self.periodic_x || (p.x >= g && p.x <= self.length - g);
            let x = if self.periodic_x {
                p.x.rem_euclid(self.length)
            } else {
                p.x
            };
            let y = if self.periodic_y {
                p.y.rem_euclid(self.height)
            } else {
                p.y
            };
            ok_y && ok_x && !self.solid.near(dvec2(x, y), g)
        });
        clear_of_walls
            && placed.iter().all(|(spec, other)| {
                // The new cell moved whole, by the periods that bring its
                // centre nearest the placed one's: node by node, a cell about
                // half a period away would be split across two images, and
                // the edges between them would cross cells they are far from.
                let c = DVec2::from(spec.center);
                let mine_c = nodes.iter().copied().sum::<DVec2>() / nodes.len() as f64;
                let off = c + self.delta(mine_c, c) - mine_c;
                let mine: Vec<DVec2> = nodes.iter().map(|&p| p + off).collect();
                let theirs: Vec<DVec2> = other.iter().map(|&p| c + self.delta(p, c)).collect();
                apart(&mine, &theirs, g) && apart(&theirs, &mine, g)
            })
    }
}
