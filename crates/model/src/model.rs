//! What a case describes: one of the paper's models ([`Params`]) or a user-defined
//! gearbox, behind one set of checked entry points (`set`, `get`, `with`, `validate`).

use crate::gearbox::Gearbox;
use crate::params::{Params, BEARING_NAMES, MESH_NAMES};
use crate::ModelError;
use serde::{Deserialize, Serialize};

/// The parameters of a case, whatever its model.
///
/// Serialized as the bare parameters (the paper's `{"mesh": .., "bearings": ..}`), so
/// documents keep their `params` block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
// the paper's parameters are the common case and are cloned per grid point: unboxed
#[allow(clippy::large_enum_variant)]
pub enum Model {
    /// The 1-DOF gear pair or the 3-DOF rotor-bearing system of the paper.
    Paper(Params),
    /// A user-defined geared system.
    Gearbox(Box<Gearbox>),
}

impl From<Gearbox> for Model {
    fn from(g: Gearbox) -> Self {
        Model::Gearbox(Box::new(g))
    }
}

impl From<Params> for Model {
    fn from(p: Params) -> Self {
        Model::Paper(p)
    }
}

impl From<&Params> for Model {
    fn from(p: &Params) -> Self {
        Model::Paper(p.clone())
    }
}

impl Model {
    /// The model's name in documents: `gear_pair`, `rotor_bearing` or `gearbox`.
    pub fn model_name(&self) -> &'static str {
        match self {
            Model::Paper(p) => p.model_name(),
            Model::Gearbox(_) => "gearbox",
        }
    }

    /// The paper's parameters, for a paper case.
    pub fn paper(&self) -> Option<&Params> {
        match self {
            Model::Paper(p) => Some(p),
            Model::Gearbox(_) => None,
        }
    }

    /// The gearbox, for a user-defined system.
    pub fn gearbox(&self) -> Option<&Gearbox> {
        match self {
            Model::Gearbox(g) => Some(g),
            Model::Paper(_) => None,
        }
    }

    /// The paper's parameters, by value, for a paper case.
    pub fn into_paper(self) -> Option<Params> {
        match self {
            Model::Paper(p) => Some(p),
            Model::Gearbox(_) => None,
        }
    }

    /// The paper's parameters, or [`ModelError::NotForModel`] naming `what` needs them.
    ///
    /// # Errors
    /// A case that is not one of the paper's models.
    pub fn require_paper(&self, what: &str, why: &str) -> Result<&Params, ModelError> {
        self.paper().ok_or_else(|| ModelError::NotForModel {
            what: what.to_string(),
            model: self.model_name().to_string(),
            why: why.to_string(),
        })
    }

    /// The dimensionless base frequency W (the paper's mesh frequency).
    pub fn omega(&self) -> f64 {
        match self {
            Model::Paper(p) => p.mesh.omega,
            Model::Gearbox(g) => g.omega(),
        }
    }

    /// Set one parameter by name, unchecked (see [`Model::set_checked`]).
    ///
    /// # Errors
    /// An unknown name or a bad index.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        match self {
            Model::Paper(p) => p.set(name, value),
            Model::Gearbox(g) => g.set(name, value),
        }
    }

    /// A parameter's value by name.
    ///
    /// # Errors
    /// An unknown name.
    pub fn get(&self, name: &str) -> Result<f64, ModelError> {
        match self {
            Model::Paper(p) => p.get(name),
            Model::Gearbox(g) => g.get(name),
        }
    }

    /// Set several parameters, then check every rule; unchanged on an error.
    ///
    /// # Errors
    /// An unknown name, or a value that breaks a rule.
    pub fn set_checked(&mut self, sets: &[(&str, f64)]) -> Result<(), ModelError> {
        let mut m = self.clone();
        for (name, value) in sets {
            m.set(name, *value)?;
        }
        m.validate()?;
        *self = m;
        Ok(())
    }

    /// A copy with one parameter set and every rule checked.
    ///
    /// # Errors
    /// As [`Model::set_checked`].
    pub fn with(&self, name: &str, value: f64) -> Result<Model, ModelError> {
        let mut m = self.clone();
        m.set_checked(&[(name, value)])?;
        Ok(m)
    }

    /// Check every field against its rule.
    ///
    /// # Errors
    /// [`ModelError::InvalidField`] naming the first bad field.
    pub fn validate(&self) -> Result<(), ModelError> {
        match self {
            Model::Paper(p) => p.validate(),
            Model::Gearbox(g) => g.validate(),
        }
    }

    /// A steady state needs damping: [`ModelError::InvalidField`] when the model has none
    /// (an undamped system never settles).
    ///
    /// # Errors
    /// No damping.
    pub fn check_damped(&self) -> Result<(), ModelError> {
        match self {
            Model::Paper(p) if p.mesh.zeta <= 0.0 => Err(ModelError::InvalidField {
                field: "zeta".into(),
                value: crate::show(p.mesh.zeta),
                rule: "must be > 0 for a steady state (an undamped system never settles)".into(),
            }),
            Model::Paper(_) => Ok(()),
            Model::Gearbox(g) => gearbox_damped(g),
        }
    }

    /// The size of the clearances (the paper's backlash `b`): the scale of amplitudes
    /// that the default bound on a branch's norm is a multiple of.
    pub fn clearance_scale(&self) -> f64 {
        match self {
            Model::Paper(p) => p.mesh.b,
            Model::Gearbox(g) => gearbox_clearance_scale(g),
        }
    }

    /// The names [`Model::set`] takes, for help texts and messages.
    pub fn set_names(&self) -> String {
        match self {
            Model::Paper(p) if p.bearings.is_some() => format!("{MESH_NAMES}, {BEARING_NAMES}"),
            Model::Paper(_) => MESH_NAMES.to_string(),
            Model::Gearbox(g) => g.set_names().join(", "),
        }
    }
}

/// The largest half clearance of a gearbox's meshes and clearance elements.
fn gearbox_clearance_scale(g: &Gearbox) -> f64 {
    let meshes = g
        .meshes
        .iter()
        .map(|m| 0.5 * (m.backlash.drive + m.backlash.coast));
    let stops = g
        .clearances
        .iter()
        .map(|c| 0.5 * (c.gap.upper + c.gap.lower));
    meshes.chain(stops).fold(0.0, f64::max)
}

/// Every mode of the linear system (mean stiffness, clearances closed) decays: the
/// eigenvalues of `[[0, I], [-M^-1 K, -M^-1 C]]` have negative real parts.
fn gearbox_damped(g: &Gearbox) -> Result<(), ModelError> {
    let sys = crate::gearbox::GearboxSystem::new(g)?;
    let (m_inv, k, c) = sys.lti_matrices();
    let n = m_inv.nrows();
    let mut a = nalgebra::DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&m_inv * &k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&m_inv * &c));
    let slowest = a
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    if slowest < 0.0 {
        return Ok(());
    }
    Err(ModelError::InvalidField {
        field: "params.damping".into(),
        value: format!("a mode with decay rate {}", crate::show(-slowest)),
        rule: "every mode at mean stiffness (clearances closed) must be damped for a steady state (an undamped mode never settles)".into(),
    })
}
