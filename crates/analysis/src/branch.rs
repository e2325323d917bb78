//! Branches of periodic orbits of a gear case in a named parameter: the start on the
//! attractor, the continuation, the switch at a period doubling, and the serialisable
//! [`Branch`] with the parameter under its own name.

use crate::landing::land;
use crate::problem::{GearProblem, GearSummary};
use crate::AnalysisError;
use geardyn_cont::floquet::multipliers;
use geardyn_cont::palc::solve_at;
use geardyn_cont::shooting::Solution;
use geardyn_cont::switching::switch_period_doubling;
use geardyn_cont::{
    continuation, ContError, ContOptions, ContStats, CoreBranch, PeriodicProblem, Point,
    SpecialKind, Stop,
};
use geardyn_flow::{FlowOptions, SteadyOptions};
use geardyn_model::Contact;
use geardyn_model::Model;
use nalgebra::DVector;
use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize, Serializer};

/// Options of [`branch`] and [`jumps`](crate::jumps()).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BranchOptions {
    /// Integrator options (the cell count is chosen from `flow.tol` at an accepted point
    /// once the parameter has moved more than [`RECHOOSE`](crate::RECHOOSE)` (1 + |lambda|)` from where it
    /// was last chosen, and held fixed in between).
    pub flow: FlowOptions,
    /// Continuation options.
    pub cont: ContOptions,
    /// March to the starting orbit (at `from`, from the static state).
    pub steady: SteadyOptions,
    /// Period of the orbits in forcing periods (default 1).
    pub period: usize,
    /// How far past a fold the jump is simulated, in W (default 1e-4).
    pub jump_offset: f64,
    /// Initial offset along the critical eigenvector when switching at a period
    /// doubling (default 1e-2).
    pub switch_delta: f64,
}

impl Default for BranchOptions {
    fn default() -> Self {
        Self {
            flow: FlowOptions::default(),
            cont: ContOptions::default(),
            steady: SteadyOptions::default(),
            period: 1,
            jump_offset: 1e-4,
            switch_delta: 1e-2,
        }
    }
}

/// One point of a branch. Serialised with the parameter value under the parameter's
/// name (`omega`, `eps`, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// Name of the continued parameter.
    pub param: String,
    /// Its value.
    pub value: f64,
    /// Section state `[q; q']` at t = 0.
    pub state: Vec<f64>,
    /// Amplitude of p.
    pub p_a: f64,
    /// Mean of p.
    pub p_m: f64,
    /// Max of p.
    pub p_max: f64,
    /// Min of p.
    pub p_min: f64,
    /// Floquet multipliers `[re, im]`, largest modulus first.
    pub multipliers: Vec<[f64; 2]>,
    /// Every multiplier inside the unit circle.
    pub stable: bool,
    /// Contact pattern.
    pub contact: Contact,
    /// Backlash crossings per forcing period.
    pub crossings_per_period: f64,
    /// Shooting residual `|phi(x) - x|_inf`.
    pub residual: f64,
    /// The parameter component of the unit tangent.
    pub dparam_ds: f64,
    /// Arclength from the start.
    pub s: f64,
}

impl Serialize for BranchPoint {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut m = ser.serialize_map(Some(14))?;
        m.serialize_entry(&self.param, &self.value)?;
        m.serialize_entry("state", &self.state)?;
        m.serialize_entry("p_a", &self.p_a)?;
        m.serialize_entry("p_m", &self.p_m)?;
        m.serialize_entry("p_max", &self.p_max)?;
        m.serialize_entry("p_min", &self.p_min)?;
        m.serialize_entry("multipliers", &self.multipliers)?;
        m.serialize_entry("stable", &self.stable)?;
        m.serialize_entry("contact", &self.contact)?;
        m.serialize_entry("crossings_per_period", &self.crossings_per_period)?;
        m.serialize_entry("residual", &self.residual)?;
        m.serialize_entry("dparam_ds", &self.dparam_ds)?;
        m.serialize_entry("s", &self.s)?;
        m.end()
    }
}

/// A located special point: `kind`, the parameter value under the parameter's name,
/// and its `data`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialPoint {
    /// `fold`, `period_doubling`, `neimark_sacker` or `grazing`.
    pub kind: SpecialKind,
    /// The orbit at the point (its `param`/`value` are the location).
    pub data: BranchPoint,
    /// Width of the final parameter bracket of the location.
    pub param_bracket: f64,
    /// Contact pattern at the branch points before and after it.
    pub contact_before: Contact,
    /// See `contact_before`.
    pub contact_after: Contact,
    /// Stability at the branch points before and after it.
    pub stable_before: bool,
    /// See `stable_before`.
    pub stable_after: bool,
    /// Index of the branch point before it in `points`.
    pub after_point: usize,
}

#[derive(Serialize)]
struct SpecialData<'a> {
    #[serde(flatten)]
    point: &'a BranchPoint,
    param_bracket: f64,
    contact_before: Contact,
    contact_after: Contact,
    stable_before: bool,
    stable_after: bool,
    after_point: usize,
}

impl Serialize for SpecialPoint {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut m = ser.serialize_map(Some(3))?;
        m.serialize_entry("kind", &self.kind)?;
        m.serialize_entry(&self.data.param, &self.data.value)?;
        m.serialize_entry(
            "data",
            &SpecialData {
                point: &self.data,
                param_bracket: self.param_bracket,
                contact_before: self.contact_before,
                contact_after: self.contact_after,
                stable_before: self.stable_before,
                stable_after: self.stable_after,
                after_point: self.after_point,
            },
        )?;
        m.end()
    }
}

/// A branch of periodic orbits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Branch {
    /// The continued parameter.
    pub param: String,
    /// Period of the orbits in forcing periods.
    pub period: usize,
    /// The requested interval.
    pub from: f64,
    /// See `from`.
    pub to: f64,
    /// Accepted points in arclength order.
    pub points: Vec<BranchPoint>,
    /// Located special points in arclength order.
    pub special_points: Vec<SpecialPoint>,
    /// `completed`, `max_steps`, or `failed` with `reason` and `last_param`.
    #[serde(flatten)]
    pub status: Stop,
    /// Counters.
    pub stats: ContStats,
    /// Shooting residual tolerance used (`|G|_inf <= tol (1 + |x|_inf)`).
    pub residual_tol: f64,
    /// The period doubling of the half-period branch this branch was switched from
    /// ([`branch_from_pd`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub switched_from: Option<Box<SpecialPoint>>,
}

fn canonical(name: &str) -> String {
    match name {
        "w" | "omega" => "omega".into(),
        other => other.to_string(),
    }
}

fn to_point(name: &str, pt: &Point<GearSummary>) -> BranchPoint {
    let s = &pt.info.summary;
    BranchPoint {
        param: name.to_string(),
        value: pt.param,
        state: pt.x.as_slice().to_vec(),
        p_a: s.p_a,
        p_m: s.p_m,
        p_max: s.p_max,
        p_min: s.p_min,
        multipliers: pt.multipliers.clone(),
        stable: pt.stable,
        contact: s.contact,
        crossings_per_period: s.crossings_per_period,
        residual: pt.residual,
        dparam_ds: pt.tangent[pt.x.len()],
        s: pt.s,
    }
}

/// The serialisable branch of a core branch.
pub fn to_branch(
    name: &str,
    from: f64,
    to: f64,
    core: &CoreBranch<GearSummary>,
    tol: f64,
) -> Branch {
    let name = canonical(name);
    let points: Vec<BranchPoint> = core.points.iter().map(|p| to_point(&name, p)).collect();
    let special_points = core
        .specials
        .iter()
        .map(|sp| {
            let (a, b) = (
                &core.points[sp.after],
                &core.points[(sp.after + 1).min(core.points.len() - 1)],
            );
            SpecialPoint {
                kind: sp.kind,
                data: to_point(&name, &sp.point),
                param_bracket: sp.param_bracket,
                contact_before: a.info.summary.contact,
                contact_after: b.info.summary.contact,
                stable_before: a.stable,
                stable_after: b.stable,
                after_point: sp.after,
            }
        })
        .collect();
    Branch {
        param: name,
        period: core.period,
        from,
        to,
        points,
        special_points,
        status: core.stop.clone(),
        stats: core.stats,
        residual_tol: tol,
        switched_from: None,
    }
}

/// The periodic orbit at `params` (parameter `name` set to `value`), found by marching
/// from the static state and polishing by Newton (or, when that fails, by Newton from
/// the static state).
///
/// # Errors
/// [`ContError::NoStart`] when Newton does not converge from the marched state.
pub fn start_orbit(
    prob: &mut GearProblem,
    value: f64,
    opts: &BranchOptions,
) -> Result<Solution, AnalysisError> {
    prob.set_param(value)?;
    let sys = prob.system().clone();
    let (x0, _, _) = land(&sys, &sys.static_state(), opts)?;
    let x0 = DVector::from_vec(x0);
    // the marched attractor may have another period than the one asked for: then try
    // Newton from the static state too
    let sol = solve_at(prob, &x0, opts.period, &opts.cont.newton)
        .or_else(|first| {
            let xs = DVector::from_vec(sys.static_state());
            solve_at(prob, &xs, opts.period, &opts.cont.newton).map_err(|_| first)
        })
        .map_err(|e| ContError::NoStart {
            param: value,
            period: opts.period,
            why: e.to_string(),
        })?;
    // a period-k branch starts on an orbit of least period k, not on a period-d orbit
    // (d a proper divisor of k) that is a fixed point of the k-period map too
    for d in (1..opts.period).filter(|d| opts.period.is_multiple_of(*d)) {
        let end = prob.propagate(&sol.x, d, false)?.x;
        let defect = (end - &sol.x).amax();
        if defect <= 1e3 * opts.cont.newton.tol * (1.0 + sol.x.amax()) {
            return Err(ContError::NoStart {
                param: value,
                period: opts.period,
                why: format!(
                    "the orbit found has period {d} (|phi_{d}(x) - x| = {defect:.1e}); start \
                     the period-{} branch at a value of the parameter where the march lands \
                     on it, or switch onto it at a period doubling",
                    opts.period
                ),
            }
            .into());
        }
    }
    Ok(sol)
}

/// The core branch in `name` over `[from, to]` from the attractor at `from`.
///
/// # Errors
/// Bad parameters or options, no starting orbit.
pub fn core_branch(
    params: &Model,
    name: &str,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<CoreBranch<GearSummary>, AnalysisError> {
    opts.cont.validate()?;
    if !(1..=64).contains(&opts.period) {
        return Err(ContError::InvalidOption {
            name: "period",
            why: "must be between 1 and 64".into(),
        }
        .into());
    }
    if !(from.is_finite() && to.is_finite() && from != to) {
        return Err(ContError::InvalidOption {
            name: "from/to",
            why: format!("need finite from != to, got {from}, {to}"),
        }
        .into());
    }
    let mut prob = GearProblem::new(params, name, opts.flow.clone())?;
    let start = start_orbit(&mut prob, from, opts)?;
    let n = start.x.len();
    let mut guide = DVector::zeros(n + 1);
    guide[n] = if to > from { 1.0 } else { -1.0 };
    Ok(continuation(
        &mut prob,
        start,
        &guide,
        (from.min(to), from.max(to)),
        opts.period,
        &opts.cont,
    ))
}

/// The branch of period-`opts.period` orbits in the parameter `name` (`omega`, `eps`,
/// `fm`, `zeta`, `fah`, ...) from the attractor at `from` to `to`, with multipliers,
/// stability, contact pattern, and every special point located. A branch that cannot
/// be continued to `to` comes back with `status: failed`, the reason and the points so far.
///
/// # Errors
/// Bad parameters or options, or no periodic orbit at `from`.
pub fn branch(
    params: &Model,
    name: &str,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<Branch, AnalysisError> {
    let core = core_branch(params, name, from, to, opts)?;
    Ok(to_branch(name, from, to, &core, opts.cont.newton.tol))
}

/// Switch at a period doubling of a computed branch onto the period-`2m` branch and
/// continue it within `[from, to]` of the parameter `name`.
///
/// # Errors
/// [`ContError::NoStart`] when the switch fails; bad parameters.
pub fn period_doubling_branch(
    params: &Model,
    name: &str,
    pd: &SpecialPoint,
    period: usize,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<Branch, AnalysisError> {
    let mut prob = GearProblem::new(params, name, opts.flow.clone())?;
    let x = DVector::from_vec(pd.data.state.clone());
    let sw = switch_period_doubling(
        &mut prob,
        &x,
        pd.data.value,
        period,
        opts.switch_delta,
        &opts.cont.newton,
    )?;
    let core = continuation(
        &mut prob,
        sw.solution,
        &sw.guide,
        (from.min(to), from.max(to)),
        2 * period,
        &opts.cont,
    );
    Ok(to_branch(name, from, to, &core, opts.cont.newton.tol))
}

/// The branch of period-`opts.period` orbits (an even period `2m`) born at the period
/// doubling of the period-`m` branch nearest to `near`: the period-`m` branch over
/// `[from, to]` from the attractor at `from`, its period doublings located, the switch
/// at the one nearest to `near` ([`switch_period_doubling`]), and the period-`2m` branch
/// continued within `[from, to]`, with the doubling under `switched_from`.
///
/// # Errors
/// An odd period, no starting orbit, no period doubling on the period-`m` branch, or a
/// switch that does not land on a period-`2m` orbit ([`ContError::NoStart`]).
pub fn branch_from_pd(
    params: &Model,
    name: &str,
    near: f64,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<Branch, AnalysisError> {
    if opts.period < 2 || !opts.period.is_multiple_of(2) {
        return Err(ContError::InvalidOption {
            name: "period",
            why: format!(
                "{}: a branch switched at a period doubling has an even period (2 for the \
                 doubling of the period-1 branch)",
                opts.period
            ),
        }
        .into());
    }
    let half = BranchOptions {
        period: opts.period / 2,
        ..opts.clone()
    };
    let core = core_branch(params, name, from, to, &half)?;
    let base = to_branch(name, from, to, &core, opts.cont.newton.tol);
    let pd = base
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
        .min_by(|a, b| {
            (a.data.value - near)
                .abs()
                .total_cmp(&(b.data.value - near).abs())
        })
        .ok_or_else(|| ContError::NoStart {
            param: near,
            period: opts.period,
            why: format!(
                "the period-{} branch from {from} to {to} has no period doubling ({} points, \
                 status {:?})",
                half.period,
                base.points.len(),
                base.status
            ),
        })?;
    let mut br = period_doubling_branch(params, name, pd, half.period, from, to, opts)?;
    br.switched_from = Some(Box::new(pd.clone()));
    Ok(br)
}

/// Multipliers of the orbit through `x` at the problem's parameter (for checks).
///
/// # Errors
/// Engine or eigenvalue failures.
pub fn multipliers_at(
    prob: &mut GearProblem,
    x: &DVector<f64>,
    periods: usize,
) -> Result<Vec<[f64; 2]>, AnalysisError> {
    let pr = prob.propagate(x, periods, true)?;
    let mono = pr.monodromy.ok_or(ContError::Singular {
        param: prob.param(),
    })?;
    Ok(multipliers(&mono, prob.param())?.pairs())
}
