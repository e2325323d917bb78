//! `geardyn simulate`: steady state at one W, its measures, a time history and the
//! boundary crossings.

use super::{require_damping, setup, Solver};
use crate::args::SimulateArgs;
use crate::output::{write_json, InputError, Schema};
use geardyn_flow::measures::sample;
use geardyn_flow::{march_to_steady, Crossing, Engine, Periodicity, PwlSystem, Record};
use geardyn_model::response::{measure_orbit, response_of, Response};
use geardyn_model::{GearSystem, ModelError, Params};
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
    params: &'a Params,
    solver: &'a Solver,
    cells_per_period: usize,
    /// Engine counters over the whole run.
    stats: geardyn_flow::FlowStats,
    steady: Response,
    /// Natural frequencies of the LTI system (mean stiffness, clearances closed).
    natural_frequencies: Vec<f64>,
    history: History,
    crossings: Vec<Crossing>,
}

fn parse_x0(s: &str, n: usize) -> Result<Vec<f64>, InputError> {
    let x: Result<Vec<f64>, _> = s.split(',').map(|v| v.trim().parse::<f64>()).collect();
    let x =
        x.map_err(|_| InputError(format!("--x0 {s:?}: expected {n} comma-separated numbers")))?;
    if x.len() != n {
        return Err(InputError(format!(
            "--x0: expected {n} finite numbers [q; q'], got {}",
            x.len()
        )));
    }
    if let Some(v) = x.iter().find(|v| !v.is_finite()) {
        return Err(InputError(format!(
            "--x0: {v} is not finite: expected {n} finite numbers [q; q']"
        )));
    }
    Ok(x)
}

pub(crate) fn run(a: &SimulateArgs) -> anyhow::Result<()> {
    let (case, solver) = setup(&a.common)?;
    require_damping(&case)?;
    if a.periods == 0 || a.periods > 100_000 || a.samples == 0 || a.samples > 100_000 {
        return Err(
            InputError("--periods and --samples must be between 1 and 100000".into()).into(),
        );
    }
    let sys = GearSystem::new(&case.params)?;
    let omega = case.params.mesh.omega;
    let wrap = |source| ModelError::Flow { omega, source };
    let x0 = match &a.x0 {
        Some(s) => parse_x0(s, sys.n_phys())?,
        None => sys.static_state(),
    };
    let mut engine = Engine::new(&sys, solver.flow.clone()).map_err(wrap)?;
    let start = engine.state(&x0, 0).map_err(wrap)?;
    let end = march_to_steady(&mut engine, start.clone(), &solver.steady).map_err(wrap)?;
    let k = match end.periodicity {
        Periodicity::Periodic { period } => period,
        Periodicity::NotPeriodic => solver.steady.max_subharmonic,
    };
    let orbit = measure_orbit(&mut engine, &end.state, k).map_err(wrap)?;
    let steady = response_of(
        &sys,
        &end.state,
        end.periodicity,
        end.periods,
        end.residual,
        &orbit,
        k,
    );

    let mut from = if a.transient {
        start
    } else {
        end.state.clone()
    };
    let t0 = from.period_index as f64 * sys.period();
    let adv = engine
        .advance(
            &mut from,
            a.periods,
            Record {
                segments: true,
                monodromy: false,
            },
        )
        .map_err(wrap)?;
    let total = a.periods * a.samples;
    let times: Vec<f64> = (0..=total)
        .map(|i| t0 + i as f64 * sys.period() / a.samples as f64)
        .collect();
    let states = sample(&mut engine, &adv.segments, &times).map_err(wrap)?;
    let names: Vec<&str> = if sys.dof() == 3 {
        vec!["y1", "y2", "p"]
    } else {
        vec!["p"]
    };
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
        cells_per_period: engine.n_cells(),
        stats: engine.stats(),
        steady,
        natural_frequencies: sys.natural_frequencies(),
        history: History { t: times, series },
        crossings: adv.crossings,
    };
    write_json(&doc, a.common.out.as_deref())
}
