//! `geardyn sweep`: frequency sweeps up and down in W.

use super::{progress, require_damping, setup, Solver};
use crate::args::{DirectionArg, SweepArgs};
use crate::output::{write_json, InputError, SolverFailure};
use crate::shard::{units, DocSchema, Shard};
use geardyn_model::response::Response;
use geardyn_model::sweep::{grid, sweep, SweepFailure};
use geardyn_model::Params;
use serde::{Deserialize, Serialize};

/// Schema name of the sweep output.
pub(crate) const SWEEP_SCHEMA: &str = "geardyn.sweep";

#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Failure {
    direction: String,
    reason: String,
}

/// The sweep document (written by `sweep`, read back by `merge`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct SweepDoc {
    pub schema: DocSchema,
    pub case: String,
    pub model: geardyn_model::ModelKind,
    pub params: Params,
    pub solver: Solver,
    /// `ok`, or `failed` with `failure`.
    pub status: String,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub failure: Option<Failure>,
    pub grid: GridDoc,
    /// This document's part of a sharded run (absent for a whole run).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub shard: Option<Shard>,
    pub up: Vec<Response>,
    pub down: Vec<Response>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct GridDoc {
    from: f64,
    to: f64,
    step: f64,
}

pub(crate) fn run(a: &SweepArgs) -> anyhow::Result<()> {
    let (case, solver) = setup(&a.common)?;
    require_damping(&case)?;
    let shard = Shard::from_arg(a.shard.as_deref())?;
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
    // each direction is one continuation chain: the unit of a shard
    let dirs: Vec<(&'static str, bool)> = units(shard, dirs.len())
        .into_iter()
        .map(|u| dirs[u])
        .collect();
    let bar = progress((ws.len() * dirs.len()) as u64);
    let mut doc = SweepDoc {
        schema: DocSchema::new(SWEEP_SCHEMA, 1),
        case: case.name.clone(),
        model: case.model,
        params: case.params.clone(),
        solver,
        status: "ok".into(),
        failure: None,
        grid: GridDoc {
            from,
            to,
            step: a.step,
        },
        shard,
        up: Vec::new(),
        down: Vec::new(),
    };
    for &(name, up) in &dirs {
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
            &doc.solver.flow,
            &doc.solver.steady,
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
            doc.status = "failed".into();
            let reason = e.to_string();
            doc.failure = Some(Failure {
                direction: name.into(),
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
