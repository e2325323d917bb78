//! `geardyn branch` and `geardyn jumps`: continuation of periodic orbits.

use super::{done, require_damping, setup, watched, Solver};
use crate::args::{BranchArgs, CommonArgs, ContArgs, JumpsArgs};
use crate::error::{CliError, CliResult};
use crate::output::{DefaultFormat, Emit, Schema};
use geardyn_analysis::{
    branch, branch_from_pd, cascade, jumps, BranchOptions, Cascade, CascadeJump, Jump, JumpKind,
    MAX_CASCADE_DEPTH,
};
use geardyn_cont::Stop;
use geardyn_model::{show, Case, Model};
use serde::Serialize;
use std::fmt::Write as _;

/// The interval and options of a continuation run.
fn cont_setup(
    case: &Case,
    solver: &Solver,
    c: &ContArgs,
    param: &str,
) -> CliResult<(f64, f64, BranchOptions)> {
    let range = case.default_omega_range().filter(|_| param == "omega");
    let from = c.from.or(range.map(|r| r[0])).ok_or_else(|| {
        CliError::BadInput(format!(
            "--from is required for --param {param} (the case has no W range that applies)"
        ))
    })?;
    let to = c.to.or(range.map(|r| r[1])).ok_or_else(|| {
        CliError::BadInput(format!(
            "--to is required for --param {param} (the case has no W range that applies)"
        ))
    })?;
    if !(from.is_finite() && to.is_finite()) || from == to {
        return Err(CliError::BadInput(format!(
            "--from {from} --to {to}: need two different finite values"
        )));
    }
    for (flag, v) in [("--from", from), ("--to", to)] {
        let mut p = case.params.clone();
        p.set(param, v)
            .and_then(|()| p.validate())
            .map_err(|e| CliError::BadInput(format!("{flag} {v}: {e}")))?;
    }
    if c.period == 0 || c.period > 16 {
        return Err(CliError::BadInput(format!(
            "--period {}: must be between 1 and 16",
            c.period
        )));
    }
    let mut opts = BranchOptions {
        flow: solver.flow.clone(),
        steady: solver.steady.clone(),
        period: c.period,
        ..BranchOptions::default()
    };
    if let Some(ds) = c.ds_max {
        opts.cont.ds_max = ds;
        // a largest step below the default first step starts at the largest step
        opts.cont.ds = opts.cont.ds.min(ds);
    }
    if let Some(n) = c.max_steps {
        opts.cont.max_steps = n;
    }
    Ok((from, to, opts))
}

/// Version of the branch and jumps outputs (2: `options` without `flow` and `steady`,
/// which are `solver`).
const CONT_DOC_VERSION: u32 = 2;

/// The continuation options as the documents hold them: [`BranchOptions`] without
/// `flow` and `steady` (the same as the document's `solver`).
fn options_doc(opts: &BranchOptions) -> CliResult<serde_json::Value> {
    let mut v = serde_json::to_value(opts)?;
    if let Some(o) = v.as_object_mut() {
        o.remove("flow");
        o.remove("steady");
    }
    Ok(v)
}

#[derive(Serialize)]
struct BranchDoc<'a, T: Serialize> {
    schema: Schema,
    case: &'a str,
    model: geardyn_model::ModelKind,
    params: &'a Model,
    solver: &'a Solver,
    options: serde_json::Value,
    #[serde(flatten)]
    result: T,
    /// How a physical-unit case was made dimensionless.
    #[serde(skip_serializing_if = "Option::is_none")]
    physical: Option<&'a crate::cases::Physical>,
}

/// Why a branch did not reach `to` (`None` when it did), for the error message.
fn incomplete(br: &geardyn_analysis::Branch, opts: &BranchOptions) -> Option<String> {
    let max_norm = opts.cont.max_norm.unwrap_or(f64::INFINITY);
    let last = br.points.last().map_or(br.from, |p| p.value);
    let name = &br.param;
    match &br.status {
        // a switched branch that merged back or closed ended where it should
        Stop::Completed | Stop::PeriodReduced { .. } | Stop::Closed { .. } => None,
        Stop::Failed { .. } => failed(&br.status),
        Stop::MaxSteps => Some(format!(
            "the step budget (--max-steps {}) ran out at {name} = {last} before {name} = {} \
             ({} points)",
            opts.cont.max_steps,
            br.to,
            br.points.len()
        )),
        Stop::Unbounded { norm, last_param } => {
            // amplitude ~ 1 / (lambda_inf - lambda) near an asymptote: extrapolate the
            // parameter linearly in 1 / |x| from the last two points to 1 / |x| = 0
            let n = br.points.len();
            let inv = |p: &geardyn_analysis::BranchPoint| {
                1.0 / p.state.iter().fold(0.0f64, |m, v| m.max(v.abs()))
            };
            let asymptote = (n >= 2)
                .then(|| {
                    let (a, b) = (&br.points[n - 2], &br.points[n - 1]);
                    let (ia, ib) = (inv(a), inv(b));
                    b.value + (b.value - a.value) * ib / (ia - ib)
                })
                .filter(|v| v.is_finite())
                .map_or(String::new(), |v| {
                    format!(", extrapolated: {name} ≈ {v:.4}")
                });
            Some(format!(
                "the orbit grows without bound: its section state reached {norm:.3e} > \
                 --max-norm {max_norm} at {name} = {last_param}; the branch climbs along an \
                 asymptote in {name} (infinite amplitude{asymptote}) and cannot be continued \
                 to {name} = {}",
                br.to
            ))
        }
    }
}

/// Why a backward leg of a switched branch did not end where it should (merged back,
/// closed, or at the end of the interval): its failure, step budget or bound.
fn leg_incomplete(stop: &Stop) -> Option<String> {
    match stop {
        Stop::Completed | Stop::PeriodReduced { .. } | Stop::Closed { .. } => None,
        Stop::Failed { .. } => failed(stop),
        Stop::MaxSteps => Some("the step budget (--max-steps) ran out".into()),
        Stop::Unbounded { norm, last_param } => Some(format!(
            "the orbit grew beyond --max-norm (largest component {norm} at {last_param})"
        )),
    }
}

fn failed(stop: &Stop) -> Option<String> {
    match stop {
        Stop::Failed { error, last_param } => Some(format!("{error} (last point at {last_param})")),
        _ => None,
    }
}

pub(crate) fn run_branch(a: &BranchArgs) -> CliResult<()> {
    let emit = Emit::of(&a.common, DefaultFormat::TableOnTerminal)?;
    let (case, solver, physical) = setup(&a.common, Some(&a.steady))?;
    require_damping(&case)?;
    case.params
        .get(&a.param)
        .map_err(|e| CliError::BadInput(format!("--param: {e}")))?;
    let (from, to, mut opts) = cont_setup(&case, &solver, &a.cont, &a.param)?;
    let max_norm = a
        .max_norm
        .unwrap_or(20.0 * (1.0 + case.params.clearance_scale()));
    if !(max_norm.is_finite() && max_norm > 0.0) {
        return Err(CliError::BadInput(format!(
            "--max-norm {max_norm}: must be a finite number > 0"
        )));
    }
    opts.cont.max_norm = Some(max_norm);
    if let Some(near) = a.from_pd {
        if !near.is_finite() {
            return Err(CliError::BadInput(format!(
                "--from-pd {near}: must be a finite parameter value"
            )));
        }
        if a.cont.period == 1 {
            // the doubling of the period-1 branch
            opts.period = 2;
        }
        if !opts.period.is_multiple_of(2) {
            return Err(CliError::BadInput(format!(
                "--from-pd with --period {}: the period of a switched branch is even",
                opts.period
            )));
        }
    }
    if a.cascade.is_none() && (a.svg.is_some() || a.png) {
        return Err(CliError::BadInput(
            "--svg/--png draw a cascade: give --cascade N too".into(),
        ));
    }
    if let Some(depth) = a.cascade {
        return run_cascade(a, &case, &solver, physical.as_ref(), from, to, opts, depth);
    }
    let (bar, observer) = watched(
        &format!("branch: continuation in {} from {from} to {to}", a.param),
        &a.param,
    );
    opts.cont.observer = observer;
    let br = match a.from_pd {
        None => branch(&case.params, &a.param, from, to, &opts),
        Some(near) => branch_from_pd(&case.params, &a.param, near, from, to, &opts),
    };
    done(bar);
    let br = br?;
    let fail = incomplete(&br, &opts);
    let doc = BranchDoc {
        schema: Schema {
            name: "geardyn.branch",
            version: CONT_DOC_VERSION,
        },
        case: &case.name,
        model: case.model,
        params: &case.params,
        solver: &solver,
        options: options_doc(&opts)?,
        result: br,
        physical: physical.as_ref(),
    };
    emit.write(&doc)?;
    match fail {
        Some(reason) => Err(CliError::SolverFailure(format!("branch: {reason}"))),
        None => Ok(()),
    }
}

/// The checks of `--cascade N` (with `--period`; `from_pd`: `branch --from-pd` given).
fn check_cascade(depth: usize, period: usize, from_pd: bool) -> CliResult<()> {
    if depth == 0 || depth > MAX_CASCADE_DEPTH {
        return Err(CliError::BadInput(format!(
            "--cascade {depth}: must be between 1 and {MAX_CASCADE_DEPTH} (too deep: \
             periods up to 16 times --period)"
        )));
    }
    if from_pd {
        return Err(CliError::BadInput(
            "--cascade with --from-pd: the cascade switches at every period doubling itself; \
             give one of them"
                .into(),
        ));
    }
    let top = period << (depth - 1);
    if top > 16 {
        return Err(CliError::BadInput(format!(
            "--cascade {depth} with --period {period}: the deepest branches would have period \
             {top} (at most 16)"
        )));
    }
    Ok(())
}

/// The first branch of a cascade that ended early, or whose backward leg did: its index
/// and why.
fn cascade_incomplete(c: &Cascade, opts: &BranchOptions) -> Option<(usize, String)> {
    c.branches.iter().find_map(|b| {
        incomplete(&b.branch, opts)
            .or_else(|| {
                b.backward_status
                    .as_ref()
                    .and_then(leg_incomplete)
                    .map(|r| format!("backward leg: {r}"))
            })
            .map(|r| (b.index, r))
    })
}

/// `geardyn branch --cascade N`: the checks, the cascade, its document and picture.
#[allow(clippy::too_many_arguments)]
fn run_cascade(
    a: &BranchArgs,
    case: &Case,
    solver: &Solver,
    physical: Option<&crate::cases::Physical>,
    from: f64,
    to: f64,
    mut opts: BranchOptions,
    depth: usize,
) -> CliResult<()> {
    check_cascade(depth, opts.period, a.from_pd.is_some())?;
    crate::render::check_picture(a.svg.as_deref(), a.png, a.common.out.as_deref(), &[])?;
    let (bar, observer) = watched(
        &format!(
            "branch --cascade {depth}: continuation in {} from {from} to {to}",
            a.param
        ),
        &a.param,
    );
    opts.cont.observer = observer;
    let found = cascade(&case.params, &a.param, from, to, depth, &opts);
    done(bar);
    let c = found?;
    let fail = cascade_incomplete(&c, &opts);
    if let Some(path) = &a.svg {
        let fig = crate::render::cascade::figure(&c, &case.name);
        crate::render::write(&fig, path, a.png)?;
    }
    let doc = BranchDoc {
        schema: Schema {
            name: "geardyn.cascade",
            version: 1,
        },
        case: &case.name,
        model: case.model,
        params: &case.params,
        solver,
        options: options_doc(&opts)?,
        result: c,
        physical,
    };
    Emit::of(&a.common, DefaultFormat::TableOnTerminal)?.write(&doc)?;
    match fail {
        Some((i, reason)) => Err(CliError::SolverFailure(format!(
            "branch --cascade: branch {i}: {reason}"
        ))),
        None => Ok(()),
    }
}

/// A jump of `geardyn jumps`: of the period-1 branch alone, or with `--cascade N` of a
/// branch of the cascade (with its `branch` and `period`).
#[derive(Serialize)]
#[serde(untagged)]
enum JumpRow {
    Plain(Jump),
    Cascade(CascadeJump),
}

impl JumpRow {
    fn jump(&self) -> &Jump {
        match self {
            JumpRow::Plain(j) => j,
            JumpRow::Cascade(c) => &c.jump,
        }
    }
}

#[derive(Serialize)]
struct EpsJumps {
    /// The eps of the run (absent for a case without one, e.g. a gearbox of two meshes).
    #[serde(skip_serializing_if = "Option::is_none")]
    eps: Option<f64>,
    jumps: Vec<JumpRow>,
    from: f64,
    to: f64,
    /// Status of the first branch (the period-1 branch of `jumps`).
    #[serde(flatten)]
    status: Stop,
    /// Why the run exits 1 after writing the document.
    #[serde(skip)]
    fail: Option<String>,
}

/// The jumps of `case` for each eps (one run without `all_eps`); with a `depth` above 1
/// those of every branch of the cascade to that depth.
fn jumps_for(
    case: &Case,
    solver: &Solver,
    c: &ContArgs,
    all_eps: bool,
    depth: Option<usize>,
) -> CliResult<Vec<EpsJumps>> {
    require_damping(case)?;
    let (from, to, opts) = cont_setup(case, solver, c, "omega")?;
    // `--cascade 1` is the period-1 branch alone: the plain jumps
    let depth = depth.filter(|&d| d > 1);
    // `None`: the case as it is (a case without eps, e.g. a gearbox of two meshes)
    let eps_values: Vec<Option<f64>> = match (&case.figure, all_eps) {
        (Some(f), true) => f.eps_values.iter().copied().map(Some).collect(),
        (None, true) => {
            return Err(CliError::BadInput(
                "--all-eps: the case has no figure.eps_values".into(),
            ))
        }
        _ => vec![None],
    };
    let mut out = Vec::new();
    let n = eps_values.len();
    for (k, eps) in eps_values.into_iter().enumerate() {
        let p = match eps {
            Some(e) => case.params.with("eps", e)?,
            None => case.params.clone(),
        };
        let eps = eps.or_else(|| p.get("eps").ok());
        let of = if n > 1 {
            format!(" (eps value {} of {n})", k + 1)
        } else {
            String::new()
        };
        let at = eps.map_or_else(String::new, |e| format!(" at eps = {}", show(e)));
        let what = match depth {
            Some(d) => format!("jumps --cascade {d}: cascade in omega{at}{of}"),
            None => format!("jumps: branch in omega{at}{of}"),
        };
        let (bar, observer) = watched(&what, "omega");
        let mut opts = opts.clone();
        opts.cont.observer = observer;
        let entry = match depth {
            None => jumps(&p, from, to, &opts).map(|j| EpsJumps {
                eps,
                fail: failed(&j.status).map(|r| format!("jumps: {r}")),
                jumps: j.jumps.into_iter().map(JumpRow::Plain).collect(),
                from: j.from,
                to: j.to,
                status: j.status,
            }),
            Some(d) => cascade(&p, "omega", from, to, d, &opts).map(|c| {
                let fail = cascade_incomplete(&c, &opts)
                    .map(|(i, r)| format!("jumps --cascade{at}: branch {i}: {r}"));
                EpsJumps {
                    eps,
                    fail,
                    // `cascade` always returns its first branch
                    status: c.branches[0].branch.status.clone(),
                    jumps: c.jumps.into_iter().map(JumpRow::Cascade).collect(),
                    from: c.from,
                    to: c.to,
                }
            }),
        };
        done(bar);
        out.push(entry?);
    }
    Ok(out)
}

fn markdown(rows: &[(String, Vec<EpsJumps>)]) -> String {
    let mut s = String::from("| case | eps | jump-up W (up sweep) | p_a before -> after | jump-down W (down sweep) | p_a before -> after |\n|---|---|---|---|---|---|\n");
    for (name, list) in rows {
        for ej in list {
            let cell = |kind: JumpKind| {
                let js: Vec<_> = ej
                    .jumps
                    .iter()
                    .map(JumpRow::jump)
                    .filter(|j| j.kind == kind)
                    .collect();
                if js.is_empty() {
                    return ("none".to_string(), String::new());
                }
                let w = js
                    .iter()
                    .map(|j| format!("{:.10}", j.omega))
                    .collect::<Vec<_>>()
                    .join(", ");
                let p = js
                    .iter()
                    .map(|j| {
                        // a landing attractor without a period: its p_a depends on the
                        // window measured
                        let mark = if j.period_after.is_none() { "*" } else { "" };
                        format!("{:.4} -> {:.4}{mark}", j.p_a_before, j.p_a_after)
                    })
                    .collect::<Vec<_>>()
                    .join(", ");
                (w, p)
            };
            let (uw, up) = cell(JumpKind::UpSweep);
            let (dw, dp) = cell(JumpKind::DownSweep);
            let status = match failed(&ej.status) {
                Some(r) => format!(" (branch failed: {r})"),
                None => String::new(),
            };
            let _ = writeln!(
                s,
                "| {name} | {} | {uw} | {up} | {dw}{status} | {dp} |",
                ej.eps.map_or_else(|| "-".to_string(), |e| e.to_string())
            );
        }
    }
    if s.contains('*') {
        s.push_str(
            "\n\\* lands on an attractor with no period up to `steady.max_subharmonic`: p_a \
             over that many periods after the march\n",
        );
    }
    s
}

pub(crate) fn run_jumps(a: &JumpsArgs) -> CliResult<()> {
    if a.markdown && (a.common.format.is_some() || a.common.compact) {
        return Err(CliError::BadInput(
            "--markdown with --format or --compact: choose one output format".into(),
        ));
    }
    if let Some(depth) = a.cascade {
        check_cascade(depth, a.cont.period, false)?;
        if a.markdown && depth > 1 {
            return Err(CliError::BadInput(format!(
                "--markdown with --cascade {depth}: the Markdown table holds the period-1 \
                 jumps only; --format table or csv lists the jumps of every branch"
            )));
        }
    }
    let emit = Emit::of(&a.common, DefaultFormat::TableOnTerminal)?;
    let (case, solver, physical) = setup(&a.common, Some(&a.steady))?;
    if !a.more.is_empty() && !a.markdown {
        return Err(CliError::BadInput(
            "--and CASE needs --markdown (one table for several cases)".into(),
        ));
    }
    let mut rows = vec![(
        case.name.clone(),
        jumps_for(&case, &solver, &a.cont, a.all_eps, a.cascade)?,
    )];
    for path in &a.more {
        let c = CommonArgs {
            case: path.clone(),
            ..clone_common(&a.common)
        };
        let (case, solver, _) = setup(&c, Some(&a.steady))?;
        rows.push((
            case.name.clone(),
            jumps_for(&case, &solver, &a.cont, a.all_eps, a.cascade)?,
        ));
    }
    if a.markdown {
        let table = markdown(&rows);
        return match &a.common.out {
            Some(p) => crate::output::write_atomic(p, table.as_bytes()),
            None => crate::output::write_stdout(table.as_bytes()),
        };
    }
    let (_, list) = rows.remove(0);
    let fail = list.iter().find_map(|e| e.fail.clone());
    #[derive(Serialize)]
    struct Result {
        jumps: Vec<JumpRow>,
        from: f64,
        to: f64,
        #[serde(skip_serializing_if = "Vec::is_empty")]
        by_eps: Vec<EpsJumps>,
    }
    let (from, to) = (list[0].from, list[0].to);
    let result = if a.all_eps {
        Result {
            jumps: Vec::new(),
            from,
            to,
            by_eps: list,
        }
    } else {
        let mut list = list;
        let only = list.remove(0);
        Result {
            jumps: only.jumps,
            from,
            to,
            by_eps: Vec::new(),
        }
    };
    let doc = BranchDoc {
        schema: Schema {
            name: "geardyn.jumps",
            version: CONT_DOC_VERSION,
        },
        case: &case.name,
        model: case.model,
        params: &case.params,
        solver: &solver,
        options: options_doc(&cont_setup(&case, &solver, &a.cont, "omega")?.2)?,
        result,
        physical: physical.as_ref(),
    };
    emit.write(&doc)?;
    match fail {
        Some(reason) => Err(CliError::SolverFailure(reason)),
        None => Ok(()),
    }
}

fn clone_common(c: &CommonArgs) -> CommonArgs {
    CommonArgs {
        case: c.case.clone(),
        sets: c.sets.clone(),
        out: None,
        order: c.order,
        tol: c.tol,
        cells: c.cells,
        format: c.format,
        compact: c.compact,
    }
}
