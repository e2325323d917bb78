//! Carry-sweeps: one parameter stepped over a list of values, each point marched to its
//! steady state from the previous point's final state (the paper's method), for any
//! parameter name of [`Params::set`]. One loop serves both policies on a failed point:
//! stop there ([`sweep`]), or record it and restart from the static state
//! ([`sweep_skipping`]).

use crate::response::{steady_response, Response};
use crate::AnalysisError;
use geardyn_flow::{FlowOptions, SteadyOptions};
use geardyn_model::{GearSystem, ModelError, Params, OMEGA_MAX};
use serde::{Deserialize, Serialize};

/// Sweep direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Increasing W.
    Up,
    /// Decreasing W.
    Down,
    /// Up, then down.
    #[default]
    Both,
}

fn field(field: &str, value: f64, rule: &str) -> ModelError {
    ModelError::InvalidField {
        field: field.to_string(),
        value: value.to_string(),
        rule: rule.to_string(),
    }
}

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
    let n = ((to - from) / step + 1e-9).floor() as usize + 1;
    if n > 1_000_000 {
        return Err(field("step", step, "gives more than 10^6 points"));
    }
    Ok((0..n).map(|i| from + i as f64 * step).collect())
}

/// What a carry-sweep sweeps: parameter `param` of `params`, with these solver settings.
#[derive(Debug, Clone, Copy)]
pub struct SweepSpec<'a> {
    /// The fixed parameters.
    pub params: &'a Params,
    /// A parameter name of [`Params::set`].
    pub param: &'a str,
    /// Engine options of every march.
    pub flow: &'a FlowOptions,
    /// Steady-state detection of every march.
    pub steady: &'a SteadyOptions,
}

/// A sweep that stopped on a failed point: the points done, and why.
#[derive(Debug)]
pub struct SweepFailure {
    /// Points computed before the failure.
    pub points: Vec<Response>,
    /// The failure ([`AnalysisError::SweepPoint`]).
    pub error: AnalysisError,
}

/// The steady response at `param = value`, marched from `x` (else the static state).
fn point(s: &SweepSpec<'_>, value: f64, x: Option<&[f64]>) -> Result<Response, AnalysisError> {
    let mut p = s.params.clone();
    p.set(s.param, value)?;
    p.validate()?;
    let sys = GearSystem::new(&p)?;
    let x0 = x.map_or_else(|| sys.static_state(), <[f64]>::to_vec);
    steady_response(&sys, &x0, s.flow, s.steady)
}

/// The one carry loop. `restart`: a failed point is recorded and the next starts from
/// the static state; else the sweep ends at it.
fn carry(
    s: &SweepSpec<'_>,
    values: &[f64],
    x_start: Option<&[f64]>,
    restart: bool,
    progress: &mut dyn FnMut(),
) -> (Vec<Response>, Vec<AnalysisError>) {
    let mut points: Vec<Response> = Vec::with_capacity(values.len());
    let mut failures = Vec::new();
    let mut x: Option<Vec<f64>> = x_start.map(<[f64]>::to_vec);
    for &v in values {
        match point(s, v, x.as_deref()) {
            Ok(r) => {
                x = Some(r.state.clone());
                points.push(r);
            }
            Err(e) => {
                failures.push(AnalysisError::SweepPoint {
                    param: s.param.to_string(),
                    value: v,
                    source: Box::new(e),
                });
                if !restart {
                    break;
                }
                x = None;
            }
        }
        progress();
    }
    (points, failures)
}

/// Sweep over `values` in the given order, continuing each point from the last state
/// (the first from `x_start`, else the static state); `progress` is called after each
/// point.
///
/// # Errors
/// [`SweepFailure`] with the points done so far; an unknown name or an invalid value
/// fails at the first point.
pub fn sweep(
    s: &SweepSpec<'_>,
    values: &[f64],
    x_start: Option<&[f64]>,
    progress: &mut dyn FnMut(),
) -> Result<Vec<Response>, SweepFailure> {
    let (points, mut failures) = carry(s, values, x_start, false, progress);
    match failures.pop() {
        None => Ok(points),
        Some(error) => Err(SweepFailure { points, error }),
    }
}

/// Sweep over `values` from the static state like [`sweep`], but a failed point is
/// recorded and skipped, and the sweep resumes from the static state: the points done
/// and the failures, each an [`AnalysisError::SweepPoint`].
pub fn sweep_skipping(s: &SweepSpec<'_>, values: &[f64]) -> (Vec<Response>, Vec<AnalysisError>) {
    carry(s, values, None, true, &mut || {})
}
