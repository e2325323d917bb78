//! Frequency sweeps in W, up and down, each point starting from the previous point's
//! final state (the paper's method).

use crate::params::{Params, OMEGA_MAX};
use crate::response::{steady_response, Response};
use crate::system::GearSystem;
use crate::ModelError;
use geardyn_flow::{FlowOptions, SteadyOptions};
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

/// The W grid `from, from + step, ..., to` (inclusive to rounding).
///
/// # Errors
/// [`ModelError::InvalidField`] for an empty or reversed range, a bad step, a range
/// beyond the allowed mesh frequencies, or more than 10^6 points.
pub fn grid(from: f64, to: f64, step: f64) -> Result<Vec<f64>, ModelError> {
    for (name, v) in [("from", from), ("to", to), ("step", step)] {
        if !v.is_finite() {
            return Err(ModelError::field(name, v, "must be a finite number"));
        }
    }
    if from <= 0.0 {
        return Err(ModelError::field(
            "from",
            from,
            "the mesh frequency must be > 0",
        ));
    }
    if to > OMEGA_MAX {
        return Err(ModelError::field(
            "to",
            to,
            "the mesh frequency must be <= 1e4 (dimensionless)",
        ));
    }
    if to < from {
        return Err(ModelError::field(
            "to",
            to,
            "must be >= from (the direction is chosen by --direction)",
        ));
    }
    if step <= 0.0 {
        return Err(ModelError::field("step", step, "must be > 0"));
    }
    let n = ((to - from) / step + 1e-9).floor() as usize + 1;
    if n > 1_000_000 {
        return Err(ModelError::field(
            "step",
            step,
            "gives more than 10^6 points",
        ));
    }
    Ok((0..n).map(|i| from + i as f64 * step).collect())
}

/// A sweep that stopped on a solver failure: the points done, and why.
#[derive(Debug, Clone)]
pub struct SweepFailure {
    /// Points computed before the failure.
    pub points: Vec<Response>,
    /// The failure.
    pub error: ModelError,
}

/// Sweep `params` over `omegas` in the given order, continuing each point from the last
/// state; `progress` is called after each point.
///
/// # Errors
/// [`SweepFailure`] with the points done so far.
pub fn sweep(
    params: &Params,
    omegas: &[f64],
    flow: &FlowOptions,
    steady: &SteadyOptions,
    x_start: Option<&[f64]>,
    progress: &mut dyn FnMut(),
) -> Result<Vec<Response>, SweepFailure> {
    let mut points: Vec<Response> = Vec::with_capacity(omegas.len());
    let mut x: Option<Vec<f64>> = x_start.map(<[f64]>::to_vec);
    for &w in omegas {
        let mut p = params.clone();
        p.mesh.omega = w;
        let res = GearSystem::new(&p).and_then(|sys| {
            let x0 = x.clone().unwrap_or_else(|| sys.static_state());
            steady_response(&sys, &x0, flow, steady)
        });
        match res {
            Ok(r) => {
                x = Some(r.state.clone());
                points.push(r);
            }
            Err(error) => return Err(SweepFailure { points, error }),
        }
        progress();
    }
    Ok(points)
}
