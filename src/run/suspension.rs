//! `metrics.suspension` of `summary.json`, for scenes with `[suspension]`:
//! the tube hematocrit and the cell-free layer at each wall, each a mean
//! over the later half of the run's observations with its standard error.

use super::Row;
use crate::state::Ring;
use serde::Serialize;

/// A mean and its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mean {
    /// The mean over the later half's observations.
    pub mean: f64,
    /// Its standard error by batch means: the observations in 8 consecutive
    /// batches, the spread of the batch means over √8 (neighbouring
    /// observations are correlated, so the observations' own spread would
    /// understate it).
    pub standard_error: f64,
}

/// The suspension's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SuspensionSummary {
    /// Tube hematocrit `H_T`: the cells' area over the fluid's area.
    pub tube_hematocrit: Mean,
    /// The cell-free layer at the bottom wall (`y = 0`) and at the top
    /// (`y = height`): the distance from the wall to the nearest membrane
    /// node, in `a`.
    pub cell_free_layer: [Mean; 2],
    /// Observations the means are taken over.
    pub observations: usize,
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

/// The figures over the later half of `rows` (time ≥ half the last row's).
pub fn summarize(rows: &[Row], rings: &[Ring], fluid_area: f64, height: f64) -> SuspensionSummary {
    let end = rows.last().map_or(0.0, |r| r.time);
    let late: Vec<&Row> = rows.iter().filter(|r| r.time >= 0.5 * end).collect();
    let area = |r: &Row| {
        r.cells
            .iter()
            .zip(rings)
            .map(|(c, ring)| ring.area0 * (1.0 + c.area_change))
            .sum::<f64>()
    };
    let lowest = |r: &Row| {
        r.cells
            .iter()
            .flat_map(|c| c.node_offsets.iter().map(move |o| c.centroid.y + o.y))
            .fold(f64::MAX, f64::min)
    };
    let highest = |r: &Row| {
        r.cells
            .iter()
            .flat_map(|c| c.node_offsets.iter().map(move |o| c.centroid.y + o.y))
            .fold(f64::MIN, f64::max)
    };
    let h_t: Vec<f64> = late.iter().map(|r| area(r) / fluid_area).collect();
    let bottom: Vec<f64> = late.iter().map(|r| lowest(r)).collect();
    let top: Vec<f64> = late.iter().map(|r| height - highest(r)).collect();
    SuspensionSummary {
        tube_hematocrit: mean(&h_t),
        cell_free_layer: [mean(&bottom), mean(&top)],
        observations: late.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
