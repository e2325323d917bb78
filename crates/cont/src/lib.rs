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
//! | [`floquet`] | multipliers (faer), stability, test functions |
//! | [`switching`] | branch switching at a period doubling |
//! | [`samples`] | reference problems with closed forms |
//! | [`gear`] | the adapter to `geardyn-model` and the CLI entry points [`branch`], [`jumps`] |
//!
//! The core modules (`problem`, `shooting`, `palc`, `floquet`, `switching`, `linalg`)
//! do not use `geardyn-model`; only [`gear`] does.

mod error;
pub mod floquet;
pub mod gear;
pub mod linalg;
pub mod palc;
mod problem;
pub mod samples;
pub mod shooting;
pub mod switching;

pub use error::ContError;
pub use gear::{
    branch, jumps, Branch, BranchOptions, BranchPoint, GearProblem, Jump, JumpKind, Jumps,
    SpecialPoint,
};
pub use palc::{continuation, ContOptions, CoreBranch, SpecialKind, Stop};
pub use problem::{OrbitInfo, PeriodicProblem, Propagation};
pub use shooting::{NewtonOptions, Solution};
