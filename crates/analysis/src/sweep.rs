//! Carry-sweeps: one parameter stepped over a list of values, each point marched to its
//! steady state from the previous point's final state (the paper's method), for any
//! parameter name of [`Model::set`], on the generic carry-sweep of
//! [`geardyn_flow::sweep`]. On a failed point a sweep stops ([`sweep`]), or records it
//! and restarts from the static state ([`sweep_skipping`]).

use crate::response::{steady_response_near, Response};
use crate::AnalysisError;
use geardyn_flow::sweep::{carry, Interrupted};
use geardyn_flow::{FlowOptions, SteadyOptions};
use geardyn_model::{GearSystem, Model, ModelError, OMEGA_MAX};

fn field(field: &str, value: f64, rule: &str) -> ModelError {
    ModelError::InvalidField {
        field: field.to_string(),
        value: geardyn_model::show(value),
        rule: rule.to_string(),
    }
}

/// Most points of one grid.
pub const MAX_POINTS: usize = 1_000_000;

/// The W grid `from, from + step, ..., to` (inclusive to rounding).
///
/// # Errors
/// [`ModelError::InvalidField`] for an empty or reversed range, a bad step, a range
/// beyond the allowed mesh frequencies, or more than 10^6 points.
pub fn grid(from: f64, to: f64, step: f64) -> Result<Vec<f64>, ModelError> {
    for (name, v) in [("from", from), ("to", to), ("step", step)] {
        if !v.is_finite() {
            return Err(field(name, v, "must be a finite number"));
        }
    }
    if from <= 0.0 {
        return Err(field("from", from, "the mesh frequency must be > 0"));
    }
    if to > OMEGA_MAX {
        return Err(field(
            "to",
            to,
            "the mesh frequency must be <= 1e4 (dimensionless)",
        ));
    }
    if to < from {
        return Err(field(
            "to",
            to,
            "must be >= from (the direction is chosen by --direction)",
        ));
    }
    if step <= 0.0 {
        return Err(field("step", step, "must be > 0"));
    }
    // counted in floating point first: a tiny step overflows any integer
    let points = ((to - from) / step + 1e-9).floor() + 1.0;
    let n = geardyn_flow::count::ceil_count(points, "sweep points", MAX_POINTS)
        .map_err(|_| field("step", step, "gives more than 10^6 points"))?;
    Ok((0..n).map(|i| from + i as f64 * step).collect())
}

/// What a carry-sweep sweeps: parameter `param` of `params`, with these solver settings.
#[derive(Debug, Clone, Copy)]
pub struct SweepSpec<'a> {
    /// The fixed parameters.
    pub params: &'a Model,
    /// A parameter name of [`Model::set`].
    pub param: &'a str,
    /// Engine options of every march.
    pub flow: &'a FlowOptions,
    /// Steady-state detection of every march.
    pub steady: &'a SteadyOptions,
}

/// A sweep that stopped on a failed point: the points done, and why
/// ([`AnalysisError::SweepPoint`]).
pub type SweepFailure = Interrupted<Response, AnalysisError>;

/// The steady response at `param = value`, marched from `x` (else the static state),
/// the cell count searched from `hint` (the last point's); and the count chosen.
fn point(
    s: &SweepSpec<'_>,
    value: f64,
    x: Option<&[f64]>,
    hint: Option<usize>,
) -> Result<(Response, usize), AnalysisError> {
    let mut p = s.params.clone();
    p.set(s.param, value)?;
    p.validate()?;
    let sys = GearSystem::new(&p)?;
    let x0 = x.map_or_else(|| sys.static_state(), <[f64]>::to_vec);
    steady_response_near(&sys, &x0, s.flow, s.steady, hint)
}

/// Sweep over `values` in the given order, continuing each point from the last state
/// (the first from `x_start`, else the static state) and searching its cell count from
/// the last point's; `progress` is called after each point.
///
/// # Errors
/// [`SweepFailure`] with the points done so far; an unknown name or an invalid value
/// fails at the first point.
// the failure carries the points done so far; one per sweep, so its size costs nothing
#[allow(clippy::result_large_err)]
pub fn sweep(
    s: &SweepSpec<'_>,
    values: &[f64],
    x_start: Option<&[f64]>,
    progress: &mut dyn FnMut(),
) -> Result<Vec<Response>, SweepFailure> {
    let mut hint = None;
    carry(
        values.iter().copied(),
        x_start.map(<[f64]>::to_vec),
        true,
        |v, x: &Option<Vec<f64>>| match point(s, v, x.as_deref(), hint) {
            Ok((r, cells)) => {
                hint = Some(cells);
                let end = Some(r.state.clone());
                Ok((r, end))
            }
            Err(e) => Err(AnalysisError::SweepPoint {
                param: s.param.to_string(),
                value: v,
                source: Box::new(e),
            }),
        },
        progress,
    )
}

/// Several independent sweeps, e.g. the up and down sweeps of `--direction both`, run
/// in parallel (rayon): each `runs[i]` is swept like [`sweep`] from the static state,
/// the results in the order of `runs`; `progress` is called after each point of any.
// the failure carries the points done so far; one per sweep, so its size costs nothing
#[allow(clippy::result_large_err)]
pub fn sweeps(
    s: &SweepSpec<'_>,
    runs: &[Vec<f64>],
    progress: &(dyn Fn() + Sync),
) -> Vec<Result<Vec<Response>, SweepFailure>> {
    use rayon::prelude::*;
    runs.par_iter()
        .map(|values| sweep(s, values, None, &mut || progress()))
        .collect()
}

/// Sweep over `values` from the static state like [`sweep`], but a failed point is
/// recorded and skipped, and the sweep resumes from the static state: the points done
/// and the failures, each an [`AnalysisError::SweepPoint`].
pub fn sweep_skipping(s: &SweepSpec<'_>, values: &[f64]) -> (Vec<Response>, Vec<AnalysisError>) {
    let (mut points, mut failures) = (Vec::with_capacity(values.len()), Vec::new());
    let mut rest = values;
    while !rest.is_empty() {
        match sweep(s, rest, None, &mut || {}) {
            Ok(done) => {
                points.extend(done);
                break;
            }
            Err(f) => {
                let skip = f.points.len() + 1;
                points.extend(f.points);
                failures.push(f.error);
                rest = &rest[skip.min(rest.len())..];
            }
        }
    }
    (points, failures)
}

/// One point of a fixed-period sweep ([`fixed_periods`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FixedPoint {
    /// The mesh frequency W.
    pub omega: f64,
    /// `(max p - min p) / 2` over the last period (exact extrema on its segments).
    pub p_a: f64,
    /// `(max p + min p) / 2` over the last period.
    pub p_m: f64,
    /// Crossings in the last period.
    pub crossings_last_period: usize,
    /// Crossings over all the periods of the point.
    pub crossings: usize,
    /// The physical state the point started from.
    pub start: Vec<f64>,
    /// The physical state after its last period.
    pub end: Vec<f64>,
}

/// A fixed-period sweep: its points and the time spent building engines.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedSweep {
    /// One per value, in order.
    pub points: Vec<FixedPoint>,
    /// Seconds spent in engine construction (cell count choice, propagators).
    pub setup_time_s: f64,
}

/// The fixed-period protocol of a reference integrator (no steady-state test): over
/// `omegas` in order, each point started from the previous point's final state (the first
/// from `x_start`, else the static state), `periods` periods from `t = 0`, `p_a` and `p_m`
/// of the mesh coordinate over the last one. `fixed_sweep` (example) and the sweep
/// benches run it.
///
/// # Errors
/// `periods == 0`, invalid parameters at a point, an engine failure.
pub fn fixed_periods(
    params: &Model,
    omegas: &[f64],
    x_start: Option<&[f64]>,
    periods: usize,
    flow: &FlowOptions,
) -> Result<FixedSweep, AnalysisError> {
    use geardyn_flow::measures::coordinate_stats;
    use geardyn_flow::{Engine, PwlSystem, Record};
    if periods == 0 {
        return Err(field("periods", 0.0, "must be >= 1").into());
    }
    let mut x = x_start.map(<[f64]>::to_vec);
    let mut setup = 0.0;
    let mut points = Vec::with_capacity(omegas.len());
    for &w in omegas {
        let mut p = params.clone();
        p.set("omega", w)?;
        p.validate()?;
        let sys = GearSystem::new(&p)?;
        let t_setup = std::time::Instant::now();
        let mut eng = Engine::new(&sys, flow.clone())?;
        setup += t_setup.elapsed().as_secs_f64();
        let x0 = x.take().unwrap_or_else(|| sys.static_state());
        let mut st = eng.state(&x0, 0)?;
        let mut crossings = 0;
        if periods > 1 {
            crossings += eng
                .advance(&mut st, periods - 1, Record::default())?
                .crossings
                .len();
        }
        let last = eng.advance(
            &mut st,
            1,
            Record {
                segments: true,
                monodromy: false,
            },
        )?;
        let (stats, _) = coordinate_stats(&mut eng, &last.segments, &[sys.mesh_coord()], None)?;
        let end = st.z.as_slice()[..sys.n_phys()].to_vec();
        points.push(FixedPoint {
            omega: w,
            p_a: stats[0].amplitude(),
            p_m: stats[0].mean,
            crossings_last_period: last.crossings.len(),
            crossings: crossings + last.crossings.len(),
            start: x0,
            end: end.clone(),
        });
        x = Some(end);
    }
    Ok(FixedSweep {
        points,
        setup_time_s: setup,
    })
}
