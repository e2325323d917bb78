//! `geardyn sweep`: frequency sweeps up and down in W.

use super::{progress, require_damping, setup, Solver};
use crate::args::{DirectionArg, SweepArgs};
use crate::output::{write_json, InputError, Schema, SolverFailure};
use geardyn_model::response::Response;
use geardyn_model::sweep::{grid, sweep, SweepFailure};
use geardyn_model::Params;
use serde::Serialize;

#[derive(Serialize)]
struct Failure {
    direction: &'static str,
    reason: String,
}

#[derive(Serialize)]
struct SweepDoc<'a> {
    schema: Schema,
    case: &'a str,
    model: geardyn_model::ModelKind,
    params: &'a Params,
    solver: &'a Solver,
    /// `ok`, or `failed` with `failure`.
    status: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    failure: Option<Failure>,
    grid: GridDoc,
    up: Vec<Response>,
    down: Vec<Response>,
}

#[derive(Serialize)]
struct GridDoc {
    from: f64,
    to: f64,
    step: f64,
}

pub(crate) fn run(a: &SweepArgs) -> anyhow::Result<()> {
    let (case, solver) = setup(&a.common)?;
    require_damping(&case)?;
    let range = case.figure.as_ref().map(|f| f.omega_range);
    let from = a.from.or(range.map(|r| r[0])).ok_or_else(|| {
        InputError("--from is required: the case has no figure.omega_range".into())
    })?;
    let to = a
        .to
        .or(range.map(|r| r[1]))
        .ok_or_else(|| InputError("--to is required: the case has no figure.omega_range".into()))?;
    let ws = grid(from, to, a.step)?;
    let dirs: &[(&'static str, bool)] = match a.direction {
        DirectionArg::Up => &[("up", true)],
        DirectionArg::Down => &[("down", false)],
        DirectionArg::Both => &[("up", true), ("down", false)],
    };
    let bar = progress((ws.len() * dirs.len()) as u64);
    let mut doc = SweepDoc {
        schema: Schema {
            name: "geardyn.sweep",
            version: 1,
        },
        case: &case.name,
        model: case.model,
        params: &case.params,
        solver: &solver,
        status: "ok",
        failure: None,
        grid: GridDoc {
            from,
            to,
            step: a.step,
        },
        up: Vec::new(),
        down: Vec::new(),
    };
    for &(name, up) in dirs {
        let order: Vec<f64> = if up {
            ws.clone()
        } else {
            ws.iter().rev().copied().collect()
        };
        let mut tick = || {
            if let Some(b) = &bar {
                b.inc(1);
            }
        };
        let (points, failed) = match sweep(
            &case.params,
            &order,
            &solver.flow,
            &solver.steady,
            None,
            &mut tick,
        ) {
            Ok(p) => (p, None),
            Err(SweepFailure { points, error }) => (points, Some(error)),
        };
        if up {
            doc.up = points;
        } else {
            doc.down = points;
        }
        if let Some(e) = failed {
            doc.status = "failed";
            let reason = e.to_string();
            doc.failure = Some(Failure {
                direction: name,
                reason: reason.clone(),
            });
            write_json(&doc, a.common.out.as_deref())?;
            return Err(SolverFailure(format!("{name} sweep: {reason}")).into());
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    write_json(&doc, a.common.out.as_deref())
}
