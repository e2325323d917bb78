//! The runs behind each Python function: validation as in the CLI, then the analysis,
//! returning the CLI's document layout as JSON text (a failed sweep or branch still
//! returns its document, with `status: "failed"`, for the Python layer to raise on).

use crate::cases::resolve;
use crate::errors::Failure;
use crate::{to_json, Opts, Sets};
use geardyn_analysis::simulation::{simulate as run_simulation, HistorySpec};
use geardyn_analysis::sweep::{grid, sweep as run_sweep, SweepFailure, SweepSpec};
use geardyn_analysis::{
    branch as run_branch, cascade as run_cascade, jumps as run_jumps, BranchOptions, Solver,
    MAX_CASCADE_DEPTH,
};
use geardyn_flow::{FlowOptions, SteadyOptions};
use geardyn_model::{Case, GearSystem};
use serde_json::{json, Value};

fn input(msg: String) -> Failure {
    Failure::Input(msg)
}

/// The case with its overrides, checked to have damping (a steady state needs it).
pub(crate) fn steady_case(case: &str, sets: &Sets) -> Result<Case, Failure> {
    let case = resolve(case, sets)?;
    case.params
        .check_damped()
        .map_err(|e| input(e.to_string()))?;
    Ok(case)
}

/// [`steady_case`] with `param` checked to be one of its parameters (a branch's).
fn continued_case(case: &str, sets: &Sets, param: &str) -> Result<Case, Failure> {
    let case = steady_case(case, sets)?;
    case.params
        .get(param)
        .map_err(|e| input(format!("param: {e}")))?;
    Ok(case)
}

/// The solver settings `(tol, steady_tol, max_periods)`, validated as the CLI's
/// `--tol`, `--steady-tol`, `--max-periods`.
pub(crate) fn solver(opts: Opts) -> Result<Solver, Failure> {
    let (tol, steady_tol, max_periods) = opts;
    let flow = FlowOptions {
        tol,
        ..FlowOptions::default()
    };
    flow.validate().map_err(|e| input(e.to_string()))?;
    let steady = SteadyOptions {
        tol: steady_tol,
        max_periods,
        ..SteadyOptions::default()
    };
    steady.validate().map_err(|e| input(e.to_string()))?;
    Ok(Solver { flow, steady })
}

/// The fields every document starts with.
pub(crate) fn head(
    schema: &str,
    case: &Case,
    solver: &Solver,
) -> Result<serde_json::Map<String, Value>, Failure> {
    let v = json!({
        "schema": {"name": schema, "version": 1},
        "case": case.name,
        "model": case.model,
        "params": case.params,
        "solver": solver,
    });
    match v {
        Value::Object(m) => Ok(m),
        _ => Err(Failure::Solver("document head is not an object".into())),
    }
}

/// The head of a `branch` or `jumps` document (the CLI's version 2): the continuation
/// `options` without `flow` and `steady`, which are the head's `solver`.
fn cont_head(
    schema: &str,
    case: &Case,
    solver: &Solver,
    opts: &BranchOptions,
) -> Result<serde_json::Map<String, Value>, Failure> {
    let mut doc = head(schema, case, solver)?;
    doc.insert("schema".into(), json!({"name": schema, "version": 2}));
    let mut options = json!(opts);
    if let Some(o) = options.as_object_mut() {
        o.remove("flow");
        o.remove("steady");
    }
    doc.insert("options".into(), options);
    Ok(doc)
}

pub(crate) fn merge<T: serde::Serialize>(
    mut doc: serde_json::Map<String, Value>,
    rest: &T,
) -> Result<String, Failure> {
    match serde_json::to_value(rest) {
        Ok(Value::Object(m)) => doc.extend(m),
        Ok(_) => return Err(Failure::Solver("result is not an object".into())),
        Err(e) => return Err(Failure::Solver(format!("serialising the result: {e}"))),
    }
    to_json(&doc)
}

pub fn simulate(
    case: &str,
    sets: &Sets,
    opts: Opts,
    periods: usize,
    samples: usize,
    transient: bool,
) -> Result<String, Failure> {
    let case = steady_case(case, sets)?;
    if periods == 0 || periods > 100_000 || samples == 0 || samples > 100_000 {
        return Err(input(
            "periods and samples must be between 1 and 100000".into(),
        ));
    }
    let solver = solver(opts)?;
    let sys = GearSystem::new(&case.params)?;
    let spec = HistorySpec {
        periods,
        samples,
        transient,
    };
    let sim = run_simulation(&sys, &sys.static_state(), &solver, spec)?;
    let names: &[&str] = if sys.dof() == 3 {
        &["y1", "y2", "p"]
    } else {
        &["p"]
    };
    let n = sys.dof();
    let mut series = serde_json::Map::new();
    for (i, name) in names.iter().enumerate() {
        let col = |k: usize| {
            Value::from(
                sim.history
                    .states
                    .iter()
                    .map(|z| z[k])
                    .collect::<Vec<f64>>(),
            )
        };
        series.insert((*name).to_string(), col(i));
        series.insert(format!("{name}_dot"), col(n + i));
    }
    let rest = json!({
        "cells_per_period": sim.cells_per_period,
        "stats": sim.stats,
        "steady": sim.steady,
        "natural_frequencies": sys.natural_frequencies(),
        "history": {"t": sim.history.times, "series": series},
        "crossings": sim.history.crossings,
    });
    merge(head("geardyn.simulate", &case, &solver)?, &rest)
}

/// A bound given, or the case's W range.
fn bound(case: &Case, v: Option<f64>, i: usize, name: &str) -> Result<f64, Failure> {
    v.or(case.default_omega_range().map(|r| r[i]))
        .ok_or_else(|| {
            input(format!(
                "{name} is required: the case has no omega_range (or figure.omega_range)"
            ))
        })
}

pub fn sweep(
    case: &str,
    sets: &Sets,
    opts: Opts,
    from: Option<f64>,
    to: Option<f64>,
    step: f64,
    direction: &str,
) -> Result<String, Failure> {
    let case = steady_case(case, sets)?;
    let dirs: &[(&str, bool)] = match direction {
        "up" => &[("up", true)],
        "down" => &[("down", false)],
        "both" => &[("up", true), ("down", false)],
        other => {
            return Err(input(format!(
                "direction {other:?}: expected \"up\", \"down\" or \"both\""
            )))
        }
    };
    let (from, to) = (bound(&case, from, 0, "from_")?, bound(&case, to, 1, "to")?);
    let ws = grid(from, to, step)?;
    let solver = solver(opts)?;
    let spec = SweepSpec {
        params: &case.params,
        param: "omega",
        flow: &solver.flow,
        steady: &solver.steady,
    };
    let mut out = json!({
        "status": "ok",
        "grid": {"from": from, "to": to, "step": step},
        "up": [],
        "down": [],
    });
    for &(name, up) in dirs {
        let order: Vec<f64> = if up {
            ws.clone()
        } else {
            ws.iter().rev().copied().collect()
        };
        let (points, failed) = match run_sweep(&spec, &order, None, &mut || {}) {
            Ok(p) => (p, None),
            Err(SweepFailure { points, error }) => (points, Some(error)),
        };
        out[name] = json!(points);
        if let Some(e) = failed {
            out["status"] = json!("failed");
            out["failure"] = json!({"direction": name, "reason": e.to_string()});
            break;
        }
    }
    merge(head("geardyn.sweep", &case, &solver)?, &out)
}

/// The interval and options of a continuation run (the CLI's checks).
fn cont_setup(
    case: &Case,
    solver: &Solver,
    from: Option<f64>,
    to: Option<f64>,
    param: &str,
    period: usize,
) -> Result<(f64, f64, BranchOptions), Failure> {
    let range = case.default_omega_range().filter(|_| param == "omega");
    let from = from.or(range.map(|r| r[0])).ok_or_else(|| {
        input(format!(
            "from_ is required for param {param} (the case has no W range that applies)"
        ))
    })?;
    let to = to.or(range.map(|r| r[1])).ok_or_else(|| {
        input(format!(
            "to is required for param {param} (the case has no W range that applies)"
        ))
    })?;
    if !(from.is_finite() && to.is_finite()) || from == to {
        return Err(input(format!(
            "from_ {from} to {to}: need two different finite values"
        )));
    }
    for (flag, v) in [("from_", from), ("to", to)] {
        let mut p = case.params.clone();
        p.set(param, v)
            .and_then(|()| p.validate())
            .map_err(|e| input(format!("{flag} {v}: {e}")))?;
    }
    if period == 0 || period > 16 {
        return Err(input(format!("period {period}: must be between 1 and 16")));
    }
    let opts = BranchOptions {
        flow: solver.flow.clone(),
        steady: solver.steady.clone(),
        period,
        ..BranchOptions::default()
    };
    Ok((from, to, opts))
}

pub fn branch(
    case: &str,
    sets: &Sets,
    opts: Opts,
    from: Option<f64>,
    to: Option<f64>,
    param: &str,
    period: usize,
) -> Result<String, Failure> {
    let case = continued_case(case, sets, param)?;
    let solver = solver(opts)?;
    let (from, to, opts) = cont_setup(&case, &solver, from, to, param, period)?;
    let br = run_branch(&case.params, param, from, to, &opts)?;
    let doc = cont_head("geardyn.branch", &case, &solver, &opts)?;
    merge(doc, &br)
}

/// The period-doubling cascade (the CLI's `branch --cascade DEPTH`): its checks, then
/// the cascade, in the layout of the `geardyn.cascade` document.
// the arguments are the Python function's keyword arguments, one for one
#[allow(clippy::too_many_arguments)]
pub fn cascade(
    case: &str,
    sets: &Sets,
    opts: Opts,
    from: Option<f64>,
    to: Option<f64>,
    param: &str,
    period: usize,
    depth: usize,
) -> Result<String, Failure> {
    let case = continued_case(case, sets, param)?;
    if depth == 0 || depth > MAX_CASCADE_DEPTH {
        return Err(input(format!(
            "depth {depth}: must be between 1 and {MAX_CASCADE_DEPTH}"
        )));
    }
    let solver = solver(opts)?;
    let (from, to, opts) = cont_setup(&case, &solver, from, to, param, period)?;
    let top = period << (depth - 1);
    if top > 16 {
        return Err(input(format!(
            "depth {depth} with period {period}: the deepest branches would have period \
             {top} (at most 16)"
        )));
    }
    let c = run_cascade(&case.params, param, from, to, depth, &opts)?;
    let mut doc = cont_head("geardyn.cascade", &case, &solver, &opts)?;
    doc.insert(
        "schema".into(),
        json!({"name": "geardyn.cascade", "version": 1}),
    );
    merge(doc, &c)
}

pub fn jumps(
    case: &str,
    sets: &Sets,
    opts: Opts,
    from: Option<f64>,
    to: Option<f64>,
) -> Result<String, Failure> {
    let case = steady_case(case, sets)?;
    let solver = solver(opts)?;
    let (from, to, opts) = cont_setup(&case, &solver, from, to, "omega", 1)?;
    let js = run_jumps(&case.params, from, to, &opts)?;
    let doc = cont_head("geardyn.jumps", &case, &solver, &opts)?;
    merge(doc, &js)
}
