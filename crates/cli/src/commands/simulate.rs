//! `geardyn simulate`: steady state at one W, its measures, a time history and the
//! boundary crossings.

use super::{RunConfig, Solver};
use crate::args::SimulateArgs;
use crate::error::{CliError, CliResult};
use crate::output::{DefaultFormat, Emit, Schema};
use geardyn_analysis::simulation::{simulate, HistorySpec};
use geardyn_analysis::Response;
use geardyn_flow::{Crossing, PwlSystem};
use geardyn_model::{GearSystem, Model};
use serde::Serialize;

#[derive(Serialize)]
struct History {
    t: Vec<f64>,
    /// One series per position coordinate (`p`, or `y1`, `y2`, `p`), then velocities.
    series: std::collections::BTreeMap<String, Vec<f64>>,
}

#[derive(Serialize)]
struct SimulateDoc<'a> {
    schema: Schema,
    case: &'a str,
    model: geardyn_model::ModelKind,
    params: &'a Model,
    solver: &'a Solver,
    cells_per_period: usize,
    /// Engine counters over the whole run.
    stats: geardyn_flow::FlowStats,
    steady: Response,
    /// Natural frequencies of the LTI system (mean stiffness, clearances closed).
    natural_frequencies: Vec<f64>,
    history: History,
    crossings: Vec<Crossing>,
    /// How a physical-unit case was made dimensionless.
    #[serde(skip_serializing_if = "Option::is_none")]
    physical: Option<crate::cases::Physical>,
}

/// Largest |entry| of `--x0` (the bound of every parameter).
const X0_MAX: f64 = 1e6;

/// Most samples of one time history (`--periods` x `--samples`, held in memory).
const MAX_HISTORY: usize = 1_000_000;

fn parse_x0(s: &str, n: usize) -> CliResult<Vec<f64>> {
    let x: Result<Vec<f64>, _> = s.split(',').map(|v| v.trim().parse::<f64>()).collect();
    let x = x.map_err(|_| {
        CliError::BadInput(format!("--x0 {s:?}: expected {n} comma-separated numbers"))
    })?;
    if x.len() != n {
        return Err(CliError::BadInput(format!(
            "--x0: expected {n} finite numbers [q; q'], got {}",
            x.len()
        )));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(CliError::BadInput(format!(
            "--x0: {v} is not finite: expected {n} finite numbers [q; q']"
        )));
    }
    // the parameters' bound: a larger state overflows the crossing search's polynomials
    if let Some(v) = x.iter().find(|v| v.abs() > X0_MAX) {
        return Err(CliError::BadInput(format!(
            "--x0: {} must be at most 1e6 in magnitude (as the parameters)",
            geardyn_model::show(*v)
        )));
    }
    Ok(x)
}

pub(crate) fn run(a: &SimulateArgs) -> CliResult<()> {
    let emit = Emit::of(&a.common, DefaultFormat::TableOnTerminal)?;
    let RunConfig {
        case,
        solver,
        physical,
    } = RunConfig::steady(&a.common, &a.steady)?;
    if a.periods == 0 || a.periods > 100_000 || a.samples == 0 || a.samples > 100_000 {
        return Err(CliError::BadInput(
            "--periods and --samples must be between 1 and 100000".into(),
        ));
    }
    // each at most 1e5: the product fits a usize
    if a.periods * a.samples > MAX_HISTORY {
        return Err(CliError::BadInput(format!(
            "--periods {} x --samples {} = {} samples: at most 10^6 in one history",
            a.periods,
            a.samples,
            a.periods * a.samples
        )));
    }
    let sys = GearSystem::new(&case.params)?;
    let x0 = match &a.x0 {
        Some(s) => parse_x0(s, sys.n_phys())?,
        None => sys.static_state(),
    };
    let spec = HistorySpec {
        periods: a.periods,
        samples: a.samples,
        transient: a.transient,
    };
    let sim = simulate(&sys, &x0, &solver, spec)?;
    let names: Vec<&str> = if sys.dof() == 3 {
        vec!["y1", "y2", "p"]
    } else {
        vec!["p"]
    };
    let states = &sim.history.states;
    let mut series = std::collections::BTreeMap::new();
    let n = sys.dof();
    for (i, name) in names.iter().enumerate() {
        series.insert(name.to_string(), states.iter().map(|z| z[i]).collect());
        series.insert(
            format!("{name}_dot"),
            states.iter().map(|z| z[n + i]).collect(),
        );
    }
    let doc = SimulateDoc {
        schema: Schema {
            name: "geardyn.simulate",
            version: 1,
        },
        case: &case.name,
        model: case.model,
        params: &case.params,
        solver: &solver,
        cells_per_period: sim.cells_per_period,
        stats: sim.stats,
        steady: sim.steady,
        natural_frequencies: sys.natural_frequencies(),
        history: History {
            t: sim.history.times,
            series,
        },
        crossings: sim.history.crossings,
        physical,
    };
    emit.write(&doc)
}
