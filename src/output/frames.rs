//! PNG frames: particles coloured by kind (or speed, or pressure, with a
//! colour bar), each membrane as a closed curve with its marker node, the
//! simulated time written in the corner. Drawn from the state either backend
//! reads back, so `--backend cpu` and `--backend gpu` give the same picture.

use crate::analysis::ring_polygon;
use crate::error::{Error, Result};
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
    fn px(&self, p: [f64; 2]) -> (f64, f64) {
        (
            self.off[0] + (p[0] - self.lo[0]) * self.scale,
            self.height as f64 - (self.off[1] + (p[1] - self.lo[1]) * self.scale),
        )
    }
}

fn disk(img: &mut RgbImage, c: (f64, f64), r: f64, col: [u8; 3]) {
    let (w, h) = img.dimensions();
    let (x0, x1) = (
        (c.0 - r).floor().max(0.0) as u32,
        ((c.0 + r).ceil() as u32).min(w.saturating_sub(1)),
    );
    let (y0, y1) = (
        (c.1 - r).floor().max(0.0) as u32,
        ((c.1 + r).ceil() as u32).min(h.saturating_sub(1)),
    );
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (dx, dy) = (x as f64 + 0.5 - c.0, y as f64 + 0.5 - c.1);
            if dx * dx + dy * dy <= r * r {
                img.put_pixel(x, y, Rgb(col));
            }
        }
    }
}

fn line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), width: f64, col: [u8; 3]) {
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) * 2.0)
        .ceil()
        .max(1.0) as usize;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        disk(
            img,
            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)),
            width,
            col,
        );
    }
}

/// 3×5 digits and a few signs, for the time label.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        '=' => [0, 7, 0, 7, 0],
        't' => [2, 7, 2, 2, 3],
        'e' => [7, 5, 7, 4, 7],
        '-' => [0, 0, 7, 0, 0],
        _ => [0, 0, 0, 0, 0],
    }
}

/// Write `s` (digits, `.`, `=`, `t`, `e`, `-`) at pixel `(x0, y0)`, `px` pixels per font pixel.
pub fn text(img: &mut RgbImage, s: &str, x0: u32, y0: u32, px: u32) {
    // A white box behind the label keeps it readable over particles.
    let (bw, bh) = ((s.chars().count() as u32 * 4 + 1) * px, 7 * px);
    for y in y0.saturating_sub(px)..(y0 + bh).min(img.height()) {
        for x in x0.saturating_sub(px)..(x0 + bw).min(img.width()) {
            img.put_pixel(x, y, Rgb([255, 255, 255]));
        }
    }
    for (k, c) in s.chars().enumerate() {
        let g = glyph(c);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..3 {
                if bits & (4 >> col) != 0 {
                    for dy in 0..px {
                        for dx in 0..px {
                            let (x, y) = (
                                x0 + (k as u32 * 4 + col) * px + dx,
                                y0 + row as u32 * px + dy,
                            );
                            if x < img.width() && y < img.height() {
                                img.put_pixel(x, y, Rgb([0, 0, 0]));
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Draw one frame of the state.
pub fn render(
    geo: &Geometry,
    rings: &[Ring],
    s: &State,
    size: (u32, u32),
    color: ColorBy,
    dx: f64,
) -> RgbImage {
    let (w, h) = size;
    let bar = if color == ColorBy::Kind { 0 } else { 24 };
    let ext = [geo.hi[0] - geo.lo[0], geo.hi[1] - geo.lo[1]];
    let scale = ((w - bar) as f64 / ext[0]).min(h as f64 / ext[1]);
    let view = View {
        lo: geo.lo,
        scale,
        height: h,
        off: [0.0, 0.5 * (h as f64 - ext[1] * scale)],
    };
    let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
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
    let r = (0.45 * dx * scale).max(0.6);
    for i in 0..s.len() {
        let k = s.kind[i] as usize;
        let col = if field.is_empty() || !moving(i) {
            KIND_COLORS[k.min(3)]
        } else {
            ramp((field[i] - fmin) / (fmax - fmin).max(1e-30))
        };
        disk(&mut img, view.px(s.pos[i]), r, col);
    }
    let slots = s.slots();
    for ring in rings {
        let poly = ring_polygon(geo, ring, &slots, s);
        let n = poly.len();
        // Draw each copy the periodic box shows (a ring across the seam appears on both sides).
        let shifts: Vec<f64> = if geo.periodic_x {
            vec![-geo.length, 0.0, geo.length]
        } else {
            vec![0.0]
        };
        for sh in shifts {
            for k in 0..n {
                let a = [poly[k][0] + sh, poly[k][1]];
                let b = [poly[(k + 1) % n][0] + sh, poly[(k + 1) % n][1]];
                line(
                    &mut img,
                    view.px(a),
                    view.px(b),
                    (0.25 * dx * scale).max(0.7),
                    MEMBRANE_COLOR,
                );
            }
            disk(
                &mut img,
                view.px([poly[0][0] + sh, poly[0][1]]),
                (0.7 * dx * scale).max(2.5),
                MARKER_COLOR,
            );
        }
    }
    if bar > 0 {
        for y in 0..h {
            let t = 1.0 - y as f64 / h as f64;
            for x in (w - bar + 6)..(w - 4) {
                img.put_pixel(x, y, Rgb(ramp(t)));
            }
        }
    }
    let px = (h / 120).max(2);
    text(&mut img, &format!("t={:.3}", s.time), 4, 4, px);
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
