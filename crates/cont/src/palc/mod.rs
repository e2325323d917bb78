//! Pseudo-arclength continuation of periodic orbits with adaptive steps, step rejection,
//! and detection and location of special points (folds, period doublings,
//! Neimark–Sacker points, grazings).
//!
//! ```text
//! predictor:  u_p = u_k + ds t_k                    u = (x, lambda)
//! corrector:  G(u) = 0,  t_k . (u - u_p) = 0        (Newton, bordered Jacobian)
//! tangent:    [G_x  G_lambda; t_k^T] t = [0; 1],  t <- t / |t|
//! ```
//!
//! A step is rejected (and retried with half the step) when Newton fails, when the new
//! tangent turns by more than the allowed angle, or when the corrected point lies too far
//! from the predictor: the branch is never left silently. Special points are located
//! between two accepted points by Illinois iteration on the arclength of the first
//! point's tangent, each trial point being corrected back onto the branch.
//!
//! A pair of special points inside one step (a multiplier through -1 and back) would
//! leave no sign change at the accepted points: the step control also slows down as a
//! multiplier approaches a critical value, and a trial whose test functions dip towards
//! zero inside the step is cut to end at the dip (`watch`).

mod locate;
mod observe;
mod watch;

use crate::floquet::{multipliers, test_functions};
use crate::problem::{OrbitInfo, PeriodicProblem};
use crate::shooting::{
    correct, corrector, fixed_normal, g_lambda, newton, pack, tangent, NewtonOptions, Solution,
};
use crate::ContError;
use locate::detect;
use nalgebra::DVector;
pub use observe::{Observer, Progress};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Options of [`continuation`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContOptions {
    /// Initial arclength step (default 0.02).
    pub ds: f64,
    /// Smallest step: below it the branch ends as failed (default 1e-7).
    pub ds_min: f64,
    /// Largest step (default 0.08).
    pub ds_max: f64,
    /// Step budget (default 5000).
    pub max_steps: usize,
    /// Smallest cosine between consecutive tangents: a step that turns the tangent more
    /// is rejected (default 0.97, about 14 degrees).
    pub min_cos: f64,
    /// The step is adapted towards this angle (radians) between consecutive tangents
    /// (default 0.12, must stay below `acos(min_cos)`).
    pub target_angle: f64,
    /// Largest distance between the predictor and the corrected point, relative to the
    /// step (default 0.5).
    pub max_deviation: f64,
    /// Special points are located until the parameter bracket is narrower than this
    /// (default 1e-11).
    pub locate_tol: f64,
    /// The branch ends as [`Stop::Unbounded`] once the largest component of an orbit's
    /// section state exceeds this (a branch climbing to infinite amplitude, e.g. towards
    /// a parametric instability of the underlying linear system; default `None`: no
    /// bound).
    pub max_norm: Option<f64>,
    /// A step whose last tangent has a parameter component of at least this (in
    /// absolute value) is corrected at the predictor's parameter value (the natural
    /// parameter, a local parametrisation in the sense of Rheinboldt), and by
    /// pseudo-arclength otherwise (default 0.3; above 1: always pseudo-arclength). Away
    /// from folds this solves the same branch point up to where it lies on the branch;
    /// all Newton iterates then share one parameter value, so a model can reuse its
    /// discretisation (the gear model's cell propagators) between them. A fold, where the
    /// component vanishes, is always passed by pseudo-arclength: one accepted step turns
    /// the tangent by at most `acos(min_cos)`.
    pub natural_min: f64,
    /// Newton options for the corrector.
    pub newton: NewtonOptions,
    /// Step control on the multipliers: a distance of the multipliers from a critical
    /// value (+1, -1, the unit circle) that shrank by the fraction `r` over a step asks
    /// for the step factor `sqrt(approach / r)` (default 0.2; in (0.148, 0.25): a straight
    /// approach crosses in a few steps, a quadratic dip is not jumped over).
    pub approach: f64,
    /// Told of every accepted step ([`Progress::Step`]; a progress bar). Not a setting:
    /// never serialised, changes no number.
    #[serde(skip)]
    pub observer: Observer,
}

impl Default for ContOptions {
    fn default() -> Self {
        Self {
            ds: 0.02,
            ds_min: 1e-7,
            ds_max: 0.08,
            max_steps: 5000,
            min_cos: 0.97,
            target_angle: 0.12,
            max_deviation: 0.5,
            locate_tol: 1e-11,
            max_norm: None,
            natural_min: 0.3,
            newton: NewtonOptions::default(),
            approach: 0.2,
            observer: Observer::default(),
        }
    }
}

impl ContOptions {
    /// Check every option once.
    ///
    /// # Errors
    /// [`ContError::InvalidOption`] naming the option.
    pub fn validate(&self) -> Result<(), ContError> {
        let bad = |name, why: &str| {
            Err(ContError::InvalidOption {
                name,
                why: why.into(),
            })
        };
        if !(self.ds_min > 0.0 && self.ds_min <= self.ds && self.ds <= self.ds_max) {
            return bad("ds", "need 0 < ds_min <= ds <= ds_max");
        }
        if !self.ds_max.is_finite() {
            return bad("ds_max", "must be finite");
        }
        if !(self.min_cos > 0.0 && self.min_cos < 1.0) {
            return bad("min_cos", "must be in (0, 1)");
        }
        if !(self.target_angle > 0.0 && self.target_angle < self.min_cos.acos()) {
            return bad("target_angle", "must be in (0, acos(min_cos))");
        }
        if !(self.max_deviation.is_finite() && self.max_deviation > 0.0) {
            return bad("max_deviation", "must be > 0");
        }
        if !(self.locate_tol.is_finite() && self.locate_tol > 0.0) {
            return bad("locate_tol", "must be > 0");
        }
        if !(self.approach > 0.148 && self.approach < 0.25) {
            return bad("approach", "must be in (0.148, 0.25)");
        }
        if self.max_steps == 0 {
            return bad("max_steps", "must be >= 1");
        }
        if self.max_norm.is_some_and(|m| m.is_nan() || m <= 0.0) {
            return bad("max_norm", "must be > 0");
        }
        // the fold guarantee: a natural step starts where the tangent turning by
        // acos(min_cos) cannot bring its parameter component to zero
        let turn = self.min_cos.acos().sin();
        if !(self.natural_min.is_finite() && self.natural_min > turn) {
            return Err(ContError::InvalidOption {
                name: "natural_min",
                why: format!(
                    "{} must be finite and above sin(acos(min_cos)) = {turn:.3} (a fold must \
                     be met by pseudo-arclength): raise natural_min or min_cos",
                    self.natural_min
                ),
            });
        }
        self.newton.validate()
    }
}

/// An accepted branch point.
#[derive(Debug, Clone, PartialEq)]
pub struct Point<S> {
    /// Parameter value.
    pub param: f64,
    /// State on the section.
    pub x: DVector<f64>,
    /// Floquet multipliers `(re, im)`, largest modulus first.
    pub multipliers: Vec<[f64; 2]>,
    /// Every multiplier inside the unit circle.
    pub stable: bool,
    /// Boundary crossings over the `m` periods.
    pub crossings: usize,
    /// Shooting residual `|G|_inf`.
    pub residual: f64,
    /// Unit tangent `(dx/ds, dlambda/ds)`.
    pub tangent: DVector<f64>,
    /// `G_lambda` at the point.
    pub g_lambda: DVector<f64>,
    /// Arclength from the start.
    pub s: f64,
    /// `[det(Phi - I), det(Phi + I), det(Phi (.) Phi - I)]`.
    pub tests: [f64; 3],
    /// Orbit measures.
    pub info: OrbitInfo<S>,
}

/// Kind of special point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpecialKind {
    /// A multiplier through +1; the parameter's tangent component changes sign.
    Fold,
    /// A multiplier through -1.
    PeriodDoubling,
    /// A complex pair through the unit circle.
    NeimarkSacker,
    /// The count of boundary crossings per period changes.
    Grazing,
}

/// A located special point.
#[derive(Debug, Clone, PartialEq)]
pub struct Special<S> {
    /// Kind.
    pub kind: SpecialKind,
    /// The point itself (tangent from the located solution).
    pub point: Point<S>,
    /// Index of the accepted point before it.
    pub after: usize,
    /// Width of the final parameter bracket.
    pub param_bracket: f64,
    /// For a grazing: which margin changed sign (`None`: located on the crossing count).
    pub margin: Option<usize>,
    /// Crossings at the two bracketing branch points (grazing).
    pub crossings: [usize; 2],
}

/// Why a branch ended. Serialised with a `status` tag (`completed`, `max_steps`,
/// `unbounded`, `failed`); every status but `completed` with a `reason` (a failure's error
/// as its message).
#[derive(Debug, Clone)]
pub enum Stop {
    /// The parameter reached the end of the interval (the last point is on it).
    Completed,
    /// The step budget ran out.
    MaxSteps,
    /// The orbit's section state grew beyond `ContOptions::max_norm` (the last point is
    /// the first one beyond it).
    Unbounded {
        /// Largest component of the last point's section state.
        norm: f64,
        /// Parameter value of the last accepted point.
        last_param: f64,
    },
    /// The orbit became one of a proper divisor `period` of the branch's period (a
    /// switched branch that merged back into the branch it doubled from; the last point
    /// is the first one within `defect` of it; [`continuation_until`]).
    PeriodReduced {
        /// The smaller period reached.
        period: usize,
        /// `|phi_period(x) - x|_inf` at the last point.
        defect: f64,
        /// Parameter value of the last accepted point.
        last_param: f64,
    },
    /// The branch came back to its first orbit (a closed loop; the last point is the
    /// first one back within a step of it; [`continuation_until`]).
    Closed {
        /// Parameter value of the last accepted point.
        last_param: f64,
    },
    /// The continuation could not proceed.
    Failed {
        /// What went wrong (shared: a branch is cloned into its serialisable forms).
        error: Arc<ContError>,
        /// Parameter value of the last accepted point.
        last_param: f64,
    },
}

impl Stop {
    fn failed(error: ContError, last_param: f64) -> Self {
        Stop::Failed {
            error: Arc::new(error),
            last_param,
        }
    }
}

/// Two failures are equal when their messages and last parameters are.
impl PartialEq for Stop {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Stop::Completed, Stop::Completed) | (Stop::MaxSteps, Stop::MaxSteps) => true,
            (
                Stop::Unbounded { norm, last_param },
                Stop::Unbounded {
                    norm: n2,
                    last_param: l2,
                },
            ) => norm == n2 && last_param == l2,
            (
                Stop::PeriodReduced {
                    period,
                    defect,
                    last_param,
                },
                Stop::PeriodReduced {
                    period: p2,
                    defect: d2,
                    last_param: l2,
                },
            ) => period == p2 && defect == d2 && last_param == l2,
            (Stop::Closed { last_param }, Stop::Closed { last_param: l2 }) => last_param == l2,
            (
                Stop::Failed { error, last_param },
                Stop::Failed {
                    error: e2,
                    last_param: l2,
                },
            ) => error.to_string() == e2.to_string() && last_param == l2,
            _ => false,
        }
    }
}

#[derive(Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
enum StopDoc {
    Completed,
    MaxSteps {
        reason: &'static str,
    },
    Unbounded {
        norm: f64,
        last_param: f64,
        reason: String,
    },
    PeriodReduced {
        reduced_to: usize,
        defect: f64,
        last_param: f64,
        reason: String,
    },
    Closed {
        last_param: f64,
        reason: &'static str,
    },
    Failed {
        reason: String,
        last_param: f64,
    },
}

impl Serialize for Stop {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        match self {
            Stop::Completed => StopDoc::Completed,
            Stop::MaxSteps => StopDoc::MaxSteps {
                reason: "the step budget (max_steps) ran out before the end of the interval",
            },
            &Stop::Unbounded { norm, last_param } => StopDoc::Unbounded {
                norm,
                last_param,
                reason: format!(
                    "the section state grew to {norm:.3e} (beyond max_norm) at the parameter \
                     {last_param}: the branch climbs towards infinite amplitude there and \
                     cannot be continued past it"
                ),
            },
            &Stop::PeriodReduced {
                period,
                defect,
                last_param,
            } => StopDoc::PeriodReduced {
                reduced_to: period,
                defect,
                last_param,
                reason: format!(
                    "the orbit became period-{period} (|phi_{period}(x) - x| = {defect:.1e}) \
                     at the parameter {last_param}: the branch merged into the period-{period} \
                     branch there"
                ),
            },
            &Stop::Closed { last_param } => StopDoc::Closed {
                last_param,
                reason: "the branch came back to its first orbit: a closed loop",
            },
            Stop::Failed { error, last_param } => StopDoc::Failed {
                reason: error.to_string(),
                last_param: *last_param,
            },
        }
        .serialize(ser)
    }
}

/// Counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ContStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Corrector solutions computed while locating special points.
    pub locate_solves: usize,
    /// Accepted steps corrected at the predictor's parameter value
    /// ([`ContOptions::natural_min`]).
    pub natural: usize,
    /// Trials cut short to end where a test function dips towards zero (counted among
    /// `rejected` too).
    #[serde(default)]
    pub dips: usize,
}

/// A computed branch.
#[derive(Debug, Clone, PartialEq)]
pub struct CoreBranch<S> {
    /// Period of the orbits in forcing periods.
    pub period: usize,
    /// Accepted points in arclength order.
    pub points: Vec<Point<S>>,
    /// Special points in arclength order.
    pub specials: Vec<Special<S>>,
    /// Why it ended.
    pub stop: Stop,
    /// Counters.
    pub stats: ContStats,
}

/// Assemble a [`Point`] of a converged solution with its tangent.
///
/// # Errors
/// Eigenvalue or propagation failures.
pub fn make_point<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    sol: &Solution,
    tangent: DVector<f64>,
    s: f64,
    m: usize,
) -> Result<Point<P::Summary>, ContError> {
    let mu = multipliers(&sol.monodromy, sol.param)?;
    let info = p.orbit_info(&sol.x, m)?;
    Ok(Point {
        param: sol.param,
        x: sol.x.clone(),
        stable: mu.is_stable(),
        multipliers: mu.pairs(),
        crossings: sol.crossings,
        residual: sol.residual,
        tests: test_functions(&sol.monodromy),
        g_lambda: sol
            .g_lambda
            .clone()
            .ok_or(ContError::Singular { param: sol.param })?,
        tangent,
        s,
        info,
    })
}

/// Find the orbit at the problem's current parameter from a guess `x0`, with `G_lambda`.
///
/// # Errors
/// Newton failures.
pub fn solve_at<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    x0: &DVector<f64>,
    m: usize,
    opts: &NewtonOptions,
) -> Result<Solution, ContError> {
    p.adapt()?;
    let mut sol = newton(p, x0, m, opts)?;
    sol.g_lambda = Some(g_lambda(p, &sol.x, m, opts.fd_step)?);
    Ok(sol)
}

/// Continue the branch through `start` (a solution with `G_lambda`), leaving along the
/// tangent oriented by `guide` (a vector in `(x, lambda)` space), until the parameter
/// leaves `[bounds.0, bounds.1]` (the last point is placed on the bound), the step budget
/// runs out, or a step below `ds_min` fails (a partial branch with [`Stop::Failed`]).
pub fn continuation<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    start: Solution,
    guide: &DVector<f64>,
    bounds: (f64, f64),
    m: usize,
    opts: &ContOptions,
) -> CoreBranch<P::Summary> {
    continuation_until(p, start, guide, bounds, m, opts, &mut |_, _| Ok(None))
}

/// A check of every accepted point of [`continuation_until`] (after the first): `Some`
/// ends the branch there with that status.
pub type StopCheck<'a, P> = dyn FnMut(&mut P, &Point<<P as PeriodicProblem>::Summary>) -> Result<Option<Stop>, ContError>
    + 'a;

/// [`continuation`] that also ends the branch when `check` says so at an accepted point
/// (the point is kept as the last one): a switched branch that merged back
/// ([`Stop::PeriodReduced`]) or closed ([`Stop::Closed`]). With a check that never
/// stops it computes the same branch as [`continuation`].
pub fn continuation_until<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    start: Solution,
    guide: &DVector<f64>,
    bounds: (f64, f64),
    m: usize,
    opts: &ContOptions,
    check: &mut StopCheck<'_, P>,
) -> CoreBranch<P::Summary> {
    let mut br = CoreBranch {
        period: m,
        points: Vec::new(),
        specials: Vec::new(),
        stop: Stop::Completed,
        stats: ContStats::default(),
    };
    if let Err(e) = opts.validate() {
        br.stop = Stop::failed(e, start.param);
        return br;
    }
    let (lo, hi) = bounds;
    let fail = |br: &mut CoreBranch<P::Summary>, e: ContError, last: f64| {
        br.stop = Stop::failed(e, last);
    };
    let first = tangent(&start, guide).and_then(|t| make_point(p, &start, t, 0.0, m));
    match first {
        Ok(pt) => br.points.push(pt),
        Err(e) => {
            fail(&mut br, e, start.param);
            return br;
        }
    }
    let mut ds = opts.ds;
    let mut steps = 0;
    // this step's trial was already cut at a dip (once per step)
    let mut cut = false;
    loop {
        if steps >= opts.max_steps {
            br.stop = Stop::MaxSteps;
            return br;
        }
        steps += 1;
        let a = br.points.last().expect("one point").clone();
        let ua = point_u(&a);
        let up = &ua + &a.tangent * ds;
        // G_lambda at the predictor, extrapolated linearly in arclength from the last two
        // points (from the last one alone at the start)
        let guess = match br.points.len().checked_sub(2).map(|i| &br.points[i]) {
            Some(prev) if a.s > prev.s => {
                &a.g_lambda + (&a.g_lambda - &prev.g_lambda) * (ds / (a.s - prev.s))
            }
            _ => a.g_lambda.clone(),
        };
        let n = a.x.len();
        let natural = a.tangent[n].abs() >= opts.natural_min;
        let normal = if natural {
            fixed_normal(n)
        } else {
            a.tangent.clone()
        };
        let trial =
            corrector(p, &up, &normal, m, &opts.newton, Some(&guess), true).and_then(|sol| {
                let t = tangent(&sol, &a.tangent)?;
                Ok((sol, t))
            });
        let ok = match &trial {
            Ok((sol, t)) => {
                let dev = (pack(sol) - &up).norm();
                t.dot(&a.tangent) >= opts.min_cos && dev <= opts.max_deviation * ds
            }
            Err(_) => false,
        };
        if !ok {
            br.stats.rejected += 1;
            ds *= 0.5;
            if ds < opts.ds_min {
                let reason = match trial {
                    Err(e) => e,
                    Ok(_) => ContError::StepTooSmall {
                        param: a.param,
                        ds_min: opts.ds_min,
                    },
                };
                fail(&mut br, reason, a.param);
                return br;
            }
            continue;
        }
        let (sol, t) = trial.expect("checked");
        let iters = sol.iterations;
        // arclength along a's tangent: `ds` for a pseudo-arclength step; for a natural
        // one, where b lies off that hyperplane, its projection, so that `locate`'s
        // pseudo-arclength solves at `ds_b` reproduce b
        let along = a.tangent.dot(&(pack(&sol) - &ua));
        let b = match make_point(p, &sol, t, a.s + along, m) {
            Ok(b) => b,
            Err(e) => {
                fail(&mut br, e, a.param);
                return br;
            }
        };
        let outside = b.param < lo || b.param > hi;
        let b = if outside {
            // place the last point on the bound: natural-parameter corrector there
            let bound = if b.param > hi { hi } else { lo };
            match end_point(p, &a, &b, bound, m, opts) {
                Ok(e) => e,
                Err(e) => {
                    fail(&mut br, e, a.param);
                    return br;
                }
            }
        } else {
            b
        };
        let ds_b = b.s - a.s;
        if !cut {
            let prev = br.points.len().checked_sub(2).map(|i| &br.points[i]);
            if let Some(h) = prev.and_then(|p| watch::dip_step(p, &a, &b)) {
                if h >= opts.ds_min && h < ds_b {
                    br.stats.rejected += 1;
                    br.stats.dips += 1;
                    cut = true;
                    ds = h;
                    continue;
                }
            }
        }
        if let Err(e) = detect(p, &mut br, &a, &b, ds_b, m, opts) {
            // a special point that cannot be located on this step: retry a shorter one
            br.stats.rejected += 1;
            ds *= 0.5;
            if outside || ds < opts.ds_min {
                fail(&mut br, e, a.param);
                return br;
            }
            continue;
        }
        br.stats.accepted += 1;
        br.stats.natural += usize::from(natural);
        cut = false;
        let norm = b.x.amax();
        let last_param = b.param;
        br.points.push(b);
        opts.observer.notify(Progress::Step {
            points: br.points.len(),
            param: last_param,
        });
        if outside {
            br.stop = Stop::Completed;
            return br;
        }
        if opts.max_norm.is_some_and(|m| norm > m) {
            br.stop = Stop::Unbounded { norm, last_param };
            return br;
        }
        match check(p, br.points.last().expect("pushed")) {
            Ok(Some(stop)) => {
                br.stop = stop;
                return br;
            }
            Ok(None) => {}
            Err(e) => {
                fail(&mut br, e, last_param);
                return br;
            }
        }
        if let Err(e) = p.set_param(sol.param).and_then(|()| p.adapt()) {
            fail(&mut br, e, sol.param);
            return br;
        }
        // step control: aim at `target_angle` between consecutive tangents, slow down
        // as a multiplier approaches a critical value and when Newton needs many
        // iterations
        let last = br.points.last().expect("pushed");
        let cos = last.tangent.dot(&a.tangent);
        let angle = cos.clamp(-1.0, 1.0).acos().max(1e-6);
        let near = watch::approach_factor(
            &watch::distances(&a),
            &watch::distances(last),
            opts.approach,
        );
        let mut factor = (opts.target_angle / angle).sqrt().min(near).clamp(0.5, 1.6);
        if iters >= 5 {
            factor = factor.min(0.6);
        } else if iters >= 4 {
            factor = factor.min(1.0);
        }
        ds = (ds * factor).clamp(opts.ds_min, opts.ds_max);
    }
}

pub(super) fn point_u<S>(pt: &Point<S>) -> DVector<f64> {
    let n = pt.x.len();
    let mut u = DVector::zeros(n + 1);
    u.rows_mut(0, n).copy_from(&pt.x);
    u[n] = pt.param;
    u
}

/// The point on the branch between `a` and `b` at parameter `bound`.
fn end_point<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    a: &Point<P::Summary>,
    b: &Point<P::Summary>,
    bound: f64,
    m: usize,
    opts: &ContOptions,
) -> Result<Point<P::Summary>, ContError> {
    let n = a.x.len();
    let (ua, ub) = (point_u(a), point_u(b));
    let theta = (bound - a.param) / (b.param - a.param);
    let up = &ua + (&ub - &ua) * theta;
    let mut up = up;
    up[n] = bound;
    let sol = correct(p, &up, &fixed_normal(n), m, &opts.newton)?;
    let t = tangent(&sol, &a.tangent)?;
    // arclength along a's tangent, as for every other step (`locate` relies on it)
    let s = a.s + a.tangent.dot(&(pack(&sol) - &ua));
    make_point(p, &sol, t, s, m)
}

/// Solve at the problem's current parameter from the guess `x0` and continue towards
/// `to` (the parameter moves towards `to` first; the interval is `[from, to]`).
///
/// # Errors
/// A start that does not converge.
pub fn branch_from<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    x0: &DVector<f64>,
    to: f64,
    m: usize,
    opts: &ContOptions,
) -> Result<CoreBranch<P::Summary>, ContError> {
    opts.validate()?;
    let from = p.param();
    let start = solve_at(p, x0, m, &opts.newton)?;
    let n = start.x.len();
    let mut guide = DVector::zeros(n + 1);
    guide[n] = if to >= from { 1.0 } else { -1.0 };
    Ok(continuation(
        p,
        start,
        &guide,
        (from.min(to), from.max(to)),
        m,
        opts,
    ))
}
