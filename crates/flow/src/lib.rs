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
//!
//! ## A system of your own
//!
//! A dead-zone oscillator `x'' + 2 zeta x' + g(x) = 0` with `g(x) = x - b` above `b`,
//! `0` in `|x| <= b`, `x + b` below `-b`: augmented state `[x, v, 1]`, one clearance.
//! Released at `x = 0` with velocity `v0`, it flies freely (`x'' = -2 zeta x'`) and meets
//! `x = b` at `t* = -ln(1 - 2 zeta b / v0) / (2 zeta)`; the engine locates that crossing.
//! Once at rest inside the dead zone (an equilibrium of the free region), the
//! multipliers of the free region's flow are 1 and `exp(-2 zeta T)`.
//!
//! ```
//! use geardyn_flow::floquet::Multipliers;
//! use geardyn_flow::{state_of, Clearance, Engine, FlowOptions, PwlSystem, Record, Region, FREE};
//! use nalgebra::{DMatrix, DVector};
//!
//! struct DeadZone { zeta: f64, period: f64, gap: [Clearance; 1] }
//!
//! impl PwlSystem for DeadZone {
//!     fn dim(&self) -> usize { 3 }
//!     fn n_phys(&self) -> usize { 2 }
//!     fn period(&self) -> f64 { self.period }
//!     fn clearances(&self) -> &[Clearance] { &self.gap }
//!     fn matrix(&self, region: Region, _t: f64, a: &mut DMatrix<f64>) {
//!         a.fill(0.0);
//!         a[(0, 1)] = 1.0;
//!         a[(1, 1)] = -2.0 * self.zeta;
//!         let s = state_of(region, 0); // +1 above b, -1 below -b, FREE inside
//!         if s != FREE {
//!             a[(1, 0)] = -1.0;
//!             a[(1, 2)] = self.gap[0].half_gap * f64::from(s);
//!         }
//!     }
//!     fn set_aux(&self, _t: f64, z: &mut DVector<f64>) { z[2] = 1.0; }
//!     fn max_frequency(&self) -> f64 { 1.0 }
//!     fn is_time_invariant(&self) -> bool { true }
//! }
//!
//! let (zeta, b, v0) = (0.05, 0.5, 1.0);
//! let sys = DeadZone { zeta, period: 1.0, gap: [Clearance::symmetric(0, b)] };
//! let mut engine = Engine::new(&sys, FlowOptions::default())?;
//! let mut st = engine.state(&[0.0, v0], 0)?;
//! let rec = Record { segments: false, monodromy: true };
//! let adv = engine.advance(&mut st, 1, rec)?;
//! let t_star = -(1.0 - 2.0 * zeta * b / v0).ln() / (2.0 * zeta);
//! assert!((adv.crossings[0].t - t_star).abs() < 1e-10, "{:?}", adv.crossings[0]);
//! assert_eq!((adv.crossings[0].from, adv.crossings[0].to), (0, 1));
//!
//! // at rest in the dead zone: multipliers 1 and exp(-2 zeta T) of the free flow
//! let mut rest = engine.state(&[0.0, 0.0], 0)?;
//! let m = engine.advance(&mut rest, 1, rec)?.monodromy.expect("recorded");
//! let mu = Multipliers::from_monodromy(&engine.physical_block(&m))?;
//! assert!((mu.spectral_radius() - 1.0).abs() < 1e-12);
//! let smallest = mu.pairs().iter().map(|p| p[0].hypot(p[1])).fold(1.0, f64::min);
//! assert!((smallest - (-2.0 * zeta * 1.0_f64).exp()).abs() < 1e-12);
//! # Ok::<(), geardyn_flow::FlowError>(())
//! ```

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
mod series;
pub mod steady;
pub mod sweep;
mod system;

pub use engine::{Advance, Crossing, Engine, FlowState, FlowStats, Propagators, Record, Segment};
pub use error::FlowError;
pub use magnus::MagnusOrder;
pub use options::{FlowOptions, TOL_MIN};
pub use steady::{march_to_steady, Event, Marcher, Periodicity, Steady, SteadyOptions};
pub use system::{
    state_of, uniform_region, with_state, Clearance, Frozen, PwlSystem, Region, BACK, DRIVE, FREE,
};
