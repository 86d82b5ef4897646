//! `rbc-sph figure`: paper-style figures from a run's outputs: a strip of
//! the frames nearest the paper's snapshot times (Fig. 3, 4, 6, 9), plots of the
//! metrics against time, velocity profiles against the exact solution for
//! the validation flows, and an overlay of the final membrane shapes of
//! several runs (a parameter study, Fig. 5 and 8).

use crate::error::{Error, Result};
use crate::output::frames::text;
use image::{imageops, Rgb, RgbImage};
use std::path::{Path, PathBuf};

fn io(p: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: p.display().to_string(),
        reason: e.to_string(),
    }
}

/// The paper's snapshot times for a scene, by its name.
pub fn paper_times(scene: &str) -> Option<&'static [f64]> {
    if scene.starts_with("contraction") {
        Some(&[0.0, 0.641, 1.60, 1.92, 2.24, 2.88])
    } else if scene.starts_with("channel") {
        Some(&[0.0, 1.28, 3.85, 6.40, 8.95])
    } else if scene.starts_with("shear-bending") {
        // Fig. 4: kt = 3, 5 and 7.
        Some(&[0.0, 3.0, 5.0, 7.0])
    } else if scene.starts_with("shear") {
        Some(&[0.0, 2.0, 3.0, 4.0, 10.0])
    } else {
        None
    }
}

/// Read `metrics.csv` as named columns.
fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = std::fs::read_to_string(path).map_err(|e| io(path, e))?;
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    Ok((head, rows))
}

/// Every figure for one run directory; returns the files written.
pub fn figures(dir: &Path) -> Result<Vec<PathBuf>> {
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("summary.json"))
            .map_err(|e| io(&dir.join("summary.json"), e))?,
    )
    .map_err(|e| io(&dir.join("summary.json"), e))?;
    let scene = summary["scene"].as_str().unwrap_or("");
    let (head, rows) = read_csv(&dir.join("metrics.csv"))?;
    let mut out = Vec::new();
    if let Some(p) = strip(dir, scene, &rows)? {
        out.push(p);
    }
    let col = |name: &str| head.iter().position(|h| h == name);
    let t: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let mut panels: Vec<(&str, Vec<f64>)> = Vec::new();
    for (name, label) in PANELS {
        if let Some(c) = col(name) {
            let v: Vec<f64> = rows.iter().map(|r| r[c]).collect();
            if v.iter().any(|x| x.is_finite()) {
                panels.push((label, v));
            }
        }
    }
    if !panels.is_empty() {
        let img = plot_panels(&t, &panels);
        let p = dir.join("metrics.png");
        img.save(&p).map_err(|e| io(&p, e))?;
        out.push(p);
    }
    if dir.join("profiles.csv").exists() {
        let p = dir.join("profiles.png");
        plot_profiles(&dir.join("profiles.csv"))?
            .save(&p)
            .map_err(|e| io(&p, e))?;
        out.push(p);
    }
    Ok(out)
}

/// The frames nearest the paper's times, stacked (frame k shows observation k; 0 is the start).
fn strip(dir: &Path, scene: &str, rows: &[Vec<f64>]) -> Result<Option<PathBuf>> {
    let frames = dir.join("frames");
    if !frames.exists() {
        return Ok(None);
    }
    let mut avail: Vec<(usize, f64)> = std::fs::read_dir(&frames)
        .map_err(|e| io(&frames, e))?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            let k: usize = name
                .strip_prefix("frame_")?
                .strip_suffix(".png")?
                .parse()
                .ok()?;
            let t = if k == 0 {
                0.0
            } else {
                rows.get(k - 1)?.first().copied()?
            };
            Some((k, t))
        })
        .collect();
    avail.sort_by_key(|a| a.0);
    if avail.is_empty() {
        return Ok(None);
    }
    let end = avail.last().map(|a| a.1).unwrap_or(0.0);
    let times: Vec<f64> = match paper_times(scene) {
        Some(t) => t
            .iter()
            .copied()
            .filter(|&x| x <= end * (1.0 + 1e-3) + 1e-9)
            .collect(),
        None => (0..5).map(|i| end * i as f64 / 4.0).collect(),
    };
    let mut picked: Vec<usize> = times
        .iter()
        .filter_map(|&t| {
            avail
                .iter()
                .min_by(|a, b| (a.1 - t).abs().total_cmp(&(b.1 - t).abs()))
                .map(|a| a.0)
        })
        .collect();
    picked.dedup();
    let imgs: Vec<RgbImage> = picked
        .iter()
        .map(|k| {
            let p = frames.join(format!("frame_{k:06}.png"));
            image::open(&p).map(|i| i.to_rgb8()).map_err(|e| io(&p, e))
        })
        .collect::<Result<_>>()?;
    let w = imgs.iter().map(|i| i.width()).max().unwrap_or(1);
    let h: u32 = imgs.iter().map(|i| i.height() + 4).sum();
    let mut fig = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    let mut y = 0;
    for i in &imgs {
        imageops::overlay(&mut fig, i, 0, y as i64);
        y += i.height() + 4;
    }
    let p = dir.join("figure.png");
    fig.save(&p).map_err(|e| io(&p, e))?;
    Ok(Some(p))
}

/// The `metrics.csv` columns `metrics.png` plots, with their panel titles.
/// (The density error away from the membrane only in scenes with cells;
/// the root mean square only in runs that wrote it.)
const PANELS: [(&str, &str); 7] = [
    ("cell0_aspect_ratio", "CELL 0 L/B"),
    ("cell0_inclination_deg", "CELL 0 THETA (DEG)"),
    ("cell0_perimeter_change", "CELL 0 DP/P0"),
    ("max_density_error", "MAX DENSITY ERROR"),
    ("rms_density_error", "RMS DENSITY ERROR"),
    (
        "density_error_away",
        "DENSITY ERROR 2H AND MORE FROM A MEMBRANE",
    ),
    ("linf_error", "LINF ERROR"),
];

const COLORS: [[u8; 3]; 7] = [
    [30, 60, 160],
    [200, 60, 60],
    [40, 150, 60],
    [200, 140, 20],
    [120, 40, 160],
    [20, 150, 160],
    [90, 90, 90],
];

fn line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), c: [u8; 3]) {
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) * 2.0)
        .ceil()
        .max(1.0) as usize;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        if x >= 0.0 && y >= 0.0 && (x as u32) < img.width() && (y as u32) < img.height() {
            img.put_pixel(x as u32, y as u32, Rgb(c));
        }
    }
}

/// Stacked panels of series against time; each panel titled and labelled
/// with its range.
fn plot_panels(t: &[f64], panels: &[(&str, Vec<f64>)]) -> RgbImage {
    let (w, ph, m) = (720u32, 160u32, 40.0);
    let mut img = RgbImage::from_pixel(w, ph * panels.len() as u32, Rgb([255, 255, 255]));
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0).max(1e-12),
    );
    for (k, (name, v)) in panels.iter().enumerate() {
        let top = k as f64 * ph as f64;
        let fin: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        let (lo, hi) = fin
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            (lo - 1.0, lo + 1.0)
        };
        let px = |ti: f64, x: f64| {
            (
                m + (ti - t0) / (t1 - t0) * (w as f64 - 2.0 * m),
                top + ph as f64 - 20.0 - (x - lo) / (hi - lo) * (ph as f64 - 40.0),
            )
        };
        line(&mut img, px(t0, lo), px(t1, lo), [150, 150, 150]);
        line(&mut img, px(t0, lo), px(t0, hi), [150, 150, 150]);
        for i in 1..t.len() {
            if v[i - 1].is_finite() && v[i].is_finite() {
                line(
                    &mut img,
                    px(t[i - 1], v[i - 1]),
                    px(t[i], v[i]),
                    COLORS[k % COLORS.len()],
                );
            }
        }
        // The title, the range (min and max of the series), and the end time.
        text(
            &mut img,
            name,
            w / 2 - 4 * name.len() as u32,
            top as u32 + 6,
            2,
        );
        text(&mut img, &format!("{hi:.4}"), 2, top as u32 + 6, 2);
        text(&mut img, &format!("{lo:.4}"), 2, top as u32 + ph - 30, 2);
        text(
            &mut img,
            &format!("t={t1:.2}"),
            w - 90,
            top as u32 + ph - 16,
            2,
        );
    }
    img
}

/// Velocity profiles (dots) against the exact solution (lines), one colour per time.
fn plot_profiles(path: &Path) -> Result<RgbImage> {
    let (_, rows) = read_csv(path)?;
    let (w, h, m) = (560u32, 560u32, 40.0);
    let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    let vmax = rows
        .iter()
        .map(|r| r[2].abs().max(r[3].abs()))
        .fold(1e-12, f64::max);
    let ymax =
        rows.iter().map(|r| r[1]).fold(1e-12, f64::max) + rows.first().map(|r| r[1]).unwrap_or(0.0);
    let px = |v: f64, y: f64| {
        (
            m + v / vmax * (w as f64 - 2.0 * m),
            h as f64 - m - y / ymax * (h as f64 - 2.0 * m),
        )
    };
    let mut times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    times.dedup();
    for (k, &t) in times.iter().enumerate() {
        let c = COLORS[k % COLORS.len()];
        let sel: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] == t).collect();
        for pair in sel.windows(2) {
            line(
                &mut img,
                px(pair[0][3], pair[0][1]),
                px(pair[1][3], pair[1][1]),
                c,
            );
        }
        for r in &sel {
            let (x, y) = px(r[2], r[1]);
            for d in -2i32..=2 {
                for e in -2i32..=2 {
                    let (a, b) = (x + d as f64, y + e as f64);
                    if a >= 0.0 && b >= 0.0 && (a as u32) < w && (b as u32) < h {
                        img.put_pixel(a as u32, b as u32, Rgb(c));
                    }
                }
            }
        }
        text(
            &mut img,
            &format!("t={t:.4}"),
            w - 110,
            10 + 14 * k as u32,
            2,
        );
    }
    line(&mut img, px(0.0, 0.0), px(vmax, 0.0), [150, 150, 150]);
    line(&mut img, px(0.0, 0.0), px(0.0, ymax), [150, 150, 150]);
    text(&mut img, "VELOCITY", w / 2 - 32, h - 24, 2);
    text(&mut img, "Y", 8, 10, 2);
    Ok(img)
}

/// Overlay the final membrane shapes of several runs, centred on their centroids.
pub fn overlay(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let (w, h) = (900u32, 500u32);
    let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
    let scale = 110.0;
    for (k, d) in dirs.iter().enumerate() {
        let p = d.join("summary.json");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&p).map_err(|e| io(&p, e))?)
                .map_err(|e| io(&p, e))?;
        let shape = s["metrics"]["cells"][0]["shape"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        let pts: Vec<(f64, f64)> = shape
            .iter()
            .filter_map(|q| Some((q[0].as_f64()?, q[1].as_f64()?)))
            .map(|(x, y)| (w as f64 / 2.0 + scale * x, h as f64 / 2.0 - scale * y))
            .collect();
        let c = COLORS[k % COLORS.len()];
        for i in 0..pts.len() {
            line(&mut img, pts[i], pts[(i + 1) % pts.len()], c);
        }
        text(&mut img, &format!("{}", k + 1), 10 + 20 * k as u32, 10, 3);
    }
    img.save(out).map_err(|e| io(out, e))
}

#[cfg(test)]
mod tests {
    use super::PANELS;
    use crate::output::frames::drawable;

    #[test]
    fn panel_titles_use_only_drawn_glyphs() {
        // The 3×5 font draws a blank for a character it lacks; a title with
        // one would print with a gap.
        for (_, title) in PANELS {
            for c in title.chars() {
                assert!(c == ' ' || drawable(c), "{title:?}: no glyph for {c:?}");
            }
        }
    }
}
