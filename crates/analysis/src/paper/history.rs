//! Steady time histories of a figure (Fig. 5): p over one response period.

use crate::response::{history as sample_history, periods_of};
use crate::{AnalysisError, Solver};
use geardyn_flow::{march_to_steady, Engine, Periodicity};
use geardyn_model::{GearSystem, Params};
use serde::Serialize;

/// Samples per mesh period of the Fig. 5 time histories.
const HISTORY_SAMPLES: usize = 200;

/// A steady time history over one response period (Fig. 5).
#[derive(Debug, Clone, Serialize)]
pub struct HistoryCurve {
    /// Legend text.
    pub label: String,
    /// The curve's eps.
    pub eps: f64,
    /// The mesh frequency.
    pub omega: f64,
    /// `periodic` (with `period`) or `not_periodic`.
    #[serde(flatten)]
    pub periodicity: Periodicity,
    /// Time in mesh periods from the start of the measured orbit.
    pub t_over_period: Vec<f64>,
    /// The mesh coordinate at those times.
    pub p: Vec<f64>,
    /// Why it failed (then the series are empty).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

/// The steady time history of `p` over one response period.
pub(super) fn history(label: String, p: &Params, solver: &Solver) -> HistoryCurve {
    let (eps, omega) = (p.mesh.eps, p.mesh.omega);
    let run = || -> Result<(Periodicity, Vec<f64>, Vec<f64>), AnalysisError> {
        let sys = GearSystem::paper(p)?;
        let wrap = AnalysisError::flow(omega);
        let mut engine = Engine::new(&sys, solver.flow.clone()).map_err(&wrap)?;
        let start = engine.state(&sys.static_state(), 0).map_err(&wrap)?;
        let end = march_to_steady(&mut engine, start, &solver.steady).map_err(&wrap)?;
        let k = periods_of(end.periodicity, &solver.steady);
        let n = k * HISTORY_SAMPLES;
        let rel: Vec<f64> = (0..=n).map(|i| i as f64 / HISTORY_SAMPLES as f64).collect();
        let h = sample_history(&mut engine, &end.state, k, |t0, period| {
            rel.iter().map(|r| t0 + r * period).collect()
        })
        .map_err(&wrap)?;
        let pc = sys.mesh_coord();
        Ok((
            end.periodicity,
            rel,
            h.states.iter().map(|z| z[pc]).collect(),
        ))
    };
    match run() {
        Ok((periodicity, t, pv)) => HistoryCurve {
            label,
            eps,
            omega,
            periodicity,
            t_over_period: t,
            p: pv,
            failure: None,
        },
        Err(e) => HistoryCurve {
            label,
            eps,
            omega,
            periodicity: Periodicity::NotPeriodic,
            t_over_period: Vec::new(),
            p: Vec::new(),
            failure: Some(e.to_string()),
        },
    }
}
