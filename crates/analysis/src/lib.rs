//! # geardyn-analysis
//!
//! Everything gear-specific that combines the generic numerical crates
//! (`geardyn-flow`, `geardyn-cont`, `geardyn-stability`) with the gear models of
//! `geardyn-model`: steady responses, sweeps, regime grids, branches and jumps, Floquet
//! maps and regime charts of gear cases, and the paper's figure jobs. It returns numbers;
//! drawing and the command line live in the `geardyn` binary.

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
