//! Solid walls inside the fluid box: axis-aligned blocks (`[walls] block`),
//! polygons (`[[walls.polygon]]`) and a mask image (`[walls] mask`, dark
//! pixels solid), as one test of where the solid is ([`Solid`]), and the
//! lattice of the box's sites marked open or solid ([`Raster`]): what the
//! seeding, the drive, the checks and the analysis read.
//!
//! The wall model is the same for every shape (Adami et al. 2012, stages
//! `wall_velocity` and `wall_pressure`): it needs no normals, only wall
//! particles within the kernel's reach of the fluid. Drawn walls (a mask or
//! polygons) are seeded that way: the solid's lattice sites within `2h` of
//! an open one, and no more. Blocks alone keep every site they cover, as
//! they always did.

use super::{Block, SceneFile};
use crate::error::{Error, Result};
use crate::scene::seed::{distance_to_polygon, inside};
use crate::state::{dvec2, DVec2};
use std::path::Path;
use std::sync::Arc;

/// A solid polygon inside the box.
#[derive(Debug, Clone, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Polygon {
    /// Its vertices in order, in `a` (at least three).
    pub vertices: Vec<[f64; 2]>,
}

/// A mask image laid over the fluid box: `solid[j * width + i]` is pixel
/// `(i, j)`, row 0 at the top of the image (`y = height`).
#[derive(Clone)]
pub struct Mask {
    width: u32,
    height: u32,
    pixel: f64,
    solid: Vec<bool>,
}

impl std::fmt::Debug for Mask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Mask({} x {} pixels of {} a)",
            self.width, self.height, self.pixel
        )
    }
}

/// Pixels darker than this (luminance, 0-255) are solid.
pub const DARK: u8 = 128;

impl Mask {
    /// Read a PNG mask whose pixels are `pixel` a wide, for a box of
    /// `length × height`; an error says what is wrong with the file, in one
    /// line.
    pub fn load(path: &Path, pixel: f64, extent: [f64; 2]) -> std::result::Result<Mask, String> {
        let shown = path.display();
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read {shown}: {e}"))?;
        let img = image::load_from_memory(&bytes)
            .map_err(|e| format!("{shown} is not a PNG image ({e})"))?
            .to_luma8();
        let (width, height) = img.dimensions();
        let fits = |n: u32, l: f64| (n as f64 * pixel - l).abs() <= 1e-6 * l.max(1.0);
        if !(fits(width, extent[0]) && fits(height, extent[1])) {
            return Err(format!(
                "{shown} is {width} x {height} pixels of {pixel} a = {} x {} a, but the box is {} x {} a",
                width as f64 * pixel,
                height as f64 * pixel,
                extent[0],
                extent[1]
            ));
        }
        let solid = img.pixels().map(|p| p.0[0] < DARK).collect();
        Ok(Mask {
            width,
            height,
            pixel,
            solid,
        })
    }

    /// Whether the pixel under `p` (inside the box) is dark.
    fn contains(&self, p: DVec2) -> bool {
        let i = (p.x / self.pixel).floor();
        let j = self.height as f64 - 1.0 - (p.y / self.pixel).floor();
        if i < 0.0 || j < 0.0 || i >= self.width as f64 || j >= self.height as f64 {
            return false;
        }
        self.solid[j as usize * self.width as usize + i as usize]
    }

    /// The pixel edges between a dark and a light pixel, in `a`.
    fn outline(&self) -> Vec<[DVec2; 2]> {
        let (w, h) = (self.width as i64, self.height as i64);
        let dark = |i: i64, j: i64| {
            (0..w).contains(&i) && (0..h).contains(&j) && self.solid[(j * w + i) as usize]
        };
        let s = self.pixel;
        // Pixel (i, j)'s corner (i, j) at x = i s, y = (h - j) s.
        let at = |i: i64, j: i64| dvec2(i as f64 * s, (h - j) as f64 * s);
        let mut out = Vec::new();
        for j in 0..h {
            for i in 0..w {
                // The edge below pixel (i, j), and the one at its left.
                if j + 1 < h && dark(i, j) != dark(i, j + 1) {
                    out.push([at(i, j + 1), at(i + 1, j + 1)]);
                }
                if i > 0 && dark(i - 1, j) != dark(i, j) {
                    out.push([at(i, j), at(i, j + 1)]);
                }
            }
        }
        out
    }
}

/// Where the solid is inside the fluid box.
#[derive(Debug, Clone, Default)]
pub struct Solid {
    blocks: Vec<Block>,
    polygons: Vec<Vec<DVec2>>,
    mask: Option<Arc<Mask>>,
    extent: [f64; 2],
    periodic: [bool; 2],
}

impl Solid {
    /// The scene file's solids; the mask is read relative to the scene
    /// file's folder (`source`).
    pub fn new(file: &SceneFile, source: &str) -> Result<Solid> {
        let bad = |key: &str, reason: String| Error::Scene {
            file: source.to_string(),
            key: key.to_string(),
            reason,
        };
        let w = &file.walls;
        let d = &file.domain;
        let extent = [d.length, d.height];
        let mask = match (&w.mask, w.pixel) {
            (None, None) => None,
            (None, Some(_)) => return Err(bad("walls.pixel", "given without walls.mask".into())),
            (Some(_), None) => {
                return Err(bad(
                    "walls.pixel",
                    "missing: give the mask's pixel size in a".into(),
                ))
            }
            (Some(m), Some(pixel)) => {
                if !(pixel.is_finite() && pixel > 0.0) {
                    return Err(bad("walls.pixel", format!("{pixel} must be positive")));
                }
                let dir = Path::new(source).parent().unwrap_or(Path::new(""));
                let path = dir.join(m);
                Some(Arc::new(
                    Mask::load(&path, pixel, extent).map_err(|r| bad("walls.mask", r))?,
                ))
            }
        };
        let mut polygons = Vec::new();
        for (k, p) in w.polygon.iter().enumerate() {
            let ok = p.vertices.len() >= 3 && p.vertices.iter().flatten().all(|v| v.is_finite());
            if !ok {
                return Err(bad(
                    &format!("walls.polygon[{k}].vertices"),
                    "needs at least three finite [x, y] vertices".into(),
                ));
            }
            polygons.push(p.vertices.iter().map(|&v| DVec2::from(v)).collect());
        }
        Ok(Solid {
            blocks: w.block.clone(),
            polygons,
            mask,
            extent,
            periodic: [d.periodic_x, d.periodic_y],
        })
    }

    /// Whether the walls are drawn (a mask or polygons), not only blocks.
    pub fn drawn(&self) -> bool {
        self.mask.is_some() || !self.polygons.is_empty()
    }

    /// `p` into the box along its periodic axes.
    fn wrap(&self, p: DVec2) -> DVec2 {
        let w = |v: f64, a: usize| {
            if self.periodic[a] {
                v.rem_euclid(self.extent[a])
            } else {
                v
            }
        };
        dvec2(w(p.x, 0), w(p.y, 1))
    }

    /// Whether `p` (in the box, or a periodic image of a point in it) is in
    /// a solid.
    pub fn contains(&self, p: DVec2) -> bool {
        let q = self.wrap(p);
        self.blocks
            .iter()
            .any(|b| q.x > b.x0 && q.x < b.x1 && q.y > b.y0 && q.y < b.y1)
            || self.polygons.iter().any(|poly| inside(poly, q))
            || self.mask.as_ref().is_some_and(|m| m.contains(q))
    }

    /// Whether `p` lies within `g` of a solid (or in it): a block widened by
    /// `g`, a polygon or its edges within `g`, a dark pixel at `p` or at one
    /// of the eight points `g` away.
    pub fn near(&self, p: DVec2, g: f64) -> bool {
        let q = self.wrap(p);
        self.blocks
            .iter()
            .any(|b| q.x > b.x0 - g && q.x < b.x1 + g && q.y > b.y0 - g && q.y < b.y1 + g)
            || self
                .polygons
                .iter()
                .any(|poly| inside(poly, q) || distance_to_polygon(poly, q) < g)
            || self
                .mask
                .as_ref()
                .is_some_and(|m| around(g).iter().any(|&o| m.contains(self.wrap(q + o))))
    }

    /// Whether `p` lies more than `tol` inside a solid: through a wall, as
    /// the analysis counts it (a block shrunk by `tol`, a polygon more than
    /// `tol` inside its edges, dark pixels at `p` and all eight points `tol`
    /// away).
    pub fn deep(&self, p: DVec2, tol: f64) -> bool {
        let q = self.wrap(p);
        self.blocks
            .iter()
            .any(|b| q.x > b.x0 + tol && q.x < b.x1 - tol && q.y > b.y0 + tol && q.y < b.y1 - tol)
            || self
                .polygons
                .iter()
                .any(|poly| inside(poly, q) && distance_to_polygon(poly, q) > tol)
            || self
                .mask
                .as_ref()
                .is_some_and(|m| around(tol).iter().all(|&o| m.contains(self.wrap(q + o))))
    }

    /// The solids' outlines as segments in `a`: blocks' and polygons'
    /// edges, and the mask's edges between dark and light pixels.
    pub fn outline(&self) -> Vec<[DVec2; 2]> {
        let mut out = Vec::new();
        for b in &self.blocks {
            let c = [
                dvec2(b.x0, b.y0),
                dvec2(b.x1, b.y0),
                dvec2(b.x1, b.y1),
                dvec2(b.x0, b.y1),
            ];
            out.extend((0..4).map(|k| [c[k], c[(k + 1) % 4]]));
        }
        for poly in &self.polygons {
            let n = poly.len();
            out.extend((0..n).map(|k| [poly[k], poly[(k + 1) % n]]));
        }
        if let Some(m) = &self.mask {
            out.extend(m.outline());
        }
        out
    }
}

/// `p` itself and the eight points `g` away along the axes and diagonals.
fn around(g: f64) -> [DVec2; 9] {
    let d = g / std::f64::consts::SQRT_2;
    [
        dvec2(0.0, 0.0),
        dvec2(g, 0.0),
        dvec2(-g, 0.0),
        dvec2(0.0, g),
        dvec2(0.0, -g),
        dvec2(d, d),
        dvec2(-d, d),
        dvec2(d, -d),
        dvec2(-d, -d),
    ]
}

/// The fluid box's lattice sites (`(i + ½) dx, (j + ½) dx`), each open or
/// solid.
#[derive(Debug, Clone)]
pub struct Raster {
    /// Sites along `x` and `y`.
    pub n: [usize; 2],
    /// The spacing.
    pub dx: f64,
    periodic: [bool; 2],
    open: Vec<bool>,
    /// The most open sites of any column, times `dx`: the widest column's
    /// open width (what the channel drive and its starting flow call `W`).
    widest_open: f64,
}

impl Raster {
    /// Mark the box's sites.
    pub fn new(file: &SceneFile, solid: &Solid) -> Raster {
        let d = &file.domain;
        let dx = file.resolution.dx;
        let n = [
            (d.length / dx).round() as usize,
            (d.height / dx).round() as usize,
        ];
        let mut open = Vec::with_capacity(n[0] * n[1]);
        for j in 0..n[1] {
            for i in 0..n[0] {
                open.push(!solid.contains(Raster::site(dx, i as i64, j as i64)));
            }
        }
        Raster::from_open(n, dx, [d.periodic_x, d.periodic_y], open)
    }

    /// The raster of sites `open` (row-major in `x`), `n` of them along each
    /// axis.
    fn from_open(n: [usize; 2], dx: f64, periodic: [bool; 2], open: Vec<bool>) -> Raster {
        let column = |i: usize| (0..n[1]).filter(|&j| open[j * n[0] + i]).count();
        let widest = (0..n[0]).map(column).max().unwrap_or(0);
        Raster {
            n,
            dx,
            periodic,
            open,
            widest_open: widest as f64 * dx,
        }
    }

    /// The position of site `(i, j)`.
    pub fn site(dx: f64, i: i64, j: i64) -> DVec2 {
        dvec2((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx)
    }

    /// Site `(i, j)` brought into the box along periodic axes, if it is in it.
    fn index(&self, i: i64, j: i64) -> Option<usize> {
        let fold = |v: i64, a: usize| {
            let n = self.n[a] as i64;
            if self.periodic[a] {
                Some(v.rem_euclid(n))
            } else {
                (0..n).contains(&v).then_some(v)
            }
        };
        Some(fold(j, 1)? as usize * self.n[0] + fold(i, 0)? as usize)
    }

    /// Whether site `(i, j)` is open fluid (sites outside a non-periodic box
    /// are the channel's own walls).
    pub fn open(&self, i: i64, j: i64) -> bool {
        self.index(i, j).is_some_and(|k| self.open[k])
    }

    /// Open sites.
    pub fn open_sites(&self) -> usize {
        self.open.iter().filter(|&&o| o).count()
    }

    /// Whether an open site lies within `reach` of site `(i, j)`.
    pub fn near_fluid(&self, i: i64, j: i64, reach: f64) -> bool {
        let k = (reach / self.dx).floor() as i64;
        let r2 = (reach / self.dx).powi(2) + 1e-9;
        (-k..=k).any(|dj| {
            (-k..=k).any(|di| ((di * di + dj * dj) as f64) <= r2 && self.open(i + di, j + dj))
        })
    }

    /// The open runs of column `i`, bottom to top, as `(first, past)` site rows.
    pub fn column_runs(&self, i: usize) -> Vec<(usize, usize)> {
        let mut runs = Vec::new();
        let mut start = None;
        for j in 0..=self.n[1] {
            let o = j < self.n[1] && self.open[j * self.n[0] + i];
            match (o, start) {
                (true, None) => start = Some(j),
                (false, Some(s)) => {
                    runs.push((s, j));
                    start = None;
                }
                _ => {}
            }
        }
        runs
    }

    /// The channel flow's starting velocity at `p` through drawn walls, by
    /// lubrication: every column carries the same flux `Q = U_m W` (`W` the
    /// widest column's open width, as in the drive), shared among its open
    /// runs as `w³`, each run a parabola, `u = 6 Q (y - a)(b - y) / Σ w³`.
    pub fn lubrication_velocity(&self, p: DVec2, mean_velocity: f64) -> f64 {
        let widest = self.widest_open;
        let i = ((p.x / self.dx).floor() as i64).rem_euclid(self.n[0] as i64) as usize;
        let runs = self.column_runs(i);
        let cubes: f64 = runs
            .iter()
            .map(|&(a, b)| ((b - a) as f64 * self.dx).powi(3))
            .sum();
        let y = p.y;
        runs.iter()
            .map(|&(a, b)| (a as f64 * self.dx, b as f64 * self.dx))
            .find(|&(a, b)| y >= a && y <= b)
            .map_or(0.0, |(a, b)| {
                6.0 * mean_velocity * widest * (y - a) * (b - y) / cubes
            })
    }

    /// The widest open run of any column, in `a`.
    pub fn widest_run(&self) -> f64 {
        (0..self.n[0])
            .flat_map(|i| self.column_runs(i))
            .map(|(a, b)| (b - a) as f64 * self.dx)
            .fold(0.0, f64::max)
    }

    /// A straight channel's walls `[y0, y1]` (midway between the last solid
    /// site and the first open one): every column open in the same one run.
    pub fn straight_gap(&self) -> Option<[f64; 2]> {
        let first = self.column_runs(0);
        let same = (1..self.n[0]).all(|i| self.column_runs(i) == first);
        match first[..] {
            [(a, b)] if same => Some([a as f64 * self.dx, b as f64 * self.dx]),
            _ => None,
        }
    }

    /// A piece of drawn solid nowhere `2h` thick, as one of its sites: each
    /// piece (solid sites joined along the axes, across periodic seams) needs
    /// a site at least `h` from every open site, so that somewhere the
    /// kernel cannot reach through it. Pieces that touch a non-periodic edge
    /// of the box join the channel's own walls and pass. A thin fin on a
    /// thick piece is not seen; a round or pointed end of a thick one is
    /// allowed, as it must be.
    pub fn thin_wall(&self, h: f64) -> Option<DVec2> {
        let nx = self.n[0] as i64;
        let mut seen = vec![false; self.open.len()];
        for start in 0..self.open.len() {
            if self.open[start] || seen[start] {
                continue;
            }
            let (mut thick, mut edge) = (false, false);
            let mut stack = vec![start];
            seen[start] = true;
            while let Some(k) = stack.pop() {
                let (i, j) = ((k as i64) % nx, (k as i64) / nx);
                thick |= !self.near_fluid(i, j, h - 1e-9 * self.dx);
                for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                    match self.index(i + di, j + dj) {
                        None => edge = true,
                        Some(m) if !self.open[m] && !seen[m] => {
                            seen[m] = true;
                            stack.push(m);
                        }
                        _ => {}
                    }
                }
            }
            if !(thick || edge) {
                let (i, j) = ((start as i64) % nx, (start as i64) / nx);
                return Some(Raster::site(self.dx, i, j));
            }
        }
        None
    }

    /// The open sites' connected parts (four neighbours, across periodic
    /// seams): how many there are, and a site of the second one.
    pub fn parts(&self) -> (usize, Option<DVec2>) {
        let nx = self.n[0] as i64;
        let mut label = vec![usize::MAX; self.open.len()];
        let mut parts = 0;
        let mut second = None;
        for start in 0..self.open.len() {
            if !self.open[start] || label[start] != usize::MAX {
                continue;
            }
            if parts == 1 {
                let (i, j) = ((start as i64) % nx, (start as i64) / nx);
                second = Some(Raster::site(self.dx, i, j));
            }
            let mut stack = vec![start];
            label[start] = parts;
            while let Some(k) = stack.pop() {
                let (i, j) = ((k as i64) % nx, (k as i64) / nx);
                for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                    if let Some(m) = self.index(i + di, j + dj) {
                        if self.open[m] && label[m] == usize::MAX {
                            label[m] = parts;
                            stack.push(m);
                        }
                    }
                }
            }
            parts += 1;
        }
        (parts, second)
    }
}

/// The checks of drawn walls: some fluid, in one connected part, and no
/// solid thinner than the kernel support between two open sites.
pub fn check(raster: &Raster, h: f64, bad: &dyn Fn(&str, String) -> Error) -> Result<()> {
    if raster.open_sites() == 0 {
        return Err(bad("walls", "the walls leave no fluid in the box".into()));
    }
    let (parts, second) = raster.parts();
    if parts > 1 {
        let p = second.unwrap_or_default();
        return Err(bad(
            "walls",
            format!(
                "the fluid falls into {parts} parts that do not connect (one holds ({:.3}, {:.3})); open or fill them",
                p.x, p.y
            ),
        ));
    }
    if let Some(p) = raster.thin_wall(h) {
        return Err(bad(
            "walls",
            format!(
                "a wall near ({:.3}, {:.3}) is thinner than the kernel support 2h = {:.4}: the fluid would see through it",
                p.x,
                p.y,
                2.0 * h
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mask from rows of text (`#` dark), top row first.
    fn mask(rows: &[&str], pixel: f64) -> Mask {
        Mask {
            width: rows[0].len() as u32,
            height: rows.len() as u32,
            pixel,
            solid: rows
                .iter()
                .flat_map(|r| r.bytes().map(|c| c == b'#'))
                .collect(),
        }
    }

    #[test]
    fn the_image_s_top_row_is_the_box_s_top() {
        let m = mask(&["#.", ".."], 0.5);
        assert!(m.contains(dvec2(0.25, 0.75)));
        assert!(!m.contains(dvec2(0.25, 0.25)));
        assert!(!m.contains(dvec2(0.75, 0.75)));
    }

    #[test]
    fn one_dark_pixel_has_four_edges() {
        let m = mask(&["...", ".#.", "..."], 1.0);
        let mut edges = m.outline();
        edges.sort_by(|a, b| {
            (a[0].x + a[0].y, a[1].x)
                .partial_cmp(&(b[0].x + b[0].y, b[1].x))
                .unwrap()
        });
        assert_eq!(edges.len(), 4);
        let length: f64 = edges.iter().map(|e| (e[1] - e[0]).length()).sum();
        assert_eq!(length, 4.0);
        for e in &edges {
            for p in e {
                assert!(
                    (1.0..=2.0).contains(&p.x) && (1.0..=2.0).contains(&p.y),
                    "{e:?}"
                );
            }
        }
    }

    /// The starting profile carries the same flux `U_m W` through every
    /// column, however its open runs are cut: here a column of one run 1 a
    /// wide and one of two runs, 0.3 and 0.5 a, whose parabolas share it as
    /// their widths cubed. Summed over the sites (the midpoint rule on a
    /// parabola falls short by `w dx² / 6` times its curvature) it is exact
    /// to `dx²`.
    #[test]
    fn the_lubrication_start_carries_one_flux_through_every_column() {
        let dx = 0.01;
        let open: Vec<bool> = (0..100)
            .flat_map(|j| [true, !(30..50).contains(&j)])
            .collect();
        let r = Raster::from_open([2, 100], dx, [true, true], open);
        for i in 0..2 {
            let q: f64 = (0..100)
                .map(|j| r.lubrication_velocity(Raster::site(dx, i, j), 1.0) * dx)
                .sum();
            assert!((q - 1.0).abs() < 1e-3, "column {i}: {q}");
        }
    }
}
