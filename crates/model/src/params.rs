//! Dimensionless parameters of the two models of the paper, with `--set` by name and
//! validation that names the field and the rule.

use crate::error::show;
use crate::ModelError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

fn default_eps_ratios() -> Vec<f64> {
    vec![1.0]
}
fn default_eps_phases() -> Vec<f64> {
    vec![PI]
}
fn is_default_eps_phases(v: &[f64]) -> bool {
    v == [PI]
}

/// How the mesh damping behaves (eq. 4 vs eq. 12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshDamping {
    /// Constant viscous mesh damping, eq. (4)/(5).
    #[default]
    Constant,
    /// `zeta(t) = zeta kappa(t)`, and no mesh damping while the teeth are separated,
    /// eq. (12) (eq. 12c read as `|p| < b`, not `|p'| < b`: see the docs).
    TimeVarying,
}

/// The mesh excitation shared by both models: stiffness and transmission-error Fourier
/// series with phases.
///
/// `kappa(t) = 1 + sum_r eps * eps_ratios[r] cos(r W t + eps_phases[r])` (eq. 3m; the
/// default phase pi gives the paper's `1 - eps cos W t`), and
/// `F_ah(t) = sum_r fah[r] (r W)^2 cos(r W t + fah_phases[r])` (eq. 3b).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mesh {
    /// Dimensionless mesh frequency W = Omega_h.
    pub omega: f64,
    /// eps = eps_1, the first stiffness harmonic; the others follow `eps_ratios`.
    pub eps: f64,
    /// eps_r / eps_1 for r = 1, 2, ... (default `[1]`).
    #[serde(default = "default_eps_ratios")]
    pub eps_ratios: Vec<f64>,
    /// Stiffness phases phi_hr (default `[pi]`).
    #[serde(
        default = "default_eps_phases",
        skip_serializing_if = "is_default_eps_phases"
    )]
    pub eps_phases: Vec<f64>,
    /// Mean load F_m.
    pub fm: f64,
    /// Transmission-error amplitudes F_ahr, r = 1, 2, ... (eq. 3c).
    pub fah: Vec<f64>,
    /// Transmission-error phases phi_er (default all 0).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fah_phases: Vec<f64>,
    /// Mesh damping ratio zeta_33.
    pub zeta: f64,
    /// Half backlash b_h / b_c (0: no backlash, f_h(p) = p).
    pub b: f64,
    /// Constant or time-varying mesh damping.
    #[serde(default)]
    pub mesh_damping: MeshDamping,
}

/// Extra parameters of the 3-DOF geared rotor-bearing system, eq. (3a).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bearings {
    /// Bearing damping ratios zeta_11, zeta_22.
    pub zeta11: f64,
    /// See `zeta11`.
    pub zeta22: f64,
    /// Mesh-to-bearing damping ratios zeta_13, zeta_23.
    pub zeta13: f64,
    /// See `zeta13`.
    pub zeta23: f64,
    /// Bearing stiffness ratios kappa_11, kappa_22.
    pub kappa11: f64,
    /// See `kappa11`.
    pub kappa22: f64,
    /// Mean mesh-to-bearing stiffness ratios kappa_13, kappa_23 (multiplied by kappa(t)).
    pub kappa13: f64,
    /// See `kappa13`.
    pub kappa23: f64,
    /// Radial preloads F_b1, F_b2.
    #[serde(default)]
    pub fb1: f64,
    /// See `fb1`.
    #[serde(default)]
    pub fb2: f64,
    /// Bearing half clearances b_b1 / b_c, b_b2 / b_c (0: linear bearing).
    #[serde(default)]
    pub bb1: f64,
    /// See `bb1`.
    #[serde(default)]
    pub bb2: f64,
    /// Torque-fluctuation amplitudes F_aTr (eq. 3d), default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fat: Vec<f64>,
    /// Torque-fluctuation phases phi_Tr.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fat_phases: Vec<f64>,
    /// Torque-fluctuation frequency Omega_T (dimensionless), needed when `fat` is set.
    #[serde(default)]
    pub omega_t: f64,
}

/// The parameters of a case: the mesh, and the bearings for the 3-DOF model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Mesh excitation, damping and backlash.
    pub mesh: Mesh,
    /// Present for the rotor-bearing model only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bearings: Option<Bearings>,
}

/// Largest number of harmonics in any Fourier list (`fah`, `eps_ratios`, `fat` and their
/// phases): each forcing harmonic adds two states, and more would only make the run crawl.
pub(crate) const MAX_HARMONICS: usize = 32;

/// Largest dimensionless mesh frequency W.
pub const OMEGA_MAX: f64 = 1e4;

/// Smallest W (and torque-fluctuation frequency): at W = 1e-3 a mesh period already holds
/// about 1000 free oscillations, more than the largest cell count resolves.
pub(crate) const OMEGA_MIN: f64 = 1e-3;

/// Largest magnitude of any other number (loads, damping, stiffness, clearances,
/// phases): the exponentials and cell counts of the engine stay representable.
pub(crate) const VALUE_MAX: f64 = 1e6;

/// The `--set` names of every model (the names [`Params::set`] takes; aliases `w`,
/// `zeta33`, `bh` aside), as listed in messages and help texts.
pub const MESH_NAMES: &str =
    "omega, eps, epsN (ratio of harmonic N), fm, fah, fahN, zeta, b, load_ratio (fm / fah1)";
/// The further `--set` names of the rotor-bearing model.
pub const BEARING_NAMES: &str =
    "zeta11, zeta22, zeta13, zeta23, kappa11, kappa22, kappa13, kappa23, fb1, fb2, bb1, bb2, fat, fatN, omega_t";

fn set_list(list: &mut Vec<f64>, index: usize, value: f64) {
    if list.len() <= index {
        list.resize(index + 1, 0.0);
    }
    list[index] = value;
}

/// A harmonic index of `fahN`, `epsN`, `fatN` beyond [`MAX_HARMONICS`] (or too long to
/// parse) is an error naming the parameter.
fn check_index(name: &str) -> Result<(), ModelError> {
    let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    let base = &name[..name.len() - digits];
    if digits > 0 && matches!(base, "fah" | "eps" | "fat") {
        let r: Option<usize> = name[base.len()..].parse().ok();
        if r.is_none_or(|r| r > MAX_HARMONICS) {
            return Err(ModelError::InvalidName {
                name: name.escape_debug().to_string(),
                rule: format!(
                    "the harmonic index of {base}N must be between 1 and {MAX_HARMONICS}"
                ),
            });
        }
    }
    Ok(())
}

/// Split `fah3` into ("fah", Some(3)).
fn split_index(name: &str) -> (&str, Option<usize>) {
    let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    if digits == 0 || digits == name.len() {
        return (name, None);
    }
    let (base, idx) = name.split_at(name.len() - digits);
    (base, idx.parse().ok())
}

impl Params {
    /// The model these parameters describe.
    pub fn model_name(&self) -> &'static str {
        if self.bearings.is_some() {
            "rotor_bearing"
        } else {
            "gear_pair"
        }
    }

    /// Set a scalar parameter by name (`--set NAME=VALUE`). List entries by suffix:
    /// `fah2` is F_ah2, `eps2` the ratio eps_2 / eps_1, `fat1` is F_aT1. `load_ratio` is
    /// `F_m / F_ah1`: setting it changes `fm` and keeps `fah1`.
    ///
    /// # Errors
    /// [`ModelError::UnknownParameter`] for a name the model does not have,
    /// [`ModelError::InvalidField`] for a harmonic index above `MAX_HARMONICS`, or a
    /// `load_ratio` that is not finite or is set while `fah1` is 0 or not finite.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        if name == "load_ratio" {
            let fah1 = self.mesh.fah.first().copied().unwrap_or(0.0);
            if !(fah1.is_finite() && fah1 != 0.0) {
                return Err(ModelError::InvalidField {
                    field: "load_ratio".into(),
                    value: show(value),
                    rule: format!("fm / fah1 needs a finite fah1 != 0 (fah1 = {})", show(fah1)),
                });
            }
            if !value.is_finite() {
                return Err(ModelError::field(
                    "load_ratio",
                    value,
                    "must be a finite number",
                ));
            }
            self.mesh.fm = value * fah1;
            return Ok(());
        }
        check_index(name)?;
        let m = &mut self.mesh;
        match name {
            "omega" | "w" => m.omega = value,
            "eps" => m.eps = value,
            "fm" => m.fm = value,
            "fah" => set_list(&mut m.fah, 0, value),
            "zeta" | "zeta33" => m.zeta = value,
            "b" | "bh" => m.b = value,
            _ => {
                let (base, idx) = split_index(name);
                match (base, idx, self.bearings.as_mut()) {
                    ("fah", Some(r), _) if r >= 1 => set_list(&mut m.fah, r - 1, value),
                    ("eps", Some(r), _) if r >= 2 => {
                        set_list(&mut m.eps_ratios, r - 1, value);
                        if m.eps_phases.len() < m.eps_ratios.len() {
                            m.eps_phases.resize(m.eps_ratios.len(), PI);
                        }
                    }
                    (_, _, Some(br)) => match name {
                        "zeta11" => br.zeta11 = value,
                        "zeta22" => br.zeta22 = value,
                        "zeta13" => br.zeta13 = value,
                        "zeta23" => br.zeta23 = value,
                        "kappa11" => br.kappa11 = value,
                        "kappa22" => br.kappa22 = value,
                        "kappa13" => br.kappa13 = value,
                        "kappa23" => br.kappa23 = value,
                        "fb1" => br.fb1 = value,
                        "fb2" => br.fb2 = value,
                        "bb1" => br.bb1 = value,
                        "bb2" => br.bb2 = value,
                        "omega_t" => br.omega_t = value,
                        "fat" => set_list(&mut br.fat, 0, value),
                        _ => match split_index(name) {
                            ("fat", Some(r)) if r >= 1 => set_list(&mut br.fat, r - 1, value),
                            _ => return Err(self.unknown(name)),
                        },
                    },
                    _ => return Err(self.unknown(name)),
                }
            }
        }
        Ok(())
    }

    fn unknown(&self, name: &str) -> ModelError {
        let known = if self.bearings.is_some() {
            format!("{MESH_NAMES}, {BEARING_NAMES}")
        } else {
            MESH_NAMES.to_string()
        };
        ModelError::UnknownParameter {
            name: name.escape_debug().to_string(),
            model: self.model_name().to_string(),
            known,
        }
    }

    /// The value of a scalar parameter by name (the names of [`Params::set`]).
    ///
    /// # Errors
    /// [`ModelError::UnknownParameter`].
    pub fn get(&self, name: &str) -> Result<f64, ModelError> {
        if name == "load_ratio" {
            let fah1 = self.mesh.fah.first().copied().unwrap_or(0.0);
            return if fah1 != 0.0 && fah1.is_finite() {
                Ok(self.mesh.fm / fah1)
            } else {
                Err(ModelError::InvalidField {
                    field: "load_ratio".into(),
                    value: format!("fm = {}, fah1 = {}", show(self.mesh.fm), show(fah1)),
                    rule: "fm / fah1 needs a finite fah1 != 0".into(),
                })
            };
        }
        check_index(name)?;
        let mut probe = self.clone();
        // set a sentinel and find which field changed: keeps get and set on one name table
        let sentinel = -1.234_567_890_123e300;
        probe.set(name, sentinel)?;
        let a = serde_json::to_value(self).unwrap_or_default();
        let b = serde_json::to_value(&probe).unwrap_or_default();
        find_changed(&a, &b, sentinel).ok_or_else(|| self.unknown(name))
    }

    /// Set several parameters by name, then check every rule: the one checked entry
    /// point for values from any source (`--set`, an axis, a grid point). On an error
    /// `self` is unchanged.
    ///
    /// # Errors
    /// As [`Params::set`] and [`Params::validate`].
    pub fn set_checked(&mut self, sets: &[(&str, f64)]) -> Result<(), ModelError> {
        let mut p = self.clone();
        for (name, value) in sets {
            p.set(name, *value)?;
        }
        p.validate()?;
        *self = p;
        Ok(())
    }

    /// A copy with one parameter set and every rule checked (a grid point, an axis end).
    ///
    /// # Errors
    /// As [`Params::set_checked`].
    pub fn with(&self, name: &str, value: f64) -> Result<Params, ModelError> {
        let mut p = self.clone();
        p.set_checked(&[(name, value)])?;
        Ok(p)
    }

    /// Check every field against its rule (the rules are listed in docs/bad-input.md).
    ///
    /// # Errors
    /// [`ModelError::InvalidField`] naming the first bad field.
    pub fn validate(&self) -> Result<(), ModelError> {
        let m = &self.mesh;
        // finite and of a magnitude the engine can take (its cell counts and exponentials
        // stay representable)
        let sane = |name: &str, v: f64| {
            if !v.is_finite() {
                Err(ModelError::field(name, v, "must be a finite number"))
            } else if v.abs() > VALUE_MAX {
                Err(ModelError::field(
                    name,
                    v,
                    "must be at most 1e6 in magnitude",
                ))
            } else {
                Ok(())
            }
        };
        for (name, v) in [
            ("omega", m.omega),
            ("eps", m.eps),
            ("fm", m.fm),
            ("zeta", m.zeta),
            ("b", m.b),
        ] {
            sane(name, v)?;
        }
        if m.omega <= 0.0 {
            return Err(ModelError::field(
                "omega",
                m.omega,
                "the mesh frequency must be > 0",
            ));
        }
        if m.omega < OMEGA_MIN {
            return Err(ModelError::field(
                "omega",
                m.omega,
                "must be >= 1e-3 (dimensionless; below it a mesh period holds more free oscillations than the engine resolves)",
            ));
        }
        if m.omega > OMEGA_MAX {
            return Err(ModelError::field(
                "omega",
                m.omega,
                "must be <= 1e4 (dimensionless)",
            ));
        }
        for (name, len) in [
            ("fah", m.fah.len()),
            ("fah_phases", m.fah_phases.len()),
            ("eps_ratios", m.eps_ratios.len()),
            ("eps_phases", m.eps_phases.len()),
        ]
        .into_iter()
        .chain(
            self.bearings
                .iter()
                .flat_map(|br| [("fat", br.fat.len()), ("fat_phases", br.fat_phases.len())]),
        ) {
            if len > MAX_HARMONICS {
                return Err(ModelError::InvalidField {
                    field: name.into(),
                    value: format!("{len} entries"),
                    rule: format!("at most {MAX_HARMONICS} harmonics"),
                });
            }
        }
        if m.zeta < 0.0 {
            return Err(ModelError::field("zeta", m.zeta, "damping must be >= 0"));
        }
        if m.b < 0.0 {
            return Err(ModelError::field(
                "b",
                m.b,
                "the half backlash must be >= 0",
            ));
        }
        if m.fah.is_empty() {
            return Err(ModelError::InvalidField {
                field: "fah".into(),
                value: "[]".into(),
                rule: "give at least the first harmonic F_ah1 (0 for none)".into(),
            });
        }
        for (i, v) in m.fah.iter().enumerate() {
            sane(&format!("fah{}", i + 1), *v)?;
        }
        for (i, v) in m.fah_phases.iter().enumerate() {
            sane(&format!("fah_phases[{i}]"), *v)?;
        }
        if !m.fah_phases.is_empty() && m.fah_phases.len() != m.fah.len() {
            return Err(ModelError::InvalidField {
                field: "fah_phases".into(),
                value: format!("{} entries", m.fah_phases.len()),
                rule: format!("must have one phase per fah harmonic ({})", m.fah.len()),
            });
        }
        if m.eps_ratios.is_empty() || m.eps_phases.len() != m.eps_ratios.len() {
            return Err(ModelError::InvalidField {
                field: "eps_phases".into(),
                value: format!("{} entries", m.eps_phases.len()),
                rule: format!(
                    "must have one phase per eps_ratios entry ({})",
                    m.eps_ratios.len()
                ),
            });
        }
        for (i, v) in m.eps_ratios.iter().enumerate() {
            sane(&format!("eps_ratios[{i}]"), *v)?;
        }
        for (i, v) in m.eps_phases.iter().enumerate() {
            sane(&format!("eps_phases[{i}]"), *v)?;
        }
        let swing: f64 = m.eps_ratios.iter().map(|r| (m.eps * r).abs()).sum();
        if swing >= 1.0 {
            return Err(ModelError::field(
                "eps",
                m.eps,
                &format!(
                    "the mesh stiffness must stay positive: sum |eps_r| = {} must be < 1",
                    show(swing)
                ),
            ));
        }
        if let Some(br) = &self.bearings {
            for (name, v) in [
                ("zeta11", br.zeta11),
                ("zeta22", br.zeta22),
                ("zeta13", br.zeta13),
                ("zeta23", br.zeta23),
                ("kappa11", br.kappa11),
                ("kappa22", br.kappa22),
                ("kappa13", br.kappa13),
                ("kappa23", br.kappa23),
                ("fb1", br.fb1),
                ("fb2", br.fb2),
                ("bb1", br.bb1),
                ("bb2", br.bb2),
                ("omega_t", br.omega_t),
            ] {
                sane(name, v)?;
                // preloads may push either way
                if !name.starts_with("fb") && v < 0.0 {
                    return Err(ModelError::field(name, v, "must be >= 0"));
                }
            }
            if br.omega_t > OMEGA_MAX {
                return Err(ModelError::field(
                    "omega_t",
                    br.omega_t,
                    "must be <= 1e4 (dimensionless)",
                ));
            }
            for (i, v) in br.fat.iter().enumerate() {
                sane(&format!("fat{}", i + 1), *v)?;
            }
            for (i, v) in br.fat_phases.iter().enumerate() {
                sane(&format!("fat_phases[{i}]"), *v)?;
            }
            if !br.fat_phases.is_empty() && br.fat_phases.len() != br.fat.len() {
                return Err(ModelError::InvalidField {
                    field: "fat_phases".into(),
                    value: format!("{} entries", br.fat_phases.len()),
                    rule: format!("must have one phase per fat harmonic ({})", br.fat.len()),
                });
            }
            if br.fat.iter().any(|a| *a != 0.0) && br.omega_t < OMEGA_MIN {
                let rule = if br.omega_t == 0.0 {
                    "must be > 0 when fat is set"
                } else {
                    "must be >= 1e-3 when fat is set"
                };
                return Err(ModelError::field("omega_t", br.omega_t, rule));
            }
            for (name, v) in [("kappa11", br.kappa11), ("kappa22", br.kappa22)] {
                if v == 0.0 {
                    return Err(ModelError::field(name, v, "bearing stiffness must be > 0"));
                }
                // the static deflection F / kappa must stay representable
                if v < 1.0 / VALUE_MAX {
                    return Err(ModelError::field(
                        name,
                        v,
                        "bearing stiffness must be >= 1e-6",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The stiffness harmonics `(eps_r, phi_hr)`, r = 1, 2, ...
    pub fn stiffness_harmonics(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let m = &self.mesh;
        m.eps_ratios
            .iter()
            .zip(&m.eps_phases)
            .map(move |(r, ph)| (m.eps * r, *ph))
    }

    /// The transmission-error harmonics `(F_ahr, phi_er)`.
    pub fn forcing_harmonics(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let m = &self.mesh;
        m.fah
            .iter()
            .enumerate()
            .map(move |(i, a)| (*a, m.fah_phases.get(i).copied().unwrap_or(0.0)))
    }

    /// `kappa(t)`.
    pub fn kappa(&self, t: f64) -> f64 {
        let w = self.mesh.omega;
        1.0 + self
            .stiffness_harmonics()
            .enumerate()
            .map(|(i, (e, ph))| e * ((i + 1) as f64 * w * t + ph).cos())
            .sum::<f64>()
    }
}

fn find_changed(a: &serde_json::Value, b: &serde_json::Value, sentinel: f64) -> Option<f64> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => y.iter().find_map(|(k, vb)| match x.get(k) {
            Some(va) => find_changed(va, vb, sentinel),
            None => find_changed(&Value::Null, vb, sentinel),
        }),
        (Value::Array(x), Value::Array(y)) => y
            .iter()
            .enumerate()
            .find_map(|(i, vb)| find_changed(x.get(i).unwrap_or(&Value::Null), vb, sentinel)),
        (va, Value::Number(n)) if n.as_f64() == Some(sentinel) => Some(va.as_f64().unwrap_or(0.0)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair() -> Params {
        serde_json::from_str(
            r#"{"mesh":{"omega":1,"eps":0.2,"fm":0.1,"fah":[0.05],"zeta":0.05,"b":1}}"#,
        )
        .unwrap()
    }

    #[test]
    fn set_and_get_by_name() {
        let mut p = pair();
        p.set("fah3", 0.01).unwrap();
        assert_eq!(p.mesh.fah, vec![0.05, 0.0, 0.01]);
        assert_eq!(p.get("fah3").unwrap(), 0.01);
        assert_eq!(p.get("eps").unwrap(), 0.2);
        p.set("eps2", 0.5).unwrap();
        assert_eq!(p.mesh.eps_ratios, vec![1.0, 0.5]);
        assert_eq!(p.mesh.eps_phases.len(), 2);
        assert!(matches!(
            p.set("kappa11", 1.0),
            Err(ModelError::UnknownParameter { .. })
        ));
    }

    /// Every bearing name of `set` writes its own field of the rotor's bearings (read
    /// directly, each given a distinct value) and `get` reads it back.
    #[test]
    fn every_bearing_name_sets_its_own_field() {
        let mut p: Params = serde_json::from_str(
            r#"{"mesh":{"omega":1,"eps":0.2,"fm":0.1,"fah":[0.01],"zeta":0.05,"b":1},
                "bearings":{"zeta11":0.01,"zeta22":0.01,"zeta13":0.0125,"zeta23":0.0125,
                "kappa11":0.5,"kappa22":0.5,"kappa13":0.25,"kappa23":0.25,
                "fb1":0,"fb2":0,"bb1":0,"bb2":0}}"#,
        )
        .unwrap();
        type Field = fn(&Bearings) -> f64;
        let fields: [(&str, Field); 14] = [
            ("zeta11", |b| b.zeta11),
            ("zeta22", |b| b.zeta22),
            ("zeta13", |b| b.zeta13),
            ("zeta23", |b| b.zeta23),
            ("kappa11", |b| b.kappa11),
            ("kappa22", |b| b.kappa22),
            ("kappa13", |b| b.kappa13),
            ("kappa23", |b| b.kappa23),
            ("fb1", |b| b.fb1),
            ("fb2", |b| b.fb2),
            ("bb1", |b| b.bb1),
            ("bb2", |b| b.bb2),
            ("omega_t", |b| b.omega_t),
            ("fat", |b| b.fat[0]),
        ];
        for (i, (name, field)) in fields.iter().enumerate() {
            let v = 0.3 + 0.01 * i as f64;
            p.set(name, v).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(field(p.bearings.as_ref().unwrap()), v, "{name}");
            assert_eq!(p.get(name).unwrap(), v, "{name}");
        }
        // each kept its own value: no name wrote another's field
        for (i, (name, field)) in fields.iter().enumerate() {
            assert_eq!(
                field(p.bearings.as_ref().unwrap()),
                0.3 + 0.01 * i as f64,
                "{name}"
            );
        }
    }

    #[test]
    fn load_ratio_sets_fm_and_keeps_fah() {
        let mut p = pair();
        assert!((p.get("load_ratio").unwrap() - 2.0).abs() < 1e-15);
        p.set("load_ratio", 10.0).unwrap();
        assert!((p.mesh.fm - 0.5).abs() < 1e-15);
        assert_eq!(p.mesh.fah, vec![0.05]);
        assert!((p.get("load_ratio").unwrap() - 10.0).abs() < 1e-15);
        let e = p.set("load_ratio", f64::NAN).unwrap_err().to_string();
        assert!(e.contains("load_ratio"), "{e}");
        p.mesh.fah = vec![0.0];
        let e = p.set("load_ratio", 1.0).unwrap_err().to_string();
        assert!(e.contains("load_ratio") && e.contains("fah1"), "{e}");
        assert!(p.get("load_ratio").is_err());
        assert!(
            (p.mesh.fm - 0.5).abs() < 1e-15,
            "a rejected set changes nothing"
        );
    }

    #[test]
    fn paper_convention_kappa() {
        let p = pair();
        // 1 - eps cos W t
        assert!((p.kappa(0.0) - 0.8).abs() < 1e-15);
    }

    #[test]
    fn validation_names_the_field() {
        let mut p = pair();
        p.mesh.zeta = -0.1;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("`zeta`"), "{e}");
        let mut p = pair();
        p.mesh.eps = 1.2;
        assert!(p.validate().unwrap_err().to_string().contains("`eps`"));
        let mut p = pair();
        p.mesh.omega = f64::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("`omega`"));
    }

    /// The documented rule "omega must be >= 1e-3": the bound itself is accepted, the
    /// next float below it is refused.
    #[test]
    fn omega_at_the_lower_bound_is_accepted() {
        let mut p = pair();
        p.mesh.omega = 1e-3;
        p.validate().expect("omega = 1e-3 is allowed");
        p.mesh.omega = f64::from_bits(1e-3f64.to_bits() - 1);
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("`omega`") && e.contains(">= 1e-3"), "{e}");
    }

    /// `kappa(t) = 1 + sum_r eps_r cos(r W t + phi_r)`: with eps = 0.2, eps2 = 0.5 (so
    /// eps_2 = 0.1) and the default phases pi, `1 - 0.2 cos W t - 0.1 cos 2 W t`, written
    /// out at W = 1.5 (harmonic r runs at r W).
    #[test]
    fn kappa_sums_harmonic_r_at_r_times_omega() {
        let mut p = pair();
        p.set("omega", 1.5).unwrap();
        p.set("eps2", 0.5).unwrap();
        for k in 0..12 {
            let t = 0.3 * f64::from(k);
            let want = 1.0 - 0.2 * (1.5 * t).cos() - 0.1 * (3.0 * t).cos();
            assert!((p.kappa(t) - want).abs() < 1e-15, "t = {t}: {}", p.kappa(t));
        }
        // half a mesh period: the first harmonic flips sign, the second does not
        let half = std::f64::consts::PI / 1.5;
        assert!((p.kappa(half) - (1.0 + 0.2 - 0.1)).abs() < 1e-15);
    }
}
