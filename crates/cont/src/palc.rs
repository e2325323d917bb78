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

use crate::floquet::{multipliers, of_pairs, test_functions};
use crate::problem::{OrbitInfo, PeriodicProblem};
use crate::shooting::{
    correct, corrector, fixed_normal, g_lambda, g_lambda_forward, newton, pack, tangent,
    NewtonOptions, Solution,
};
use crate::ContError;
use geardyn_flow::root;
use nalgebra::DVector;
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
/// `unbounded`, `failed`); a failure's error as its message under `reason`.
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
    MaxSteps,
    Unbounded { norm: f64, last_param: f64 },
    Failed { reason: String, last_param: f64 },
}

impl Serialize for Stop {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        match self {
            Stop::Completed => StopDoc::Completed,
            Stop::MaxSteps => StopDoc::MaxSteps,
            &Stop::Unbounded { norm, last_param } => StopDoc::Unbounded { norm, last_param },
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
                    Ok(_) => ContError::InvalidOption {
                        name: "ds_min",
                        why: "step fell below ds_min: the tangent turns too fast or the \
                              corrector leaves the predictor"
                            .into(),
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
        let norm = b.x.amax();
        let last_param = b.param;
        br.points.push(b);
        if outside {
            br.stop = Stop::Completed;
            return br;
        }
        if opts.max_norm.is_some_and(|m| norm > m) {
            br.stop = Stop::Unbounded { norm, last_param };
            return br;
        }
        if let Err(e) = p.set_param(sol.param).and_then(|()| p.adapt()) {
            fail(&mut br, e, sol.param);
            return br;
        }
        // step control: aim at `target_angle` between consecutive tangents, slow down
        // when Newton needs many iterations
        let cos = br.points.last().expect("pushed").tangent.dot(&a.tangent);
        let angle = cos.clamp(-1.0, 1.0).acos().max(1e-6);
        let mut factor = (opts.target_angle / angle).sqrt().clamp(0.5, 1.6);
        if iters >= 5 {
            factor = factor.min(0.6);
        } else if iters >= 4 {
            factor = factor.min(1.0);
        }
        ds = (ds * factor).clamp(opts.ds_min, opts.ds_max);
    }
}

fn point_u<S>(pt: &Point<S>) -> DVector<f64> {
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

/// Detect the special points between accepted points `a` and `b` and locate them.
fn detect<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    br: &mut CoreBranch<P::Summary>,
    a: &Point<P::Summary>,
    b: &Point<P::Summary>,
    ds: f64,
    m: usize,
    opts: &ContOptions,
) -> Result<(), ContError> {
    let n = a.x.len();
    let after = br.points.len() - 1;
    let mut found: Vec<Special<P::Summary>> = Vec::new();
    let changed = |fa: f64, fb: f64| (fa > 0.0) != (fb > 0.0);
    // fold: the parameter component of the tangent changes sign
    if changed(a.tangent[n], b.tangent[n]) {
        let f = |_: &mut P, s: &Solution, t: Option<&DVector<f64>>| {
            t.map(|t| t[n])
                .ok_or(ContError::Singular { param: s.param })
        };
        let (pt, w) = locate(
            p,
            (a, b, ds),
            (a.tangent[n], b.tangent[n]),
            m,
            opts,
            true,
            f,
            false,
        )?;
        found.push(special(SpecialKind::Fold, pt, after, w, None, a, b));
    }
    if changed(a.tests[1], b.tests[1]) {
        let f =
            |_: &mut P, s: &Solution, _: Option<&DVector<f64>>| Ok(test_functions(&s.monodromy)[1]);
        let (pt, w) = locate(
            p,
            (a, b, ds),
            (a.tests[1], b.tests[1]),
            m,
            opts,
            false,
            f,
            false,
        )?;
        found.push(special(
            SpecialKind::PeriodDoubling,
            pt,
            after,
            w,
            None,
            a,
            b,
        ));
    }
    if n >= 3 && changed(a.tests[2], b.tests[2]) {
        let f =
            |_: &mut P, s: &Solution, _: Option<&DVector<f64>>| Ok(test_functions(&s.monodromy)[2]);
        let (pt, w) = locate(
            p,
            (a, b, ds),
            (a.tests[2], b.tests[2]),
            m,
            opts,
            false,
            f,
            false,
        )?;
        if of_pairs(&pt.multipliers).has_unit_complex_pair(1e-6) {
            found.push(special(
                SpecialKind::NeimarkSacker,
                pt,
                after,
                w,
                None,
                a,
                b,
            ));
        }
    }
    if a.crossings != b.crossings {
        let mut any = false;
        for k in 0..a.info.margins.len().min(b.info.margins.len()) {
            let (fa, fb) = (a.info.margins[k], b.info.margins[k]);
            if changed(fa, fb) {
                any = true;
                let f = move |p: &mut P, s: &Solution, _: Option<&DVector<f64>>| {
                    Ok(p.orbit_info(&s.x, m)?.margins[k])
                };
                let (pt, w) = locate(p, (a, b, ds), (fa, fb), m, opts, false, f, false)?;
                found.push(special(SpecialKind::Grazing, pt, after, w, Some(k), a, b));
            }
        }
        if !any {
            let ca = a.crossings;
            let f = move |_: &mut P, s: &Solution, _: Option<&DVector<f64>>| {
                Ok(if s.crossings == ca { -1.0 } else { 1.0 })
            };
            let (pt, w) = locate(p, (a, b, ds), (-1.0, 1.0), m, opts, false, f, true)?;
            found.push(special(SpecialKind::Grazing, pt, after, w, None, a, b));
        }
    }
    found.sort_by(|x, y| x.point.s.total_cmp(&y.point.s));
    br.stats.locate_solves += found.len();
    br.specials.extend(found);
    Ok(())
}

fn special<S>(
    kind: SpecialKind,
    point: Point<S>,
    after: usize,
    w: f64,
    margin: Option<usize>,
    a: &Point<S>,
    b: &Point<S>,
) -> Special<S> {
    Special {
        kind,
        point,
        after,
        param_bracket: w,
        margin,
        crossings: [a.crossings, b.crossings],
    }
}

/// Locate a sign change of `f` between accepted points `a` and `b` (`ds` apart along
/// `a`'s tangent), by Illinois, or bisection for a discrete `f` (`geardyn_flow::root`), correcting every probe
/// onto the branch: at arclength `s in (0, ds)` along `a`'s tangent by pseudo-arclength,
/// or — when `a` is a natural-parameter point ([`ContOptions::natural_min`]; never the
/// bracket of a fold) and `f` needs no tangent — at the parameter a fraction `s / ds` of
/// the way from `a` to `b`, with the parameter fixed. `f` gets the probe's tangent when
/// `needs_tangent` (only then is the probe's `G_lambda` computed). Stops when the
/// parameter bracket is narrower than `locate_tol` and the `s` bracket narrower than
/// `1e-7`. Returns the best point and the final parameter bracket width.
#[allow(clippy::too_many_arguments)]
fn locate<P, F>(
    p: &mut P,
    (a, b, ds): (&Point<P::Summary>, &Point<P::Summary>, f64),
    (fa, fb): (f64, f64),
    m: usize,
    opts: &ContOptions,
    needs_tangent: bool,
    mut f: F,
    discrete: bool,
) -> Result<(Point<P::Summary>, f64), ContError>
where
    P: PeriodicProblem + ?Sized,
    F: FnMut(&mut P, &Solution, Option<&DVector<f64>>) -> Result<f64, ContError>,
{
    let n = a.x.len();
    let (ua, ub) = (point_u(a), point_u(b));
    let natural = !needs_tangent && a.tangent[n].abs() >= opts.natural_min;
    let fixed = fixed_normal(n);
    type Probe = (Solution, Option<DVector<f64>>);
    // the predictor at `s` interpolates the solutions at the bracket's ends `(s0, u0)`,
    // `(s1, u1)`: on the probe's hyperplane (both modes), and within the bracket's
    // curvature error of the branch, so late probes converge in one Newton step
    let eval = |p: &mut P,
                s: f64,
                (s0, u0): (f64, &DVector<f64>),
                (s1, u1): (f64, &DVector<f64>)|
     -> Result<Probe, ContError> {
        // G_lambda interpolated between the bracketing branch points
        let guess = &a.g_lambda + (&b.g_lambda - &a.g_lambda) * (s / ds);
        let up = u0 + (u1 - u0) * ((s - s0) / (s1 - s0));
        let sol = if natural {
            corrector(p, &up, &fixed, m, &opts.newton, Some(&guess), false)?
        } else {
            let newton = &opts.newton;
            corrector(p, &up, &a.tangent, m, newton, Some(&guess), needs_tangent)?
        };
        let t = if needs_tangent {
            Some(tangent(&sol, &a.tangent)?)
        } else {
            None
        };
        Ok((sol, t))
    };
    if (fa > 0.0) == (fb > 0.0) {
        return Err(ContError::InvalidOption {
            name: "locate",
            why: format!("no sign change to locate ({fa:e}, {fb:e})"),
        });
    }
    // `(s, param, u)` of `a`, `b` and every probe: the bracket's ends are among them
    let mut ends: Vec<(f64, f64, DVector<f64>)> =
        vec![(0.0, a.param, ua.clone()), (ds, b.param, ub.clone())];
    let mut last: Option<(Probe, f64)> = None;
    let find = |s: f64, ends: &[(f64, f64, DVector<f64>)]| {
        ends.iter()
            .rev()
            .find(|e| e.0 == s)
            .map(|e| (e.1, e.2.clone()))
            .expect("a bracket end is a probe")
    };
    let settings = root::Settings {
        method: if discrete {
            root::Method::Bisection
        } else {
            root::Method::Illinois
        },
        max_iter: 200,
    };
    let ends_cell = std::cell::RefCell::new(&mut ends);
    // the bracket before each probe (the predictor interpolates its ends)
    let bracket_cell = std::cell::Cell::new((0.0, ds));
    let br = root::find(
        |s| {
            let (s0, s1) = bracket_cell.get();
            let (u0, u1) = {
                let e = ends_cell.borrow();
                (find(s0, &e).1, find(s1, &e).1)
            };
            let (sol, t) = eval(p, s, (s0, &u0), (s1, &u1))?;
            let fs = f(p, &sol, t.as_ref())?;
            ends_cell.borrow_mut().push((s, sol.param, pack(&sol)));
            last = Some(((sol, t), s));
            Ok(fs)
        },
        (0.0, fa),
        (ds, fb),
        &settings,
        |br| {
            bracket_cell.set((br.a, br.b));
            let e = ends_cell.borrow();
            let (l0, l1) = (find(br.a, &e).0, find(br.b, &e).0);
            (l1 - l0).abs() <= opts.locate_tol && br.width() <= 1e-7
        },
    )?;
    if br.status == root::Status::NotBracketed {
        return Err(ContError::InvalidOption {
            name: "locate",
            why: format!("values that do not bracket a sign change ({fa:e}, {fb:e})"),
        });
    }
    let bracket = (br.a, br.b);
    let (l0, l1) = (find(bracket.0, &ends).0, find(bracket.1, &ends).0);
    let width = (l1 - l0).abs();
    let ((mut sol, t), s) = match last {
        Some(b) => b,
        None => {
            let (u0, u1) = (find(bracket.0, &ends).1, find(bracket.1, &ends).1);
            (
                eval(p, bracket.1, (bracket.0, &u0), (bracket.1, &u1))?,
                bracket.1,
            )
        }
    };
    let t = match t {
        Some(t) => t,
        None => {
            // the probe's G_lambda (a forward difference) and tangent, for the point
            p.set_param(sol.param)?;
            let phi = p.propagate(&sol.x, m, false)?.x;
            let step = opts.newton.fd_forward;
            sol.g_lambda = Some(g_lambda_forward(p, &sol.x, &phi, m, step)?);
            tangent(&sol, &a.tangent)?
        }
    };
    let along = if natural {
        a.tangent.dot(&(pack(&sol) - &ua))
    } else {
        s
    };
    let pt = make_point(p, &sol, t, a.s + along, m)?;
    Ok((pt, width))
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
