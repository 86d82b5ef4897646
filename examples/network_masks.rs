//! Draws the wall masks of `cases/network/` (dark = solid), each from the
//! shape written here, at the pixel size its scene gives:
//!
//! ```text
//! cargo run --release --example network_masks -- cases/network/masks
//! ```
//!
//! - `channel.png`: a straight channel 1 a wide between solid bands, the
//!   mask twin of `cases/poiseuille.toml`;
//! - `stenosis.png`: a channel 2.5 a wide narrowed by half over 4 a (a
//!   cosine bump from each wall);
//! - `loop-symmetric.png`, `loop-asymmetric.png`: a parent vessel 3.2 a
//!   wide that splits round an island into two daughters (1.92 a each, or
//!   2.56 a and 1.28 a: 1:1 and 2:1) that merge again, on a box periodic in
//!   `x`.

use image::{GrayImage, Luma};
use std::f64::consts::PI;
use std::path::Path;

/// A mask `length × height` a at `pixel` a a pixel, solid where `solid(x, y)`
/// at the pixel's centre.
fn draw(length: f64, height: f64, pixel: f64, solid: impl Fn(f64, f64) -> bool) -> GrayImage {
    let (w, h) = (
        (length / pixel).round() as u32,
        (height / pixel).round() as u32,
    );
    GrayImage::from_fn(w, h, |i, j| {
        let x = (i as f64 + 0.5) * pixel;
        let y = height - (j as f64 + 0.5) * pixel;
        Luma([if solid(x, y) { 0 } else { 255 }])
    })
}

/// A smooth step from 0 (at `s <= 0`) to 1 (at `s >= 1`).
fn ramp(s: f64) -> f64 {
    0.5 - 0.5 * (PI * s.clamp(0.0, 1.0)).cos()
}

/// The straight channel: bands 0.1 a thick, 1 a of fluid between them.
fn channel() -> GrayImage {
    draw(0.25, 1.2, 0.025, |_, y| !(0.1..1.1).contains(&y))
}

/// The stenosis: a 16 a × 3.3 a box, bands 0.4 a, a channel 2.5 a wide
/// whose walls each move in by 0.625 a (half the width in all) over
/// `x = 8 ± 2`.
fn stenosis() -> GrayImage {
    let (band, width, centre) = (0.4, 2.5, 8.0);
    draw(16.0, width + 2.0 * band, 0.05, |x, y| {
        let s = (x - centre).abs() / 2.0;
        let bump = if s < 1.0 {
            0.25 * width * 0.5 * (1.0 + (PI * s).cos())
        } else {
            0.0
        };
        y < band + bump || y > band + width - bump
    })
}

/// The loop: a 24 a × 5.76 a box with bands 0.48 a; the parent 3.2 a
/// wide, centred, widens over 2 a to the branch section 4.8 a wide (x = 6
/// to 18), where an island 0.96 a thick with round ends splits it into
/// daughters `lower` and `3.84 a - lower` wide. Every width is a whole
/// number of the loops' dx = 0.16, so the lattice keeps the daughters'
/// ratio (pixels of 0.032 a, so that no site of the lattice falls on a
/// pixel's edge).
fn bifurcation(lower: f64) -> GrayImage {
    let (band, parent, section) = (0.48, 3.2, 4.8);
    let (height, centre) = (section + 2.0 * band, band + 0.5 * section);
    let (x1, x2, taper) = (6.0, 18.0, 2.0);
    let island = 0.96;
    let (lo, hi) = (band + lower, band + lower + island);
    let mid = 0.5 * (lo + hi);
    draw(24.0, height, 0.032, move |x, y| {
        let open = ramp((x - (x1 - taper)) / taper) * ramp(((x2 + taper) - x) / taper);
        let half = 0.5 * (parent + (section - parent) * open);
        let outside = (y - centre).abs() > half;
        // The island: a stadium from x1 + 1 to x2 - 1.
        let (a, b) = (x1 + 1.0 + 0.5 * island, x2 - 1.0 - 0.5 * island);
        let cx = x.clamp(a, b);
        let in_island = ((x - cx).powi(2) + (y - mid).powi(2)).sqrt() < 0.5 * island;
        outside || in_island
    })
}

fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or("cases/network/masks".into());
    let dir = Path::new(&dir);
    std::fs::create_dir_all(dir).expect("the masks' folder");
    let masks = [
        ("channel.png", channel()),
        ("stenosis.png", stenosis()),
        ("loop-symmetric.png", bifurcation(1.92)),
        ("loop-asymmetric.png", bifurcation(1.28)),
    ];
    for (name, img) in masks {
        let path = dir.join(name);
        img.save(&path).expect("a mask written");
        println!(
            "{} ({} x {} pixels)",
            path.display(),
            img.width(),
            img.height()
        );
    }
}
