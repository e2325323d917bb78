//! Charts of a gear case: every curve of special points (fold, period doubling,
//! Neimark–Sacker, grazing) of the period-1 branch in a rectangle of two named
//! parameters, seeded from one-parameter branches in x at a few y values and traced by
//! `geardyn_cont::curves`, with their codimension-two points; and those of the period-2,
//! 4, ... branches of the seed branches' period-doubling cascades, traced on the
//! k-period map ([`CurveOptions::max_period`]).
//!
//! **Regimes** on each side of a curve: on the seed's one-parameter branch in `a` (over
//! the chart's range from the attractor at its start), at a probe on each side of the
//! seed, every orbit of the branch at the probe (corrected there), with its stability
//! and contact. Orbits on branches not connected to that one are not seen.

use crate::branch::{core_branch, to_branch, Branch, BranchOptions};
use crate::cascade::{cascade_branches, MAX_CASCADE_DEPTH};
use crate::plane::Plane;
use crate::problem::{GearProblem, GearSummary};
use crate::AnalysisError;
use geardyn_cont::curves::{
    self, trace_curve, Codim2Point, Curve, CurveKind, CurveRun, TestFunction, TraceOptions, Traced,
};
use geardyn_cont::floquet::multipliers;
use geardyn_cont::shooting::{correct, fixed_normal, NewtonOptions};
use geardyn_cont::{
    ContError, CoreBranch, PeriodicProblem, PlaneProblem, Progress, SpecialKind, Stop,
};
use geardyn_model::Contact;
use geardyn_model::Model;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// The period-1 orbits found at one probe point of the plane.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Regime {
    /// Probe point `(x, y)`.
    pub at: [f64; 2],
    /// Period of the orbits in forcing periods (that of the curve's branch).
    pub period: usize,
    /// Contact pattern of each stable orbit.
    pub stable: Vec<Contact>,
    /// Contact pattern of each unstable orbit.
    pub unstable: Vec<Contact>,
    /// Status of the branch the orbits come from (`completed` unless it failed).
    pub branch_status: String,
}

impl Regime {
    fn describe(&self) -> String {
        let list = |v: &[Contact]| {
            v.iter()
                .map(|c| contact_name(*c))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let total = self.stable.len() + self.unstable.len();
        let mut s = format!(
            "{total} period-{} orbit{} on the branch, {} stable",
            self.period,
            if total == 1 { "" } else { "s" },
            self.stable.len()
        );
        if !self.stable.is_empty() {
            s += &format!(" ({})", list(&self.stable));
        }
        if !self.unstable.is_empty() {
            s += &format!("; unstable: {}", list(&self.unstable));
        }
        if self.branch_status != "completed" {
            s += &format!(" [branch {}]", self.branch_status);
        }
        s
    }
}

pub(crate) fn contact_name(c: Contact) -> &'static str {
    match c {
        Contact::NoImpact => "no_impact",
        Contact::SingleSided => "single_sided",
        Contact::DoubleSided => "double_sided",
        Contact::NoContact => "no_contact",
    }
}

/// Counters of a [`trace_curves`] run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct CurveStats {
    /// One-parameter seed branches computed.
    pub branches: usize,
    /// Seed special points found on the seed branches.
    pub seeds: usize,
    /// Seeds skipped because a traced curve already passes through them.
    pub duplicates: usize,
    /// Period-doubled branches switched at the seed branches' doublings (and at
    /// theirs, down to `max_period`).
    pub doubled_branches: usize,
    /// Seeds on a doubled branch at the doubling it was born at (or merges into): a
    /// vertical birth, whose curve is that doubling's ([`CurveOptions::max_period`]).
    pub births: usize,
    /// Accepted curve points.
    pub points: usize,
    /// Rejected curve steps.
    pub rejected: usize,
    /// Period-map propagations.
    pub propagations: usize,
}

/// The result of [`trace_curves`].
#[derive(Debug, Clone, Serialize)]
pub struct CurveSet {
    /// x parameter name and range.
    pub x: (String, f64, f64),
    /// y parameter name and range.
    pub y: (String, f64, f64),
    /// The traced curves.
    pub curves: Vec<Curve<Regime>>,
    /// The codimension-two points on them.
    pub codim2: Vec<Codim2Point>,
    /// Everything that did not work (seed branches that failed, seeds that could not
    /// be started), one line each; empty when all went through.
    pub status: Vec<String>,
    /// Counters.
    pub stats: CurveStats,
}

/// Options of [`trace_curves`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurveOptions {
    /// One-parameter branches (seeds and side probes), flow and Newton options.
    pub branch: BranchOptions,
    /// Number of seed y values, evenly spaced with both ends (default 5).
    pub seeds: usize,
    /// Explicit seed y values (override `seeds` when not empty).
    pub seed_values: Vec<f64>,
    /// Further levels `y = const` where every curve's crossing is located exactly.
    pub levels: Vec<f64>,
    /// Which kinds to trace (default all).
    pub kinds: Vec<CurveKind>,
    /// Longest period of the orbits whose curves are traced: 1, 2, 4, 8 or 16 (default
    /// 4). Above 1, the period-doubling cascade of every seed branch is switched down to
    /// this period ([`cascade_branches`]) and the special points on the doubled branches
    /// seed curves of period-`k` orbits, traced on the `k`-period map.
    pub max_period: usize,
    /// Initial arclength step in scaled units (default 0.01).
    pub ds: f64,
    /// Smallest step: below it the curve ends as failed (default 1e-6).
    pub ds_min: f64,
    /// Largest step (default 0.04).
    pub ds_max: f64,
    /// Point budget per direction (default 2000).
    pub max_points: usize,
    /// Tolerance on the scalar condition `|h|` (default 1e-11).
    pub test_tol: f64,
    /// Relative step of the central differences in `u` (default 1e-5).
    pub fd_step: f64,
    /// Smallest cosine between consecutive tangents (default 0.95).
    pub min_cos: f64,
    /// Step adaptation target angle in radians (default 0.1).
    pub target_angle: f64,
    /// A curve whose steps stay below `creep_ds` (scaled) for `creep_steps` accepted
    /// steps ends as failed: it is creeping towards a non-smooth point (default 1e-4).
    pub creep_ds: f64,
    /// See `creep_ds` (default 25).
    pub creep_steps: usize,
    /// Compute the regimes on the two sides of every curve (default true).
    pub sides: bool,
    /// Offset of the side probes from the seed in x, relative to the x range (default 0.02).
    pub side_offset: f64,
}

impl Default for CurveOptions {
    fn default() -> Self {
        Self {
            branch: BranchOptions::default(),
            seeds: 5,
            seed_values: Vec::new(),
            levels: Vec::new(),
            kinds: vec![
                CurveKind::Fold,
                CurveKind::PeriodDoubling,
                CurveKind::NeimarkSacker,
                CurveKind::Grazing,
            ],
            max_period: 4,
            ds: 0.01,
            ds_min: 1e-6,
            ds_max: 0.04,
            max_points: 2000,
            test_tol: 1e-11,
            fd_step: 1e-5,
            min_cos: 0.95,
            target_angle: 0.1,
            creep_ds: 1e-4,
            creep_steps: 25,
            sides: true,
            side_offset: 0.02,
        }
    }
}

impl CurveOptions {
    /// The options of the generic tracer.
    pub fn trace_options(&self) -> TraceOptions {
        TraceOptions {
            newton: self.branch.cont.newton.clone(),
            ds: self.ds,
            ds_min: self.ds_min,
            ds_max: self.ds_max,
            max_points: self.max_points,
            test_tol: self.test_tol,
            fd_step: self.fd_step,
            min_cos: self.min_cos,
            target_angle: self.target_angle,
            creep_ds: self.creep_ds,
            creep_steps: self.creep_steps,
            observer: self.branch.cont.observer.clone(),
        }
    }

    /// Check every option.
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
        if self.seed_values.is_empty() && self.seeds == 0 {
            return bad("seeds", "need at least one seed value");
        }
        if self
            .seed_values
            .iter()
            .chain(&self.levels)
            .any(|v| !v.is_finite())
        {
            return bad("seed_values/levels", "must be finite");
        }
        if !(self.side_offset.is_finite() && self.side_offset > 0.0 && self.side_offset < 0.5) {
            return bad("side_offset", "must be in (0, 0.5)");
        }
        if !(self.max_period.is_power_of_two() && self.max_period <= 1 << (MAX_CASCADE_DEPTH - 1)) {
            return bad(
                "max_period",
                &format!(
                    "{}: must be 1, 2, 4, 8 or 16 (the periods of a doubling cascade)",
                    self.max_period
                ),
            );
        }
        if self.branch.period != 1 {
            return bad(
                "branch.period",
                "curves are traced for period-1 orbits only",
            );
        }
        self.trace_options().validate()?;
        self.branch.cont.validate()
    }
}

/// Evaluate the test function of `kind` at `u = (state, x value, y value)` with the
/// derivative step `opts.fd_step`, the borders given (or chosen at `u`), and the cell
/// count chosen at `u`. `margin` selects the margin of a grazing curve.
///
/// # Errors
/// Bad names, parameters or state length; engine failures.
pub fn test_function(
    params: &Model,
    names: (&str, &str),
    u: &[f64],
    kind: CurveKind,
    margin: Option<usize>,
    borders: Option<&(Vec<f64>, Vec<f64>)>,
    opts: &CurveOptions,
) -> Result<TestFunction, AnalysisError> {
    let plane = Plane::new(
        params,
        &canonical(names.0),
        &canonical(names.1),
        &opts.branch.flow,
    )?;
    Ok(curves::test_function(
        plane,
        u,
        kind,
        margin,
        borders,
        &opts.trace_options(),
    )?)
}

/// Trace, in the rectangle x in [x.1, x.2], y in [y.1, y.2], every curve of special points
/// (fold, period doubling, Neimark–Sacker, grazing) of the period-1 branch, seeded from
/// one-parameter branches in x at a few y values, and of the period-k branches switched
/// at their period doublings (up to `opts.max_period`), plus the codimension-two points
/// on them.
/// Parameter names are those of `Model::set` ("omega", "eps", "fm", "fah", "zeta", "b",
/// "load_ratio", ...).
///
/// Each seed special point is followed in both directions until the curve leaves the
/// rectangle (its last point placed on the boundary), closes, runs out of points, or
/// fails ([`CurveEnd::Failed`](geardyn_cont::curves::CurveEnd::Failed) with the reason). A seed through which an already traced
/// curve of the same kind passes (its exact level crossing within `1e-7 (1 + |x|)`) is
/// not traced again. Seed branches that fail are reported in [`CurveSet::status`].
///
/// # Errors
/// Bad options, parameter names or rectangle.
pub fn trace_curves(
    params: &Model,
    x: (&str, f64, f64),
    y: (&str, f64, f64),
    opts: &CurveOptions,
) -> Result<CurveSet, AnalysisError> {
    opts.validate()?;
    for (name, lo, hi) in [x, y] {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(ContError::InvalidOption {
                name: "range",
                why: format!("{name}: need finite from < to, got {lo}, {hi}"),
            }
            .into());
        }
    }
    let (xn, yn) = (canonical(x.0), canonical(y.0));
    if xn == yn {
        return Err(ContError::InvalidOption {
            name: "range",
            why: format!("x and y are the same parameter `{xn}`"),
        }
        .into());
    }
    if (xn == "load_ratio" && yn == "fm") || (xn == "fm" && yn == "load_ratio") {
        return Err(ContError::InvalidOption {
            name: "range",
            why: "load_ratio sets fm: they cannot be the two axes".into(),
        }
        .into());
    }
    let plane = Plane::new(params, &xn, &yn, &opts.branch.flow)?;
    let n = plane.dim();
    let rect = [(x.1, x.2), (y.1, y.2)];
    let seeds: Vec<f64> = if opts.seed_values.is_empty() {
        if opts.seeds == 1 {
            vec![0.5 * (y.1 + y.2)]
        } else {
            (0..opts.seeds)
                .map(|i| y.1 + (y.2 - y.1) * i as f64 / (opts.seeds - 1) as f64)
                .collect()
        }
    } else {
        opts.seed_values.clone()
    };
    if let Some(bad) = seeds.iter().find(|v| **v < y.1 || **v > y.2) {
        return Err(ContError::InvalidOption {
            name: "seed_values",
            why: format!("{bad} lies outside the y range [{}, {}]", y.1, y.2),
        }
        .into());
    }
    let mut levels: Vec<f64> = seeds.iter().chain(&opts.levels).copied().collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    let trace = opts.trace_options();

    let mut set = CurveSet {
        x: (xn.clone(), x.1, x.2),
        y: (yn.clone(), y.1, y.2),
        curves: Vec::new(),
        codim2: Vec::new(),
        status: Vec::new(),
        stats: CurveStats::default(),
    };
    // the seed branches and their cascades first (each independent of the curves), so
    // that the number of seed points is known to the observer
    let count = |phase, done, total| {
        opts.branch
            .cont
            .observer
            .notify(Progress::Count { phase, done, total })
    };
    let mut branches: Vec<SeedBranch> = Vec::new();
    let mut seeds_found: Vec<Seed> = Vec::new();
    for (k, &ys) in seeds.iter().enumerate() {
        match seed_branch(&plane, ys, x.1, x.2, &opts.branch) {
            Ok(core) => {
                set.stats.branches += 1;
                if let Stop::Failed { error, last_param } = &core.stop {
                    set.status.push(format!(
                        "seed branch at {yn} = {ys} failed at {xn} = {last_param}: {error}"
                    ));
                }
                let index = branches.len();
                for sp in &core.specials {
                    seeds_found.push(Seed {
                        kind: CurveKind::from(sp.kind),
                        period: 1,
                        margin: sp.margin,
                        x: sp.point.param,
                        y: ys,
                        state: sp.point.x.clone(),
                        branch: index,
                    });
                }
                branches.push(SeedBranch {
                    period: 1,
                    points: core.points.iter().map(|p| (p.param, p.x.clone())).collect(),
                    specials: core.specials.iter().map(|sp| sp.point.param).collect(),
                    stop: core.stop.clone(),
                });
                if opts.max_period > 1 {
                    let first = to_branch(&xn, x.1, x.2, &core, opts.branch.cont.newton.tol);
                    if let Err(e) = doubled_seeds(
                        &plane,
                        (ys, x.1, x.2),
                        first,
                        opts,
                        &mut branches,
                        &mut seeds_found,
                        &mut set,
                    ) {
                        set.status
                            .push(format!("period doublings at {yn} = {ys}: {e}"));
                    }
                }
            }
            Err(e) => set
                .status
                .push(format!("seed branch at {yn} = {ys}: no branch: {e}")),
        }
        count("seed branches", k + 1, seeds.len());
    }
    seeds_found.retain(|sd| opts.kinds.contains(&sd.kind));
    let total = seeds_found.len();
    let mut origin = Vec::new();
    for (handled, sd) in seeds_found.iter().enumerate() {
        count("curve seeds (traced, or on a traced curve)", handled, total);
        set.stats.seeds += 1;
        let (kind, xs, ys) = (sd.kind, sd.x, sd.y);
        let named = if sd.period == 1 {
            String::new()
        } else {
            format!(" (period {})", sd.period)
        };
        if kind == CurveKind::Grazing && sd.margin.is_none() {
            set.status.push(format!(
                "grazing{named} at {xn} = {xs}, {yn} = {ys}: located on the crossing count only \
                 (no margin changes sign); not traced"
            ));
            continue;
        }
        let covered = set.curves.iter().any(|c| {
            c.kind == kind
                && c.period == sd.period
                && c.margin == sd.margin
                && c.crossings
                    .iter()
                    .any(|l| l.y == ys && (l.x - xs).abs() <= 1e-7 * (1.0 + xs.abs()))
        });
        if covered {
            set.stats.duplicates += 1;
            continue;
        }
        let mut u0 = DVector::zeros(n + 2);
        u0.rows_mut(0, n).copy_from(&sd.state);
        u0[n] = xs;
        u0[n + 1] = ys;
        let run: CurveRun<Regime> = trace_curve(
            plane.with_period(sd.period),
            kind,
            sd.margin,
            &u0,
            rect,
            &levels,
            &trace,
        );
        match run.outcome {
            Ok(Traced {
                curve,
                codim2,
                rejected,
            }) => {
                set.stats.points += curve.points.len();
                set.stats.rejected += rejected;
                let index = set.curves.len();
                set.codim2.extend(
                    codim2
                        .into_iter()
                        .map(|p| Codim2Point { curve: index, ..p }),
                );
                set.curves.push(curve);
                origin.push(sd.branch);
            }
            Err(e) => set.status.push(format!(
                "{kind:?}{named} seed at {xn} = {xs}, {yn} = {ys}: could not start: {e}"
            )),
        }
        set.stats.propagations += run.propagations;
    }
    count("curve seeds (traced, or on a traced curve)", total, total);
    if opts.sides {
        for (c, &b) in origin.iter().enumerate() {
            let [xs, ys] = set.curves[c].seed;
            let br = &branches[b];
            // stay closer to the seed than to any other special point of its branch
            let nearest = br
                .specials
                .iter()
                .map(|v| (v - xs).abs())
                .filter(|d| *d > 1e-9 * (1.0 + xs.abs()))
                .fold(f64::INFINITY, f64::min);
            let dx = (opts.side_offset * (x.2 - x.1)).min(0.45 * nearest);
            let mut regimes = Vec::new();
            for px in [xs - dx, xs + dx] {
                let p = [px.clamp(x.1, x.2), ys];
                match regime_at(&plane, p, br, &opts.branch) {
                    Ok(r) => regimes.push(r),
                    Err(e) => set.status.push(format!(
                        "sides of curve {c}: no regime at ({}, {}): {e}",
                        p[0], p[1]
                    )),
                }
            }
            let curve = &mut set.curves[c];
            if regimes.len() == 2 {
                curve.sides = [regimes[0].describe(), regimes[1].describe()];
            }
            curve.side_regimes = regimes;
        }
    }
    Ok(set)
}

fn canonical(name: &str) -> String {
    match name {
        "w" | "omega" => "omega".into(),
        "zeta33" => "zeta".into(),
        "bh" => "b".into(),
        other => other.to_string(),
    }
}

fn seed_branch(
    plane: &Plane,
    y: f64,
    x0: f64,
    x1: f64,
    opts: &BranchOptions,
) -> Result<CoreBranch<GearSummary>, AnalysisError> {
    let p = plane.params_at(x0, y)?;
    core_branch(&p, &plane.names()[0], x0, x1, opts)
}

/// A one-parameter branch in x at a seed level whose special points seed curves: a seed
/// branch, or a branch of its period-doubling cascade.
struct SeedBranch {
    period: usize,
    /// `(x, section state)` of its points.
    points: Vec<(f64, DVector<f64>)>,
    /// `x` of its special points.
    specials: Vec<f64>,
    stop: Stop,
}

/// A special point of a [`SeedBranch`] from which a curve is traced.
struct Seed {
    kind: CurveKind,
    period: usize,
    margin: Option<usize>,
    x: f64,
    y: f64,
    state: DVector<f64>,
    /// Its branch in the list of seed branches.
    branch: usize,
}

/// The period-doubling cascade below the seed branch `first` at `y = ys` down to
/// `opts.max_period`: each doubled branch joins `branches`, and each of its special
/// points joins `seeds`, except those at a doubling of its parent branch (a vertical
/// birth: while the orbit stays in one region the system is linear, the doubled orbits
/// at the doubling form a segment at one x, and its fold and grazing lie at that x; their
/// curves are the doubling's). A grazing seed's margin is the one nearest to zero there.
fn doubled_seeds(
    plane: &Plane,
    (ys, x0, x1): (f64, f64, f64),
    first: Branch,
    opts: &CurveOptions,
    branches: &mut Vec<SeedBranch>,
    seeds: &mut Vec<Seed>,
    set: &mut CurveSet,
) -> Result<(), AnalysisError> {
    let [xn, yn] = plane.names();
    let depth = opts.max_period.trailing_zeros() as usize + 1;
    let params = plane.params_at(x0, ys)?;
    let (cascade, doublings) = cascade_branches(&params, xn, (x0, x1), depth, first, &opts.branch);
    for d in &doublings {
        if let Some(why) = d.skipped.as_ref().filter(|_| d.period < opts.max_period) {
            set.status.push(format!(
                "period doubling (period {}) at {xn} = {}, {yn} = {ys}: no doubled branch: {why}",
                d.period, d.value
            ));
        }
    }
    let n = plane.dim();
    for cb in cascade.iter().filter(|cb| cb.level > 0) {
        let br = &cb.branch;
        set.stats.doubled_branches += 1;
        let parent = &cascade[cb.parent.unwrap_or(0)].branch;
        let births: Vec<f64> = parent
            .special_points
            .iter()
            .filter(|sp| sp.kind == SpecialKind::PeriodDoubling)
            .map(|sp| sp.data.value)
            .collect();
        let index = branches.len();
        let k = br.period;
        for sp in &br.special_points {
            let kind = CurveKind::from(sp.kind);
            if !opts.kinds.contains(&kind) {
                continue;
            }
            let xs = sp.data.value;
            if births
                .iter()
                .any(|v| (v - xs).abs() <= 1e-6 * (1.0 + v.abs()))
            {
                set.stats.births += 1;
                continue;
            }
            let state = DVector::from_vec(sp.data.state.clone());
            let margin = if kind == CurveKind::Grazing {
                let mut u = DVector::zeros(n + 2);
                u.rows_mut(0, n).copy_from(&state);
                u[n] = xs;
                u[n + 1] = ys;
                let m = plane.with_period(k).margins(&u)?;
                m.iter()
                    .enumerate()
                    .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                    .filter(|(_, v)| v.abs() <= 1e-6 * (1.0 + state.amax()))
                    .map(|(i, _)| i)
            } else {
                None
            };
            seeds.push(Seed {
                kind,
                period: k,
                margin,
                x: xs,
                y: ys,
                state,
                branch: index,
            });
        }
        branches.push(SeedBranch {
            period: k,
            points: br
                .points
                .iter()
                .map(|p| (p.value, DVector::from_vec(p.state.clone())))
                .collect(),
            specials: br.special_points.iter().map(|sp| sp.data.value).collect(),
            stop: br.status.clone(),
        });
    }
    Ok(())
}

/// The orbits of `br`'s period at `at` on the x branch `br` computed at `at[1]`
/// (corrected at `at[0]` from the branch points that bracket it).
fn regime_at(
    plane: &Plane,
    at: [f64; 2],
    br: &SeedBranch,
    opts: &BranchOptions,
) -> Result<Regime, AnalysisError> {
    let [x, y] = at;
    let p = plane.params_at(x, y)?;
    let mut prob = GearProblem::new(&p, &plane.names()[0], opts.flow.clone())?;
    prob.adapt()?;
    let n = plane.dim();
    let k = br.period;
    let normal = fixed_normal(n);
    let (mut stable, mut unstable) = (Vec::new(), Vec::new());
    let newton = NewtonOptions {
        gl_reuse: 0.0,
        ..opts.cont.newton.clone()
    };
    for w in br.points.windows(2) {
        let (pa, pb) = (w[0].0 - x, w[1].0 - x);
        if !(pa * pb < 0.0 || pb == 0.0) {
            continue;
        }
        let theta = if pb == pa { 1.0 } else { -pa / (pb - pa) };
        let mut up = DVector::zeros(n + 1);
        let xs = &w[0].1 + (&w[1].1 - &w[0].1) * theta;
        up.rows_mut(0, n).copy_from(&xs);
        up[n] = x;
        let sol = correct(&mut prob, &up, &normal, k, &newton)?;
        let mu = multipliers(&sol.monodromy, x)?;
        let contact = prob.orbit_info(&sol.x, k)?.summary.contact;
        if mu.is_stable() {
            stable.push(contact);
        } else {
            unstable.push(contact);
        }
    }
    let branch_status = match &br.stop {
        Stop::Completed => "completed".to_string(),
        Stop::MaxSteps => "max_steps".to_string(),
        Stop::Unbounded { last_param, .. } => format!("unbounded at {last_param}"),
        Stop::PeriodReduced { last_param, .. } => format!("period_reduced at {last_param}"),
        Stop::Closed { last_param } => format!("closed at {last_param}"),
        Stop::Failed { last_param, .. } => format!("failed at {last_param}"),
    };
    Ok(Regime {
        at,
        period: k,
        stable,
        unstable,
        branch_status,
    })
}
