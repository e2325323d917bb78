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
//! | [`GearProblem`] | a gear case as a [`geardyn_cont::PeriodicProblem`] in any named parameter |
//! | [`branch()`], [`core_branch`], [`period_doubling_branch`] | branches of periodic orbits with their special points, serialisable as [`Branch`] |
//! | [`jumps()`], [`jumps_of`] | the jumps of a frequency range and where they land |
//! | [`floquet_map`] | Floquet maps of gear cases: a region of a gear system as a [`geardyn_stability::LtvFamily`], every axis value checked |
//! | [`Plane`] | a gear case as a [`geardyn_cont::PlaneProblem`] in two named parameters |
//! | [`trace_curves`] | the curves of special points of a chart and the regimes beside them |
//! | [`paper`] | the paper's figure jobs: sweeps, branches, time histories, physical figures, bifurcation diagrams |
//! | [`Solver`] | the engine and steady-state settings of a run |
//! | [`AnalysisError`] | every failure, naming where it happened, with [`AnalysisError::is_bad_input`] |

#![warn(missing_docs)]

pub mod branch;
pub mod curves;
mod error;
pub mod floquet_map;
pub mod jumps;
mod landing;
mod orbit;
pub mod paper;
pub mod plane;
pub mod problem;
pub mod regime;
pub mod response;
pub mod simulation;
mod solver;
pub mod sweep;

pub use branch::{
    branch, branch_from_pd, core_branch, multipliers_at, period_doubling_branch, start_orbit,
    to_branch, Branch, BranchOptions, BranchPoint, SpecialPoint,
};
pub use curves::{test_function, trace_curves, CurveOptions, CurveSet, CurveStats, Regime};
pub use error::{chain_message, AnalysisError, AxisValueError};
pub use jumps::{jumps, jumps_of, Jump, JumpKind, Jumps};
pub use plane::Plane;
pub use problem::{GearProblem, GearSummary, RECHOOSE};
pub use response::{Measures, Response};
pub use solver::Solver;
