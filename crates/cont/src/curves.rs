//! Two-parameter continuation of the special points of period-1 orbits: fold (jump),
//! period-doubling, Neimark–Sacker and grazing curves in a plane of two named
//! parameters `(a, b)` (x and y of a chart), with their codimension-two points.
//!
//! ```text
//! unknowns   u = (x, a, b)                        x: section state at t = 0
//! equations  G(u) = phi_T(x; a, b) - x = 0        (n equations)
//!            h(u) = 0                             (one scalar condition per kind)
//! fold / PD / NS   h = g from  [S  c_b] [v]   [0]      S = M - I, M + I, M (.) M - I
//!                              [c_c^T 0] [g] = [1]      (minimally augmented, borders
//!                                                       updated at every accepted point)
//! grazing          h = margin_k(u) = e.g. min_t p(t) - b   (OrbitInfo::margins)
//! ```
//!
//! `M` is the exact monodromy of the period map. Pseudo-arclength continuation runs in
//! the scaled unknowns `z = u / s` (`s = 1` for the state, the rectangle's widths for
//! `a` and `b`), so one unit of arclength crosses the chart once.
//!
//! **Derivatives.** `G_x = M - I` is exact. `G_a`, `G_b` and all second derivatives
//! are central differences of the exact monodromy at `u +- h_j e_j`,
//! `h_j = fd_step (1 + |u_j|)`: the gradient of `g` is `dg/du_j = -w^T (dS/du_j) v`
//! (`w` from the transposed bordered system), with `dS/du_j` the central difference of
//! `S(M)`. Inside one region pattern the flow is affine in `x`, so `dM/dx` comes only
//! from the crossing times' dependence on `x`; `dM/da`, `dM/db` also from the
//! matrices. The propagations at `a +- h`, `b +- h` give `G_a`, `G_b` too. For grazing,
//! `h` and its gradient are central differences of the margin. The cell count of the
//! engine is chosen at every accepted point and held fixed until the next, so all these
//! differences see one smooth map. The test `curves.rs` checks the gradient against a
//! central difference of `g` itself and against a second step.
//!
//! **Codimension two** (located by Illinois on the arclength, each trial corrected back
//! onto the curve): a cusp where the fold's quadratic coefficient `w^T B(v, v)`
//! (`= -(grad_x g) . v`) changes sign; a fold-grazing point where a margin of the fold
//! orbit changes sign; a PD turning point where a parameter component of the PD curve's
//! tangent changes sign; a PD-grazing point where a margin of the PD orbit does.
//!
//! **Regimes** on each side of a curve: on the seed's one-parameter branch in `a` (over
//! the chart's range from the attractor at its start), at a probe on each side of the
//! seed, every orbit of the branch at the probe (corrected there), with its stability
//! and contact. Orbits on branches not connected to that one are not seen.

use crate::floquet::{has_unit_complex_pair, is_stable, multipliers};
use crate::gear::{core_branch, BranchOptions, GearProblem, GearSummary};
use crate::linalg::{amax, second_compound, solve};
use crate::palc::{CoreBranch, SpecialKind, Stop};
use crate::problem::{OrbitInfo, PeriodicProblem};
use crate::shooting::{correct as correct_1p, NewtonOptions};
use crate::ContError;
use geardyn_flow::{Engine, FlowOptions, PwlSystem, Record};
use geardyn_model::Contact;
use geardyn_model::{GearSystem, Params};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Kind of a curve of special points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurveKind {
    /// A multiplier at +1 (jump boundary).
    Fold,
    /// A multiplier at -1.
    PeriodDoubling,
    /// A complex pair on the unit circle.
    NeimarkSacker,
    /// The orbit touches a clearance boundary tangentially.
    Grazing,
}

impl CurveKind {
    fn of(kind: SpecialKind) -> Self {
        match kind {
            SpecialKind::Fold => CurveKind::Fold,
            SpecialKind::PeriodDoubling => CurveKind::PeriodDoubling,
            SpecialKind::NeimarkSacker => CurveKind::NeimarkSacker,
            SpecialKind::Grazing => CurveKind::Grazing,
        }
    }
}

/// How one end of a curve came about.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "end", rename_all = "snake_case")]
pub enum CurveEnd {
    /// The curve left the rectangle; its last point lies on the boundary.
    Boundary,
    /// The curve came back to its first point (closed).
    Closed,
    /// The point budget ran out.
    MaxPoints,
    /// The continuation could not proceed.
    Failed {
        /// What went wrong.
        reason: String,
        /// `(x, y)` of the last accepted point.
        at: [f64; 2],
    },
}

/// Where a curve crosses one of the levels `y = const` (the seed values and
/// [`CurveOptions::levels`]), located exactly by a corrector at that `y`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LevelCrossing {
    /// The level.
    pub y: f64,
    /// `x` of the curve there.
    pub x: f64,
    /// Section state of the orbit there.
    pub state: Vec<f64>,
}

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

fn contact_name(c: Contact) -> &'static str {
    match c {
        Contact::NoImpact => "no_impact",
        Contact::SingleSided => "single_sided",
        Contact::DoubleSided => "double_sided",
        Contact::NoContact => "no_contact",
    }
}

/// A traced curve.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// Kind.
    pub kind: CurveKind,
    /// `(x, y)` polyline in the two parameters, in continuation order.
    pub points: Vec<[f64; 2]>,
    /// The regime on each side (computed at the two probes of `side_regimes`; empty
    /// strings when [`CurveOptions::sides`] is off).
    pub sides: [String; 2],
    /// The probes behind `sides`, on the seed's branch (at the seed's y): `sides[0]` at
    /// the smaller x, `sides[1]` at the larger, each `side_offset` times the x range
    /// from the seed (or less, to stay nearer the seed than any other special point).
    pub side_regimes: Vec<Regime>,
    /// Section state of the orbit at each point.
    pub states: Vec<Vec<f64>>,
    /// For a grazing curve: the index of the margin that vanishes
    /// (`OrbitInfo::margins`: `[min q - b, max q - b, min q + b, max q + b]` per clearance).
    pub margin: Option<usize>,
    /// The one-parameter special point the curve was started from.
    pub seed: [f64; 2],
    /// Exact crossings of the levels.
    pub crossings: Vec<LevelCrossing>,
    /// How the first and the last point came about.
    pub ends: [CurveEnd; 2],
}

/// Kind of a codimension-two point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Codim2Kind {
    /// Two folds meet and the multi-valued region ends (quadratic coefficient zero).
    Cusp,
    /// The fold orbit touches a clearance boundary (a margin of the fold orbit is zero).
    FoldGrazing,
    /// The period-doubling curve turns in x or in y.
    PdTurning,
    /// The period-doubling orbit touches a clearance boundary.
    PdGrazing,
}

/// A located codimension-two point.
#[derive(Debug, Clone, Serialize)]
pub struct Codim2Point {
    /// Kind.
    pub kind: Codim2Kind,
    /// x parameter.
    pub x: f64,
    /// y parameter.
    pub y: f64,
    /// Index of the curve in [`CurveSet::curves`].
    pub curve: usize,
    /// Section state of the orbit.
    pub state: Vec<f64>,
    /// For `fold_grazing` and `pd_grazing`: which margin vanishes; for `pd_turning`: 0
    /// when x turns, 1 when y turns.
    pub index: Option<usize>,
    /// The test function at the located point (|value| shows how well it is located).
    pub test_value: f64,
    /// Width of the final arclength bracket (scaled units).
    pub bracket: f64,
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
    pub curves: Vec<Curve>,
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
    /// Threads for the finite differences (default 2).
    pub threads: usize,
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
            threads: 2,
        }
    }
}

impl CurveOptions {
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
        if !(self.ds_min > 0.0 && self.ds_min <= self.ds && self.ds <= self.ds_max) {
            return bad("ds", "need 0 < ds_min <= ds <= ds_max");
        }
        if !(self.ds_max.is_finite() && self.ds_max <= 0.5) {
            return bad("ds_max", "must be finite and <= 0.5");
        }
        if self.max_points < 2 {
            return bad("max_points", "must be >= 2");
        }
        if !(self.test_tol.is_finite() && self.test_tol > 0.0) {
            return bad("test_tol", "must be > 0");
        }
        if !(self.fd_step.is_finite() && self.fd_step > 0.0 && self.fd_step < 1e-2) {
            return bad("fd_step", "must be in (0, 1e-2)");
        }
        if !(self.min_cos > 0.0 && self.min_cos < 1.0) {
            return bad("min_cos", "must be in (0, 1)");
        }
        if !(self.target_angle > 0.0 && self.target_angle < self.min_cos.acos()) {
            return bad("target_angle", "must be in (0, acos(min_cos))");
        }
        if !(self.side_offset.is_finite() && self.side_offset > 0.0 && self.side_offset < 0.5) {
            return bad("side_offset", "must be in (0, 0.5)");
        }
        if !(self.creep_ds.is_finite() && self.creep_ds >= 0.0) || self.creep_steps == 0 {
            return bad(
                "creep_ds/creep_steps",
                "need creep_ds >= 0 and creep_steps >= 1",
            );
        }
        if !(1..=64).contains(&self.threads) {
            return bad("threads", "must be between 1 and 64");
        }
        if self.branch.period != 1 {
            return bad(
                "branch.period",
                "curves are traced for period-1 orbits only",
            );
        }
        self.branch.cont.validate()
    }
}

fn model_err(param: f64) -> impl Fn(geardyn_model::ModelError) -> ContError {
    move |e| ContError::Model {
        param,
        reason: e.to_string(),
    }
}

fn flow_err(param: f64) -> impl Fn(geardyn_flow::FlowError) -> ContError {
    move |source| ContError::Flow { param, source }
}

/// The gear model in the plane of two named parameters.
#[derive(Debug, Clone)]
struct Plane {
    base: Params,
    names: [String; 2],
    flow: FlowOptions,
    cells: Option<usize>,
    n: usize,
}

impl Plane {
    fn new(params: &Params, x: &str, y: &str, flow: &FlowOptions) -> Result<Self, ContError> {
        let sys = GearSystem::new(params).map_err(model_err(f64::NAN))?;
        for name in [x, y] {
            params.get(name).map_err(model_err(f64::NAN))?;
        }
        Ok(Self {
            base: params.clone(),
            names: [x.to_string(), y.to_string()],
            flow: flow.clone(),
            cells: None,
            n: sys.n_phys(),
        })
    }

    fn params_at(&self, a: f64, b: f64) -> Result<Params, ContError> {
        let mut p = self.base.clone();
        // `load_ratio` reads fah1: set it after the other parameter
        let order = if self.names[0] == "load_ratio" {
            [(1, b), (0, a)]
        } else {
            [(0, a), (1, b)]
        };
        for (i, v) in order {
            p.set(&self.names[i], v).map_err(|e| ContError::Model {
                param: v,
                reason: format!("{} = {v}: {e}", self.names[i]),
            })?;
        }
        Ok(p)
    }

    fn system(&self, a: f64, b: f64) -> Result<GearSystem, ContError> {
        GearSystem::new(&self.params_at(a, b)?).map_err(|e| ContError::Model {
            param: a,
            reason: format!("{} = {a}, {} = {b}: {e}", self.names[0], self.names[1]),
        })
    }

    fn flow_opts(&self) -> FlowOptions {
        let mut f = self.flow.clone();
        if f.cells.is_none() {
            f.cells = self.cells;
        }
        f
    }

    /// Choose the cell count at `(a, b)` and hold it.
    fn adapt(&mut self, a: f64, b: f64) -> Result<(), ContError> {
        if self.flow.cells.is_some() {
            return Ok(());
        }
        let sys = self.system(a, b)?;
        let e = Engine::new(&sys, self.flow.clone()).map_err(flow_err(a))?;
        self.cells = Some(e.n_cells());
        Ok(())
    }

    /// `phi_T(x)` and (optionally) the monodromy of every state of `xs` at `(a, b)`,
    /// with one engine.
    #[allow(clippy::type_complexity)]
    fn propagate_states(
        &self,
        a: f64,
        b: f64,
        xs: &[DVector<f64>],
        monodromy: bool,
    ) -> Result<Vec<(DVector<f64>, Option<DMatrix<f64>>)>, ContError> {
        let n = self.n;
        let sys = self.system(a, b)?;
        let mut engine = Engine::new(&sys, self.flow_opts()).map_err(flow_err(a))?;
        xs.iter()
            .map(|x| {
                let mut st = engine.state(x.as_slice(), 0).map_err(flow_err(a))?;
                let adv = engine
                    .advance(
                        &mut st,
                        1,
                        Record {
                            segments: false,
                            monodromy,
                        },
                    )
                    .map_err(flow_err(a))?;
                Ok((
                    st.z.rows(0, n).into_owned(),
                    adv.monodromy.map(|m| engine.physical_block(&m)),
                ))
            })
            .collect()
    }

    fn orbit_info(&self, u: &DVector<f64>) -> Result<OrbitInfo<GearSummary>, ContError> {
        let n = self.n;
        let p = self.params_at(u[n], u[n + 1])?;
        let mut prob = GearProblem::new(&p, &self.names[0], self.flow_opts())?;
        prob.orbit_info(&u.rows(0, n).into_owned(), 1)
    }
}

/// Run `f(0..count)` on up to `threads` threads, keeping the order.
fn par_map<T: Send, F: Fn(usize) -> T + Sync>(count: usize, threads: usize, f: F) -> Vec<T> {
    let threads = threads.clamp(1, count.max(1));
    if threads == 1 {
        return (0..count).map(&f).collect();
    }
    let chunk = count.div_ceil(threads);
    std::thread::scope(|sc| {
        let f = &f;
        let handles: Vec<_> = (1..threads)
            .map(|k| sc.spawn(move || (k * chunk..((k + 1) * chunk).min(count)).map(f).collect()))
            .collect();
        let mut out: Vec<T> = (0..chunk.min(count)).map(f).collect();
        for h in handles {
            let part: Vec<T> = h.join().unwrap_or_else(|e| std::panic::resume_unwind(e));
            out.extend(part);
        }
        out
    })
}

fn margin_of(info: &OrbitInfo<GearSummary>, k: usize) -> Result<f64, ContError> {
    info.margins
        .get(k)
        .copied()
        .ok_or(ContError::InvalidOption {
            name: "margin",
            why: format!("the orbit has no margin {k}"),
        })
}

/// `S(M)` of a bordered kind.
fn shifted(kind: CurveKind, m: &DMatrix<f64>) -> DMatrix<f64> {
    let k = m.nrows();
    match kind {
        CurveKind::Fold | CurveKind::Grazing => m - DMatrix::identity(k, k),
        CurveKind::PeriodDoubling => m + DMatrix::identity(k, k),
        CurveKind::NeimarkSacker => {
            let c = second_compound(m);
            let r = c.nrows();
            c - DMatrix::identity(r, r)
        }
    }
}

/// `(v, g, w)` of the bordered system `[[S, bb], [cc^T, 0]] [v; g] = [0; 1]` and its
/// transpose `[[S^T, cc], [bb^T, 0]] [w; g] = [0; 1]`.
fn bordered(
    s: &DMatrix<f64>,
    bb: &DVector<f64>,
    cc: &DVector<f64>,
) -> Option<(DVector<f64>, f64, DVector<f64>)> {
    let k = s.nrows();
    let mut a = DMatrix::zeros(k + 1, k + 1);
    a.view_mut((0, 0), (k, k)).copy_from(s);
    for i in 0..k {
        a[(i, k)] = bb[i];
        a[(k, i)] = cc[i];
    }
    let mut e = DVector::zeros(k + 1);
    e[k] = 1.0;
    let vg = solve(&a, &e)?;
    let wg = solve(&a.transpose(), &e)?;
    Some((
        vg.rows(0, k).into_owned(),
        vg[k],
        wg.rows(0, k).into_owned(),
    ))
}

/// Initial borders: the singular vectors of the smallest singular value of `S`.
fn initial_borders(s: &DMatrix<f64>) -> Option<(DVector<f64>, DVector<f64>)> {
    let svd = s.clone().svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let (imin, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    Some((
        u.column(imin).into_owned(),
        vt.row(imin).transpose().into_owned(),
    ))
}

/// The scalar condition and the Jacobian of the curve system at one point.
#[derive(Debug, Clone)]
struct Eval {
    /// `[G; h]`.
    f: DVector<f64>,
    /// `d[G; h] / du`, `(n + 1) x (n + 2)`.
    jac: DMatrix<f64>,
    /// Right and left null vectors of `S` (bordered kinds).
    vw: Option<(DVector<f64>, DVector<f64>)>,
}

impl Eval {
    /// The fold's quadratic coefficient up to a positive factor: `-(grad_x g) . v / |v|`.
    fn quadratic(&self, n: usize) -> f64 {
        match &self.vw {
            Some((v, _)) if v.len() == n => {
                -(0..n).map(|j| self.jac[(n, j)] * v[j]).sum::<f64>() / v.norm()
            }
            _ => f64::NAN,
        }
    }
}

/// The curve system of one kind in a plane: evaluation, corrector, tangent.
struct System<'a> {
    plane: Plane,
    kind: CurveKind,
    margin: Option<usize>,
    borders: Option<(DVector<f64>, DVector<f64>)>,
    scale: DVector<f64>,
    opts: &'a CurveOptions,
    propagations: usize,
}

impl System<'_> {
    fn n(&self) -> usize {
        self.plane.n
    }

    fn eval(&mut self, u: &DVector<f64>) -> Result<Eval, ContError> {
        let n = self.n();
        let (kind, fd, threads) = (self.kind, self.opts.fd_step, self.opts.threads);
        let h: Vec<f64> = (0..n + 2).map(|j| fd * (1.0 + u[j].abs())).collect();
        let x = u.rows(0, n).into_owned();
        let (a, b) = (u[n], u[n + 1]);
        let grazing = kind == CurveKind::Grazing;
        // the base point and its state perturbations share one engine (its cell
        // propagators are computed once); the parameter perturbations run beside them
        let mut states = vec![x.clone()];
        if !grazing {
            for j in 0..n {
                for sign in [1.0, -1.0] {
                    let mut xp = x.clone();
                    xp[j] += sign * h[j];
                    states.push(xp);
                }
            }
        }
        let shifts = [
            (a + h[n], b),
            (a - h[n], b),
            (a, b + h[n + 1]),
            (a, b - h[n + 1]),
        ];
        let plane = &self.plane;
        let at_shifts = || -> Result<Vec<_>, ContError> {
            shifts
                .iter()
                .map(|&(pa, pb)| plane.propagate_states(pa, pb, std::slice::from_ref(&x), !grazing))
                .map(|r| r.map(|mut v| v.remove(0)))
                .collect()
        };
        let (xres, pres) = if threads >= 2 {
            std::thread::scope(|sc| {
                let hd = sc.spawn(at_shifts);
                let xr = plane.propagate_states(a, b, &states, true);
                (
                    xr,
                    hd.join().unwrap_or_else(|e| std::panic::resume_unwind(e)),
                )
            })
        } else {
            (plane.propagate_states(a, b, &states, true), at_shifts())
        };
        self.propagations += states.len() + shifts.len();
        let (mut xres, mut pres) = (xres?, pres?);
        let (phi, mono) = std::mem::take(&mut xres[0]);
        let mono = mono.ok_or(ContError::Singular { param: a })?;
        let mut f = DVector::zeros(n + 1);
        f.rows_mut(0, n).copy_from(&(&phi - &x));
        let mut jac = DMatrix::zeros(n + 1, n + 2);
        jac.view_mut((0, 0), (n, n)).copy_from(&mono);
        for i in 0..n {
            jac[(i, i)] -= 1.0;
        }
        for k in 0..2 {
            let col = (&pres[2 * k].0 - &pres[2 * k + 1].0) / (2.0 * h[n + k]);
            jac.view_mut((0, n + k), (n, 1)).copy_from(&col);
        }
        // monodromies at u +- h_j e_j: entries 2j (plus) and 2j + 1 (minus)
        let mut pm: Vec<Option<DMatrix<f64>>> = Vec::with_capacity(2 * (n + 2));
        if !grazing {
            pm.extend(xres.iter_mut().skip(1).map(|r| r.1.take()));
        }
        pm.extend(pres.iter_mut().map(|r| r.1.take()));
        if grazing {
            let k = self.margin.unwrap_or(0);
            let margins = par_map(2 * (n + 2) + 1, threads, |i| {
                let mut up = u.clone();
                if i > 0 {
                    let j = (i - 1) / 2;
                    up[j] += if i % 2 == 1 { h[j] } else { -h[j] };
                }
                margin_of(&plane.orbit_info(&up)?, k)
            });
            let m = margins.into_iter().collect::<Result<Vec<_>, _>>()?;
            f[n] = m[0];
            for j in 0..n + 2 {
                jac[(n, j)] = (m[1 + 2 * j] - m[2 + 2 * j]) / (2.0 * h[j]);
            }
            return Ok(Eval { f, jac, vw: None });
        }
        let s0 = shifted(kind, &mono);
        if self.borders.is_none() {
            self.borders = initial_borders(&s0);
        }
        let (bb, cc) = self
            .borders
            .as_ref()
            .ok_or(ContError::Singular { param: u[n] })?;
        let (v, g, w) = bordered(&s0, bb, cc).ok_or(ContError::Singular { param: u[n] })?;
        f[n] = g;
        for j in 0..n + 2 {
            let (mp, mm) = (pm[2 * j].take(), pm[2 * j + 1].take());
            let (mp, mm) = mp.zip(mm).ok_or(ContError::Singular { param: u[n] })?;
            let ds = (shifted(kind, &mp) - shifted(kind, &mm)) / (2.0 * h[j]);
            jac[(n, j)] = -w.dot(&(&ds * &v));
        }
        Ok(Eval {
            f,
            jac,
            vw: Some((v, w)),
        })
    }

    fn scaled_jac(&self, ev: &Eval) -> DMatrix<f64> {
        let mut j = ev.jac.clone();
        for c in 0..j.ncols() {
            let s = self.scale[c];
            j.column_mut(c).scale_mut(s);
        }
        j
    }

    fn converged(&self, ev: &Eval, u: &DVector<f64>) -> bool {
        let n = self.n();
        let g = amax(&ev.f.rows(0, n).into_owned());
        let x = amax(&u.rows(0, n).into_owned());
        g <= self.opts.branch.cont.newton.tol * (1.0 + x)
            && ev.f[n].abs() <= self.opts.test_tol * (1.0 + x)
    }

    /// Newton on `[F(u); normal . (z - z_p)] = 0` in scaled unknowns.
    fn correct(
        &mut self,
        z_p: &DVector<f64>,
        normal: &DVector<f64>,
    ) -> Result<(DVector<f64>, Eval, usize), ContError> {
        let n = self.n();
        // twice the branch's budget: near a grazing the monodromy is only continuous, the
        // difference Jacobian is less accurate and Newton converges linearly
        let max_iter = 2 * self.opts.branch.cont.newton.max_iter;
        let mut z = z_p.clone();
        let mut history = Vec::new();
        for it in 0..=max_iter {
            let u = z.component_mul(&self.scale);
            let ev = self.eval(&u)?;
            history.push(amax(&ev.f));
            if self.converged(&ev, &u) {
                return Ok((u, ev, it));
            }
            if it == max_iter || !ev.f.iter().all(|v| v.is_finite()) {
                break;
            }
            let jz = self.scaled_jac(&ev);
            let mut a = DMatrix::zeros(n + 2, n + 2);
            a.view_mut((0, 0), (n + 1, n + 2)).copy_from(&jz);
            a.row_mut(n + 1).copy_from(&normal.transpose());
            let mut rhs = DVector::zeros(n + 2);
            rhs.rows_mut(0, n + 1).copy_from(&(-&ev.f));
            rhs[n + 1] = -normal.dot(&(&z - z_p));
            let dz = solve(&a, &rhs).ok_or(ContError::Singular { param: u[n] })?;
            z += dz;
        }
        Err(ContError::NewtonNoConvergence {
            param: z[n] * self.scale[n],
            residuals: history,
        })
    }

    /// Unit tangent (scaled) oriented along `prev`.
    fn tangent(&self, ev: &Eval, prev: &DVector<f64>) -> Result<DVector<f64>, ContError> {
        let n = self.n();
        let jz = self.scaled_jac(ev);
        let mut a = DMatrix::zeros(n + 2, n + 2);
        a.view_mut((0, 0), (n + 1, n + 2)).copy_from(&jz);
        a.row_mut(n + 1).copy_from(&prev.transpose());
        let mut rhs = DVector::zeros(n + 2);
        rhs[n + 1] = 1.0;
        let t = solve(&a, &rhs).ok_or(ContError::Singular { param: f64::NAN })?;
        let norm = t.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(ContError::Singular { param: f64::NAN });
        }
        Ok(t / norm)
    }

    /// A null vector of the scaled Jacobian (the tangent up to sign).
    fn null_vector(&self, ev: &Eval) -> Result<DVector<f64>, ContError> {
        let n = self.n();
        let jz = self.scaled_jac(ev);
        let mut a = DMatrix::zeros(n + 2, n + 2);
        a.view_mut((0, 0), (n + 1, n + 2)).copy_from(&jz);
        let svd = a.svd(false, true);
        let vt = svd.v_t.ok_or(ContError::Singular { param: f64::NAN })?;
        let (imin, _) = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .ok_or(ContError::Singular { param: f64::NAN })?;
        Ok(vt.row(imin).transpose().into_owned())
    }

    /// Correct `z_guess` onto the curve with scaled component `j` fixed at `value`.
    fn correct_at(
        &mut self,
        z_guess: &DVector<f64>,
        j: usize,
        value: f64,
    ) -> Result<(DVector<f64>, Eval, usize), ContError> {
        let mut z_p = z_guess.clone();
        z_p[j] = value / self.scale[j];
        let mut normal = DVector::zeros(z_p.len());
        normal[j] = 1.0;
        let (mut u, ev, it) = self.correct(&z_p, &normal)?;
        // the constraint is linear: only rounding separates u[j] from value
        u[j] = value;
        Ok((u, ev, it))
    }

    /// Update the borders to the null vectors of the accepted point.
    fn accept(&mut self, ev: &Eval, u: &DVector<f64>) -> Result<(), ContError> {
        if let Some((v, w)) = &ev.vw {
            let (nv, nw) = (v.norm(), w.norm());
            if nv > 0.0 && nw > 0.0 && nv.is_finite() && nw.is_finite() {
                self.borders = Some((w / nw, v / nv));
            }
        }
        let n = self.n();
        self.plane.adapt(u[n], u[n + 1])
    }
}

/// An accepted curve point.
#[derive(Debug, Clone)]
struct CPt {
    u: DVector<f64>,
    /// Scaled unit tangent.
    t: DVector<f64>,
    quadratic: f64,
    margins: Vec<f64>,
}

struct Half {
    pts: Vec<CPt>,
    end: CurveEnd,
    codim2: Vec<Codim2Point>,
    crossings: Vec<LevelCrossing>,
    rejected: usize,
}

struct Tracer<'a> {
    sys: System<'a>,
    rect: [(f64, f64); 2],
    levels: Vec<f64>,
}

impl<'a> Tracer<'a> {
    fn n(&self) -> usize {
        self.sys.n()
    }

    fn point(&mut self, u: DVector<f64>, ev: &Eval, t: DVector<f64>) -> Result<CPt, ContError> {
        let n = self.n();
        let margins = if matches!(self.sys.kind, CurveKind::Fold | CurveKind::PeriodDoubling) {
            self.sys.plane.orbit_info(&u)?.margins
        } else {
            Vec::new()
        };
        Ok(CPt {
            quadratic: ev.quadratic(n),
            u,
            t,
            margins,
        })
    }

    fn xy(&self, u: &DVector<f64>) -> [f64; 2] {
        let n = self.n();
        [u[n], u[n + 1]]
    }

    fn z(&self, u: &DVector<f64>) -> DVector<f64> {
        u.component_div(&self.sys.scale)
    }

    fn inside(&self, u: &DVector<f64>) -> bool {
        let [x, y] = self.xy(u);
        let [(x0, x1), (y0, y1)] = self.rect;
        x >= x0 && x <= x1 && y >= y0 && y <= y1
    }

    /// Follow the curve from `start` along `start.t` until it leaves the rectangle,
    /// closes, runs out of points or fails.
    fn half(&mut self, start: CPt, borders: Option<(DVector<f64>, DVector<f64>)>) -> Half {
        self.sys.borders = borders;
        let opts = self.sys.opts;
        let z0 = self.z(&start.u);
        let mut out = Half {
            pts: vec![start],
            end: CurveEnd::MaxPoints,
            codim2: Vec::new(),
            crossings: Vec::new(),
            rejected: 0,
        };
        let mut ds = opts.ds;
        let mut creeping = 0;
        while out.pts.len() < opts.max_points {
            let a = out.pts.last().expect("a point").clone();
            let za = self.z(&a.u);
            let zp = &za + &a.t * ds;
            let trial = self.sys.correct(&zp, &a.t).and_then(|(u, ev, it)| {
                let t = self.sys.tangent(&ev, &a.t)?;
                Ok((u, ev, it, t))
            });
            let ok = match &trial {
                Ok((u, _, _, t)) => {
                    let dev = (self.z(u) - &zp).norm();
                    t.dot(&a.t) >= opts.min_cos && dev <= 0.5 * ds
                }
                Err(_) => false,
            };
            if !ok {
                out.rejected += 1;
                ds *= 0.5;
                if ds < opts.ds_min {
                    let reason = match trial {
                        Err(e) => e.to_string(),
                        Ok(_) => "the step fell below ds_min: the tangent turns too fast or \
                                  the corrector leaves the predictor"
                            .into(),
                    };
                    out.end = CurveEnd::Failed {
                        reason,
                        at: self.xy(&a.u),
                    };
                    return out;
                }
                continue;
            }
            let (u, ev, iters, t) = trial.expect("checked");
            let step = (|| -> Result<(CPt, bool), ContError> {
                if self.sys.kind == CurveKind::NeimarkSacker {
                    // the bialternate g also vanishes at a neutral saddle (real mu_i mu_j = 1)
                    let k = ev.jac.nrows() - 1;
                    let m = ev.jac.view((0, 0), (k, k)) + DMatrix::identity(k, k);
                    let mu = multipliers(&m, u[k])?;
                    if !has_unit_complex_pair(&mu, 1e-6) {
                        return Err(ContError::InvalidOption {
                            name: "neimark_sacker",
                            why: format!(
                                "no complex pair on the unit circle (multipliers {mu:?}): \
                                 a neutral saddle, not a Neimark-Sacker point"
                            ),
                        });
                    }
                }
                let mut b = self.point(u, &ev, t)?;
                let outside = !self.inside(&b.u);
                if outside && self.on_boundary_towards(&a, &b) {
                    return Ok((a.clone(), true));
                }
                if outside {
                    b = self.boundary_point(&a, &b)?;
                }
                self.levels_between(&a, &b, &mut out.crossings)?;
                self.codim2_between(&a, &b, &mut out.codim2)?;
                Ok((b, outside))
            })();
            let (b, outside) = match step {
                Ok((b, true)) if b.u == a.u => {
                    // `a` lies on the boundary and the curve leaves through it
                    out.end = CurveEnd::Boundary;
                    return out;
                }
                Ok(s) => s,
                Err(e) => {
                    out.end = CurveEnd::Failed {
                        reason: e.to_string(),
                        at: self.xy(&a.u),
                    };
                    return out;
                }
            };
            if let Err(e) = self.sys.accept(&ev, &b.u) {
                out.end = CurveEnd::Failed {
                    reason: e.to_string(),
                    at: self.xy(&b.u),
                };
                out.pts.push(b);
                return out;
            }
            let zb = self.z(&b.u);
            let cos = b.t.dot(&a.t);
            out.pts.push(b);
            if outside {
                out.end = CurveEnd::Boundary;
                return out;
            }
            if out.pts.len() > 3 && (&zb - &z0).norm() < ds.max(opts.ds) {
                let first = out.pts[0].clone();
                out.pts.push(first);
                out.end = CurveEnd::Closed;
                return out;
            }
            creeping = if ds < opts.creep_ds { creeping + 1 } else { 0 };
            if creeping >= opts.creep_steps {
                let last = out.pts.last().expect("pushed");
                let closest = last
                    .margins
                    .iter()
                    .map(|m| m.abs())
                    .fold(f64::INFINITY, f64::min);
                out.end = CurveEnd::Failed {
                    reason: format!(
                        "the curve creeps: {} steps below {:e} (a non-smooth point, e.g. the \
                         orbit grazing a boundary: smallest |margin| here {closest:e})",
                        opts.creep_steps, opts.creep_ds
                    ),
                    at: self.xy(&last.u),
                };
                return out;
            }
            let angle = cos.clamp(-1.0, 1.0).acos().max(1e-6);
            let mut factor = (opts.target_angle / angle).sqrt().clamp(0.5, 1.6);
            if iters >= 5 {
                factor = factor.min(0.6);
            }
            ds = (ds * factor).clamp(opts.ds_min, opts.ds_max);
        }
        out
    }

    /// `a` lies on a side of the rectangle that `b` is beyond.
    fn on_boundary_towards(&self, a: &CPt, b: &CPt) -> bool {
        let (pa, pb) = (self.xy(&a.u), self.xy(&b.u));
        (0..2).any(|k| {
            let (lo, hi) = self.rect[k];
            (pa[k] == lo && pb[k] < lo) || (pa[k] == hi && pb[k] > hi)
        })
    }

    /// The point where the segment `a -> b` leaves the rectangle, corrected there.
    fn boundary_point(&mut self, a: &CPt, b: &CPt) -> Result<CPt, ContError> {
        let n = self.n();
        let (pa, pb) = (self.xy(&a.u), self.xy(&b.u));
        let mut best: Option<(f64, usize, f64)> = None;
        for k in 0..2 {
            let (lo, hi) = self.rect[k];
            for bound in [lo, hi] {
                let cross = (pa[k] - bound) * (pb[k] - bound) < 0.0 || pb[k] == bound;
                let beyond = if bound == lo { pb[k] < lo } else { pb[k] > hi };
                if cross && beyond {
                    let theta = (bound - pa[k]) / (pb[k] - pa[k]);
                    if best.is_none_or(|(t, _, _)| theta < t) {
                        best = Some((theta, k, bound));
                    }
                }
            }
        }
        let (theta, k, bound) = best.ok_or(ContError::InvalidOption {
            name: "rectangle",
            why: "the curve left the rectangle without crossing its boundary".into(),
        })?;
        let (za, zb) = (self.z(&a.u), self.z(&b.u));
        let guess = &za + (&zb - &za) * theta;
        let (u, ev, _) = self.sys.correct_at(&guess, n + k, bound)?;
        let t = self.sys.tangent(&ev, &a.t)?;
        self.point(u, &ev, t)
    }

    fn levels_between(
        &mut self,
        a: &CPt,
        b: &CPt,
        out: &mut Vec<LevelCrossing>,
    ) -> Result<(), ContError> {
        let n = self.n();
        let (ya, yb) = (a.u[n + 1], b.u[n + 1]);
        for y in self.levels.clone() {
            let hit_b = y == yb;
            let strictly = (ya - y) * (yb - y) < 0.0;
            if !(hit_b || strictly) {
                continue;
            }
            let u = if hit_b {
                b.u.clone()
            } else {
                let (za, zb) = (self.z(&a.u), self.z(&b.u));
                let theta = (y - ya) / (yb - ya);
                let guess = &za + (&zb - &za) * theta;
                self.sys.correct_at(&guess, n + 1, y)?.0
            };
            out.push(LevelCrossing {
                y,
                x: u[n],
                state: u.rows(0, n).iter().copied().collect(),
            });
        }
        Ok(())
    }

    fn codim2_between(
        &mut self,
        a: &CPt,
        b: &CPt,
        out: &mut Vec<Codim2Point>,
    ) -> Result<(), ContError> {
        let n = self.n();
        let changed =
            |fa: f64, fb: f64| fa.is_finite() && fb.is_finite() && (fa > 0.0) != (fb > 0.0);
        match self.sys.kind {
            CurveKind::Fold => {
                if changed(a.quadratic, b.quadratic) {
                    let p = self.locate(a, b, (a.quadratic, b.quadratic), |_, _, ev, _| {
                        Ok(ev.quadratic(n))
                    })?;
                    out.push(Codim2Point {
                        kind: Codim2Kind::Cusp,
                        index: None,
                        ..p
                    });
                }
                for k in 0..a.margins.len().min(b.margins.len()) {
                    if changed(a.margins[k], b.margins[k]) {
                        let p = self.locate(a, b, (a.margins[k], b.margins[k]), |s, u, _, _| {
                            margin_of(&s.plane.orbit_info(u)?, k)
                        })?;
                        out.push(Codim2Point {
                            kind: Codim2Kind::FoldGrazing,
                            index: Some(k),
                            ..p
                        });
                    }
                }
            }
            CurveKind::PeriodDoubling => {
                for k in 0..a.margins.len().min(b.margins.len()) {
                    if changed(a.margins[k], b.margins[k]) {
                        let p = self.locate(a, b, (a.margins[k], b.margins[k]), |s, u, _, _| {
                            margin_of(&s.plane.orbit_info(u)?, k)
                        })?;
                        out.push(Codim2Point {
                            kind: Codim2Kind::PdGrazing,
                            index: Some(k),
                            ..p
                        });
                    }
                }
                for k in 0..2 {
                    let (fa, fb) = (a.t[n + k], b.t[n + k]);
                    if changed(fa, fb) {
                        let tref = a.t.clone();
                        let p = self.locate(a, b, (fa, fb), move |s, _, ev, _| {
                            Ok(s.tangent(ev, &tref)?[n + k])
                        })?;
                        out.push(Codim2Point {
                            kind: Codim2Kind::PdTurning,
                            index: Some(k),
                            ..p
                        });
                    }
                }
            }
            CurveKind::NeimarkSacker | CurveKind::Grazing => {}
        }
        Ok(())
    }

    /// Illinois on the arclength `s` along `a`'s tangent between `a` and `b`, every trial
    /// corrected onto the curve with the hyperplane normal to `a.t`.
    fn locate<F>(
        &mut self,
        a: &CPt,
        b: &CPt,
        (fa, fb): (f64, f64),
        mut f: F,
    ) -> Result<Codim2Point, ContError>
    where
        F: FnMut(&mut System<'a>, &DVector<f64>, &Eval, &DVector<f64>) -> Result<f64, ContError>,
    {
        let n = self.n();
        let za = self.z(&a.u);
        let sb = (self.z(&b.u) - &za).dot(&a.t);
        let (mut s0, mut f0, mut s1, mut f1) = (0.0, fa, sb, fb);
        let mut best: Option<(DVector<f64>, f64)> = None;
        for _ in 0..80 {
            if (s1 - s0).abs() <= 1e-11 {
                break;
            }
            let s = {
                let s = s1 - f1 * (s1 - s0) / (f1 - f0);
                if s.is_finite() && s > s0.min(s1) && s < s0.max(s1) {
                    s
                } else {
                    0.5 * (s0 + s1)
                }
            };
            let zp = &za + &a.t * s;
            let (u, ev, _) = self.sys.correct(&zp, &a.t)?;
            let fs = f(&mut self.sys, &u, &ev, &a.t)?;
            if (fs > 0.0) != (f1 > 0.0) {
                (s0, f0) = (s1, f1);
            } else {
                f0 *= 0.5;
            }
            (s1, f1) = (s, fs);
            best = Some((u, fs));
            if fs == 0.0 {
                break;
            }
        }
        let (u, value) = best.ok_or(ContError::InvalidOption {
            name: "locate",
            why: "no trial point".into(),
        })?;
        Ok(Codim2Point {
            kind: Codim2Kind::Cusp,
            x: u[n],
            y: u[n + 1],
            curve: 0,
            state: u.rows(0, n).iter().copied().collect(),
            index: None,
            test_value: value,
            bracket: (s1 - s0).abs(),
        })
    }
}

/// The scalar condition `h` of a curve kind and its gradient in `u = (x, a, b)` at one
/// point (for checks of the derivatives; [`trace_curves`] uses the same evaluation).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestFunction {
    /// `h(u)`: the bordered `g` (fold, PD, NS) or the margin (grazing).
    pub value: f64,
    /// `dh / du`, `n + 2` entries (state, then the x and y parameters).
    pub gradient: Vec<f64>,
    /// `|phi_T(x) - x|_inf`.
    pub residual: f64,
    /// The borders `(b, c)` used (the smallest singular vectors of `S` when not given).
    pub borders: Option<(Vec<f64>, Vec<f64>)>,
    /// The fold's quadratic coefficient up to a positive factor (NaN for other kinds).
    pub quadratic: f64,
}

/// Evaluate the test function of `kind` at `u = (state, x value, y value)` with the
/// derivative step `opts.fd_step`, the borders given (or chosen at `u`), and the cell
/// count chosen at `u`. `margin` selects the margin of a grazing curve.
///
/// # Errors
/// Bad names, parameters or state length; engine failures.
pub fn test_function(
    params: &Params,
    names: (&str, &str),
    u: &[f64],
    kind: CurveKind,
    margin: Option<usize>,
    borders: Option<&(Vec<f64>, Vec<f64>)>,
    opts: &CurveOptions,
) -> Result<TestFunction, ContError> {
    let mut plane = Plane::new(
        params,
        &canonical(names.0),
        &canonical(names.1),
        &opts.branch.flow,
    )?;
    let n = plane.n;
    if u.len() != n + 2 {
        return Err(ContError::InvalidOption {
            name: "u",
            why: format!("need {} entries (state, x, y), got {}", n + 2, u.len()),
        });
    }
    let u = DVector::from_column_slice(u);
    plane.adapt(u[n], u[n + 1])?;
    let mut sys = System {
        plane,
        kind,
        margin,
        borders: borders
            .map(|(b, c)| (DVector::from_column_slice(b), DVector::from_column_slice(c))),
        scale: DVector::from_element(n + 2, 1.0),
        opts,
        propagations: 0,
    };
    let ev = sys.eval(&u)?;
    Ok(TestFunction {
        value: ev.f[n],
        gradient: ev.jac.row(n).iter().copied().collect(),
        residual: amax(&ev.f.rows(0, n).into_owned()),
        borders: sys
            .borders
            .map(|(b, c)| (b.iter().copied().collect(), c.iter().copied().collect())),
        quadratic: ev.quadratic(n),
    })
}

/// Trace, in the rectangle x in [x.1, x.2], y in [y.1, y.2], every curve of special points
/// (fold, period doubling, Neimark–Sacker, grazing) of the period-1 branch, seeded from
/// one-parameter branches in x at a few y values, plus the codimension-two points on them.
/// Parameter names are those of `Params::set` ("omega", "eps", "fm", "fah", "zeta", "b",
/// "load_ratio", ...).
///
/// Each seed special point is followed in both directions until the curve leaves the
/// rectangle (its last point placed on the boundary), closes, runs out of points, or
/// fails ([`CurveEnd::Failed`] with the reason). A seed through which an already traced
/// curve of the same kind passes (its exact level crossing within `1e-7 (1 + |x|)`) is
/// not traced again. Seed branches that fail are reported in [`CurveSet::status`].
///
/// # Errors
/// Bad options, parameter names or rectangle.
pub fn trace_curves(
    params: &Params,
    x: (&str, f64, f64),
    y: (&str, f64, f64),
    opts: &CurveOptions,
) -> Result<CurveSet, ContError> {
    opts.validate()?;
    for (name, lo, hi) in [x, y] {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(ContError::InvalidOption {
                name: "range",
                why: format!("{name}: need finite from < to, got {lo}, {hi}"),
            });
        }
    }
    let (xn, yn) = (canonical(x.0), canonical(y.0));
    if xn == yn {
        return Err(ContError::InvalidOption {
            name: "range",
            why: format!("x and y are the same parameter `{xn}`"),
        });
    }
    if (xn == "load_ratio" && yn == "fm") || (xn == "fm" && yn == "load_ratio") {
        return Err(ContError::InvalidOption {
            name: "range",
            why: "load_ratio sets fm: they cannot be the two axes".into(),
        });
    }
    let plane = Plane::new(params, &xn, &yn, &opts.branch.flow)?;
    let n = plane.n;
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
        });
    }
    let mut levels: Vec<f64> = seeds.iter().chain(&opts.levels).copied().collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    let mut scale = DVector::from_element(n + 2, 1.0);
    scale[n] = x.2 - x.1;
    scale[n + 1] = y.2 - y.1;

    let mut set = CurveSet {
        x: (xn.clone(), x.1, x.2),
        y: (yn.clone(), y.1, y.2),
        curves: Vec::new(),
        codim2: Vec::new(),
        status: Vec::new(),
        stats: CurveStats::default(),
    };
    let mut branches: Vec<(f64, CoreBranch<GearSummary>)> = Vec::new();
    for &ys in &seeds {
        let core = match seed_branch(&plane, ys, x.1, x.2, &opts.branch) {
            Ok(c) => c,
            Err(e) => {
                set.status
                    .push(format!("seed branch at {yn} = {ys}: no branch: {e}"));
                continue;
            }
        };
        set.stats.branches += 1;
        if let Stop::Failed { reason, last_param } = &core.stop {
            set.status.push(format!(
                "seed branch at {yn} = {ys} failed at {xn} = {last_param}: {reason}"
            ));
        }
        for sp in &core.specials {
            let kind = CurveKind::of(sp.kind);
            if !opts.kinds.contains(&kind) {
                continue;
            }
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
            let mut tr = Tracer {
                sys: System {
                    plane: plane.clone(),
                    kind,
                    margin: sp.margin,
                    borders: None,
                    scale: scale.clone(),
                    opts,
                    propagations: 0,
                },
                rect,
                levels: levels.clone(),
            };
            match trace_from(&mut tr, &u0) {
                Ok((curve, codim2, rejected)) => {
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
            set.stats.propagations += tr.sys.propagations;
        }
        branches.push((ys, core));
    }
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
) -> Result<CoreBranch<GearSummary>, ContError> {
    let p = plane.params_at(x0, y)?;
    core_branch(&p, &plane.names[0], x0, x1, opts)
}

/// Start at the seed `u0`, trace both directions and join them.
fn trace_from(
    tr: &mut Tracer<'_>,
    u0: &DVector<f64>,
) -> Result<(Curve, Vec<Codim2Point>, usize), ContError> {
    let n = tr.n();
    let kind = tr.sys.kind;
    tr.sys.plane.adapt(u0[n], u0[n + 1])?;
    let z0 = tr.z(u0);
    let (u, ev, _) = tr.sys.correct_at(&z0, n + 1, u0[n + 1])?;
    let t = tr.sys.null_vector(&ev)?;
    tr.sys.accept(&ev, &u)?;
    let borders = tr.sys.borders.clone();
    let start = tr.point(u.clone(), &ev, t.clone())?;
    let seed_crossing = LevelCrossing {
        y: u[n + 1],
        x: u[n],
        state: u.rows(0, n).iter().copied().collect(),
    };
    let fwd = tr.half(start.clone(), borders.clone());
    let mut rejected = fwd.rejected;
    let mut crossings = vec![seed_crossing];
    crossings.extend(fwd.crossings.iter().cloned());
    let mut codim2 = fwd.codim2;
    let (pts, ends) = if fwd.end == CurveEnd::Closed {
        (fwd.pts, [CurveEnd::Closed, CurveEnd::Closed])
    } else {
        let back_start = CPt {
            t: -&start.t,
            ..start.clone()
        };
        tr.sys.plane.adapt(u[n], u[n + 1])?;
        let back = tr.half(back_start, borders);
        rejected += back.rejected;
        crossings.extend(back.crossings);
        codim2.extend(back.codim2);
        let mut pts: Vec<CPt> = back.pts.into_iter().rev().collect();
        pts.pop();
        pts.extend(fwd.pts);
        (pts, [back.end, fwd.end])
    };
    let curve = Curve {
        kind,
        points: pts.iter().map(|p| [p.u[n], p.u[n + 1]]).collect(),
        sides: [String::new(), String::new()],
        side_regimes: Vec::new(),
        states: pts
            .iter()
            .map(|p| p.u.rows(0, n).iter().copied().collect())
            .collect(),
        margin: tr.sys.margin,
        seed: [u0[n], u0[n + 1]],
        crossings,
        ends,
    };
    Ok((curve, codim2, rejected))
}

/// The period-1 orbits at `at` on the x branch `br` computed at `at[1]` (corrected at
/// `at[0]` from the branch points that bracket it).
fn regime_at(
    plane: &Plane,
    at: [f64; 2],
    br: &CoreBranch<GearSummary>,
    opts: &BranchOptions,
) -> Result<Regime, ContError> {
    let [x, y] = at;
    let p = plane.params_at(x, y)?;
    let mut prob = GearProblem::new(&p, &plane.names[0], opts.flow.clone())?;
    prob.adapt()?;
    let n = plane.n;
    let mut normal = DVector::zeros(n + 1);
    normal[n] = 1.0;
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
        let sol = correct_1p(&mut prob, &up, &normal, 1, &newton)?;
        let mu = multipliers(&sol.monodromy, x)?;
        let contact = prob.orbit_info(&sol.x, 1)?.summary.contact;
        if is_stable(&mu) {
            stable.push(contact);
        } else {
            unstable.push(contact);
        }
    }
    let branch_status = match &br.stop {
        Stop::Completed => "completed".to_string(),
        Stop::MaxSteps => "max_steps".to_string(),
        Stop::Unbounded { last_param, .. } => format!("unbounded at {last_param}"),
        Stop::Failed { last_param, .. } => format!("failed at {last_param}"),
    };
    Ok(Regime {
        at,
        stable,
        unstable,
        branch_status,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `P R(r, theta) P^-1` with `R` = rotation-dilation `r e^{+-i theta}` and 1/2.
    fn ns_matrix(r: f64, theta: f64) -> DMatrix<f64> {
        let (c, s) = (r * theta.cos(), r * theta.sin());
        let m = DMatrix::from_row_slice(3, 3, &[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 0.5]);
        let p = DMatrix::from_row_slice(3, 3, &[1.0, 0.3, -0.2, 0.1, 1.0, 0.4, 0.5, -0.1, 1.0]);
        let pinv = p.clone().try_inverse().unwrap();
        p * m * pinv
    }

    /// The bordered Neimark–Sacker function (second compound) vanishes where the pair
    /// crosses the unit circle, changes sign there, and its gradient formula
    /// `dg/dr = -w^T (dS/dr) v` equals the central difference of `g` itself.
    #[test]
    fn neimark_sacker_bordered_function_and_gradient() {
        let theta = 0.7;
        let kind = CurveKind::NeimarkSacker;
        let (bb, cc) = initial_borders(&shifted(kind, &ns_matrix(1.0, theta))).unwrap();
        let g = |r: f64| bordered(&shifted(kind, &ns_matrix(r, theta)), &bb, &cc).unwrap();
        assert!(g(1.0).1.abs() < 1e-13, "{}", g(1.0).1);
        assert!(g(0.9).1 * g(1.1).1 < 0.0);
        for r in [0.9, 1.0, 1.07] {
            let (v, _, w) = g(r);
            let h = 1e-5;
            let ds = (shifted(kind, &ns_matrix(r + h, theta))
                - shifted(kind, &ns_matrix(r - h, theta)))
                / (2.0 * h);
            let formula = -w.dot(&(&ds * &v));
            let fd = (g(r + h).1 - g(r - h).1) / (2.0 * h);
            assert!(
                (formula - fd).abs() < 1e-8 * fd.abs().max(1.0),
                "r = {r}: {formula} vs {fd}"
            );
            assert!(formula.abs() > 1e-3, "a transversal crossing");
        }
    }
}
