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
//! | [`Model`] | what a case describes (the paper's [`Params`] or a [`Gearbox`]), `--set` by name, validation |
//! | [`Params`] | the paper's dimensionless parameters |
//! | [`Gearbox`] | a user-defined geared system: N DOF, several meshes, clearances |
//! | [`GearSystem`] | a model as a [`geardyn_flow::PwlSystem`] ([`PaperSystem`] or [`GearboxSystem`] inside) |
//! | [`Contact`] | the contact pattern of the mesh over an orbit |
//!
//! Steady responses, sweeps and regime grids of these models live in `geardyn-analysis`.
//!
//! A case file of the paper, a parameter changed through the one checked entry point
//! ([`Model::with`]), and a bad value refused with the field named:
//!
//! ```
//! use geardyn_model::{Case, GearSystem, ModelKind};
//!
//! let case = Case::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json"))?;
//! assert_eq!(case.model, ModelKind::GearPair);
//! let get = |name| case.params.get(name);
//! assert_eq!((get("eps")?, get("fm")?, get("zeta")?, get("b")?), (0.2, 0.1, 0.05, 1.0));
//!
//! let p = case.params.with("eps", 0.1)?;
//! assert_eq!(p.get("eps")?, 0.1);
//! assert_eq!(case.params.get("eps")?, 0.2); // `with` returns a copy
//!
//! let err = case.params.with("zeta", -1.0).unwrap_err();
//! assert!(err.is_bad_input() && err.to_string().contains("zeta"), "{err}");
//! assert!(case.params.with("nosuch", 1.0).unwrap_err().to_string().contains("nosuch"));
//!
//! // the 1-DOF gear pair: state (p, p'), one clearance (the backlash), static
//! // deflection F_m + b in drive contact
//! let sys = GearSystem::new(&p)?;
//! assert_eq!(sys.dof(), 1);
//! assert!((sys.static_state()[0] - (0.1 + 1.0)).abs() < 1e-12);
//! # Ok::<(), geardyn_model::ModelError>(())
//! ```

#![warn(missing_docs)]

mod case;
mod contact;
mod error;
pub mod gearbox;
mod model;
mod paper;
mod params;
pub mod physical;
mod system;

pub use case::{read_limited, Case, Figure, ModelKind, CASE_FILE_MAX_BYTES, CASE_SCHEMA};
pub use contact::{contact_of, Contact};
pub use error::{show, ModelError};
pub use gearbox::{Gearbox, GearboxSystem};
pub use model::Model;
pub use paper::{dead_zone, PaperSystem};
pub use params::{Bearings, Mesh, MeshDamping, Params, BEARING_NAMES, MESH_NAMES, OMEGA_MAX};
pub use system::GearSystem;
