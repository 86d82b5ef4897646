//! Cross-sections (`[[observe.section]]`): what flows through a line
//! segment at each observation (the `section_*` columns of `metrics.csv`),
//! and over the later half of the run (`metrics.sections` and
//! `metrics.split` of `summary.json`).
//!
//! A section's flux is `Σ V_i (u_i · n) w(d_i)` over the moving particles
//! beside the segment (`V = m/ρ`, `n` the segment's normal, its direction
//! turned clockwise: a segment drawn upwards counts flow along `+x`; `d_i`
//! the particle's distance from the segment's line, `w` the 1D cubic
//! spline of smoothing length `2 dx`, whose sum over any lattice of
//! spacing `dx` is 1 to 0.1 %, so the estimate does not depend on where
//! the segment falls between particles); its cell flux the same over the
//! cells' particles (cytoplasm and membrane). Cells crossed counts the cells' centroids
//! through the segment along `n` (less those back), from the first
//! observation on.

use super::suspension::{mean, Mean};
use super::Row;
use crate::scene::{Scene, Section};
use crate::state::{DVec2, Geometry, Kind, State};
use serde::{Deserialize, Serialize};

/// One section at one observation.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SectionRow {
    /// Volume flux per unit depth through the segment, along its normal.
    pub flux: f64,
    /// The same over the cells' particles.
    pub cell_flux: f64,
    /// Cells' centroids through the segment so far, along the normal less
    /// against it.
    pub cells_crossed: i64,
}

/// `p - from` for a section, by the minimum image about its midpoint (so a
/// segment as long as the box still sees all of itself).
fn from_start(geo: &Geometry, sec: &Section, p: DVec2) -> DVec2 {
    let (a, b) = (DVec2::from(sec.from), DVec2::from(sec.to));
    let mid = 0.5 * (a + b);
    geo.delta(p, mid) + (mid - a)
}

/// The unit tangent and normal of a section, and its length.
fn frame(s: &Section) -> (DVec2, DVec2, f64) {
    let d = DVec2::from(s.to) - DVec2::from(s.from);
    let len = d.length();
    let t = d / len;
    (t, DVec2::new(t.y, -t.x), len)
}

/// Every section of the scene in state `s`; `centroids` the cells'
/// centroids now and at the previous observation (if any).
pub fn measure(
    scene: &Scene,
    geo: &Geometry,
    s: &State,
    centroids: (&[DVec2], Option<&Row>),
) -> Vec<SectionRow> {
    let hs = 2.0 * scene.dx();
    let (now, prev) = centroids;
    scene
        .file
        .observe
        .section
        .iter()
        .enumerate()
        .map(|(k, sec)| {
            let (t, n, len) = frame(sec);
            let (mut flux, mut cell_flux) = (0.0, 0.0);
            for i in 0..s.len() {
                let kind = Kind::from_u32(s.kind[i]);
                if !kind.is_moving() {
                    continue;
                }
                let d = from_start(geo, sec, s.pos[i]);
                let (along, off) = (d.dot(t), d.dot(n));
                if !(0.0..=len).contains(&along) || off.abs() >= 2.0 * hs {
                    continue;
                }
                let w = spline_1d(off.abs() / hs) / hs;
                let q = scene.mass_of(s.kind[i]) / s.rho[i] * s.vel[i].dot(n) * w;
                flux += q;
                if matches!(kind, Kind::Cytoplasm | Kind::Membrane) {
                    cell_flux += q;
                }
            }
            let before = prev.map_or(0, |r| r.sections[k].cells_crossed);
            let crossed: i64 = prev.map_or(0, |r| {
                r.cells
                    .iter()
                    .zip(now)
                    .map(|(c, &c1)| crossing(geo, sec, c.centroid, c1))
                    .sum()
            });
            SectionRow {
                flux,
                cell_flux,
                cells_crossed: before + crossed,
            }
        })
        .collect()
}

/// The 1D cubic spline at `q = |d| / h`, times `h` (it integrates to 1).
fn spline_1d(q: f64) -> f64 {
    let s = 2.0 / 3.0;
    if q < 1.0 {
        s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    } else if q < 2.0 {
        s * 0.25 * (2.0 - q).powi(3)
    } else {
        0.0
    }
}

/// +1 where a centroid's move from `c0` to `c1` (the shorter way round a
/// periodic box) crosses the section along its normal, -1 against it, 0
/// otherwise.
fn crossing(geo: &Geometry, sec: &Section, c0: DVec2, c1: DVec2) -> i64 {
    let (t, n, len) = frame(sec);
    let a = from_start(geo, sec, c0);
    let b = a + geo.delta(c1, c0);
    let (oa, ob) = (a.dot(n), b.dot(n));
    if (oa < 0.0) == (ob < 0.0) {
        return 0;
    }
    let at = a + (b - a) * (oa / (oa - ob));
    if !(0.0..=len).contains(&at.dot(t)) {
        return 0;
    }
    if ob > oa {
        1
    } else {
        -1
    }
}

/// A section over the later half of the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionSummary {
    /// The section's name.
    pub name: String,
    /// Flux through it.
    pub flux: Mean,
    /// The cells' flux through it.
    pub cell_flux: Mean,
    /// The cells' share of the flux, `Σ cell flux / Σ flux` (the discharge
    /// hematocrit through the section), by batch ratios.
    pub discharge_hematocrit: Mean,
    /// Cells' centroids through it over the whole run.
    pub cells_crossed: i64,
    /// The length of the segment outside the solid (the vessel's width
    /// across a section drawn from wall to wall), in `a`.
    pub open_length: f64,
}

/// How two sections (`[observe] split`, e.g. the daughters of a
/// bifurcation) share the flow and the cells over the later half.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SplitSummary {
    /// The two sections, the first the branch the fractions are of.
    pub sections: [String; 2],
    /// The first's share of the two fluxes, `Σ Q_1 / Σ (Q_1 + Q_2)`.
    pub flow_fraction: Mean,
    /// The first's share of the two cell fluxes.
    pub cell_fraction: Mean,
    /// `cell_fraction / flow_fraction`: above 1 where the first branch
    /// takes more than its share of the cells.
    pub ratio: Mean,
    /// The first's share of the cells crossed through both over the run.
    pub cells_crossed_fraction: f64,
    /// The cells crossed through each over the later half.
    pub later_cells_crossed: [i64; 2],
    /// How far the first's share of the later half's crossings lies above
    /// its flow fraction `F` in binomial standard errors,
    /// `(k/n - F) / √(F (1 - F) / n)`: as if each crossing chose its branch
    /// in proportion to the flow, independently (the same cells come round
    /// again, so this is a guide, not a test).
    pub crossing_z: f64,
    /// With `[observe] parent`: the phase-separation law's cell fraction
    /// (Pries et al. 1990, `blood::pries_phase_separation`) at the measured
    /// flow fraction, for the sections' open widths in µm (`a` = 3.9 µm)
    /// and the parent's discharge hematocrit.
    pub pries_cell_fraction: Option<f64>,
    /// The widths (daughters, then parent) and hematocrit the law was
    /// taken at.
    pub pries_at: Option<([f64; 3], f64)>,
}

/// The ratio of sums `Σ a / Σ b` of the pairs `(a, b)`, with the standard
/// error of the 8 consecutive batches' own ratios (the batch means of
/// [`mean`], for a ratio of sums).
fn batch_ratio(series: &[(f64, f64)]) -> Mean {
    batched(series.len(), |r| ratio_of_sums(&series[r]))
}

/// `Σ a / Σ b` over the pairs `(a, b)`.
fn ratio_of_sums(s: &[(f64, f64)]) -> f64 {
    let (a, b) = s.iter().fold((0.0, 0.0), |(a, b), x| (a + x.0, b + x.1));
    a / b
}

/// `f` of the whole series of `len` observations, with the standard error
/// of `f` over its 8 consecutive batches (NaN with fewer observations).
fn batched(len: usize, f: impl Fn(std::ops::Range<usize>) -> f64) -> Mean {
    let size = len / 8;
    let standard_error = if size == 0 {
        f64::NAN
    } else {
        let batches: Vec<f64> = (0..8).map(|b| f(b * size..(b + 1) * size)).collect();
        mean(&batches).standard_error
    };
    Mean {
        mean: f(0..len),
        standard_error,
    }
}

/// The length of a section outside the solid, sampled every `dx / 8`.
fn open_length(scene: &Scene, sec: &Section) -> f64 {
    let (t, _, len) = frame(sec);
    let step = scene.dx() / 8.0;
    let n = (len / step).ceil() as usize;
    let from = DVec2::from(sec.from);
    let open = (0..n)
        .filter(|&k| {
            !scene
                .solid
                .contains(from + t * ((k as f64 + 0.5) * len / n as f64))
        })
        .count();
    open as f64 * len / n as f64
}

/// The later half's rows (time ≥ half the last row's).
fn later_half(rows: &[Row]) -> Vec<&Row> {
    let end = rows.last().map_or(0.0, |r| r.time);
    rows.iter().filter(|r| r.time >= 0.5 * end).collect()
}

/// The sections' summaries.
pub fn summarize(scene: &Scene, rows: &[Row]) -> Vec<SectionSummary> {
    let late = later_half(rows);
    let last = rows.last();
    scene
        .file
        .observe
        .section
        .iter()
        .enumerate()
        .map(|(k, sec)| {
            let of = |f: fn(&SectionRow) -> f64| {
                mean(&late.iter().map(|r| f(&r.sections[k])).collect::<Vec<_>>())
            };
            let pairs: Vec<(f64, f64)> = late
                .iter()
                .map(|r| (r.sections[k].cell_flux, r.sections[k].flux))
                .collect();
            SectionSummary {
                name: sec.name.clone(),
                flux: of(|s| s.flux),
                cell_flux: of(|s| s.cell_flux),
                discharge_hematocrit: batch_ratio(&pairs),
                cells_crossed: last.map_or(0, |r| r.sections[k].cells_crossed),
                open_length: open_length(scene, sec),
            }
        })
        .collect()
}

/// The split of `[observe] split`, if the scene names one.
pub fn split(scene: &Scene, rows: &[Row]) -> Option<SplitSummary> {
    let names = scene.file.observe.split.clone()?;
    let index = |name: &str| {
        scene
            .file
            .observe
            .section
            .iter()
            .position(|s| s.name == name)
    };
    let (a, b) = (index(&names[0])?, index(&names[1])?);
    let late = later_half(rows);
    let share = |f: fn(&SectionRow) -> f64| -> Vec<(f64, f64)> {
        late.iter()
            .map(|r| {
                let (x, y) = (f(&r.sections[a]), f(&r.sections[b]));
                (x, x + y)
            })
            .collect()
    };
    let (flow, cells) = (share(|s| s.flux), share(|s| s.cell_flux));
    // The ratio of the two fractions, batch by batch.
    let ratio = batched(late.len(), |r| {
        ratio_of_sums(&cells[r.clone()]) / ratio_of_sums(&flow[r])
    });
    let flow_fraction = batch_ratio(&flow);
    let pries_at = scene.file.observe.parent.as_ref().and_then(|p| {
        let k = scene
            .file
            .observe
            .section
            .iter()
            .position(|s| &s.name == p)?;
        let sections = &scene.file.observe.section;
        let um = |s: &Section| open_length(scene, s) * crate::blood::A_MICRONS;
        let pairs: Vec<(f64, f64)> = late
            .iter()
            .map(|r| (r.sections[k].cell_flux, r.sections[k].flux))
            .collect();
        let h_d = batch_ratio(&pairs).mean;
        Some(([um(&sections[a]), um(&sections[b]), um(&sections[k])], h_d))
    });
    let pries_cell_fraction =
        pries_at.map(|(d, h)| crate::blood::pries_phase_separation(flow_fraction.mean, d, h));
    let crossed = rows.last().map_or([0, 0], |r| {
        [r.sections[a].cells_crossed, r.sections[b].cells_crossed]
    });
    // The later half's crossings: from the row before its first on.
    let first = rows.len() - late.len();
    let before = first.checked_sub(1).map_or([0, 0], |k| {
        [
            rows[k].sections[a].cells_crossed,
            rows[k].sections[b].cells_crossed,
        ]
    });
    let later_cells_crossed = [crossed[0] - before[0], crossed[1] - before[1]];
    let n = (later_cells_crossed[0] + later_cells_crossed[1]) as f64;
    let f = flow_fraction.mean;
    let crossing_z = (later_cells_crossed[0] as f64 / n - f) / (f * (1.0 - f) / n).sqrt();
    Some(SplitSummary {
        sections: names,
        flow_fraction,
        cell_fraction: batch_ratio(&cells),
        ratio,
        cells_crossed_fraction: crossed[0] as f64 / (crossed[0] + crossed[1]) as f64,
        later_cells_crossed,
        crossing_z,
        pries_cell_fraction,
        pries_at,
    })
}
