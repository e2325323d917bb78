//! # geardyn-flow
//!
//! Event-driven integration of piecewise-linear, periodically time-varying systems
//!
//! ```text
//! z' = A_s(t) z,   A_s(t + T) = A_s(t),   s = region (contact state of every clearance)
//! ```
//!
//! | item | role |
//! |---|---|
//! | [`PwlSystem`] | the system: augmented matrices per region, clearances, period |
//! | [`magnus`] | Magnus `Omega` of order 4 and 6 on Gauss–Legendre nodes |
//! | [`expm`] | Padé scaling-and-squaring `exp(A)`, Taylor `exp(A) v` |
//! | [`Engine`] | cell propagators per region (each computed on first use, reused every period; [`Propagators`] hands them to a later engine of the same system), crossings, saltation, monodromy |
//! | kernels | for systems affine in one scalar ([`PwlSystem::affine_parts`]): sixth-order cells with one commutator on fixed-size matrices, one exponential for a time-invariant region |
//! | [`floquet`] | Floquet multipliers of a monodromy: one type, spectral radius, stability |
//! | [`steady`] | march to a steady state, detect period k |
//! | [`root`] | the one bracketing root finder (Illinois, bisection mode) |
//! | [`sweep`] | the carry-sweep: each point from the previous point's final state |
//! | [`measures`] | exact extrema, averages and samples of recorded segments |
//!
//! A region whose matrix does not depend on time is integrated exactly (to rounding): the
//! Magnus series then reduces to `Omega = h A`.

#![warn(missing_docs)]

pub mod count;
mod engine;
mod error;
pub mod expm;
pub mod floquet;
pub mod kernel;
pub mod lyapunov;
pub mod magnus;
pub mod measures;
mod options;
pub mod root;
pub mod steady;
pub mod sweep;
mod system;

pub use engine::{Advance, Crossing, Engine, FlowState, FlowStats, Propagators, Record, Segment};
pub use error::FlowError;
pub use magnus::MagnusOrder;
pub use options::{FlowOptions, TOL_MIN};
pub use steady::{march_to_steady, Event, Marcher, Periodicity, Steady, SteadyOptions};
pub use system::{
    state_of, uniform_region, with_state, Clearance, PwlSystem, Region, BACK, DRIVE, FREE,
};
