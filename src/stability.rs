//! Blow-up detection at each observation: non-finite values, supersonic
//! speed, density error past a bound, a membrane segment stretched past a
//! bound, a particle through a wall. Stops the run with a typed error naming
//! step, time, particle, cause and the limit most likely violated.

use crate::error::{Error, Result};
use crate::plan::Plan;
use crate::run::Row;
use crate::scene::Scene;
use crate::state::Ring;

/// Density error past which the weakly compressible model has broken down.
/// The sound speed is chosen for 1 %; membrane nodes at a freshly seeded rim
/// tip (radius ≈ 1.6 dx at the paper's resolution) start near 30 % and relax
/// within 0.1 a/U, so the detector's bound sits above that transient.
pub const MAX_DENSITY_ERROR: f64 = 0.5;
/// Membrane stretch `l/l0` past which the ring can no longer hold fluid (2h ≈ 2.4 l0).
pub const MAX_STRETCH: f64 = 2.5;

fn tightest(plan: &Plan) -> String {
    plan.limits
        .iter()
        .min_by(|a, b| a.dt.total_cmp(&b.dt))
        .map(|l| format!("{} Δt ≤ {:.3e} (Δt was {:.3e})", l.name, l.dt, plan.dt))
        .unwrap_or_default()
}

/// Check one observation.
pub fn check(scene: &Scene, plan: &Plan, rings: &[Ring], row: &Row) -> Result<()> {
    let f = &row.flow;
    let blow = |particle: u32, cause: String, limit: String| Error::BlowUp {
        step: row.step,
        time: row.time,
        particle,
        cause,
        limit,
    };
    if let Some(id) = f.non_finite {
        return Err(blow(
            id,
            "non-finite position, velocity or density".into(),
            tightest(plan),
        ));
    }
    if f.max_speed > scene.sound_speed {
        return Err(blow(
            f.fastest,
            format!(
                "speed {:.3e} exceeds the sound speed {:.3e}",
                f.max_speed, scene.sound_speed
            ),
            tightest(plan),
        ));
    }
    // In the EDAC scheme the density is only the particles' volumes, not the
    // pressure: pairs of particles crowd it up (past 2 ρ0 in Taylor-Green, as
    // in PySPH's EDAC) while the flow stays right, so it bounds nothing there.
    if !plan.edac && f.max_density_error > MAX_DENSITY_ERROR {
        return Err(blow(
            f.densest,
            format!(
                "density error {:.3} exceeds {MAX_DENSITY_ERROR}",
                f.max_density_error
            ),
            plan.limits
                .iter()
                .find(|l| l.name == "acoustic")
                .map(|l| format!("acoustic Δt ≤ {:.3e}", l.dt))
                .unwrap_or_default(),
        ));
    }
    for (i, c) in row.cells.iter().enumerate() {
        if c.max_stretch > MAX_STRETCH {
            return Err(blow(
                rings
                    .get(i)
                    .map(|r| r.first_id + c.max_stretch_node as u32)
                    .unwrap_or(0),
                format!(
                    "cell {i}: a membrane segment is stretched to {:.2} l0 (bound {MAX_STRETCH})",
                    c.max_stretch
                ),
                plan.limits
                    .iter()
                    .find(|l| l.name == "springs")
                    .map(|l| format!("springs Δt ≤ {:.3e}", l.dt))
                    .unwrap_or_default(),
            ));
        }
    }
    if let Some(c) = row.crossing {
        return Err(blow(
            rings.get(c.cell).map_or(0, |r| r.first_id + c.node as u32),
            format!(
                "membranes crossed: node {} of cell {} is inside cell {}",
                c.node, c.cell, c.inside
            ),
            tightest(plan),
        ));
    }
    if f.wall_crossings > 0 {
        return Err(blow(
            0,
            format!("{} particles went through a wall", f.wall_crossings),
            tightest(plan),
        ));
    }
    Ok(())
}
