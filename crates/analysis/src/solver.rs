//! The solver settings of a run: engine options and steady-state detection, validated
//! by the front end and echoed into every output.

use geardyn_flow::{FlowOptions, SteadyOptions};
use serde::{Deserialize, Serialize};

/// Engine options and steady-state detection of every march of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solver {
    /// Engine options.
    pub flow: FlowOptions,
    /// Steady-state detection.
    pub steady: SteadyOptions,
}
