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
//! | [`Contact`] | the contact pattern of the mesh over an orbit |
//!
//! Steady responses, sweeps and regime grids of these models live in `geardyn-analysis`.

#![warn(missing_docs)]

mod case;
mod contact;
mod error;
mod params;
pub mod physical;
mod system;

pub use case::{read_limited, Case, Figure, ModelKind, CASE_FILE_MAX_BYTES, CASE_SCHEMA};
pub use contact::{contact_of, Contact};
pub use error::{show, ModelError};
pub use params::{Bearings, Mesh, MeshDamping, Params, BEARING_NAMES, MESH_NAMES, OMEGA_MAX};
pub use system::{dead_zone, GearSystem};
