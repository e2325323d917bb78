//! The sweeps of a figure: the carry-sweep that records a failed point and restarts
//! from the static state, and for a linear system (no clearance) the points of its
//! instability tongues listed as unbounded and every other point started on its
//! periodic orbit.

use crate::response::{settled_on, Response};
use crate::sweep::{sweep_skipping, SweepSpec};
use crate::{AnalysisError, Solver};
use geardyn_flow::{Engine, PwlSystem, Record};
use geardyn_model::{GearSystem, Model, Params};
use serde::Serialize;

/// A W where the linear time-varying system (no clearance) is parametrically unstable:
/// the response grows without bound, so there is no steady state to measure.
#[derive(Debug, Serialize, Clone, Copy)]
pub struct Unbounded {
    /// The mesh frequency.
    pub omega: f64,
    /// Spectral radius of the one-period monodromy of the homogeneous system (> 1).
    pub spectral_radius: f64,
}

/// One sweep of a figure.
pub(super) struct SweepOut {
    pub points: Vec<Response>,
    pub failures: Vec<String>,
    pub unbounded: Vec<Unbounded>,
}

/// A sweep over `ws` in the given direction; a point where the solver fails is recorded
/// and skipped, and the sweep resumes from the static state. For a linear system the
/// points inside an instability tongue (Floquet spectral radius > 1) are not marched
/// (the motion would grow until it overflows) but listed as unbounded.
pub(super) fn figure_sweep(p: &Params, ws: &[f64], up: bool, solver: &Solver) -> SweepOut {
    let order: Vec<f64> = if up {
        ws.to_vec()
    } else {
        ws.iter().rev().copied().collect()
    };
    let mut points = Vec::with_capacity(order.len());
    let mut failures = Vec::new();
    let mut unbounded = Vec::new();
    let mut runs: Vec<Vec<f64>> = vec![Vec::new()];
    for &w in &order {
        if super::is_linear(p) {
            let mut q = p.clone();
            q.mesh.omega = w;
            // a failed monodromy leaves the point to the sweep, which reports its own error
            if let Ok(m) = crate::floquet_map::monodromy(&q.clone().into(), None, solver.flow.tol) {
                if m.spectral_radius > 1.0 {
                    unbounded.push(Unbounded {
                        omega: w,
                        spectral_radius: m.spectral_radius,
                    });
                    runs.push(Vec::new());
                    continue;
                }
            }
        }
        if let Some(run) = runs.last_mut() {
            run.push(w);
        }
    }
    if super::is_linear(p) {
        // a linear system has one periodic orbit, the attractor when the spectral radius
        // is < 1: start each point on it and let the march confirm it
        for &w in runs.iter().flatten() {
            let mut q = p.clone();
            q.mesh.omega = w;
            match linear_response(&q, solver) {
                Ok(r) => points.push(r),
                Err(error) => failures.push(error.to_string()),
            }
        }
        return SweepOut {
            points,
            failures,
            unbounded,
        };
    }
    let model = Model::from(p);
    let spec = SweepSpec {
        params: &model,
        param: "omega",
        flow: &solver.flow,
        steady: &solver.steady,
    };
    for run in &runs {
        let (done, failed) = sweep_skipping(&spec, run);
        points.extend(done);
        failures.extend(failed.iter().map(ToString::to_string));
    }
    SweepOut {
        points,
        failures,
        unbounded,
    }
}

/// The steady response of the linear system `p`, marched from its periodic orbit: the
/// fixed point `x = (I - Phi_xx)^-1 Phi_xa aux(0)` of the engine's one-period augmented
/// map `z(T) = Phi z(0)`, `z = [x; aux]` (from the static state if that solve fails).
/// The march still has to find the section samples repeating.
fn linear_response(p: &Params, solver: &Solver) -> Result<Response, AnalysisError> {
    let wrap = AnalysisError::flow(p.mesh.omega);
    let sys = GearSystem::paper(p)?;
    let mut engine = Engine::new(&sys, solver.flow.clone()).map_err(&wrap)?;
    let st0 = engine.state(&sys.static_state(), 0).map_err(&wrap)?;
    let mut st = st0.clone();
    let rec = Record {
        segments: false,
        monodromy: true,
    };
    let phi = engine.advance(&mut st, 1, rec).map_err(&wrap)?.monodromy;
    let n = sys.n_phys();
    let fixed = phi.and_then(|phi| {
        let dim = phi.nrows();
        let a = nalgebra::DMatrix::<f64>::identity(n, n) - phi.view((0, 0), (n, n));
        let rhs = phi.view((0, n), (n, dim - n)) * st0.z.rows(n, dim - n);
        a.lu()
            .solve(&rhs)
            .filter(|x| x.iter().all(|v| v.is_finite()))
    });
    let start = match fixed {
        Some(x) => engine.state(x.as_slice(), 0).map_err(&wrap)?,
        None => st0,
    };
    Ok(settled_on(&mut engine, start, &solver.steady)
        .map_err(&wrap)?
        .0)
}
