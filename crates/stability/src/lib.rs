//! # geardyn-stability
//!
//! Floquet stability maps of parametric resonances of the linear time-varying gear
//! models, with the tongue boundaries traced as curves:
//!
//! ```text
//! x' = (A0 + kappa(t) A1) x,   kappa(t) = 1 + sum_r eps_r cos(r W t + phi_r),   M = Phi(T, 0)
//! ```
//!
//! | item | role |
//! |---|---|
//! | [`floquet_map`] | spectral radius of `M` on a grid of two named parameters, tongue boundaries as labelled polylines |
//! | [`Axis`], [`MapOptions`] | the grid and the solver settings (validated) |
//! | [`FloquetMap`], [`Boundary`] | serde output: axes, `spectral_radius[y][x]`, `boundaries` |
//! | [`BoundaryTest`], [`test_function`] | smooth test functions `det(M ∓ I)`, `det(M ⊙ M - I)`, Krein discriminant |
//! | [`monodromy`], [`Homogeneous`] | the monodromy at one point (order-6 Magnus cells, cell count from a tolerance) |
//! | [`hill`] | independent reference: Mathieu characteristic values (Hill matrices), gear-pair tongue boundaries |
//! | [`heat_map_svg`] | SVG heat map of `log10` spectral radius with the boundaries drawn and labelled |
//! | [`StabilityError`] | every failure, naming the bad input |

mod error;
pub mod hill;
mod kernel;
mod ltv;
mod map;
mod svg;
mod tests_fn;

pub use error::{StabilityError, MAX_AXIS_POINTS};
pub use ltv::Homogeneous;
pub use map::{
    floquet_map, monodromy, Axis, Boundary, FloquetMap, MapOptions, MapStats, Monodromy, MAP_SCHEMA,
};
pub use svg::heat_map_svg;
pub use tests_fn::{multipliers, slog, spectral_radius, test_function, BoundaryTest};
