//! PNG frames: particles coloured by kind (or speed, or pressure, with a
//! colour bar), each membrane as a closed curve with its marker node, the
//! simulated time written in the corner. A frame is first laid out as a list
//! of filled shapes in pixels ([`layout`]); the CPU ([`rasterise`]) or the
//! GPU (`gpu::render`, a render pass into an offscreen texture) fills them,
//! and [`decorate`] adds the colour bar and the time label.

use crate::analysis::ring_polygon;
use crate::error::{Error, Result};
use crate::state::{dvec2, DVec2};
use crate::state::{Geometry, Kind, Ring, State};
use image::{Rgb, RgbImage};
use std::path::Path;

/// What colours the particles.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
pub enum ColorBy {
    /// Plasma, cytoplasm, membrane, wall.
    Kind,
    /// Speed, blue (0) to red (max of the frame).
    Speed,
    /// Pressure, blue (min) to red (max).
    Pressure,
}

/// Colours by kind.
pub const KIND_COLORS: [[u8; 3]; 4] = [
    [140, 180, 230],
    [230, 110, 100],
    [150, 20, 20],
    [90, 90, 90],
];
/// The membrane curve.
pub const MEMBRANE_COLOR: [u8; 3] = [150, 20, 20];
/// The marker node.
pub const MARKER_COLOR: [u8; 3] = [20, 160, 40];
/// The walls' outline.
pub const OUTLINE_COLOR: [u8; 3] = [30, 30, 30];
/// Each cell's own colour where a scene has several (cell `k` takes
/// `CELL_COLORS[k % 8]`): its membrane curve, and its cytoplasm half way to
/// white.
pub const CELL_COLORS: [[u8; 3]; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// Half way from `c` to white.
fn pale(c: [u8; 3]) -> [u8; 3] {
    c.map(|v| ((v as u16 + 255) / 2) as u8)
}

/// The cell each cytoplasm particle is inside (by its ring's polygon), for
/// colouring the cells by their own index.
fn cell_of_particles(geo: &Geometry, polys: &[Vec<DVec2>], s: &State) -> Vec<Option<usize>> {
    let boxes: Vec<(DVec2, DVec2)> = polys
        .iter()
        .map(|p| {
            p.iter()
                .fold((p[0], p[0]), |(lo, hi), &q| (lo.min(q), hi.max(q)))
        })
        .collect();
    (0..s.len())
        .map(|i| {
            if s.kind[i] != Kind::Cytoplasm as u32 {
                return None;
            }
            polys.iter().zip(&boxes).position(|(poly, (lo, hi))| {
                let c = 0.5 * (*lo + *hi);
                let q = c + geo.delta(s.pos[i], c);
                q.cmpge(*lo).all() && q.cmple(*hi).all() && crate::scene::seed::inside(poly, q)
            })
        })
        .collect()
}

fn ramp(t: f64) -> [u8; 3] {
    // Blue → cyan → yellow → red.
    let t = t.clamp(0.0, 1.0);
    let (r, g, b) = if t < 1.0 / 3.0 {
        (0.0, 3.0 * t, 1.0)
    } else if t < 2.0 / 3.0 {
        (3.0 * t - 1.0, 1.0, 2.0 - 3.0 * t)
    } else {
        (1.0, 3.0 - 3.0 * t, 0.0)
    };
    [(255.0 * r) as u8, (255.0 * g) as u8, (255.0 * b) as u8]
}

/// Maps box coordinates to pixels (y up).
struct View {
    lo: [f64; 2],
    scale: f64,
    height: u32,
    off: [f64; 2],
}

impl View {
    fn px(&self, p: DVec2) -> (f64, f64) {
        (
            self.off[0] + (p[0] - self.lo[0]) * self.scale,
            self.height as f64 - (self.off[1] + (p[1] - self.lo[1]) * self.scale),
        )
    }
}

/// One filled shape of a frame, in pixels (y down): the set of pixels whose
/// centres lie within `r` of the segment `a`-`b` (a disk when `a = b`). Both
/// rasterisers fill exactly this set, in order, later shapes on top.
#[derive(Debug, Clone, Copy)]
pub struct Shape {
    /// One end.
    pub a: [f64; 2],
    /// The other end.
    pub b: [f64; 2],
    /// Radius.
    pub r: f64,
    /// Colour.
    pub col: [u8; 3],
}

/// Everything a frame shows, laid out in pixels; rasterised by
/// [`rasterise`] on the CPU or by `gpu::render::FrameRenderer` on the GPU.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Width and height, pixels.
    pub size: (u32, u32),
    /// Particles, then membrane segments, then marker nodes.
    pub shapes: Vec<Shape>,
    /// Width of the colour bar at the right (0: colouring by kind).
    pub bar: u32,
    /// Simulated time, for the label.
    pub time: f64,
    /// What the colour bar shows and its range over the moving particles
    /// (`None`: colouring by kind).
    pub scale: Option<(&'static str, f64, f64)>,
}

/// Width of the colour bar for a colouring, pixels.
fn bar_width(color: ColorBy) -> u32 {
    if color == ColorBy::Kind {
        0
    } else {
        24
    }
}

/// The default frame size: 1200 pixels wide, as tall as the box (walls
/// included) needs beside the colour bar.
pub fn auto_size(geo: &Geometry, color: ColorBy) -> (u32, u32) {
    let aspect = (geo.hi[1] - geo.lo[1]) / (geo.hi[0] - geo.lo[0]);
    let w = 1200u32;
    let h = ((w - bar_width(color)) as f64 * aspect).round();
    (w, h.clamp(64.0, 4800.0) as u32)
}

/// Lay out one frame of the state; `walls`: the outline of the walls drawn
/// inside the box (`Solid::outline`), drawn over the particles. Several
/// cells coloured by kind each take their own colour.
pub fn layout(
    geo: &Geometry,
    rings: &[Ring],
    s: &State,
    size: (u32, u32),
    (color, dx): (ColorBy, f64),
    walls: &[[DVec2; 2]],
) -> Layout {
    let (w, h) = size;
    let bar = bar_width(color);
    let ext = [geo.hi[0] - geo.lo[0], geo.hi[1] - geo.lo[1]];
    let scale = ((w - bar) as f64 / ext[0]).min(h as f64 / ext[1]);
    let view = View {
        lo: geo.lo,
        scale,
        height: h,
        off: [0.0, 0.5 * (h as f64 - ext[1] * scale)],
    };
    let px = |p: DVec2| {
        let (x, y) = view.px(p);
        [x, y]
    };
    let field: Vec<f64> = match color {
        ColorBy::Speed => s
            .vel
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1]).sqrt())
            .collect(),
        ColorBy::Pressure => s.p.clone(),
        ColorBy::Kind => Vec::new(),
    };
    let moving = |i: usize| Kind::from_u32(s.kind[i]).is_moving();
    let (fmin, fmax) = (0..s.len())
        .filter(|&i| !field.is_empty() && moving(i))
        .fold((f64::MAX, f64::MIN), |(a, b), i| {
            (a.min(field[i]), b.max(field[i]))
        });
    let mut shapes = Vec::with_capacity(s.len() + 128);
    let r = (0.45 * dx * scale).max(0.6);
    let slots = s.slots();
    let polys: Vec<Vec<DVec2>> = rings
        .iter()
        .map(|ring| ring_polygon(geo, ring, &slots, s))
        .collect();
    let own = color == ColorBy::Kind && rings.len() > 1;
    let cell_of = if own {
        cell_of_particles(geo, &polys, s)
    } else {
        Vec::new()
    };
    for i in 0..s.len() {
        let k = s.kind[i] as usize;
        let col = match cell_of.get(i).copied().flatten() {
            Some(c) => pale(CELL_COLORS[c % 8]),
            None if field.is_empty() || !moving(i) => KIND_COLORS[k.min(3)],
            None => ramp((field[i] - fmin) / (fmax - fmin).max(1e-30)),
        };
        let c = px(s.pos[i]);
        shapes.push(Shape { a: c, b: c, r, col });
    }
    for w in walls {
        shapes.push(Shape {
            a: px(w[0]),
            b: px(w[1]),
            r: (0.15 * dx * scale).max(0.6),
            col: OUTLINE_COLOR,
        });
    }
    for (index, poly) in polys.iter().enumerate() {
        let n = poly.len();
        let membrane = if own {
            CELL_COLORS[index % 8]
        } else {
            MEMBRANE_COLOR
        };
        // Each copy the periodic box shows (a ring across the seam appears on both sides).
        let shifts: Vec<f64> = if geo.periodic_x {
            vec![-geo.length, 0.0, geo.length]
        } else {
            vec![0.0]
        };
        for sh in shifts {
            for k in 0..n {
                shapes.push(Shape {
                    a: px(dvec2(poly[k][0] + sh, poly[k][1])),
                    b: px(dvec2(poly[(k + 1) % n][0] + sh, poly[(k + 1) % n][1])),
                    r: (0.25 * dx * scale).max(0.7),
                    col: membrane,
                });
            }
            let m = px(dvec2(poly[0][0] + sh, poly[0][1]));
            shapes.push(Shape {
                a: m,
                b: m,
                r: (0.7 * dx * scale).max(2.5),
                col: MARKER_COLOR,
            });
        }
    }
    let scale = match color {
        ColorBy::Kind => None,
        ColorBy::Speed => Some(("speed (U)", fmin, fmax)),
        ColorBy::Pressure => Some(("p (ρ0 U²)", fmin, fmax)),
    };
    Layout {
        size,
        shapes,
        bar,
        time: s.time,
        scale,
    }
}

/// Fill one shape (the pixels whose centres lie within `r` of the segment).
fn fill(img: &mut RgbImage, sh: &Shape) {
    let (w, h) = img.dimensions();
    let lo = [sh.a[0].min(sh.b[0]) - sh.r, sh.a[1].min(sh.b[1]) - sh.r];
    let hi = [sh.a[0].max(sh.b[0]) + sh.r, sh.a[1].max(sh.b[1]) + sh.r];
    if hi[0] < 0.0 || hi[1] < 0.0 || lo[0] >= w as f64 || lo[1] >= h as f64 {
        return;
    }
    let (x0, x1) = (
        lo[0].floor().max(0.0) as u32,
        (hi[0].ceil() as u32).min(w - 1),
    );
    let (y0, y1) = (
        lo[1].floor().max(0.0) as u32,
        (hi[1].ceil() as u32).min(h - 1),
    );
    let ab = [sh.b[0] - sh.a[0], sh.b[1] - sh.a[1]];
    let ab2 = (ab[0] * ab[0] + ab[1] * ab[1]).max(1e-12);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let p = [x as f64 + 0.5 - sh.a[0], y as f64 + 0.5 - sh.a[1]];
            let t = ((p[0] * ab[0] + p[1] * ab[1]) / ab2).clamp(0.0, 1.0);
            let d = [p[0] - t * ab[0], p[1] - t * ab[1]];
            if d[0] * d[0] + d[1] * d[1] <= sh.r * sh.r {
                img.put_pixel(x, y, Rgb(sh.col));
            }
        }
    }
}

/// Rasterise a layout's shapes on the CPU, onto white.
pub fn rasterise(l: &Layout) -> RgbImage {
    let mut img = RgbImage::from_pixel(l.size.0, l.size.1, Rgb([255, 255, 255]));
    for sh in &l.shapes {
        fill(&mut img, sh);
    }
    img
}

/// The colour bar (its quantity, maximum and minimum written beside it) and
/// the time label, drawn over a rasterised frame.
pub fn decorate(img: &mut RgbImage, l: &Layout) {
    let (w, h) = l.size;
    let size = (h / 40).clamp(12, 28);
    if l.bar > 0 {
        for y in 0..h {
            let t = 1.0 - y as f64 / h as f64;
            for x in (w - l.bar + 6)..(w - 4) {
                img.put_pixel(x, y, image::Rgb(ramp(t)));
            }
        }
    }
    if let Some((what, lo, hi)) = l.scale {
        let right = |s: &str| (w - l.bar) as i32 - crate::plot::text_width(s, size) as i32 - 6;
        let (top, bottom) = (
            format!("{what}: max {}", crate::plot::num(hi)),
            format!("min {}", crate::plot::num(lo)),
        );
        crate::plot::label(img, &top, (right(&top), 4), size);
        let low = h as i32 - (1.1 * size as f64) as i32 - 6;
        crate::plot::label(img, &bottom, (right(&bottom), low), size);
    }
    crate::plot::label(img, &format!("t = {:.3} a/U", l.time), (6, 4), size);
}

/// Draw one frame of the state on the CPU.
pub fn render(
    geo: &Geometry,
    rings: &[Ring],
    s: &State,
    size: (u32, u32),
    color: ColorBy,
    dx: f64,
) -> RgbImage {
    let l = layout(geo, rings, s, size, (color, dx), &[]);
    let mut img = rasterise(&l);
    decorate(&mut img, &l);
    img
}

/// Draw and write `DIR/frames/frame_NNNNNN.png`.
pub fn write_frame(dir: &Path, index: usize, img: &RgbImage) -> Result<()> {
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).map_err(|e| Error::Io {
        path: frames.display().to_string(),
        reason: e.to_string(),
    })?;
    let path = frames.join(format!("frame_{index:06}.png"));
    img.save(&path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}
