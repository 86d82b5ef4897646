//! The suspension's figures, for scenes with `[suspension]`: each
//! observation's (the suspension's columns of `metrics.csv`,
//! [`crate::output::SUSPENSION_COLUMNS`]) and their
//! means over the later half of the run with standard errors
//! (`metrics.suspension` of `summary.json`).

use super::observers::RunContext;
use super::Row;
use crate::analysis::{self, CellShape};
use crate::scene::seed::perimeter_area;
use crate::scene::suspension::fluid_area;
use crate::scene::{CellSpec, Flow, SceneFile};
use crate::state::{DVec2, State};
use serde::{Deserialize, Serialize};

/// A mean and its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mean {
    /// The mean over the later half's observations.
    #[serde(deserialize_with = "nan_if_null")]
    pub mean: f64,
    /// Its standard error by batch means: the observations in 8 consecutive
    /// batches, the spread of the batch means over √8 (neighbouring
    /// observations are correlated, so the observations' own spread would
    /// understate it).
    #[serde(deserialize_with = "nan_if_null")]
    pub standard_error: f64,
}

/// The suspension's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuspensionSummary {
    /// The channel's width (`domain.height`), in `a`.
    pub width: f64,
    /// The hematocrit the cells were placed at (`suspension.hematocrit`).
    #[serde(deserialize_with = "nan_if_null")]
    pub target_hematocrit: f64,
    /// Tube hematocrit `H_T`: the cells' area over the fluid's area.
    pub tube_hematocrit: Mean,
    /// Discharge hematocrit `H_D`: the cells' flux over the fluid's.
    pub discharge_hematocrit: Mean,
    /// `H_T / H_D` (the Fåhræus ratio), the mean of each observation's ratio.
    pub tube_over_discharge: Mean,
    /// Relative apparent viscosity `η_rel = Q_0 / Q` (plane channels
    /// without blocks; `Q_0` the plasma-only flow rate under the same body
    /// force, exact).
    pub relative_viscosity: Option<Mean>,
    /// The cells' mean velocity over the fluid's (the mean over cells).
    pub cell_velocity_ratio: Mean,
    /// The cell-free layer at the bottom wall (`y = 0`) and at the top
    /// (`y = height`): the distance from the wall to the nearest membrane
    /// node, in `a`.
    pub cell_free_layer: [Mean; 2],
    /// The hematocrit across the channel.
    pub hematocrit_profile: Profile,
    /// Whether the later half is steady, by the rule of [`Steady`].
    pub steady: Steady,
    /// Scenes with stiffened and normal cells: each group's distance to the
    /// nearer wall.
    pub margination: Option<Margination>,
    /// Observations the means are taken over.
    pub observations: usize,
}

/// The stiffened cells' distance to the nearer wall against the normal
/// cells', each the later half's mean of the group's mean centroid distance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Margination {
    /// The normal cells'.
    pub normal: Mean,
    /// The stiffened cells'.
    pub stiff: Mean,
    /// Both groups' distances at the first observation (normal, stiff).
    /// The placement spreads the stiff cells over the distances, but a few
    /// cells on a lattice's rows cannot match the normal ones' mean exactly,
    /// so the measure is each group's drift from here.
    pub initial: [f64; 2],
    /// How much farther the stiff cells have moved towards the walls than
    /// the normal ones, over its standard error:
    /// `((normal - normal₀) - (stiff - stiff₀)) / √(SE_normal² + SE_stiff²)`
    /// (the first observation's distances exact); positive where the stiff
    /// cells marginate.
    #[serde(deserialize_with = "nan_if_null")]
    pub z: f64,
}

/// The hematocrit across the channel: the share of each horizontal strip
/// (`bins` of them, wall to wall) that lies inside cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Each strip's centre, in `a`.
    pub y: Vec<f64>,
    /// Each strip's mean over the later half.
    #[serde(deserialize_with = "nans_if_null")]
    pub mean: Vec<f64>,
    /// Its standard error.
    #[serde(deserialize_with = "nans_if_null")]
    pub standard_error: Vec<f64>,
}

/// The steady-state rule: the later half's first and second halves agree on
/// `quantity` (`η_rel` where the scene has it, else `H_T/H_D`) within three
/// standard errors of their difference (each half's own by batch means).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Steady {
    /// The quantity the rule reads.
    pub quantity: String,
    /// Its means over the later half's first and second halves.
    pub halves: [Mean; 2],
    /// `|difference| / its standard error` (NaN with too few observations).
    #[serde(deserialize_with = "nan_if_null")]
    pub z: f64,
    /// `z ≤ 3`.
    pub steady: bool,
}

/// One observation of a suspension (scenes with `[suspension]`): what the
/// suspension's columns of `metrics.csv` write.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SuspensionRow {
    /// `H_T`: the cells' polygon areas over the fluid's area.
    pub tube_hematocrit: f64,
    /// `H_D`: `Σ A_c U_c / Σ (m/ρ) u_x`, `U_c` each cell's mean velocity
    /// ([`analysis::cell_velocities`]).
    pub discharge_hematocrit: f64,
    /// The flow rate per unit depth, `Σ (m/ρ) u_x / L`.
    pub flow_rate: f64,
    /// `Q_0 / Q` (plane channels without blocks).
    pub relative_viscosity: Option<f64>,
    /// The mean over cells of `U_c / U`, `U` the fluid's mean velocity.
    pub cell_velocity_ratio: f64,
    /// Distance from each wall to the nearest membrane node.
    pub cell_free_layer: [f64; 2],
    /// The hematocrit in each strip across the channel.
    pub profile: Vec<f64>,
    /// The mean distance from a cell's centroid to the nearer wall, over
    /// the normal cells and over the stiffened ones (`None` for a group
    /// with no cell).
    #[serde(default)]
    pub wall_distance: [Option<f64>; 2],
}

/// Measure the suspension in state `s`, its cells' polygons `polys` and
/// shapes `cells`.
pub fn measure(
    ctx: &RunContext,
    polys: &[Vec<DVec2>],
    cells: &[CellShape],
    s: &State,
) -> SuspensionRow {
    let (scene, geo) = (ctx.scene, &ctx.geo);
    let file = &scene.file;
    let height = file.domain.height;
    let areas: Vec<f64> = cells.iter().map(|c| c.area).collect();
    let (u_cells, [flux, volume]) = analysis::cell_velocities(scene, (geo, ctx.rings, polys), s);
    let mean_u = flux / volume;
    let ys = || {
        cells
            .iter()
            .flat_map(|c| c.node_offsets.iter().map(move |o| c.centroid.y + o.y))
    };
    let flow_rate = flux / file.domain.length;
    let plain = file.walls.block.is_empty();
    let relative_viscosity = match file.flow {
        Flow::Channel { mean_velocity } if plain => Some(mean_velocity * height / flow_rate),
        _ => None,
    };
    let bins = file.suspension.as_ref().map_or(20, |s| s.profile_bins) as usize;
    SuspensionRow {
        tube_hematocrit: areas.iter().sum::<f64>() / fluid_area(file, scene.raster.as_ref()),
        discharge_hematocrit: areas.iter().zip(&u_cells).map(|(a, u)| a * u).sum::<f64>() / flux,
        flow_rate,
        relative_viscosity,
        cell_velocity_ratio: u_cells.iter().sum::<f64>() / (u_cells.len() as f64 * mean_u),
        cell_free_layer: [
            ys().fold(f64::MAX, f64::min),
            height - ys().fold(f64::MIN, f64::max),
        ],
        profile: strip_shares(polys, [file.domain.length, height], bins),
        wall_distance: [false, true].map(|stiff| {
            let d: Vec<f64> = cells
                .iter()
                .zip(&file.cell)
                .filter(|(_, spec)| is_stiff(spec) == stiff)
                .map(|(c, _)| c.centroid.y.min(height - c.centroid.y))
                .collect();
            (!d.is_empty()).then(|| d.iter().sum::<f64>() / d.len() as f64)
        }),
    }
}

/// A stiffened cell: its shear or bending modulus scaled.
fn is_stiff(spec: &CellSpec) -> bool {
    spec.shear_scale != 1.0 || spec.stiffness_scale != 1.0
}

/// The share of each of `bins` equal strips of the box `[0, length) ×
/// [0, height]` inside the polygons: the area below each strip's edges by
/// clipping, differenced, over the strip's area.
pub fn strip_shares(polys: &[Vec<DVec2>], [length, height]: [f64; 2], bins: usize) -> Vec<f64> {
    let below = |c: f64| polys.iter().map(|p| area_below(p, c)).sum::<f64>();
    let edges: Vec<f64> = (0..=bins)
        .map(|k| below(height * k as f64 / bins as f64))
        .collect();
    let strip = length * height / bins as f64;
    edges.windows(2).map(|w| (w[1] - w[0]) / strip).collect()
}

/// The area of `poly` below the line `y = c`: one Sutherland-Hodgman clip
/// against the half-plane, then the seeding's shoelace.
fn area_below(poly: &[DVec2], c: f64) -> f64 {
    let n = poly.len();
    let mut clipped: Vec<DVec2> = Vec::with_capacity(n + 2);
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        if a.y <= c {
            clipped.push(a);
        }
        if (a.y <= c) != (b.y <= c) {
            let t = (c - a.y) / (b.y - a.y);
            clipped.push(DVec2::new(a.x + t * (b.x - a.x), c));
        }
    }
    perimeter_area(&clipped).1.abs()
}

/// `summary.json` writes a non-finite number as `null`; read it back as NaN.
pub fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`nan_if_null`] for each number of a list.
fn nans_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v = Vec::<Option<f64>>::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// Batches of the standard error.
const BATCHES: usize = 8;

/// The mean of `v` and its batch-means standard error (NaN with fewer
/// observations than batches).
pub fn mean(v: &[f64]) -> Mean {
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n.max(1) as f64;
    if n < BATCHES {
        return Mean {
            mean,
            standard_error: f64::NAN,
        };
    }
    let size = n / BATCHES;
    let means: Vec<f64> = (0..BATCHES)
        .map(|b| v[b * size..(b + 1) * size].iter().sum::<f64>() / size as f64)
        .collect();
    let m = means.iter().sum::<f64>() / BATCHES as f64;
    let var = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (BATCHES - 1) as f64;
    Mean {
        mean,
        standard_error: (var / BATCHES as f64).sqrt(),
    }
}

/// The figures over the later half of `rows` (time ≥ half the last
/// row's); rows without a suspension's figures (none in a run of a
/// `[suspension]` scene) are passed over.
pub fn summarize(rows: &[Row], file: &SceneFile) -> SuspensionSummary {
    let height = file.domain.height;
    let end = rows.last().map_or(0.0, |r| r.time);
    let late: Vec<&SuspensionRow> = rows
        .iter()
        .filter(|r| r.time >= 0.5 * end)
        .filter_map(|r| r.suspension.as_ref())
        .collect();
    let of =
        |f: &dyn Fn(&SuspensionRow) -> f64| mean(&late.iter().map(|r| f(r)).collect::<Vec<_>>());
    let eta = late.iter().all(|r| r.relative_viscosity.is_some()) && !late.is_empty();
    let bins = late.first().map_or(0, |r| r.profile.len());
    let profile: Vec<Mean> = (0..bins).map(|k| of(&|r| r.profile[k])).collect();
    let (quantity, series): (&'static str, Vec<f64>) = if eta {
        (
            "relative_viscosity",
            late.iter()
                .map(|r| r.relative_viscosity.unwrap_or(f64::NAN))
                .collect(),
        )
    } else {
        (
            "tube_over_discharge",
            late.iter()
                .map(|r| r.tube_hematocrit / r.discharge_hematocrit)
                .collect(),
        )
    };
    SuspensionSummary {
        width: height,
        target_hematocrit: file.suspension.as_ref().map_or(f64::NAN, |s| s.hematocrit),
        tube_hematocrit: of(&|r| r.tube_hematocrit),
        discharge_hematocrit: of(&|r| r.discharge_hematocrit),
        tube_over_discharge: of(&|r| r.tube_hematocrit / r.discharge_hematocrit),
        relative_viscosity: eta.then(|| of(&|r| r.relative_viscosity.unwrap_or(f64::NAN))),
        cell_velocity_ratio: of(&|r| r.cell_velocity_ratio),
        cell_free_layer: [of(&|r| r.cell_free_layer[0]), of(&|r| r.cell_free_layer[1])],
        hematocrit_profile: Profile {
            y: (0..bins)
                .map(|k| height * (k as f64 + 0.5) / bins as f64)
                .collect(),
            mean: profile.iter().map(|m| m.mean).collect(),
            standard_error: profile.iter().map(|m| m.standard_error).collect(),
        },
        steady: steady(quantity, &series),
        margination: margination(&late, rows.iter().find_map(|r| r.suspension.as_ref())),
        observations: late.len(),
    }
}

/// [`Margination`] over the later half's rows, where both groups have cells.
fn margination(late: &[&SuspensionRow], first: Option<&SuspensionRow>) -> Option<Margination> {
    let group = |g: usize| -> Option<Mean> {
        let d: Option<Vec<f64>> = late.iter().map(|r| r.wall_distance[g]).collect();
        d.filter(|d| !d.is_empty()).map(|d| mean(&d))
    };
    let (normal, stiff) = (group(0)?, group(1)?);
    let se = (normal.standard_error.powi(2) + stiff.standard_error.powi(2)).sqrt();
    let first = first?.wall_distance;
    let initial = [first[0]?, first[1]?];
    let drift = (normal.mean - initial[0]) - (stiff.mean - initial[1]);
    Some(Margination {
        normal,
        stiff,
        initial,
        z: drift / se,
    })
}

/// [`Steady`] for `series` (the later half's observations).
fn steady(quantity: &str, series: &[f64]) -> Steady {
    let (a, b) = series.split_at(series.len() / 2);
    let halves = [mean(a), mean(b)];
    let se = (halves[0].standard_error.powi(2) + halves[1].standard_error.powi(2)).sqrt();
    let z = (halves[0].mean - halves[1].mean).abs() / se;
    Steady {
        quantity: quantity.into(),
        halves,
        z,
        steady: z <= 3.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square from y = 0.25 to 1.25 in a 2 × 2 box, four strips of
    /// 0.5: it fills 0.25, 0.5 and 0.25 of the first three strips' height
    /// over half the box's length; a diamond's clipped halves sum to its area.
    #[test]
    fn strip_shares_clip_the_polygons_exactly() {
        let sq = vec![
            DVec2::new(0.0, 0.25),
            DVec2::new(1.0, 0.25),
            DVec2::new(1.0, 1.25),
            DVec2::new(0.0, 1.25),
        ];
        let s = strip_shares(&[sq], [2.0, 2.0], 4);
        let want = [0.25, 0.5, 0.25, 0.0];
        for (got, want) in s.iter().zip(want) {
            assert!((got - want).abs() < 1e-12, "{s:?}");
        }
        let diamond = vec![
            DVec2::new(0.0, -1.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(-1.0, 0.0),
        ];
        assert!((area_below(&diamond, 0.0) - 1.0).abs() < 1e-12);
        assert!((area_below(&diamond, 0.5) - 1.75).abs() < 1e-12);
        assert_eq!(area_below(&diamond, -2.0), 0.0);
    }

    /// The batch means: 8 batches of two, alternating 1 and 3 within each
    /// batch, have equal means, so no error; batches of 1, 1 and 3, 3
    /// alternating give means 1, 3, …: SE = std(1, 3, …)/√8.
    #[test]
    fn batch_means_standard_error() {
        let flat: Vec<f64> = (0..16)
            .map(|k| if k % 2 == 0 { 1.0 } else { 3.0 })
            .collect();
        let m = mean(&flat);
        assert_eq!(m.mean, 2.0);
        assert_eq!(m.standard_error, 0.0);
        let steps: Vec<f64> = (0..16)
            .map(|k| if (k / 2) % 2 == 0 { 1.0 } else { 3.0 })
            .collect();
        let m = mean(&steps);
        let sd = (8.0 * 1.0 / 7.0f64).sqrt();
        assert!((m.standard_error - sd / 8f64.sqrt()).abs() < 1e-12, "{m:?}");
        assert!(
            mean(&[1.0, 2.0]).standard_error.is_nan(),
            "too few observations"
        );
    }
}
