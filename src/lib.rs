//! rbc-sph: a 2D smoothed-particle-hydrodynamics model of red blood cells in
//! capillary flows, after *A particle model of erythrocytes* (cubic-spline kernel,
//! density summation, Tait EOS, Morris viscosity, the two-step explicit
//! scheme, Monaghan's artificial stress; a membrane of Skalak springs with
//! element-bending-group bending about the biconcave rest shape).
//!
//! Flow of data: a [`scene::Scene`] (TOML) is seeded into a [`state::State`];
//! its [`plan::Plan`] lists the stages and Δt limits the scene needs; a
//! [`backend::Backend`] steps it; [`run::run`] observes and writes outputs.

pub mod analysis;
pub mod backend;
pub mod bench;
pub mod blood;
pub mod cpu;
pub mod error;
pub mod figure;
pub mod gpu;
pub mod output;
pub mod params;
pub mod physics;
pub mod plan;
pub mod plot;
pub mod run;
pub mod scene;
pub mod skin;
pub mod stability;
pub mod state;
pub mod sweep;
pub mod validate;

pub use backend::Backend;
pub use error::{Error, Result};
pub use plan::Plan;
pub use scene::Scene;

/// What build produced a result: recorded in `summary.json` and `bench --json`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BuildInfo {
    /// The crate version.
    pub version: &'static str,
    /// The git commit (`-dirty` when the tracked files differed from it;
    /// `unknown` outside a git checkout).
    pub commit: &'static str,
}

impl BuildInfo {
    /// This binary's.
    pub fn this() -> BuildInfo {
        BuildInfo {
            version: env!("CARGO_PKG_VERSION"),
            commit: env!("RBC_SPH_COMMIT"),
        }
    }
}
