//! `rbc-sph figure`: paper-style figures from a run's outputs: a strip of
//! the frames nearest the paper's snapshot times (Fig. 3, 4, 6, 9), plots of the
//! metrics against time, velocity profiles against the exact solution for
//! the validation flows, and an overlay of the final membrane shapes of
//! several runs (a parameter study, Fig. 5 and 8).

use crate::error::{Error, Result};
use crate::output::FLOW_COLUMNS;
use crate::plot;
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

/// Read a CSV file of numbers as named columns (an empty or unparsable
/// field reads as NaN).
fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let mut r = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(|e| io(path, e))?;
    let head: Vec<String> = r
        .headers()
        .map_err(|e| io(path, e))?
        .iter()
        .map(String::from)
        .collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| io(path, e))?;
        rows.push(rec.iter().map(|v| v.parse().unwrap_or(f64::NAN)).collect());
    }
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
    let time = col(FLOW_COLUMNS[0].0).unwrap_or(0);
    let t: Vec<f64> = rows.iter().map(|r| r[time]).collect();
    let mut panels = Vec::new();
    for &(name, label, scale) in PANELS {
        let Some(c) = col(name) else { continue };
        let points: Vec<(f64, f64)> = rows
            .iter()
            .zip(&t)
            .map(|(r, &ti)| (ti, scale * r.get(c).copied().unwrap_or(f64::NAN)))
            .collect();
        if points.iter().any(|p| p.1.is_finite()) {
            let reference = paper_value(scene, name).map(|(v, what)| (scale * v, what.to_string()));
            panels.push(plot::Panel {
                label: label.to_string(),
                points,
                reference,
            });
        }
    }
    if !panels.is_empty() {
        let p = dir.join("metrics.png");
        let x_label = if col("cell0_aspect_ratio").is_some() {
            "t (a/U)"
        } else {
            "t (scene units)"
        };
        save(&plot::panels(&panels, x_label).map_err(|e| io(&p, e))?, &p)?;
        out.push(p);
    }
    if let Some(p) = split_figure(dir, &summary)? {
        out.push(p);
    }
    if dir.join("profiles.csv").exists() {
        let p = dir.join("profiles.png");
        save(&plot_profiles(&dir.join("profiles.csv"), &p)?, &p)?;
        out.push(p);
    }
    Ok(out)
}

/// `split.png` for a run with `[observe] split` and `parent`: the first
/// daughter's share of the cells against its share of the flow, measured
/// (with its standard error), beside Pries et al. 1990's phase-separation
/// law for the run's widths and parent hematocrit, and the diagonal of no
/// separation.
fn split_figure(dir: &Path, summary: &serde_json::Value) -> Result<Option<PathBuf>> {
    let split = &summary["metrics"]["split"];
    let Some(at) = split["pries_at"].as_array() else {
        return Ok(None);
    };
    let widths: Vec<f64> = at[0]
        .as_array()
        .map(|w| w.iter().filter_map(|v| v.as_f64()).collect())
        .unwrap_or_default();
    let (Ok(d), Some(h_d)) = (<[f64; 3]>::try_from(widths), at[1].as_f64()) else {
        return Ok(None);
    };
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let (fq, fe, se) = (
        num(&split["flow_fraction"]["mean"]),
        num(&split["cell_fraction"]["mean"]),
        num(&split["cell_fraction"]["standard_error"]),
    );
    let name = split["sections"][0].as_str().unwrap_or("first");
    let law: Vec<(f64, f64, f64)> = (0..=200)
        .map(|k| {
            let x = k as f64 / 200.0;
            (x, crate::blood::pries_phase_separation(x, d, h_d), 0.0)
        })
        .collect();
    let curves = vec![
        plot::Curve {
            name: format!(
                "Pries 1990: {:.1}, {:.1} µm daughters of {:.1} µm, H_D {:.2}",
                d[0], d[1], d[2], h_d
            ),
            points: law,
            colour: 1,
            style: plot::CurveStyle::Reference,
        },
        plot::Curve {
            name: "no separation".into(),
            points: vec![(0.0, 0.0, 0.0), (1.0, 1.0, 0.0)],
            colour: 2,
            style: plot::CurveStyle::Reference,
        },
        plot::Curve {
            name: format!("measured ({})", summary["scene"].as_str().unwrap_or("")),
            points: vec![(fq, fe, if se.is_finite() { se } else { 0.0 })],
            colour: 0,
            style: plot::CurveStyle::Measured,
        },
    ];
    let panel = plot::StudyPanel {
        label: format!("cell fraction into {name}"),
        curves,
    };
    let p = dir.join("split.png");
    let img =
        plot::study(&[panel], &format!("flow fraction into {name}")).map_err(|e| io(&p, e))?;
    save(&img, &p)?;
    Ok(Some(p))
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

/// The `metrics.csv` columns `metrics.png` plots: the column, its axis
/// label with its unit, and the factor from the column's value to that unit.
/// (The density error away from the membrane only in scenes with cells;
/// the root mean square only in runs that wrote it.)
const PANELS: &[(&str, &str, f64)] = &[
    ("cell0_aspect_ratio", "cell 0: L/B", 1.0),
    ("cell0_inclination_deg", "cell 0: θ (°)", 1.0),
    ("cell0_perimeter_change", "cell 0: ΔP/P0 (%)", 100.0),
    ("max_density_error", "max |ρ/ρ0 − 1| (%)", 100.0),
    ("rms_density_error", "rms |ρ/ρ0 − 1| (%)", 100.0),
    ("density_error_away", "≥ 2h from a membrane (%)", 100.0),
    ("linf_error", "L∞ error (% of peak)", 100.0),
];

/// The paper's figure for a `metrics.csv` column of a scene, drawn as a
/// reference line: the tank-treading cell of Fig. 3 (L/B = 6.22, θ = 13°),
/// in the scenes that are that cell (`shear` and its coarse twin).
fn paper_value(scene: &str, column: &str) -> Option<(f64, &'static str)> {
    if !matches!(scene, "shear" | "shear-coarse") {
        return None;
    }
    match column {
        "cell0_aspect_ratio" => Some((6.22, "paper, Fig. 3")),
        "cell0_inclination_deg" => Some((13.0, "paper, Fig. 3")),
        _ => None,
    }
}

fn save(img: &RgbImage, p: &Path) -> Result<()> {
    img.save(p).map_err(|e| io(p, e))
}

/// Velocity profiles (dots) against the exact solution (lines), one colour
/// per time, from `profiles.csv` (`time,y,vx,exact`).
fn plot_profiles(path: &Path, out: &Path) -> Result<RgbImage> {
    let (_, rows) = read_csv(path)?;
    let mut times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    times.dedup();
    let profiles: Vec<plot::Profile> = times
        .iter()
        .map(|&t| {
            let sel = rows.iter().filter(|r| r[0] == t);
            plot::Profile {
                time: t,
                measured: sel.clone().map(|r| (r[2], r[1])).collect(),
                exact: sel.map(|r| (r[3], r[1])).collect(),
            }
        })
        .collect();
    plot::profiles(&profiles, ("v_x (scene units)", "y (scene units)")).map_err(|e| io(out, e))
}

/// Overlay the final membrane shapes of several runs, centred on their
/// centroids, each named by its run directory; a run may also be given as
/// its `summary.json` alone (a kept summary under `results/`), named by the
/// file's stem.
pub fn overlay(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let mut curves = Vec::new();
    for d in dirs {
        let p = if d.is_file() {
            d.clone()
        } else {
            d.join("summary.json")
        };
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
            .collect();
        let named = if d.is_file() {
            d.file_stem()
        } else {
            d.file_name()
        };
        let name = named.map_or(d.display().to_string(), |n| n.to_string_lossy().to_string());
        curves.push((name, pts));
    }
    let labels = (
        "final membrane shapes, centred on their centroids",
        "x − x_c (a)",
        "y − y_c (a)",
    );
    save(&plot::curves(&curves, labels).map_err(|e| io(out, e))?, out)
}

#[cfg(test)]
mod tests {
    use super::{paper_value, PANELS};

    /// The paper's reference lines are drawn only on the columns plotted and
    /// only in the scenes that are the paper's Fig. 3 cell.
    #[test]
    fn paper_values_only_for_plotted_columns_of_their_scene() {
        for column in ["cell0_aspect_ratio", "cell0_inclination_deg"] {
            assert!(PANELS.iter().any(|p| p.0 == column), "{column} is plotted");
            assert!(paper_value("shear", column).is_some());
            assert!(paper_value("shear-g-low", column).is_none(), "another G");
        }
        assert_eq!(
            paper_value("shear", "cell0_aspect_ratio").map(|v| v.0),
            Some(6.22)
        );
    }

    /// Every column the plots read is one `metrics.csv` writes (a renamed
    /// column would otherwise drop its panel silently).
    #[test]
    fn plotted_columns_are_written() {
        let head = crate::output::header(1, true, false, &[]);
        for (column, _, _) in PANELS {
            assert!(head.iter().any(|h| h == column), "{column} not in {head:?}");
        }
        assert_eq!(head[0], "time");
    }
}
