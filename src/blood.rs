//! The suspension study against measured blood: the in-vitro relations of
//! `docs/suspension.md` (Pries et al. 1992 and 1990, Deng et al. 1989) and
//! the study's table and figure, written by `rbc-sph sweep` (or `--collect`)
//! whenever its runs are suspensions.
//!
//! The relations are for 3D glass tubes (Pries) and for slits (Deng); the
//! model is 2D, so the tubes compare by trend only. Widths in µm take a
//! cell's radius `a` as [`A_MICRONS`].

use crate::error::{Error, Result};
use crate::plot::{self, Curve, CurveStyle, StudyPanel};
use crate::sweep::SweepRow;
use std::fmt::Write as _;
use std::path::Path;

/// A red cell's radius `a` in µm: a channel `W/a` wide is `3.9 W/a` µm.
pub const A_MICRONS: f64 = 3.9;

/// Relative apparent viscosity of blood in a glass tube of diameter `d` µm
/// at discharge hematocrit `h_d` (Pries, Neuhaus & Gaehtgens 1992).
pub fn pries_1992_viscosity(d: f64, h_d: f64) -> f64 {
    let eta45 = 220.0 * (-1.3 * d).exp() + 3.2 - 2.44 * (-0.06 * d.powf(0.645)).exp();
    let s = 1.0 / (1.0 + 1e-11 * d.powi(12));
    let c = (0.8 + (-0.075 * d).exp()) * (-1.0 + s) + s;
    1.0 + (eta45 - 1.0) * ((1.0 - h_d).powf(c) - 1.0) / (0.55f64.powf(c) - 1.0)
}

/// The Fåhræus ratio `H_T/H_D` in a tube of diameter `d` µm (Pries,
/// Secomb, Gaehtgens et al. 1990).
pub fn pries_1990_ratio(d: f64, h_d: f64) -> f64 {
    h_d + (1.0 - h_d) * (1.0 + 1.7 * (-0.415 * d).exp() - 0.6 * (-0.011 * d).exp())
}

/// The share of the cells that enter daughter `α` of a bifurcation that
/// takes the share `fq_b` of the blood flow: Pries et al. 1990's
/// phase-separation law in the form of Pries & Secomb 2005, for daughters
/// `d_alpha`, `d_beta` and parent `d_parent` µm wide and the parent's
/// discharge hematocrit `h_d` (`../shared/BLOOD.md`).
pub fn pries_phase_separation(fq_b: f64, [d_alpha, d_beta, d_parent]: [f64; 3], h_d: f64) -> f64 {
    let r2 = (d_alpha / d_beta).powi(2);
    let a = -13.29 * (r2 - 1.0) / (r2 + 1.0) * (1.0 - h_d) / d_parent;
    let b = 1.0 + 6.98 * (1.0 - h_d) / d_parent;
    let x0 = 0.964 * (1.0 - h_d) / d_parent;
    if fq_b <= x0 {
        return 0.0;
    }
    if fq_b >= 1.0 - x0 {
        return 1.0;
    }
    let logit = |x: f64| (x / (1.0 - x)).ln();
    let z = a + b * logit((fq_b - x0) / (1.0 - 2.0 * x0));
    1.0 / (1.0 + (-z).exp())
}

/// Slit flow at `H_D` = 0.30 (Deng, Barnes & Wang 1989): `(gap µm, H_slit/H_D)`,
/// the two values the paper's text gives.
pub const DENG_1989: [(f64, f64); 2] = [(4.1, 0.83), (7.0, 0.66)];

/// Write `suspension.csv`, `suspension.md` and `suspension.png` for the
/// rows that are suspensions (none: nothing is written), each at its
/// channel's width and target hematocrit.
pub fn write(out: &Path, rows: &[SweepRow]) -> Result<()> {
    let runs: Vec<(f64, f64, &SweepRow)> = rows
        .iter()
        .filter_map(|r| {
            let s = r.suspension.as_ref()?;
            Some((s.width, s.target_hematocrit, r))
        })
        .collect();
    if runs.is_empty() {
        return Ok(());
    }
    let (csv, mut md) = table(&runs);
    let summaries: Vec<crate::validate::suspension::StudyRun> = runs
        .iter()
        .filter_map(|&(w, h, r)| Some((w, h, r.suspension.as_ref()?)))
        .collect();
    md.push_str("\n| trend | measured | bound | verdict |\n|---|---|---|---|\n");
    for c in crate::validate::suspension::study_checks(&summaries) {
        let row = c.row();
        // The validation row without its seconds column.
        let cut = row
            .trim_end_matches('|')
            .rfind('|')
            .map_or(row.len(), |k| k + 1);
        md.push_str(&row[..cut]);
        md.push('\n');
    }
    let io = |p: &Path, e: String| Error::Io {
        path: p.display().to_string(),
        reason: e,
    };
    for (name, text) in [("suspension.csv", csv), ("suspension.md", md)] {
        std::fs::write(out.join(name), text).map_err(|e| io(&out.join(name), e.to_string()))?;
    }
    let png = out.join("suspension.png");
    figure(&runs)
        .map_err(|e| io(&png, e))?
        .save(&png)
        .map_err(|e| io(&png, e.to_string()))
}

/// The study's table: a row a run, each figure with its standard error.
fn table(runs: &[(f64, f64, &SweepRow)]) -> (String, String) {
    let mut csv = String::from("width_a,width_um,hematocrit,tube_hematocrit,tube_hematocrit_se,discharge_hematocrit,discharge_hematocrit_se,tube_over_discharge,tube_over_discharge_se,relative_viscosity,relative_viscosity_se,cell_free_layer_bottom,cell_free_layer_bottom_se,cell_free_layer_top,cell_free_layer_top_se,steady,steady_z,wall_seconds\n");
    let mut md = String::from("| width (a) | width (µm) | H | H_T | H_D | H_T/H_D | η_rel | cell-free layer (a), bottom / top | steady (z) | wall s |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for &(w, h, r) in runs {
        let Some(s) = &r.suspension else { continue };
        let eta = s
            .relative_viscosity
            .unwrap_or(crate::run::suspension::Mean {
                mean: f64::NAN,
                standard_error: f64::NAN,
            });
        let pm = |m: &crate::run::suspension::Mean, d: usize| {
            format!("{:.d$} ± {:.d$}", m.mean, m.standard_error)
        };
        let [lo, hi] = &s.cell_free_layer;
        let _ = writeln!(
            csv,
            "{w},{:.2},{h},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{:.3},{:.1}",
            w * A_MICRONS,
            s.tube_hematocrit.mean,
            s.tube_hematocrit.standard_error,
            s.discharge_hematocrit.mean,
            s.discharge_hematocrit.standard_error,
            s.tube_over_discharge.mean,
            s.tube_over_discharge.standard_error,
            eta.mean,
            eta.standard_error,
            lo.mean,
            lo.standard_error,
            hi.mean,
            hi.standard_error,
            s.steady.steady,
            s.steady.z,
            r.wall_seconds
        );
        let _ = writeln!(
            md,
            "| {w} | {:.1} | {h} | {} | {} | {} | {} | {} / {} | {} ({:.1}) | {:.0} |",
            w * A_MICRONS,
            pm(&s.tube_hematocrit, 4),
            pm(&s.discharge_hematocrit, 4),
            pm(&s.tube_over_discharge, 4),
            pm(&eta, 3),
            pm(lo, 3),
            pm(hi, 3),
            if s.steady.steady { "yes" } else { "no" },
            s.steady.z,
            r.wall_seconds
        );
    }
    (csv, md)
}

/// Three panels against the width in µm: `η_rel`, `H_T/H_D` and the
/// cell-free layer (the mean of the two walls'), a series per hematocrit
/// with error bars, the in-vitro relations dashed at the same hematocrits
/// (taken as discharge hematocrits) and Deng's slit values as points.
fn figure(runs: &[(f64, f64, &SweepRow)]) -> std::result::Result<image::RgbImage, String> {
    let mut levels: Vec<f64> = runs.iter().map(|r| r.1).collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    let widths = runs.iter().map(|r| r.0 * A_MICRONS);
    let (lo, hi) = widths.fold((f64::MAX, f64::MIN), |(a, b), w| (a.min(w), b.max(w)));
    let span: Vec<f64> = (0..=40).map(|k| lo + (hi - lo) * k as f64 / 40.0).collect();
    let measured =
        |f: &dyn Fn(&crate::run::suspension::SuspensionSummary) -> Option<(f64, f64)>| {
            levels
                .iter()
                .enumerate()
                .map(|(k, &h)| {
                    let mut points: Vec<(f64, f64, f64)> = runs
                        .iter()
                        .filter(|r| r.1 == h)
                        .filter_map(|r| {
                            let s = r.2.suspension.as_ref()?;
                            f(s).map(|(m, se)| (r.0 * A_MICRONS, m, se))
                        })
                        .collect();
                    points.sort_by(|a, b| a.0.total_cmp(&b.0));
                    Curve {
                        name: format!("this model, H = {h}"),
                        points,
                        colour: k,
                        style: CurveStyle::Measured,
                    }
                })
                .collect::<Vec<_>>()
        };
    let reference = |name: &str, f: fn(f64, f64) -> f64| {
        levels
            .iter()
            .enumerate()
            .map(|(k, &h)| Curve {
                name: format!("{name}, H_D = {h}"),
                points: span.iter().map(|&d| (d, f(d, h), 0.0)).collect(),
                colour: k,
                style: CurveStyle::Reference,
            })
            .collect::<Vec<_>>()
    };
    let mut eta = measured(&|s| s.relative_viscosity.map(|m| (m.mean, m.standard_error)));
    eta.extend(reference("Pries 1992 (tubes)", pries_1992_viscosity));
    let mut ratio = measured(&|s| {
        Some((
            s.tube_over_discharge.mean,
            s.tube_over_discharge.standard_error,
        ))
    });
    ratio.extend(reference("Pries 1990 (tubes)", pries_1990_ratio));
    ratio.push(Curve {
        name: "Deng 1989 (slits), H_D = 0.3".into(),
        points: DENG_1989.iter().map(|&(d, v)| (d, v, 0.0)).collect(),
        colour: 6,
        style: CurveStyle::Points,
    });
    let layer = measured(&|s| {
        let [a, b] = s.cell_free_layer;
        let se = 0.5 * (a.standard_error.powi(2) + b.standard_error.powi(2)).sqrt();
        Some((0.5 * (a.mean + b.mean) * A_MICRONS, se * A_MICRONS))
    });
    plot::study(
        &[
            StudyPanel {
                label: "relative apparent viscosity η_rel".into(),
                curves: eta,
            },
            StudyPanel {
                label: "H_T / H_D".into(),
                curves: ratio,
            },
            StudyPanel {
                label: "cell-free layer (µm, mean of both walls)".into(),
                curves: layer,
            },
        ],
        "channel width (µm, a = 3.9 µm)",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The phase-separation law conserves cells (the daughters' shares sum
    /// to 1 when their roles swap), splits a symmetric bifurcation evenly
    /// at an even flow split, gives the branch with more flow more than its
    /// share of cells, and sends no cells below `X0`.
    #[test]
    fn the_phase_separation_law_skims_plasma() {
        let (d, h) = ([10.0, 5.0, 12.0], 0.3);
        for fq in [0.2, 0.5, 0.7, 0.9] {
            let (a, b) = (
                pries_phase_separation(fq, d, h),
                pries_phase_separation(1.0 - fq, [d[1], d[0], d[2]], h),
            );
            assert!((a + b - 1.0).abs() < 1e-12, "{fq}: {a} + {b}");
        }
        let sym = [8.0, 8.0, 10.0];
        assert!((pries_phase_separation(0.5, sym, h) - 0.5).abs() < 1e-12);
        assert!(pries_phase_separation(0.7, sym, h) > 0.7);
        assert!(pries_phase_separation(0.3, sym, h) < 0.3);
        assert_eq!(pries_phase_separation(0.05, sym, h), 0.0);
    }

    /// The two fits give the table of values the study's references list
    /// (docs/suspension.md, from the papers), to its two decimals.
    #[test]
    fn the_fits_give_the_published_values() {
        let table = [
            (5.0, [1.16, 1.31, 1.47], [0.70, 0.75, 0.81]),
            (10.0, [1.07, 1.17, 1.33], [0.57, 0.64, 0.72]),
            (20.0, [1.13, 1.31, 1.59], [0.59, 0.66, 0.74]),
            (40.0, [1.21, 1.49, 1.92], [0.67, 0.73, 0.79]),
        ];
        for (d, eta, ratio) in table {
            for (k, h) in [0.15, 0.30, 0.45].into_iter().enumerate() {
                let e = pries_1992_viscosity(d, h);
                let r = pries_1990_ratio(d, h);
                assert!((e - eta[k]).abs() <= 0.0051, "η_rel({d}, {h}) = {e}");
                assert!((r - ratio[k]).abs() <= 0.0051, "H_T/H_D({d}, {h}) = {r}");
            }
        }
    }
}
