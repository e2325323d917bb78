//! # geardyn-cont
//!
//! Periodic orbits of periodically forced piecewise-linear systems by shooting,
//! pseudo-arclength continuation in any scalar parameter, Floquet multipliers, special
//! points (fold, period doubling, Neimark–Sacker, grazing), jumps, and branch switching
//! at period doublings.
//!
//! ```text
//! G(x, lambda) = phi_{mT}(x; lambda) - x = 0,    G_x = Phi - I (exact monodromy)
//! ```
//!
//! | item | role |
//! |---|---|
//! | [`PeriodicProblem`] | what the core sees: set a parameter, propagate over m periods with the monodromy |
//! | [`shooting`] | Newton, `G_lambda` by central differences, bordered corrector, tangent |
//! | [`palc`] | pseudo-arclength continuation, step control, special-point location |
//! | [`floquet`] | multipliers (`geardyn_flow::floquet::Multipliers`), test functions |
//! | [`switching`] | branch switching at a period doubling |
//! | [`samples`] | reference problems with closed forms |
//! | [`curves`] | two-parameter continuation of fold, period-doubling, Neimark–Sacker and grazing curves behind [`PlaneProblem`], codimension-two points |
//!
//! The crate knows no model: the gear models' adapter (a [`PeriodicProblem`] and a
//! [`PlaneProblem`] of a gear case), branches and jumps in named parameters and their
//! JSON live in `geardyn-analysis`.
//!
//! ## Continuation on a sample problem
//!
//! The fixed points of the logistic map `x -> r x (1 - x)` ([`samples::LogisticMap`]):
//! `x* = 1 - 1/r` with multiplier `2 - r`, so the branch loses stability by a period
//! doubling at `r = 3` exactly (closed forms, May 1976).
//!
//! ```
//! use geardyn_cont::palc::{continuation, solve_at};
//! use geardyn_cont::samples::LogisticMap;
//! use geardyn_cont::{ContOptions, SpecialKind, Stop};
//! use nalgebra::DVector;
//!
//! let opts = ContOptions::default();
//! let mut map = LogisticMap { r: 2.5 };
//! // the start by Newton from a guess, then pseudo-arclength towards increasing r
//! let start = solve_at(&mut map, &DVector::from_element(1, 0.5), 1, &opts.newton)?;
//! let guide = DVector::from_vec(vec![0.0, 1.0]); // (dx, dr): move r up
//! let br = continuation(&mut map, start, &guide, (2.5, 3.4), 1, &opts);
//! assert_eq!(br.stop, Stop::Completed);
//! for pt in &br.points {
//!     assert!((pt.x[0] - (1.0 - 1.0 / pt.param)).abs() < 1e-10);
//!     assert_eq!(pt.stable, pt.param < 3.0);
//! }
//! let pd = &br.specials[0];
//! assert_eq!((br.specials.len(), pd.kind), (1, SpecialKind::PeriodDoubling));
//! assert!((pd.point.param - 3.0).abs() < 1e-9, "{}", pd.point.param);
//! # Ok::<(), geardyn_cont::ContError>(())
//! ```
//!
//! ## Tolerances (defaults)
//!
//! | what | rule |
//! |---|---|
//! | shooting residual | `|phi_{mT}(x) - x|_inf <= 1e-11 (1 + |x|_inf)` ([`NewtonOptions::tol`]) |
//! | `G_lambda` | in the corrector a forward difference from the iterate's own period map, `h = 1e-7 (1 + |lambda|)` (one propagation); reused inside one corrector while the iterate moves less than `1e-6 (1 + |u|_inf)`; the first corrector step of a continuation step uses `G_lambda` extrapolated along the branch (`shooting::corrector`), a step at fixed parameter none until the solution; starting points (`solve_at`) central differences, `h = 1e-5 (1 + |lambda|)` |
//! | corrector | at the predictor's parameter value (natural parameter: every Newton iterate shares one parameter value, so the gear model's cell propagators are computed once per step) while the last tangent's parameter component is `>= 0.3`; pseudo-arclength otherwise, so folds are always met by pseudo-arclength |
//! | special points | Illinois (`geardyn_flow::root`) on arclength until the parameter bracket is `<= 1e-11` and the arclength bracket `<= 1e-7` (each reported with its `param_bracket`) |
//! | step control | reject when Newton fails, the tangent turns by more than `acos(0.97)` or the corrected point lies more than `0.5 ds` from the predictor; adapt towards 0.12 rad per step, and by `sqrt(0.2 / r)` when a multiplier's distance from +1, -1 or the unit circle shrank by the fraction `r` over the step; a trial whose test functions (or grazing margins) dip towards zero inside the step, by the parabola through the last three points, is cut to end at the dip (a pair of special points is never stepped over); `1e-7 <= ds <= 0.08` |
//! | integrator (gear models) | the engine's `FlowOptions::tol` (1e-12) chooses the cell count at an accepted point (searched from the last count, `Engine::new_near`) once the parameter has moved more than `0.01 (1 + |lambda|)` from where it was last chosen (a continuation step's Newton iterates move further on the count in use); it is held fixed until the next, so the period map is smooth in `lambda` |
//!
//! Measured on Fig. 4 (eps = 0.2; `cargo test --release -p geardyn-analysis --test
//! convergence -- --nocapture`): halving the integrator tolerance from 1e-12 moves the
//! two folds by 3.1e-15 and 6.4e-14 (from 1e-10: 2.3e-13 and 7.7e-12).

#![warn(missing_docs)]

pub mod curves;
mod error;
pub mod floquet;
pub mod linalg;
pub mod palc;
mod problem;
pub mod samples;
pub mod shooting;
pub mod switching;

pub use curves::PlaneProblem;
pub use error::{ContError, ProblemError};
pub use palc::{
    continuation, continuation_until, ContOptions, ContStats, CoreBranch, Observer, Point,
    Progress, Special, SpecialKind, Stop, StopCheck,
};
pub use problem::{OrbitInfo, PeriodicProblem, Propagation};
pub use shooting::{NewtonOptions, Solution};
