//! The system every analysis integrates: one [`PwlSystem`] for whatever a [`Model`]
//! describes, with the observables the analyses read (the mesh coordinate, its
//! backlash, the mesh force and its mean, the static state).

use crate::gearbox::GearboxSystem;
use crate::model::Model;
use crate::paper::PaperSystem;
use crate::params::Params;
use crate::ModelError;
use geardyn_flow::{Clearance, PwlSystem, Region};
use nalgebra::{DMatrix, DVector};

/// A case's model ready to integrate.
#[derive(Debug, Clone)]
pub struct GearSystem {
    model: Model,
    inner: Inner,
}

#[derive(Debug, Clone)]
// one per engine, built once: the size of the paper's variant costs nothing
#[allow(clippy::large_enum_variant)]
enum Inner {
    Paper(PaperSystem),
    Gearbox(Box<GearboxSystem>),
}

/// `inner` as a `&dyn`-free match: each arm calls the same method.
macro_rules! each {
    ($self:expr, $s:ident => $e:expr) => {
        match &$self.inner {
            Inner::Paper($s) => $e,
            Inner::Gearbox($s) => $e,
        }
    };
}

impl GearSystem {
    /// Build the system of a validated model.
    ///
    /// # Errors
    /// [`ModelError::InvalidField`] from validation.
    pub fn new(model: &Model) -> Result<Self, ModelError> {
        let inner = match model {
            Model::Paper(p) => Inner::Paper(PaperSystem::new(p)?),
            Model::Gearbox(g) => Inner::Gearbox(Box::new(GearboxSystem::new(g)?)),
        };
        Ok(Self {
            model: model.clone(),
            inner,
        })
    }

    /// The system of the paper's parameters `p`.
    ///
    /// # Errors
    /// As [`GearSystem::new`].
    pub fn paper(p: &Params) -> Result<Self, ModelError> {
        Self::new(&Model::Paper(p.clone()))
    }

    /// The model it was built from.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The base frequency W.
    pub fn omega(&self) -> f64 {
        self.model.omega()
    }

    /// Degrees of freedom: position coordinates of the state.
    pub fn dof(&self) -> usize {
        each!(self, s => s.dof())
    }

    /// Index of the mesh coordinate (the first mesh's deflection `p`) in the positions.
    pub fn mesh_coord(&self) -> usize {
        match &self.inner {
            Inner::Paper(s) => s.mesh_coord(),
            Inner::Gearbox(s) => s.mesh_coord(0),
        }
    }

    /// Index of the mesh's backlash in [`PwlSystem::clearances`], if it has backlash.
    pub fn mesh_clearance(&self) -> Option<usize> {
        match &self.inner {
            Inner::Paper(s) => s.mesh_clearance(),
            Inner::Gearbox(s) => s.mesh_clearance(0),
        }
    }

    /// Elastic force of the mesh at time `t` and coordinates `q` (the state's first
    /// `dof` components; the dynamic factor's numerator).
    pub fn mesh_force(&self, t: f64, q: &[f64]) -> f64 {
        match &self.inner {
            Inner::Paper(s) => s.mesh_force(t, q),
            Inner::Gearbox(s) => s.mesh_force(0, t, q),
        }
    }

    /// The mean mesh force (the dynamic factor's denominator): the paper's `F_m`.
    pub fn mean_mesh_force(&self) -> f64 {
        match &self.inner {
            Inner::Paper(s) => s.params().mesh.fm,
            Inner::Gearbox(s) => s.mean_mesh_force(0),
        }
    }

    /// The mesh stiffness variation `kappa(t)` of the first mesh.
    pub fn kappa(&self, t: f64) -> f64 {
        match &self.inner {
            Inner::Paper(s) => s.kappa(t),
            Inner::Gearbox(s) => s.kappa(0, t),
        }
    }

    /// The user-defined system inside, for a gearbox case (its meshes, coordinate names).
    pub fn gearbox(&self) -> Option<&GearboxSystem> {
        match &self.inner {
            Inner::Gearbox(s) => Some(s),
            Inner::Paper(_) => None,
        }
    }

    /// The names of the physical state `[q; q']` in state order: `p, dp` (the paper's
    /// gear pair), `y1, y2, p, dy1, dy2, dp` (its rotor-bearing system), a gearbox's
    /// engine coordinates ([`GearboxSystem::coordinate_names`]) and their `d`-prefixed
    /// velocities.
    pub fn state_names(&self) -> Vec<String> {
        let positions: Vec<String> = match &self.inner {
            Inner::Paper(s) if s.dof() == 3 => ["y1", "y2", "p"].map(String::from).to_vec(),
            Inner::Paper(_) => vec!["p".to_string()],
            Inner::Gearbox(s) => s.coordinate_names(),
        };
        let velocities = positions.iter().map(|n| format!("d{n}"));
        positions.iter().cloned().chain(velocities).collect()
    }

    /// The state index of `name` of [`GearSystem::state_names`] (also `p'` or `p_dot`
    /// for `dp`), `None` when there is no such coordinate.
    pub fn state_index(&self, name: &str) -> Option<usize> {
        let name = name.trim();
        let canon = match name.strip_suffix('\'').or(name.strip_suffix("_dot")) {
            Some(base) => format!("d{base}"),
            None => name.to_string(),
        };
        self.state_names().iter().position(|n| *n == canon)
    }

    /// Static equilibrium at mean stiffness, clearances closed on the loaded side, at
    /// rest: a starting point for sweeps.
    pub fn static_state(&self) -> Vec<f64> {
        each!(self, s => s.static_state())
    }

    /// The undamped LTI natural frequencies at mean stiffness, clearances closed,
    /// ascending.
    pub fn natural_frequencies(&self) -> Vec<f64> {
        each!(self, s => s.natural_frequencies())
    }

    /// `(M^-1, K, C)` at mean stiffness, in the state's coordinates.
    pub fn lti_matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        each!(self, s => s.lti_matrices())
    }
}

impl PwlSystem for GearSystem {
    fn dim(&self) -> usize {
        each!(self, s => s.dim())
    }
    fn n_phys(&self) -> usize {
        each!(self, s => s.n_phys())
    }
    fn period(&self) -> f64 {
        each!(self, s => s.period())
    }
    fn clearances(&self) -> &[Clearance] {
        each!(self, s => s.clearances())
    }
    fn matrix(&self, region: Region, t: f64, a: &mut DMatrix<f64>) {
        each!(self, s => s.matrix(region, t, a))
    }
    fn set_aux(&self, t: f64, z: &mut DVector<f64>) {
        each!(self, s => s.set_aux(t, z))
    }
    fn max_frequency(&self) -> f64 {
        each!(self, s => s.max_frequency())
    }
    fn is_time_invariant(&self) -> bool {
        each!(self, s => s.is_time_invariant())
    }
    fn breakpoints(&self) -> Vec<f64> {
        each!(self, s => s.breakpoints())
    }
    fn affine_parts(&self, region: Region, a0: &mut DMatrix<f64>, a1: &mut DMatrix<f64>) -> bool {
        each!(self, s => s.affine_parts(region, a0, a1))
    }
    fn affine_coefficient(&self, t: f64) -> f64 {
        each!(self, s => s.affine_coefficient(t))
    }
    fn affine_coefficient_taylor(&self, t: f64, h: f64, out: &mut [f64]) -> bool {
        each!(self, s => s.affine_coefficient_taylor(t, h, out))
    }
    fn n_regions(&self) -> usize {
        each!(self, s => s.n_regions())
    }
    fn region_of(&self, x: &[f64]) -> Region {
        each!(self, s => s.region_of(x))
    }
}
