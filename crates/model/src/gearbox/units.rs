//! Physical units in: a gearbox written in SI (`"units": {"system": "si"}`) converted to
//! the paper's dimensionless form, with the scales reported.
//!
//! ```text
//! omega_n = sqrt(k_1 mean(kappa_1) / m_e1),   m_e1 = 1 / (c_1^T M^-1 c_1)   (mesh 1)
//! t_bar = omega_n t,   q_bar = q / L,   F_bar = F / (k* L),   k* = k_1 mean(kappa_1)
//! ```
//!
//! so masses become `M omega_n^2 / k*`, stiffnesses `K / k*`, dashpots `C omega_n / k*`,
//! lengths (backlash, gaps, TE amplitudes) `/ L`, loads `/ (k* L)`, frequencies
//! `/ omega_n`; coefficients, `kappa` waveforms, ratios, phases and damping ratios are
//! unchanged. Mesh 1 then has unit mean stiffness and unit effective mass, the paper's
//! scaling. `L` is `units.length`, by default the half backlash of mesh 1.

use super::build::bad;
use super::Gearbox;
use crate::ModelError;
use serde::{Deserialize, Serialize};

/// The unit system of a gearbox's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnitSystem {
    /// kg, m, s, N (kg m^2, rad, N m for rotations).
    Si,
}

/// Physical units of a gearbox's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Units {
    /// The unit system.
    pub system: UnitSystem,
    /// The characteristic length `L` in metres (default: the half backlash of mesh 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
}

/// The scales of a conversion: a physical quantity is its dimensionless value times its
/// scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scales {
    /// `omega_n = sqrt(k* / m_e1)` in rad/s: frequencies are `W omega_n`.
    pub omega_n: f64,
    /// `1 / omega_n` in s.
    pub time: f64,
    /// `L` in m.
    pub length: f64,
    /// `k*`, the mean stiffness of mesh 1, in N/m.
    pub stiffness: f64,
    /// `m_e1`, the effective mass of mesh 1's coordinate, in kg.
    pub mass: f64,
    /// `k* L` in N.
    pub force: f64,
}

impl Gearbox {
    /// The dimensionless gearbox of a gearbox in physical units (itself when `units` is
    /// not set) and the scales used.
    ///
    /// The result is not validated here ([`Gearbox::validate`] of a gearbox with units
    /// validates it: the fields' paths are the same, the values shown dimensionless).
    ///
    /// # Errors
    /// [`ModelError::InvalidField`]: no length scale (no `units.length` and no backlash
    /// on mesh 1), or mesh 1 gives no scales (no stiffness, a singular mass matrix).
    pub fn to_dimensionless(&self) -> Result<(Gearbox, Option<Scales>), ModelError> {
        let Some(units) = self.units else {
            return Ok((self.clone(), None));
        };
        let UnitSystem::Si = units.system;
        if self.meshes.is_empty() {
            return Err(bad("params.meshes", "[]", "give at least one mesh"));
        }
        let mesh = &self.meshes[0];
        let length = match units.length {
            Some(l) => {
                if !(l.is_finite() && l > 0.0) {
                    return Err(bad(
                        "params.units.length",
                        crate::error::show(l),
                        "the length scale must be a finite number > 0 (m)",
                    ));
                }
                l
            }
            None => {
                let b = 0.5 * (mesh.backlash.drive + mesh.backlash.coast);
                if !(b.is_finite() && b > 0.0) {
                    return Err(bad(
                        "params.units.length",
                        "none",
                        "give the length scale (m): mesh 1 has no backlash to default to",
                    ));
                }
                b
            }
        };
        let mut raw = self.clone();
        raw.units = None;
        let n = raw.dofs.len();
        let shaped = match &raw.mass {
            super::Mass::Diagonal(d) => d.len() == n,
            super::Mass::Full(r) => r.len() == n && r.iter().all(|row| row.len() == n),
        };
        if n == 0 || !shaped {
            // the field rules name what is wrong
            return super::validate::fields(&raw).map(|_| (raw, None));
        }
        let m = super::build::mass_matrix(&raw);
        let m_inv = m.clone().try_inverse().ok_or_else(|| {
            bad(
                "params.mass",
                "singular",
                "the mass matrix must be positive definite",
            )
        })?;
        let c = super::build::coord_vec(&raw, &mesh.coordinate);
        let inv_me = (c.transpose() * &m_inv * &c)[(0, 0)];
        let kstar = mesh.stiffness * super::wave::Wave::of(mesh.variation.as_ref()).mean();
        if !(inv_me.is_finite() && inv_me > 0.0 && kstar.is_finite() && kstar > 0.0) {
            return Err(bad(
                "params.meshes[0]",
                "no stiffness or mass",
                "mesh 1 needs a stiffness > 0 and a coordinate with mass to give the scales",
            ));
        }
        let me = 1.0 / inv_me;
        let wn = (kstar / me).sqrt();
        let s = Scales {
            omega_n: wn,
            time: 1.0 / wn,
            length,
            stiffness: kstar,
            mass: me,
            force: kstar * length,
        };
        let mass = |v: f64| v * wn * wn / kstar;
        let stiff = |v: f64| v / kstar;
        let dash = |v: f64| v * wn / kstar;
        let len = |v: f64| v / length;
        let force = |v: f64| v / (kstar * length);
        let mut g = raw;
        g.omega /= wn;
        g.mass = match &g.mass {
            super::Mass::Diagonal(d) => super::Mass::Diagonal(d.iter().map(|v| mass(*v)).collect()),
            super::Mass::Full(r) => super::Mass::Full(
                r.iter()
                    .map(|row| row.iter().map(|v| mass(*v)).collect())
                    .collect(),
            ),
        };
        if let Some(c) = &mut g.damping {
            for row in c.iter_mut() {
                for v in row.iter_mut() {
                    *v = dash(*v);
                }
            }
        }
        for sp in &mut g.springs {
            sp.stiffness = stiff(sp.stiffness);
            sp.damping = dash(sp.damping);
        }
        for m in &mut g.meshes {
            m.stiffness = stiff(m.stiffness);
            if let Some(c) = &mut m.damping.constant {
                *c = dash(*c);
            }
            if let Some(r) = &mut m.damping.reference_mass {
                *r = mass(*r);
            }
            for h in &mut m.te {
                h.amplitude = len(h.amplitude);
            }
            m.backlash.drive = len(m.backlash.drive);
            m.backlash.coast = len(m.backlash.coast);
        }
        for cl in &mut g.clearances {
            cl.stiffness = stiff(cl.stiffness);
            cl.damping = dash(cl.damping);
            cl.gap.upper = len(cl.gap.upper);
            cl.gap.lower = len(cl.gap.lower);
        }
        for l in g.loads.values_mut() {
            l.constant = force(l.constant);
            for h in &mut l.harmonics {
                h.amplitude = force(h.amplitude);
            }
        }
        Ok((g, Some(s)))
    }
}
