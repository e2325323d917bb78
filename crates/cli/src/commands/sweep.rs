//! `geardyn sweep`: frequency sweeps up and down in W.

use super::{done, progress, tick, RunConfig, Solver};
use crate::args::{DirectionArg, SweepArgs};
use crate::error::{CliError, CliResult};
use crate::output::{DefaultFormat, Emit};
use crate::shard::{units, DocSchema, Shard};
use geardyn_analysis::sweep::{sweeps, SweepFailure, SweepSpec};
use geardyn_analysis::Response;
use geardyn_model::Model;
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
    pub params: Model,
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
    /// How a physical-unit case was made dimensionless.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub physical: Option<crate::cases::Physical>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct GridDoc {
    from: f64,
    to: f64,
    step: f64,
}

pub(crate) fn run(a: &SweepArgs) -> CliResult<()> {
    let emit = Emit::of(&a.common, DefaultFormat::Json)?;
    let cfg = RunConfig::steady(&a.common, &a.steady)?;
    let shard = Shard::from_arg(a.shard.as_deref())?;
    emit.json_only_for_shards(shard.is_some())?;
    let axis = cfg.omega_axis(a.from, a.to, a.step)?;
    let ws = &axis.values;
    let RunConfig {
        case,
        solver,
        physical,
    } = cfg;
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
    let bar = progress("sweep", (ws.len() * dirs.len()) as u64, "W points");
    let mut doc = SweepDoc {
        schema: DocSchema::new(SWEEP_SCHEMA, 1),
        case: case.name.clone(),
        model: case.model,
        params: case.params.clone(),
        solver,
        status: "ok".into(),
        failure: None,
        grid: GridDoc {
            from: axis.from,
            to: axis.to,
            step: axis.step,
        },
        shard,
        up: Vec::new(),
        down: Vec::new(),
        physical,
    };
    // the directions are independent chains: swept in parallel, kept in order
    let orders: Vec<Vec<f64>> = dirs
        .iter()
        .map(|&(_, up)| {
            if up {
                ws.clone()
            } else {
                ws.iter().rev().copied().collect()
            }
        })
        .collect();
    let spec = SweepSpec {
        params: &case.params,
        param: "omega",
        flow: &doc.solver.flow,
        steady: &doc.solver.steady,
    };
    let results = sweeps(&spec, &orders, &|| tick(&bar));
    let mut first_failure = None;
    for (&(name, up), result) in dirs.iter().zip(results) {
        let (points, failed) = match result {
            Ok(p) => (p, None),
            Err(SweepFailure { points, error }) => (points, Some(error)),
        };
        if up {
            doc.up = points;
        } else {
            doc.down = points;
        }
        if let Some(e) = failed {
            first_failure.get_or_insert((name, e.to_string()));
        }
    }
    if let Some((name, reason)) = first_failure {
        done(bar);
        doc.status = "failed".into();
        doc.failure = Some(Failure {
            direction: name.into(),
            reason: reason.clone(),
        });
        emit.write(&doc)?;
        return Err(CliError::SolverFailure(format!("{name} sweep: {reason}")));
    }
    done(bar);
    emit.write(&doc)
}
