//! The rules of every field of a [`Gearbox`], each error naming the field by its path
//! in the case file (`params.meshes[1].variation.contact_ratio.ratio`).

use super::build::bad;
use super::{Coordinate, Gearbox, Harmonic, Mass, Variation};
use crate::error::show;
use crate::params::{MAX_HARMONICS, OMEGA_MAX, OMEGA_MIN, VALUE_MAX};
use crate::ModelError;

/// Most DOFs of a gearbox.
pub(crate) const MAX_DOFS: usize = 24;
/// Most clearances with a gap (meshes with backlash and clearance elements): the engine
/// has `3^n` regions.
pub(crate) const MAX_CLEARANCES: usize = 8;
/// Most samples of a stiffness table.
pub(crate) const MAX_TABLE: usize = 4096;

fn sane(field: &str, v: f64) -> Result<(), ModelError> {
    if !v.is_finite() {
        Err(bad(field, show(v), "must be a finite number"))
    } else if v.abs() > VALUE_MAX {
        Err(bad(field, show(v), "must be at most 1e6 in magnitude"))
    } else {
        Ok(())
    }
}

fn at_least(field: &str, v: f64, min: f64, rule: &str) -> Result<(), ModelError> {
    sane(field, v)?;
    if v < min {
        return Err(bad(field, show(v), rule));
    }
    Ok(())
}

fn positive(field: &str, v: f64, what: &str) -> Result<(), ModelError> {
    sane(field, v)?;
    if v <= 0.0 {
        return Err(bad(field, show(v), format!("{what} must be > 0")));
    }
    Ok(())
}

fn name_ok(field: &str, name: &str) -> Result<(), ModelError> {
    if name.is_empty()
        || name.len() > 64
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(bad(
            field,
            format!("\"{}\"", name.escape_debug()),
            "a name is 1 to 64 letters, digits, `_` or `-`",
        ));
    }
    Ok(())
}

fn coordinate(g: &Gearbox, field: &str, c: &Coordinate) -> Result<(), ModelError> {
    for (name, a) in c {
        let f = format!("{field}.{name}");
        if !g.dofs.contains(name) {
            return Err(bad(
                f,
                format!("\"{}\"", name.escape_debug()),
                format!("no such DOF (the DOFs: {})", g.dofs.join(", ")),
            ));
        }
        sane(&f, *a)?;
    }
    if c.values().all(|a| *a == 0.0) {
        return Err(bad(
            field,
            "all zeros",
            "a coordinate needs at least one DOF with a nonzero coefficient",
        ));
    }
    Ok(())
}

fn harmonics(field: &str, list: &[Harmonic]) -> Result<(), ModelError> {
    if list.len() > MAX_HARMONICS {
        return Err(bad(
            field,
            format!("{} entries", list.len()),
            format!("at most {MAX_HARMONICS} harmonics"),
        ));
    }
    for (r, h) in list.iter().enumerate() {
        sane(&format!("{field}[{r}].amplitude"), h.amplitude)?;
        sane(&format!("{field}[{r}].phase"), h.phase)?;
    }
    Ok(())
}

fn matrix(field: &str, rows: &[Vec<f64>], n: usize) -> Result<(), ModelError> {
    if rows.len() != n || rows.iter().any(|r| r.len() != n) {
        return Err(bad(
            field,
            format!("{} rows", rows.len()),
            format!("must be {n} rows of {n} numbers (one per DOF)"),
        ));
    }
    let mut big = 0.0f64;
    for (i, r) in rows.iter().enumerate() {
        for (j, v) in r.iter().enumerate() {
            sane(&format!("{field}[{i}][{j}]"), *v)?;
            big = big.max(v.abs());
        }
    }
    for (i, row) in rows.iter().enumerate() {
        for (j, other) in rows.iter().enumerate().take(i) {
            if (row[j] - other[i]).abs() > 1e-12 * big {
                return Err(bad(
                    format!("{field}[{i}][{j}]"),
                    format!("{} vs [{j}][{i}] = {}", show(row[j]), show(other[i])),
                    "the matrix must be symmetric",
                ));
            }
        }
    }
    Ok(())
}

/// Every field's own rule (the assembled system adds: independent coordinates, no
/// rigid-body mode, rational frequency ratios, a positive definite mass matrix).
pub(crate) fn fields(g: &Gearbox) -> Result<(), ModelError> {
    sane("params.omega", g.omega)?;
    if !(OMEGA_MIN..=OMEGA_MAX).contains(&g.omega) {
        return Err(bad(
            "params.omega",
            show(g.omega),
            "the base frequency must be between 1e-3 and 1e4 (dimensionless)",
        ));
    }
    let n = g.dofs.len();
    if n == 0 || n > MAX_DOFS {
        return Err(bad(
            "params.dofs",
            format!("{n} names"),
            format!("give 1 to {MAX_DOFS} DOF names"),
        ));
    }
    for (i, d) in g.dofs.iter().enumerate() {
        name_ok(&format!("params.dofs[{i}]"), d)?;
        if g.dofs[..i].contains(d) {
            return Err(bad(
                format!("params.dofs[{i}]"),
                format!("\"{d}\""),
                "the DOF names must be distinct",
            ));
        }
    }
    match &g.mass {
        Mass::Diagonal(d) => {
            if d.len() != n {
                return Err(bad(
                    "params.mass",
                    format!("{} masses", d.len()),
                    format!("one mass per DOF ({n})"),
                ));
            }
            for (i, m) in d.iter().enumerate() {
                positive(&format!("params.mass[{i}]"), *m, "a mass")?;
            }
        }
        Mass::Full(rows) => {
            matrix("params.mass", rows, n)?;
            let m = super::build::mass_matrix(g);
            if m.cholesky().is_none() {
                return Err(bad(
                    "params.mass",
                    "not positive definite",
                    "the mass matrix must be positive definite",
                ));
            }
        }
    }
    if let Some(c) = &g.damping {
        matrix("params.damping", c, n)?;
        let cm = nalgebra::DMatrix::from_fn(n, n, |i, j| c[i][j]);
        let big = cm.amax();
        if cm.symmetric_eigenvalues().iter().any(|l| *l < -1e-12 * big) {
            return Err(bad(
                "params.damping",
                "an eigenvalue < 0",
                "the damping matrix must be positive semi-definite (no energy input)",
            ));
        }
    }
    if let Some(z) = &g.modal_damping {
        if z.len() != n {
            return Err(bad(
                "params.modal_damping",
                format!("{} ratios", z.len()),
                format!("one ratio per mode ({n})"),
            ));
        }
        for (i, v) in z.iter().enumerate() {
            at_least(
                &format!("params.modal_damping[{i}]"),
                *v,
                0.0,
                "damping must be >= 0",
            )?;
        }
    }
    for (i, s) in g.springs.iter().enumerate() {
        let f = format!("params.springs[{i}]");
        if let Some(name) = &s.name {
            name_ok(&format!("{f}.name"), name)?;
        }
        coordinate(g, &format!("{f}.coordinate"), &s.coordinate)?;
        at_least(
            &format!("{f}.stiffness"),
            s.stiffness,
            0.0,
            "a stiffness must be >= 0",
        )?;
        at_least(
            &format!("{f}.damping"),
            s.damping,
            0.0,
            "damping must be >= 0",
        )?;
    }
    if g.meshes.is_empty() {
        return Err(bad("params.meshes", "[]", "give at least one mesh"));
    }
    let mut gaps = 0;
    for (k, m) in g.meshes.iter().enumerate() {
        let f = format!("params.meshes[{k}]");
        if let Some(name) = &m.name {
            name_ok(&format!("{f}.name"), name)?;
        }
        coordinate(g, &format!("{f}.coordinate"), &m.coordinate)?;
        positive(&format!("{f}.stiffness"), m.stiffness, "the mesh stiffness")?;
        positive(&format!("{f}.ratio"), m.ratio, "the mesh frequency ratio")?;
        variation(&format!("{f}.variation"), m.variation.as_ref())?;
        let d = &m.damping;
        if d.zeta.is_some() && d.constant.is_some() {
            return Err(bad(
                format!("{f}.damping"),
                "zeta and constant",
                "give the damping as a ratio `zeta` or a dashpot `constant`, not both",
            ));
        }
        if let Some(z) = d.zeta {
            at_least(&format!("{f}.damping.zeta"), z, 0.0, "damping must be >= 0")?;
        }
        if let Some(c) = d.constant {
            at_least(
                &format!("{f}.damping.constant"),
                c,
                0.0,
                "damping must be >= 0",
            )?;
        }
        if let Some(mr) = d.reference_mass {
            positive(&format!("{f}.damping.reference_mass"), mr, "a mass")?;
        }
        harmonics(&format!("{f}.te"), &m.te)?;
        let b = &m.backlash;
        at_least(
            &format!("{f}.backlash.drive"),
            b.drive,
            0.0,
            "a clearance must be >= 0",
        )?;
        at_least(
            &format!("{f}.backlash.coast"),
            b.coast,
            0.0,
            "a clearance must be >= 0",
        )?;
        if b.drive + b.coast > 0.0 {
            gaps += 1;
        }
    }
    for (j, c) in g.clearances.iter().enumerate() {
        let f = format!("params.clearances[{j}]");
        if let Some(name) = &c.name {
            name_ok(&format!("{f}.name"), name)?;
        }
        coordinate(g, &format!("{f}.coordinate"), &c.coordinate)?;
        positive(
            &format!("{f}.stiffness"),
            c.stiffness,
            "the contact stiffness",
        )?;
        at_least(
            &format!("{f}.damping"),
            c.damping,
            0.0,
            "damping must be >= 0",
        )?;
        at_least(
            &format!("{f}.gap.upper"),
            c.gap.upper,
            0.0,
            "a clearance must be >= 0",
        )?;
        at_least(
            &format!("{f}.gap.lower"),
            c.gap.lower,
            0.0,
            "a clearance must be >= 0",
        )?;
        if c.gap.upper + c.gap.lower > 0.0 {
            gaps += 1;
        }
    }
    if gaps > MAX_CLEARANCES {
        return Err(bad(
            "params.clearances",
            format!("{gaps} clearances"),
            format!("at most {MAX_CLEARANCES} meshes with backlash and clearance elements with a gap (the engine has 3^n contact regions)"),
        ));
    }
    let mut names: Vec<String> = (0..g.meshes.len()).map(|k| g.mesh_name(k)).collect();
    names.extend((0..g.clearances.len()).map(|j| g.clearance_name(j)));
    for (i, nm) in names.iter().enumerate() {
        if names[..i].contains(nm) || g.dofs.contains(nm) {
            return Err(bad(
                "params",
                format!("\"{nm}\""),
                "mesh, clearance and DOF names must be distinct",
            ));
        }
    }
    for (dof, load) in &g.loads {
        let f = format!("params.loads.{dof}");
        if !g.dofs.contains(dof) {
            return Err(bad(
                f,
                format!("\"{}\"", dof.escape_debug()),
                format!("no such DOF (the DOFs: {})", g.dofs.join(", ")),
            ));
        }
        sane(&format!("{f}.constant"), load.constant)?;
        harmonics(&format!("{f}.harmonics"), &load.harmonics)?;
    }
    Ok(())
}

fn variation(f: &str, v: Option<&Variation>) -> Result<(), ModelError> {
    match v {
        None => Ok(()),
        Some(Variation::Fourier(four)) => {
            let f = format!("{f}.fourier");
            sane(&format!("{f}.eps"), four.eps)?;
            for (list, name) in [(&four.ratios, "ratios"), (&four.phases, "phases")] {
                if list.len() > MAX_HARMONICS {
                    return Err(bad(
                        format!("{f}.{name}"),
                        format!("{} entries", list.len()),
                        format!("at most {MAX_HARMONICS} harmonics"),
                    ));
                }
                for (i, x) in list.iter().enumerate() {
                    sane(&format!("{f}.{name}[{i}]"), *x)?;
                }
            }
            if four.ratios.is_empty() {
                return Err(bad(
                    format!("{f}.ratios"),
                    "[]",
                    "give at least one ratio ([1] for eps alone)",
                ));
            }
            if four.phases.len() > four.ratios.len() {
                return Err(bad(
                    format!("{f}.phases"),
                    format!("{} entries", four.phases.len()),
                    format!("at most one phase per ratio ({})", four.ratios.len()),
                ));
            }
            let swing: f64 = four.harmonics().map(|(e, _)| e.abs()).sum();
            if swing >= 1.0 {
                return Err(bad(
                    format!("{f}.eps"),
                    show(four.eps),
                    format!(
                        "the mesh stiffness must stay positive: sum |eps_r| = {} must be < 1",
                        show(swing)
                    ),
                ));
            }
            Ok(())
        }
        Some(Variation::ContactRatio(c)) => {
            let f = format!("{f}.contact_ratio");
            sane(&format!("{f}.ratio"), c.ratio)?;
            if !(c.ratio > 1.0 && c.ratio < 3.0) {
                return Err(bad(
                    format!("{f}.ratio"),
                    show(c.ratio),
                    "the contact ratio must be > 1 and < 3 (one to three tooth pairs)",
                ));
            }
            if c.ratio == 2.0 {
                return Err(bad(
                    format!("{f}.ratio"),
                    show(c.ratio),
                    "a contact ratio of exactly 2 has no rectangular waveform: give the constant stiffness instead",
                ));
            }
            positive(&format!("{f}.low"), c.low, "a stiffness")?;
            positive(&format!("{f}.high"), c.high, "a stiffness")?;
            sane(&format!("{f}.phase"), c.phase)
        }
        Some(Variation::Table(t)) => {
            let f = format!("{f}.table");
            sane(&format!("{f}.phase"), t.phase)?;
            if t.position.len() != t.value.len() {
                return Err(bad(
                    format!("{f}.value"),
                    format!("{} values", t.value.len()),
                    format!("one value per position ({})", t.position.len()),
                ));
            }
            if t.position.len() < 2 || t.position.len() > MAX_TABLE {
                return Err(bad(
                    format!("{f}.position"),
                    format!("{} positions", t.position.len()),
                    format!("give 2 to {MAX_TABLE} samples over one mesh cycle"),
                ));
            }
            for (i, (s, v)) in t.position.iter().zip(&t.value).enumerate() {
                sane(&format!("{f}.position[{i}]"), *s)?;
                positive(&format!("{f}.value[{i}]"), *v, "the stiffness")?;
            }
            if t.position[0] != 0.0 {
                return Err(bad(
                    format!("{f}.position[0]"),
                    show(t.position[0]),
                    "the table must cover one mesh cycle: the first position is 0",
                ));
            }
            for i in 1..t.position.len() {
                if t.position[i] <= t.position[i - 1] {
                    return Err(bad(
                        format!("{f}.position[{i}]"),
                        show(t.position[i]),
                        "positions must be strictly increasing",
                    ));
                }
            }
            let last = t.position.len() - 1;
            if t.position[last] > 1.0 {
                return Err(bad(
                    format!("{f}.position[{last}]"),
                    show(t.position[last]),
                    "positions are fractions of one mesh cycle, in [0, 1]",
                ));
            }
            if t.position[last] == 1.0 && t.value[last] != t.value[0] {
                return Err(bad(
                    format!("{f}.value[{last}]"),
                    show(t.value[last]),
                    "the table is periodic: the value at position 1 must equal the value at 0",
                ));
            }
            if t.position[last] == 1.0 && last < 2 {
                return Err(bad(
                    format!("{f}.position"),
                    "2 positions",
                    "give at least two distinct samples in [0, 1)",
                ));
            }
            Ok(())
        }
    }
}

impl Gearbox {
    /// Check every rule: each field's own, then the assembled system's (independent
    /// mesh and clearance coordinates, a positive definite mass matrix, no rigid-body
    /// mode, frequency ratios of small integers).
    ///
    /// # Errors
    /// [`ModelError::InvalidField`] naming the first bad field by its path in the case
    /// file, e.g. `params.meshes[0].coordinate.th_x`.
    ///
    /// A gearbox in physical units is checked after its conversion
    /// ([`Gearbox::to_dimensionless`]).
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.units.is_some() {
            return self.to_dimensionless()?.0.validate();
        }
        fields(self)?;
        super::build::build(self).map(|_| ())
    }
}
