//! One simulation: the steady state from a start, its measures, and a sampled time
//! history (of the steady state or of the transient), all on one engine.

use crate::response::{history, steady_on, History, Response};
use crate::{AnalysisError, Solver};
use geardyn_flow::{Engine, FlowStats};
use geardyn_model::GearSystem;

/// What to sample after the steady state is found.
#[derive(Debug, Clone, Copy)]
pub struct HistorySpec {
    /// Mesh periods of history.
    pub periods: usize,
    /// Samples per mesh period.
    pub samples: usize,
    /// Sample from the start (the transient), not from the steady state.
    pub transient: bool,
}

/// The result of [`simulate`].
pub struct Simulation {
    /// The measured steady state.
    pub steady: Response,
    /// Cells per period the engine chose.
    pub cells_per_period: usize,
    /// Engine counters over the whole run.
    pub stats: FlowStats,
    /// The sampled history and its boundary crossings.
    pub history: History,
}

/// March `sys` from `x0` to its steady state, measure it, then sample `spec.periods`
/// periods at `spec.samples` per period.
///
/// # Errors
/// [`AnalysisError::FlowAt`] for any engine failure.
pub fn simulate(
    sys: &GearSystem,
    x0: &[f64],
    solver: &Solver,
    spec: HistorySpec,
) -> Result<Simulation, AnalysisError> {
    let wrap = AnalysisError::flow(sys.omega());
    let mut engine = Engine::new(sys, solver.flow.clone()).map_err(&wrap)?;
    let start = engine.state(x0, 0).map_err(&wrap)?;
    let (steady, end) = steady_on(&mut engine, start.clone(), &solver.steady).map_err(&wrap)?;
    let from = if spec.transient { &start } else { &end };
    let total = spec.periods * spec.samples;
    let history = history(&mut engine, from, spec.periods, |t0, period| {
        (0..=total)
            .map(|i| t0 + i as f64 * period / spec.samples as f64)
            .collect()
    })
    .map_err(&wrap)?;
    Ok(Simulation {
        steady,
        cells_per_period: engine.n_cells(),
        stats: engine.stats(),
        history,
    })
}
