//! # geardyn-stability
//!
//! Floquet stability maps of parametric resonances of any linear time-varying system
//! given by its affine parts, with the tongue boundaries traced as curves:
//!
//! ```text
//! x' = (A0 + kappa(t) A1) x,   kappa(t) = 1 + sum_r e_r cos(r W t + phi_r),   M = Phi(T, 0)
//! ```
//!
//! | item | role |
//! |---|---|
//! | [`LtvFamily`], [`LtvMatrices`], [`Excitation`] | the system at each point of a plane of two named parameters (the caller's; e.g. the gear models in `geardyn-analysis`) |
//! | [`Mathieu`] | the damped Mathieu equation as a family over `(W, eps)` |
//! | [`floquet_map`] | spectral radius of `M` on a grid of two named parameters, tongue boundaries as labelled polylines |
//! | [`Axis`], [`MapOptions`] | the grid and the solver settings (validated) |
//! | [`floquet_map_lines`], [`floquet_map_from_lines`] | the same map in parts: grid lines computed apart (shards), then assembled and traced |
//! | [`FloquetMap`], [`Boundary`] | serde output: axes, `spectral_radius[y][x]`, `boundaries` |
//! | [`BoundaryTest`], [`test_function`] | smooth test functions `det(M ∓ I)`, `det(M ⊙ M - I)`, Krein discriminant |
//! | [`Multipliers`] | the multipliers of a monodromy (geardyn-flow's one type) |
//! | [`monodromy`], [`Homogeneous`] | the monodromy of one system (order-6 Magnus cells, cell count from a tolerance) |
//! | [`hill`] | independent reference: Mathieu characteristic values (Hill matrices), gear-pair tongue boundaries |
//! | [`StabilityError`] | every failure, naming the bad input |
//!
//! ```
//! use geardyn_stability::{floquet_map, Axis, MapOptions, Mathieu};
//!
//! // the undamped Mathieu equation p'' + (1 - eps cos W t) p = 0
//! let map = floquet_map(
//!     &Mathieu { zeta: 0.0 },
//!     &Axis::parse("--x", "omega:1.5:2.5:41", 100)?,
//!     &Axis::parse("--y", "eps:0:0.5:11", 100)?,
//!     &MapOptions::default(),
//! )?;
//! // the principal tongue W ~ 2 w1 / 1, bounded by a multiplier at -1
//! let b = map.boundaries.iter().find(|b| b.tongue == "2w1/1").unwrap();
//! assert_eq!(b.test.formula(), "det(M + I)");
//! assert_eq!(map.spectral_radius.len(), 11); // rows: eps
//! # Ok::<(), geardyn_stability::StabilityError>(())
//! ```
//!
//! Grid layout: `spectral_radius[j][i]` is at `(x_i, y_j)`; the boundary points are
//! `[x, y]`. Without damping the spectral radius is 1 (to rounding) everywhere in the
//! stable region, which is why the boundaries are zeros of smooth test functions and
//! never of `radius - 1`.

#![warn(missing_docs)]

pub mod axis;
mod error;
pub mod hill;
mod kernel;
mod ltv;
mod map;
mod mathieu;
mod tests_fn;

pub use axis::{Axis, AxisError, AxisProblem};
pub use error::{StabilityError, MAX_AXIS_POINTS};
pub use geardyn_flow::floquet::Multipliers;
pub use ltv::{Excitation, Homogeneous, LtvFamily, LtvMatrices};
pub use map::{
    floquet_map, floquet_map_from_lines, floquet_map_lines, monodromy, Boundary, FloquetMap,
    MapLine, MapOptions, MapStats, Monodromy, MAP_SCHEMA,
};
pub use mathieu::Mathieu;
pub use tests_fn::{slog, test_function, BoundaryTest};
