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
//! | [`basins`] | basins of attraction at one W: the attractor of every initial state of a grid, the distinct attractors, their fractions |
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
//!
//! ## Steady states and sweeps against the closed form
//!
//! Heavily loaded and with a constant mesh stiffness (`eps = 0`, `F_m = 1 > F_ah`), the
//! teeth never separate and the gear pair is the linear oscillator
//! `p'' + 2 zeta p' + p = F_m + b + F_ah W^2 cos W t`: `p_a = F_ah W^2 / |1 - W^2 + 2 i zeta W|`.
//!
//! ```
//! use geardyn_analysis::response::steady_response;
//! use geardyn_analysis::sweep::{sweep, SweepSpec};
//! use geardyn_flow::{FlowOptions, SteadyOptions};
//! use geardyn_model::{Case, GearSystem};
//!
//! let case = Case::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json"))?;
//! let params = case.params.with("eps", 0.0)?.with("fm", 1.0)?;
//! let (zeta, fah) = (params.get("zeta")?, params.get("fah")?);
//! let amplitude = |w: f64| fah * w * w / ((1.0 - w * w).powi(2) + (2.0 * zeta * w).powi(2)).sqrt();
//! let (flow, steady) = (FlowOptions::default(), SteadyOptions::default());
//!
//! // one steady state, marched from the static state
//! let sys = GearSystem::new(&params.with("omega", 0.8)?)?;
//! let r = steady_response(&sys, &sys.static_state(), &flow, &steady)?;
//! assert!((r.p_a - amplitude(0.8)).abs() < 1e-8 * amplitude(0.8));
//! assert!((r.p_m - (1.0 + 1.0)).abs() < 1e-8); // F_m + b
//!
//! // a sweep in W, each point from the previous one's final state
//! let spec = SweepSpec { params: &params, param: "omega", flow: &flow, steady: &steady };
//! let ws = [0.5, 0.9, 1.0, 1.1, 1.5];
//! let points = sweep(&spec, &ws, None, &mut || {}).map_err(|f| f.error)?;
//! for (w, r) in ws.iter().zip(&points) {
//!     assert!((r.p_a - amplitude(*w)).abs() < 1e-8 * amplitude(*w), "W = {w}");
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Branches and jumps
//!
//! The branch of Fig. 4 (eps = 0.2) in W: its multipliers obey Liouville's formula
//! `mu_1 mu_2 = exp(-2 zeta T)`, `T = 2 pi / W` (the damping is constant), and its two
//! folds that end a stable branch are the jumps (the README's table).
//!
//! ```
//! use geardyn_analysis::{branch, jumps, BranchOptions, JumpKind};
//! use geardyn_model::Case;
//!
//! let case = Case::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json"))?;
//! let opts = BranchOptions::default();
//! let br = branch(&case.params, "omega", 0.5, 1.0, &opts)?;
//! for pt in &br.points {
//!     let [(a, b), (c, d)] = [0, 1].map(|k| (pt.multipliers[k][0], pt.multipliers[k][1]));
//!     let det = (a * c - b * d, a * d + b * c); // mu_1 mu_2
//!     let liouville = (-2.0 * 0.05 * 2.0 * std::f64::consts::PI / pt.value).exp();
//!     assert!((det.0 - liouville).abs() < 1e-7 * liouville && det.1.abs() < 1e-9);
//! }
//! assert!(br.special_points.iter().any(|sp| sp.kind == geardyn_cont::SpecialKind::Fold));
//!
//! let js = jumps(&case.params, 0.5, 1.0, &opts)?.jumps;
//! let at = |kind| js.iter().find(|j| j.kind == kind).map(|j| j.omega).unwrap();
//! assert!((at(JumpKind::UpSweep) - 0.7561953713).abs() < 1e-9);
//! assert!((at(JumpKind::DownSweep) - 0.6054594069).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod basins;
pub mod branch;
pub mod cascade;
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
pub use cascade::{
    cascade, switched_branch, Cascade, CascadeBranch, CascadeJump, Doubling, MAX_CASCADE_DEPTH,
};
pub use curves::{test_function, trace_curves, CurveOptions, CurveSet, CurveStats, Regime};
pub use error::{chain_message, AnalysisError, AxisValueError};
pub use jumps::{jumps, jumps_of, jumps_of_branch, Jump, JumpKind, Jumps};
pub use plane::Plane;
pub use problem::{GearProblem, GearSummary, RECHOOSE};
pub use response::{Measures, Response};
pub use solver::Solver;
