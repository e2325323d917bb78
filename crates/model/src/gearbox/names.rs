//! `--set` names of a gearbox: qualified (`mesh2.eps`, `spring1.k`, `load.th_p`) and,
//! for a case with one mesh, the paper's (`eps`, `fah`, `fm`, `zeta`, `b`, ...).

use super::build::bad;
use super::{Fourier, Gearbox, Harmonic, Variation};
use crate::error::show;
use crate::params::MAX_HARMONICS;
use crate::ModelError;
use std::f64::consts::PI;

/// The qualified names of one mesh (after `meshK.`), as listed in messages.
pub const GEARBOX_MESH_NAMES: &str = "k (stiffness scale), eps, epsN (ratio of harmonic N), contact_ratio, low, high, ratio (frequency / W), zeta, c (dashpot), b (both sides), drive, coast, te or fah (TE harmonic 1), teN or fahN";

/// Where a name points.
enum Slot {
    Omega,
    Mesh(usize, MeshField),
    Spring(usize, &'static str),
    Clearance(usize, &'static str),
    Load(String, Option<usize>),
    /// The static mean force of the only mesh.
    Fm,
    /// `fm / te1` of the only mesh.
    LoadRatio,
}

#[derive(Clone, Copy)]
enum MeshField {
    K,
    Eps,
    EpsRatio(usize),
    ContactRatio,
    Low,
    High,
    Ratio,
    Zeta,
    C,
    B,
    Drive,
    Coast,
    Te(usize),
}

/// `eps12` -> ("eps", Some(12)).
fn split_index(name: &str) -> (&str, Option<usize>) {
    let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    if digits == 0 || digits == name.len() || digits > 6 {
        return (name, None);
    }
    let (base, idx) = name.split_at(name.len() - digits);
    (base, idx.parse().ok())
}

fn mesh_field(f: &str) -> Option<MeshField> {
    use MeshField::*;
    Some(match f {
        "k" | "stiffness" => K,
        "eps" => Eps,
        "contact_ratio" => ContactRatio,
        "low" => Low,
        "high" => High,
        "ratio" => Ratio,
        "zeta" => Zeta,
        "c" => C,
        "b" => B,
        "drive" => Drive,
        "coast" => Coast,
        "te" | "fah" => Te(1),
        _ => match split_index(f) {
            ("eps", Some(r)) if r >= 2 => EpsRatio(r),
            ("eps", Some(1)) => Eps,
            ("te" | "fah", Some(r)) if r >= 1 => Te(r),
            _ => return None,
        },
    })
}

impl Gearbox {
    fn element(
        &self,
        prefix: &str,
        kind: &str,
        count: usize,
        names: impl Fn(usize) -> String,
    ) -> Option<usize> {
        if let Some(rest) = prefix.strip_prefix(kind) {
            if let Ok(i) = rest.parse::<usize>() {
                return (1..=count).contains(&i).then(|| i - 1);
            }
        }
        (0..count).find(|&i| names(i) == prefix)
    }

    fn slot(&self, name: &str) -> Result<Slot, ModelError> {
        if matches!(name, "omega" | "w") {
            return Ok(Slot::Omega);
        }
        let single = self.meshes.len() == 1;
        if single {
            match name {
                "fm" => return Ok(Slot::Fm),
                "load_ratio" => return Ok(Slot::LoadRatio),
                "bh" => return Ok(Slot::Mesh(0, MeshField::B)),
                "zeta33" => return Ok(Slot::Mesh(0, MeshField::Zeta)),
                _ => {
                    if !name.contains('.') {
                        if let Some(f) = mesh_field(name).filter(|f| {
                            matches!(
                                f,
                                MeshField::Eps
                                    | MeshField::EpsRatio(_)
                                    | MeshField::Te(_)
                                    | MeshField::Zeta
                                    | MeshField::B
                            ) && !name.starts_with("te")
                        }) {
                            return self.checked(name, Slot::Mesh(0, f));
                        }
                    }
                }
            }
        }
        let unknown = || self.unknown(name);
        let (prefix, field) = name.split_once('.').ok_or_else(unknown)?;
        if prefix == "load" {
            let (dof, h) = match field.split_once('.') {
                Some((d, h)) => (d, Some(h.parse::<usize>().map_err(|_| unknown())?)),
                None => (field, None),
            };
            if !self.dofs.iter().any(|d| d == dof) {
                return Err(unknown());
            }
            return self.checked(name, Slot::Load(dof.to_string(), h));
        }
        if let Some(k) = self.element(prefix, "mesh", self.meshes.len(), |k| self.mesh_name(k)) {
            let f = mesh_field(field).ok_or_else(unknown)?;
            return self.checked(name, Slot::Mesh(k, f));
        }
        if let Some(j) = self.element(prefix, "clearance", self.clearances.len(), |j| {
            self.clearance_name(j)
        }) {
            let f = match field {
                "k" => "k",
                "c" => "c",
                "gap" => "gap",
                "upper" => "upper",
                "lower" => "lower",
                _ => return Err(unknown()),
            };
            return Ok(Slot::Clearance(j, f));
        }
        let spring_name = |i: usize| {
            self.springs[i]
                .name
                .clone()
                .unwrap_or_else(|| format!("spring{}", i + 1))
        };
        if let Some(i) = self.element(prefix, "spring", self.springs.len(), spring_name) {
            let f = match field {
                "k" => "k",
                "c" => "c",
                _ => return Err(unknown()),
            };
            return Ok(Slot::Spring(i, f));
        }
        Err(unknown())
    }

    /// Harmonic indices beyond the limit are refused by name.
    fn checked(&self, name: &str, s: Slot) -> Result<Slot, ModelError> {
        let r = match &s {
            Slot::Mesh(_, MeshField::EpsRatio(r) | MeshField::Te(r)) => *r,
            Slot::Load(_, Some(r)) => *r,
            _ => 1,
        };
        if r == 0 || r > MAX_HARMONICS {
            return Err(ModelError::InvalidName {
                name: name.escape_debug().to_string(),
                rule: format!("the harmonic index must be between 1 and {MAX_HARMONICS}"),
            });
        }
        Ok(s)
    }

    fn unknown(&self, name: &str) -> ModelError {
        ModelError::UnknownParameter {
            name: name.escape_debug().to_string(),
            model: "gearbox".into(),
            known: self.set_names().join(", "),
        }
    }

    /// Every name [`Gearbox::set`] accepts (harmonic indices shown as `N`).
    pub fn set_names(&self) -> Vec<String> {
        let mut out = vec!["omega".to_string()];
        if self.meshes.len() == 1 {
            for n in [
                "eps",
                "epsN",
                "fah",
                "fahN",
                "fm",
                "zeta",
                "b",
                "load_ratio",
            ] {
                out.push(n.into());
            }
        }
        for k in 0..self.meshes.len() {
            let m = format!("mesh{}", k + 1);
            for f in [
                "k",
                "eps",
                "epsN",
                "contact_ratio",
                "low",
                "high",
                "ratio",
                "zeta",
                "c",
                "b",
                "drive",
                "coast",
                "te",
                "teN",
            ] {
                out.push(format!("{m}.{f}"));
            }
        }
        for i in 0..self.springs.len() {
            out.push(format!("spring{}.k", i + 1));
            out.push(format!("spring{}.c", i + 1));
        }
        for j in 0..self.clearances.len() {
            for f in ["k", "c", "gap", "upper", "lower"] {
                out.push(format!("clearance{}.{f}", j + 1));
            }
        }
        for d in &self.dofs {
            out.push(format!("load.{d}"));
            out.push(format!("load.{d}.N"));
        }
        out
    }

    /// Set one parameter by name (not validated: see [`Gearbox::with`]). Qualified names:
    /// `omega` (`w`); `meshK.k`, `.eps`, `.epsN` (ratio of harmonic N to the first, as
    /// the paper's), `.contact_ratio`, `.low`, `.high`, `.ratio`, `.zeta`, `.c`, `.b`
    /// (both sides), `.drive`, `.coast`, `.te`/`.teN` (`.fah`/`.fahN`: TE amplitude of
    /// harmonic N); `springK.k`, `.c`; `clearanceK.k`, `.c`, `.gap`, `.upper`, `.lower`;
    /// `load.DOF` (constant), `load.DOF.N` (harmonic N). `meshK` may also be the mesh's
    /// name. With one mesh the paper's names work too: `eps`, `epsN`, `fah`, `fahN`,
    /// `zeta`, `b`, `fm` (the static mean mesh force: every constant load is scaled to
    /// give it) and `load_ratio` (`fm / fah1`).
    ///
    /// # Errors
    /// [`ModelError::UnknownParameter`] for a name the gearbox does not have,
    /// [`ModelError::InvalidName`] for a harmonic index out of range,
    /// [`ModelError::InvalidField`] for a value that cannot be placed (`eps` on a
    /// contact-ratio mesh, `fm` when no load reaches the mesh).
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        match self.slot(name)? {
            Slot::Omega => self.omega = value,
            Slot::Fm | Slot::LoadRatio => {
                let target = if matches!(self.slot(name)?, Slot::Fm) {
                    value
                } else {
                    let a = self.meshes[0].te.first().map_or(0.0, |h| h.amplitude);
                    if !(a.is_finite() && a != 0.0) {
                        return Err(bad(
                            name,
                            show(value),
                            format!("fm / fah1 needs a finite fah1 != 0 (fah1 = {})", show(a)),
                        ));
                    }
                    value * a
                };
                if !target.is_finite() {
                    return Err(bad(name, show(value), "must be a finite number"));
                }
                let now = self.get("fm")?;
                if now == 0.0 || !now.is_finite() {
                    return Err(bad(
                        name,
                        show(value),
                        "the constant loads give no static mesh force to scale: set a load (load.DOF) instead",
                    ));
                }
                let factor = target / now;
                for l in self.loads.values_mut() {
                    l.constant *= factor;
                }
            }
            Slot::Mesh(k, f) => self.set_mesh(name, k, f, value)?,
            Slot::Spring(i, f) => {
                let s = &mut self.springs[i];
                match f {
                    "k" => s.stiffness = value,
                    _ => s.damping = value,
                }
            }
            Slot::Clearance(j, f) => {
                let c = &mut self.clearances[j];
                match f {
                    "k" => c.stiffness = value,
                    "c" => c.damping = value,
                    "upper" => c.gap.upper = value,
                    "lower" => c.gap.lower = value,
                    _ => {
                        c.gap.upper = value;
                        c.gap.lower = value;
                    }
                }
            }
            Slot::Load(dof, h) => {
                let l = self.loads.entry(dof).or_default();
                match h {
                    None => l.constant = value,
                    Some(r) => {
                        if l.harmonics.len() < r {
                            l.harmonics.resize(
                                r,
                                Harmonic {
                                    amplitude: 0.0,
                                    phase: 0.0,
                                },
                            );
                        }
                        l.harmonics[r - 1].amplitude = value;
                    }
                }
            }
        }
        Ok(())
    }

    fn set_mesh(
        &mut self,
        name: &str,
        k: usize,
        f: MeshField,
        value: f64,
    ) -> Result<(), ModelError> {
        let m = &mut self.meshes[k];
        let wrong = |what: &str| {
            bad(
                name,
                show(value),
                format!(
                    "mesh {} has no {what} (its stiffness variation is of another kind)",
                    k + 1
                ),
            )
        };
        match f {
            MeshField::K => m.stiffness = value,
            MeshField::Eps | MeshField::EpsRatio(_) => {
                if m.variation.is_none() {
                    m.variation = Some(Variation::Fourier(Fourier {
                        eps: 0.0,
                        ratios: vec![1.0],
                        phases: Vec::new(),
                    }));
                }
                let Some(Variation::Fourier(four)) = &mut m.variation else {
                    return Err(wrong("Fourier eps"));
                };
                match f {
                    MeshField::EpsRatio(r) => {
                        if four.ratios.len() < r {
                            four.ratios.resize(r, 0.0);
                        }
                        four.ratios[r - 1] = value;
                        if !four.phases.is_empty() && four.phases.len() < r {
                            four.phases.resize(r, PI);
                        }
                    }
                    _ => four.eps = value,
                }
            }
            MeshField::ContactRatio | MeshField::Low | MeshField::High => {
                let Some(Variation::ContactRatio(c)) = &mut m.variation else {
                    return Err(wrong("contact-ratio waveform"));
                };
                match f {
                    MeshField::ContactRatio => c.ratio = value,
                    MeshField::Low => c.low = value,
                    _ => c.high = value,
                }
            }
            MeshField::Ratio => m.ratio = value,
            MeshField::Zeta => {
                m.damping.zeta = Some(value);
                m.damping.constant = None;
            }
            MeshField::C => {
                m.damping.constant = Some(value);
                m.damping.zeta = None;
            }
            MeshField::B => {
                m.backlash.drive = value;
                m.backlash.coast = value;
            }
            MeshField::Drive => m.backlash.drive = value,
            MeshField::Coast => m.backlash.coast = value,
            MeshField::Te(r) => {
                if m.te.len() < r {
                    m.te.resize(
                        r,
                        Harmonic {
                            amplitude: 0.0,
                            phase: 0.0,
                        },
                    );
                }
                m.te[r - 1].amplitude = value;
            }
        }
        Ok(())
    }

    /// The value of a parameter by name (the names of [`Gearbox::set`]; `b` is the
    /// drive side).
    ///
    /// # Errors
    /// As [`Gearbox::set`]; `fm` needs a valid gearbox.
    pub fn get(&self, name: &str) -> Result<f64, ModelError> {
        Ok(match self.slot(name)? {
            Slot::Omega => self.omega,
            Slot::Fm => {
                let sys = super::GearboxSystem::new(self)?;
                sys.mean_mesh_force(0) * sys.scales().map_or(1.0, |s| s.force)
            }
            Slot::LoadRatio => {
                let a = self.meshes[0].te.first().map_or(0.0, |h| h.amplitude);
                if !(a.is_finite() && a != 0.0) {
                    return Err(bad(
                        name,
                        format!("fah1 = {}", show(a)),
                        "fm / fah1 needs a finite fah1 != 0",
                    ));
                }
                self.get("fm")? / a
            }
            Slot::Mesh(k, f) => {
                let m = &self.meshes[k];
                let four = match &m.variation {
                    Some(Variation::Fourier(f)) => Some(f),
                    _ => None,
                };
                let cr = match &m.variation {
                    Some(Variation::ContactRatio(c)) => Some(c),
                    _ => None,
                };
                let none = |what: &str| bad(name, "-", format!("mesh {} has no {what}", k + 1));
                match f {
                    MeshField::K => m.stiffness,
                    MeshField::Eps => four.map_or(0.0, |f| f.eps),
                    MeshField::EpsRatio(r) => {
                        four.map_or(0.0, |f| f.ratios.get(r - 1).copied().unwrap_or(0.0))
                    }
                    MeshField::ContactRatio => cr.ok_or_else(|| none("contact ratio"))?.ratio,
                    MeshField::Low => cr.ok_or_else(|| none("contact ratio"))?.low,
                    MeshField::High => cr.ok_or_else(|| none("contact ratio"))?.high,
                    MeshField::Ratio => m.ratio,
                    MeshField::Zeta => m.damping.zeta.ok_or_else(|| {
                        none("damping ratio zeta (its damping is a dashpot `constant`)")
                    })?,
                    MeshField::C => m
                        .damping
                        .constant
                        .ok_or_else(|| none("dashpot `constant` (its damping is a ratio zeta)"))?,
                    MeshField::B | MeshField::Drive => m.backlash.drive,
                    MeshField::Coast => m.backlash.coast,
                    MeshField::Te(r) => m.te.get(r - 1).map_or(0.0, |h| h.amplitude),
                }
            }
            Slot::Spring(i, f) => {
                let s = &self.springs[i];
                if f == "k" {
                    s.stiffness
                } else {
                    s.damping
                }
            }
            Slot::Clearance(j, f) => {
                let c = &self.clearances[j];
                match f {
                    "k" => c.stiffness,
                    "c" => c.damping,
                    "lower" => c.gap.lower,
                    _ => c.gap.upper,
                }
            }
            Slot::Load(dof, h) => {
                let l = self.loads.get(&dof);
                match h {
                    None => l.map_or(0.0, |l| l.constant),
                    Some(r) => l
                        .and_then(|l| l.harmonics.get(r - 1))
                        .map_or(0.0, |h| h.amplitude),
                }
            }
        })
    }

    /// Set several parameters, then check every rule; on an error `self` is unchanged.
    ///
    /// # Errors
    /// As [`Gearbox::set`] and [`Gearbox::validate`].
    pub fn set_checked(&mut self, sets: &[(&str, f64)]) -> Result<(), ModelError> {
        let mut g = self.clone();
        for (name, value) in sets {
            g.set(name, *value)?;
        }
        g.validate()?;
        *self = g;
        Ok(())
    }

    /// A copy with one parameter set and every rule checked.
    ///
    /// # Errors
    /// As [`Gearbox::set_checked`].
    pub fn with(&self, name: &str, value: f64) -> Result<Gearbox, ModelError> {
        let mut g = self.clone();
        g.set_checked(&[(name, value)])?;
        Ok(g)
    }
}
