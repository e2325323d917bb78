//! # geardyn-analysis
//!
//! Everything gear-specific that combines the generic numerical crates
//! (`geardyn-flow`, `geardyn-cont`, `geardyn-stability`) with the gear models of
//! `geardyn-model`: steady responses, sweeps, regime grids, branches and jumps, Floquet
//! maps and regime charts of gear cases, and the paper's figure jobs. It returns numbers;
//! drawing and the command line live in the `geardyn` binary.
//!
//! | item | role |
//! |---|---|
//! | [`response`] | steady-state measures (`p_a`, `p_m`, ...) of one orbit, sampled time histories |
//! | [`simulation`] | one run: steady state from a start and a sampled history, on one engine |
//! | [`sweep`] | carry-sweeps in any parameter, stopping at or skipping a failed point |
//! | [`regime`] | regime grids: contact, multi-valuedness and periodicity per cell of a two-parameter grid, by sweeps |
//! | [`paper`] | the paper's figure jobs: sweeps, branches, time histories, physical figures, bifurcation diagrams |
//! | [`Solver`] | the engine and steady-state settings of a run |
//! | [`AnalysisError`] | every failure, naming where it happened |

#![warn(missing_docs)]

mod error;
pub mod paper;
pub mod regime;
pub mod response;
pub mod simulation;
mod solver;
pub mod sweep;

pub use error::AnalysisError;
pub use response::{Measures, Response};
pub use solver::Solver;
