//! Two-parameter continuation of the special points of period-1 orbits: fold (jump),
//! period-doubling, Neimark–Sacker and grazing curves in a plane of two named
//! parameters `(a, b)` (x and y of a chart), with their codimension-two points, for any
//! [`PlaneProblem`].
//!
//! ```text
//! unknowns   u = (x, a, b)                        x: section state at t = 0
//! equations  G(u) = phi_T(x; a, b) - x = 0        (n equations)
//!            h(u) = 0                             (one scalar condition per kind)
//! fold / PD / NS   h = g from  [S  c_b] [v]   [0]      S = M - I, M + I, M (.) M - I
//!                              [c_c^T 0] [g] = [1]      (minimally augmented, borders
//!                                                       updated at every accepted point)
//! grazing          h = margin_k(u) = e.g. min_t p(t) - b   (PlaneProblem::margins)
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
//! problem ([`PlaneProblem::adapt`]) is chosen at every accepted point and held fixed until the next, so all these
//! differences see one smooth map. The gear tests (`geardyn-analysis`) check the gradient against a
//! central difference of `g` itself and against a second step.
//!
//! **Codimension two** (located by Illinois on the arclength, each trial corrected back
//! onto the curve): a cusp where the fold's quadratic coefficient `w^T B(v, v)`
//! (`= -(grad_x g) . v`) changes sign; a fold-grazing point where a margin of the fold
//! tangent changes sign; a PD-grazing point where a margin of the PD orbit does.
//!
//! **Corners.** Where a fold or PD curve meets a grazing, the orbit's crossing sequence
//! changes and the period map is only continuous: the curve may turn sharply there and
//! the tracer creeps towards it. A curve that stops with a margin near zero is passed
//! through the corner (`corner.rs`): the corner is the zero of the margin extrapolated
//! along the curve (reported as its `fold_grazing` / `pd_grazing` point), the
//! continuation on the far side is where the test function changes sign on a circle of
//! radius `ds / 10` around it (with the margin's sign flipped), and the trace resumes
//! from there.
//!
//! [`trace_curve`] follows one curve from a seed in both directions; seeding (from
//! one-parameter branches) and the regimes beside a curve are the caller's.

mod codim2;
mod corner;
mod system;
mod tracer;

pub use system::PlaneProblem;

use crate::linalg::amax;
use crate::palc::SpecialKind;
use crate::shooting::NewtonOptions;
use crate::ContError;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use system::System;
use tracer::{trace_from, Tracer};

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

impl From<SpecialKind> for CurveKind {
    fn from(kind: SpecialKind) -> Self {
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

/// Where a curve crosses one of the levels `y = const` given to [`trace_curve`], located
/// exactly by a corrector at that `y`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LevelCrossing {
    /// The level.
    pub y: f64,
    /// `x` of the curve there.
    pub x: f64,
    /// Section state of the orbit there.
    pub state: Vec<f64>,
}

/// A traced curve. `R` describes the regime probed on each side of it, filled in by the
/// caller ([`trace_curve`] leaves `sides` and `side_regimes` empty).
#[derive(Debug, Clone, Serialize)]
pub struct Curve<R> {
    /// Kind.
    pub kind: CurveKind,
    /// Period of its orbits in forcing periods ([`PlaneProblem::period`]).
    pub period: usize,
    /// `(x, y)` polyline in the two parameters, in continuation order.
    pub points: Vec<[f64; 2]>,
    /// The regime on each side (described from the two probes of `side_regimes`;
    /// empty strings when none were computed).
    pub sides: [String; 2],
    /// The probes behind `sides`: `sides[0]` at the smaller x, `sides[1]` at the larger.
    pub side_regimes: Vec<R>,
    /// Section state of the orbit at each point.
    pub states: Vec<Vec<f64>>,
    /// For a grazing curve: the index of the margin that vanishes
    /// ([`PlaneProblem::margins`]).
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
    /// Index of the curve in the caller's list (0 from [`trace_curve`]).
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

/// The scalar condition `h` of a curve kind and its gradient in `u = (x, a, b)` at one
/// point (for checks of the derivatives; [`trace_curve`] uses the same evaluation).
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

/// Options of [`trace_curve`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TraceOptions {
    /// Newton options of the corrector (`tol` on `|G|_inf`; twice `max_iter` iterations).
    pub newton: NewtonOptions,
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
    /// Told of every point added to the curve ([`Progress::CurvePoint`]; a progress
    /// bar). Not a setting: never serialised, changes no number.
    ///
    /// [`Progress::CurvePoint`]: crate::Progress::CurvePoint
    #[serde(skip)]
    pub observer: crate::Observer,
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            newton: NewtonOptions::default(),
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
            observer: crate::Observer::default(),
        }
    }
}

impl TraceOptions {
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
        if !(self.creep_ds.is_finite() && self.creep_ds >= 0.0) || self.creep_steps == 0 {
            return bad(
                "creep_ds/creep_steps",
                "need creep_ds >= 0 and creep_steps >= 1",
            );
        }
        self.newton.validate()
    }
}

/// One curve traced by [`trace_curve`].
#[derive(Debug, Clone)]
pub struct Traced<R> {
    /// The curve, both directions joined.
    pub curve: Curve<R>,
    /// Its codimension-two points (`curve` index 0).
    pub codim2: Vec<Codim2Point>,
    /// Rejected steps.
    pub rejected: usize,
}

/// The outcome of [`trace_curve`] and the period-map propagations it used (counted
/// whether or not the curve could be started).
#[derive(Debug)]
pub struct CurveRun<R> {
    /// The curve, or why it could not be started.
    pub outcome: Result<Traced<R>, ContError>,
    /// Period-map propagations.
    pub propagations: usize,
}

/// The scaled unknowns' scale of a rectangle: 1 for the state, the widths for `a`, `b`.
fn scale_of(n: usize, rect: [(f64, f64); 2]) -> DVector<f64> {
    let mut scale = DVector::from_element(n + 2, 1.0);
    scale[n] = rect[0].1 - rect[0].0;
    scale[n + 1] = rect[1].1 - rect[1].0;
    scale
}

/// Trace the curve of `kind` (for grazing: of the margin `margin`) through the seed
/// `u0 = (x, a, b)` of `problem` in both directions until it leaves the rectangle `rect`
/// (its last point placed on the boundary), closes, runs out of points, or fails
/// ([`CurveEnd::Failed`] with the reason), locating its crossings of the `levels`
/// `b = const` and its codimension-two points. The seed is first corrected at its `b`.
pub fn trace_curve<R, P: PlaneProblem>(
    problem: P,
    kind: CurveKind,
    margin: Option<usize>,
    u0: &DVector<f64>,
    rect: [(f64, f64); 2],
    levels: &[f64],
    opts: &TraceOptions,
) -> CurveRun<R> {
    let n = problem.dim();
    let mut tr = Tracer {
        sys: System {
            plane: problem,
            kind,
            margin,
            borders: None,
            scale: scale_of(n, rect),
            opts,
            propagations: 0,
        },
        rect,
        levels: levels.to_vec(),
    };
    let outcome = trace_from(&mut tr, u0);
    CurveRun {
        outcome,
        propagations: tr.sys.propagations,
    }
}

/// Evaluate the test function of `kind` at `u = (state, a, b)` with the derivative step
/// `opts.fd_step`, the borders given (or chosen at `u`), and the discretisation chosen at
/// `u`. `margin` selects the margin of a grazing curve.
///
/// # Errors
/// A `u` of the wrong length; problem failures.
pub fn test_function<P: PlaneProblem>(
    mut problem: P,
    u: &[f64],
    kind: CurveKind,
    margin: Option<usize>,
    borders: Option<&(Vec<f64>, Vec<f64>)>,
    opts: &TraceOptions,
) -> Result<TestFunction, ContError> {
    let n = problem.dim();
    if u.len() != n + 2 {
        return Err(ContError::InvalidOption {
            name: "u",
            why: format!("need {} entries (state, x, y), got {}", n + 2, u.len()),
        });
    }
    let u = DVector::from_column_slice(u);
    problem.adapt([u[n], u[n + 1]])?;
    let mut sys = System {
        plane: problem,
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
