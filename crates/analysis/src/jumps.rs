//! The jumps of a frequency range: the folds of the W branch that end a stable branch,
//! and the attractor each jump lands on.

use crate::branch::{core_branch, BranchOptions};
use crate::landing::land;
use crate::problem::GearSummary;
use crate::AnalysisError;
use geardyn_cont::{ContError, CoreBranch, SpecialKind, Stop};
use geardyn_model::Contact;
use geardyn_model::{GearSystem, Model};
use serde::{Deserialize, Serialize};

/// Where a frequency sweep jumps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JumpKind {
    /// An increasing-W sweep jumps here.
    UpSweep,
    /// A decreasing-W sweep jumps here.
    DownSweep,
}

/// A jump: a fold that ends a stable branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Jump {
    /// `up_sweep` or `down_sweep`.
    pub kind: JumpKind,
    /// The fold frequency.
    pub omega: f64,
    /// `p_a` of the orbit at the fold.
    pub p_a_before: f64,
    /// `p_a` of the attractor the motion lands on.
    pub p_a_after: f64,
    /// The frequency the landing was simulated at (`omega` plus or minus `jump_offset`).
    pub omega_after: f64,
    /// Period of the attractor landed on (`None`: not periodic within the budget).
    pub period_after: Option<usize>,
    /// Contact pattern of the fold orbit.
    pub contact_before: Contact,
    /// Contact pattern of the attractor landed on.
    pub contact_after: Contact,
}

/// The jumps of a frequency range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Jumps {
    /// The jumps in arclength order of the branch.
    pub jumps: Vec<Jump>,
    /// The range.
    pub from: f64,
    /// See `from`.
    pub to: f64,
    /// Status of the underlying branch.
    #[serde(flatten)]
    pub status: Stop,
}

/// The jumps of a computed W branch: every fold with a stable side, simulated from the
/// fold orbit at `jump_offset` past the fold.
///
/// # Errors
/// Model or engine failures of the landing simulation.
pub fn jumps_of(
    params: &Model,
    core: &CoreBranch<GearSummary>,
    opts: &BranchOptions,
) -> Result<Vec<Jump>, AnalysisError> {
    let mut out = Vec::new();
    for sp in core.specials.iter().filter(|s| s.kind == SpecialKind::Fold) {
        let a = &core.points[sp.after];
        let Some(b) = core.points.get(sp.after + 1) else {
            continue;
        };
        if a.stable == b.stable {
            continue;
        }
        let n = a.x.len();
        let summary = &sp.point.info.summary;
        out.push(jump_at(
            params,
            (sp.point.param, a.tangent[n].signum()),
            sp.point.x.as_slice(),
            (summary.p_a, summary.contact),
            opts,
        )?);
    }
    Ok(out)
}

/// The jump at the fold `omega` reached sweeping in direction `dir` (the sign of W's
/// change), from the fold orbit `state` with its `(p_a, contact)`: the landing simulated
/// at `jump_offset` past the fold.
fn jump_at(
    params: &Model,
    (omega, dir): (f64, f64),
    state: &[f64],
    (p_a_before, contact_before): (f64, Contact),
    opts: &BranchOptions,
) -> Result<Jump, AnalysisError> {
    let omega_after = omega + dir * opts.jump_offset;
    let mut p = params.clone();
    let model_err = |e| ContError::model(omega_after, e);
    p.set("omega", omega_after).map_err(model_err)?;
    let sys = GearSystem::new(&p).map_err(model_err)?;
    let (_, periodicity, after) = land(&sys, state, opts)?;
    Ok(Jump {
        kind: if dir > 0.0 {
            JumpKind::UpSweep
        } else {
            JumpKind::DownSweep
        },
        omega,
        p_a_before,
        p_a_after: after.p_a,
        omega_after,
        period_after: match periodicity {
            geardyn_flow::Periodicity::Periodic { period } => Some(period),
            geardyn_flow::Periodicity::NotPeriodic => None,
        },
        contact_before,
        contact_after: after.contact,
    })
}

/// The jumps of a serialisable W branch of any period ([`jumps_of`] on a
/// [`Branch`](crate::Branch), e.g. a switched branch of a cascade): every fold whose
/// neighbouring branch points differ in stability ends a stable segment; the landing is
/// simulated from the fold orbit at `jump_offset` past the fold in the direction the
/// branch arrives at it (`dparam_ds` of the point before it).
///
/// # Errors
/// Model or engine failures of the landing simulation.
pub fn jumps_of_branch(
    params: &Model,
    br: &crate::Branch,
    opts: &BranchOptions,
) -> Result<Vec<Jump>, AnalysisError> {
    let mut out = Vec::new();
    if br.param != "omega" {
        return Ok(out);
    }
    for sp in br
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::Fold)
    {
        if sp.stable_before == sp.stable_after {
            continue;
        }
        let Some(a) = br.points.get(sp.after_point) else {
            continue;
        };
        out.push(jump_at(
            params,
            (sp.data.value, a.dparam_ds.signum()),
            &sp.data.state,
            (sp.data.p_a, sp.data.contact),
            opts,
        )?);
    }
    Ok(out)
}

/// The jump-up and jump-down frequencies of W in `[from, to]`: the W branch from the
/// attractor at `from`, its folds that end a stable branch, and the attractor each jump
/// lands on.
///
/// # Errors
/// As [`branch`](crate::branch()), and failures of the landing simulation.
pub fn jumps(
    params: &Model,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<Jumps, AnalysisError> {
    let core = core_branch(params, "omega", from, to, opts)?;
    Ok(Jumps {
        jumps: jumps_of(params, &core, opts)?,
        from,
        to,
        status: core.stop,
    })
}
