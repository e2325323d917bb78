//! Charts of a gear case: every curve of special points (fold, period doubling,
//! Neimark–Sacker, grazing) of the period-1 branch in a rectangle of two named
//! parameters, seeded from one-parameter branches in x at a few y values and traced by
//! `geardyn_cont::curves`, with their codimension-two points.
//!
//! **Regimes** on each side of a curve: on the seed's one-parameter branch in `a` (over
//! the chart's range from the attractor at its start), at a probe on each side of the
//! seed, every orbit of the branch at the probe (corrected there), with its stability
//! and contact. Orbits on branches not connected to that one are not seen.

use crate::branch::{core_branch, BranchOptions};
use crate::plane::Plane;
use crate::problem::{GearProblem, GearSummary};
use crate::AnalysisError;
use geardyn_cont::curves::{
    self, trace_curve, Codim2Point, Curve, CurveKind, CurveRun, TestFunction, TraceOptions, Traced,
};
use geardyn_cont::floquet::multipliers;
use geardyn_cont::shooting::{correct, fixed_normal, NewtonOptions};
use geardyn_cont::{ContError, CoreBranch, PeriodicProblem, Progress, Stop};
use geardyn_model::Contact;
use geardyn_model::Model;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// The period-1 orbits found at one probe point of the plane.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Regime {
    /// Probe point `(x, y)`.
    pub at: [f64; 2],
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
            "{total} period-1 orbit{} on the branch, {} stable",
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
/// one-parameter branches in x at a few y values, plus the codimension-two points on them.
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
    let mut branches: Vec<(f64, CoreBranch<GearSummary>)> = Vec::new();
    // the seed branches first (each independent of the curves), so that the number of
    // seed points is known to the observer
    let count = |phase, done, total| {
        opts.branch
            .cont
            .observer
            .notify(Progress::Count { phase, done, total })
    };
    let mut cores = Vec::with_capacity(seeds.len());
    for (k, &ys) in seeds.iter().enumerate() {
        cores.push((ys, seed_branch(&plane, ys, x.1, x.2, &opts.branch)));
        count("seed branches", k + 1, seeds.len());
    }
    let total = cores
        .iter()
        .filter_map(|(_, c)| c.as_ref().ok())
        .flat_map(|c| &c.specials)
        .filter(|sp| opts.kinds.contains(&CurveKind::from(sp.kind)))
        .count();
    let mut handled = 0;
    for (ys, core) in cores {
        let core = match core {
            Ok(c) => c,
            Err(e) => {
                set.status
                    .push(format!("seed branch at {yn} = {ys}: no branch: {e}"));
                continue;
            }
        };
        set.stats.branches += 1;
        if let Stop::Failed { error, last_param } = &core.stop {
            set.status.push(format!(
                "seed branch at {yn} = {ys} failed at {xn} = {last_param}: {error}"
            ));
        }
        for sp in &core.specials {
            let kind = CurveKind::from(sp.kind);
            if !opts.kinds.contains(&kind) {
                continue;
            }
            count("curve seeds (traced, or on a traced curve)", handled, total);
            handled += 1;
            set.stats.seeds += 1;
            let xs = sp.point.param;
            if kind == CurveKind::Grazing && sp.margin.is_none() {
                set.status.push(format!(
                    "grazing at {xn} = {xs}, {yn} = {ys}: located on the crossing count only \
                     (no margin changes sign); not traced"
                ));
                continue;
            }
            let covered = set.curves.iter().any(|c| {
                c.kind == kind
                    && c.margin == sp.margin
                    && c.crossings
                        .iter()
                        .any(|l| l.y == ys && (l.x - xs).abs() <= 1e-7 * (1.0 + xs.abs()))
            });
            if covered {
                set.stats.duplicates += 1;
                continue;
            }
            let mut u0 = DVector::zeros(n + 2);
            u0.rows_mut(0, n).copy_from(&sp.point.x);
            u0[n] = xs;
            u0[n + 1] = ys;
            let run: CurveRun<Regime> =
                trace_curve(plane.clone(), kind, sp.margin, &u0, rect, &levels, &trace);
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
                }
                Err(e) => set.status.push(format!(
                    "{kind:?} seed at {xn} = {xs}, {yn} = {ys}: could not start: {e}"
                )),
            }
            set.stats.propagations += run.propagations;
        }
        branches.push((ys, core));
    }
    count("curve seeds (traced, or on a traced curve)", handled, total);
    if opts.sides {
        for c in 0..set.curves.len() {
            let [xs, ys] = set.curves[c].seed;
            let Some((_, br)) = branches.iter().find(|(v, _)| *v == ys) else {
                continue;
            };
            // stay closer to the seed than to any other special point of its branch
            let nearest = br
                .specials
                .iter()
                .map(|sp| (sp.point.param - xs).abs())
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

/// The period-1 orbits at `at` on the x branch `br` computed at `at[1]` (corrected at
/// `at[0]` from the branch points that bracket it).
fn regime_at(
    plane: &Plane,
    at: [f64; 2],
    br: &CoreBranch<GearSummary>,
    opts: &BranchOptions,
) -> Result<Regime, AnalysisError> {
    let [x, y] = at;
    let p = plane.params_at(x, y)?;
    let mut prob = GearProblem::new(&p, &plane.names()[0], opts.flow.clone())?;
    prob.adapt()?;
    let n = plane.dim();
    let normal = fixed_normal(n);
    let (mut stable, mut unstable) = (Vec::new(), Vec::new());
    let newton = NewtonOptions {
        gl_reuse: 0.0,
        ..opts.cont.newton.clone()
    };
    for w in br.points.windows(2) {
        let (pa, pb) = (w[0].param - x, w[1].param - x);
        if !(pa * pb < 0.0 || pb == 0.0) {
            continue;
        }
        let theta = if pb == pa { 1.0 } else { -pa / (pb - pa) };
        let mut up = DVector::zeros(n + 1);
        let xs = &w[0].x + (&w[1].x - &w[0].x) * theta;
        up.rows_mut(0, n).copy_from(&xs);
        up[n] = x;
        let sol = correct(&mut prob, &up, &normal, 1, &newton)?;
        let mu = multipliers(&sol.monodromy, x)?;
        let contact = prob.orbit_info(&sol.x, 1)?.summary.contact;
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
        stable,
        unstable,
        branch_status,
    })
}
