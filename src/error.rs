//! Typed errors of the library; every message is one line.

use thiserror::Error;

/// Everything the library can fail with.
#[derive(Debug, Error)]
pub enum Error {
    /// A scene file is malformed or describes impossible physics.
    #[error("{file}: key `{key}`: {reason}")]
    Scene {
        /// The scene file.
        file: String,
        /// The dotted key at fault.
        key: String,
        /// Why.
        reason: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {reason}")]
    Io {
        /// The path.
        path: String,
        /// Why.
        reason: String,
    },
    /// The run became numerically unstable.
    #[error("blow-up at step {step}, t = {time:.6}: particle {particle}: {cause} (likely limit: {limit})")]
    BlowUp {
        /// Step number.
        step: u64,
        /// Simulated time.
        time: f64,
        /// Particle id.
        particle: u32,
        /// What was detected.
        cause: String,
        /// The Δt limit that was likely violated.
        limit: String,
    },
    /// Between two sorts of the neighbour grid the particles outran both
    /// of the skin guard's tests (`crate::skin`; `resolution.sort_every`).
    #[error("step {step}, t = {time:.6}: since the last sort of the neighbour grid a particle moved {moved:.4e}, more than the {allowed:.4e} its cells allow, and neighbours parted by up to {parted:.4e} in a band of rows, more than twice that: lower resolution.sort_every ({sort_every})")]
    Skin {
        /// `resolution.sort_every`.
        sort_every: u32,
        /// The largest displacement since the sort.
        moved: f64,
        /// What the grid allows a particle (half the cells' room beyond `2h`).
        allowed: f64,
        /// The room the band test needed (`crate::skin::Spread::band_need`).
        parted: f64,
        /// Step number.
        step: u64,
        /// Simulated time.
        time: f64,
    },
    /// The requested backend cannot run here.
    #[error("backend: {0}")]
    Backend(String),
}

/// Result with the library's error.
pub type Result<T> = std::result::Result<T, Error>;
