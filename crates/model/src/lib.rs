//! # geardyn-model
//!
//! The models of Kahraman & Singh (J. Sound Vib. 1991) as piecewise-linear systems:
//!
//! ```text
//! M q'' + C(t) q' + K(t) f(q) = F(t)       (eq. 3a; 1-DOF: eq. 4, 5, 6, 12, 13)
//! ```
//!
//! | item | role |
//! |---|---|
//! | [`Case`] | a case file: model, parameters, figure |
//! | [`Params`] | dimensionless parameters, `--set` by name, validation |
//! | [`GearSystem`] | the model as a [`geardyn_flow::PwlSystem`] |
//! | [`response`] | steady-state measures (`p_a`, `p_m`, ...) |
//! | [`sweep`] | frequency sweeps up and down |

mod case;
mod error;
mod params;
pub mod physical;
pub mod response;
pub mod sweep;
mod system;

pub use case::{Case, Figure, ModelKind, CASE_SCHEMA};
pub use error::ModelError;
pub use params::{Bearings, Mesh, MeshDamping, Params};
pub use response::{Contact, Response};
pub use system::{dead_zone, GearSystem};
