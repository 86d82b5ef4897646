//! The one interface the CLI, tests and benchmarks step a simulation through.

use crate::error::Result;
use crate::plan::Plan;
use crate::state::State;

/// A way of stepping a scene: the CPU reference or the GPU.
pub trait Backend {
    /// `"cpu"` or `"gpu"`.
    fn name(&self) -> &'static str;
    /// The device that runs it (CPU model and threads, or the GPU adapter).
    fn adapter(&self) -> String;
    /// The Plan it runs (each path's own `resolution.sort_every` default).
    fn plan(&self) -> &Plan;
    /// Set the time step used by later steps.
    fn set_dt(&mut self, dt: f64);
    /// Take `steps` steps.
    fn advance(&mut self, steps: u64) -> Result<()>;
    /// The current state (any order; particles carry ids).
    fn state(&mut self) -> State;
    /// Wall seconds spent in each stage so far, by stage name.
    fn stage_seconds(&self) -> Vec<(String, f64)>;
    /// Device seconds of the steps advanced, where the backend keeps a
    /// device clock (a GPU with timestamp queries, asked to).
    fn device_seconds(&self) -> Option<f64> {
        None
    }
    /// Calls of `advance` done again with a sort before every evaluation
    /// because a particle outran the neighbour grid's skin
    /// (`resolution.sort_every > 1`).
    fn redone(&self) -> u64 {
        0
    }
    /// Dependent device operations (dispatches, clears, copies) encoded so
    /// far, where the backend has a device.
    fn dependent_operations(&self) -> Option<u64> {
        None
    }
    /// The most neighbour candidates a particle had in a call so far, and
    /// how many a list holds, where the backend keeps fixed lists (the GPU).
    fn candidate_room(&self) -> Option<(u32, u32)> {
        None
    }
}
