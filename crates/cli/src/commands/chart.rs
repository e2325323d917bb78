//! `geardyn chart`: regime chart over two parameters. The regime grid (by sweeps up
//! and down along x, one row per y value, rows in parallel) comes from
//! `geardyn_analysis::regime`; the curves of special points from
//! `geardyn_analysis::trace_curves`. JSON, and an SVG drawn from the JSON document
//! (so `geardyn merge --svg` draws the same picture from shards).

use super::{done, progress, require_damping, setup, tick, watched, Solver};
use crate::args::ChartArgs;
use crate::error::{CliError, CliResult};
use crate::output::{DefaultFormat, Emit};
use crate::shard::{units, DocSchema, Shard};
use geardyn_analysis::regime::{
    check_grid_points, regime_rows, GridAxis, RegimeOptions, Row, MAX_BASIN_STARTS, MAX_STARTS,
};
use geardyn_analysis::{trace_curves, CurveOptions};
use geardyn_model::{Model, ModelKind};
use serde::{Deserialize, Serialize};

/// Schema name of the chart output.
pub(crate) const CHART_SCHEMA: &str = "geardyn.chart";

/// Version of the chart output and its shards (2: `options.curve_options.branch`
/// without `flow` and `steady`, which are `solver`; 3: `options.starts` and each cell's
/// `attractors`; 4: curves of period-k orbits, each curve's and side regime's `period`,
/// `options.basin_starts`).
pub(crate) const CHART_VERSION: u32 = 4;

/// Settings of the chart beyond the solver's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ChartOptions {
    /// Relative tolerance for two marches to have reached the same attractor.
    pub same_tol: f64,
    /// Starting states marched at every cell beyond the two sweeps'.
    pub starts: usize,
    /// Side of the grid of basin starts marched at every cell (0: none).
    #[serde(default)]
    pub basin_starts: usize,
    /// Whether the curves are traced (by the whole run, or by shard 1).
    pub curves: bool,
    /// The options of the curve tracing ([`CurveOptions`] without
    /// `branch.flow` and `branch.steady`: those are the run's `solver`).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub curve_options: Option<serde_json::Value>,
}

/// Where a chart run failed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ChartFailure {
    /// `grid` or `curves`.
    pub stage: String,
    /// The grid row (stage `grid`).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub row: Option<usize>,
    /// The reason.
    pub reason: String,
}

/// The chart document (written by `chart`, read back by `merge`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct ChartDoc {
    pub schema: DocSchema,
    pub case: String,
    pub model: ModelKind,
    pub params: Model,
    pub solver: Solver,
    pub options: ChartOptions,
    /// Horizontal axis (the swept parameter).
    pub x: GridAxis,
    /// Vertical axis (one row per value).
    pub y: GridAxis,
    /// This document's part of a sharded run (absent for a whole run).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub shard: Option<Shard>,
    /// `ok`, or `failed` with `failure`.
    pub status: String,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub failure: Option<ChartFailure>,
    /// The grid rows computed, in increasing j: `rows[.].cells[i]` is at `(x_i, y_j)`.
    pub rows: Vec<Row>,
    /// The curves and codimension-two points (`null` with `--no-curves`, or on a shard
    /// other than 1).
    pub curves: Option<serde_json::Value>,
    /// How a physical-unit case was made dimensionless.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub physical: Option<crate::cases::Physical>,
}

/// The curve options as the document holds them: without `branch.flow` and
/// `branch.steady` (the same as the document's `solver`).
fn curve_options_doc(c: &CurveOptions) -> CliResult<serde_json::Value> {
    let mut v = serde_json::to_value(c)?;
    if let Some(b) = v
        .get_mut("branch")
        .and_then(serde_json::Value::as_object_mut)
    {
        b.remove("flow");
        b.remove("steady");
    }
    Ok(v)
}

/// An axis of `--x` / `--y`: name, range and the point count if given.
type AxisSpec = (String, f64, f64, Option<usize>);

/// `NAME:FROM:TO:N` (or `NAME:FROM:TO`, the count then from `--grid`) of `--x` / `--y`,
/// `NAME` a parameter of `--set`.
fn parse_axis(flag: &str, spec: &str, params: &Model) -> CliResult<AxisSpec> {
    let (name, from, to, n) = super::parse_axis_spec(flag, spec, "omega:0.2:2:46")?;
    params
        .get(&name)
        .map_err(|e| CliError::BadInput(format!("{flag}: {e}")))?;
    Ok((name, from, to, n))
}

/// `NX:NY` of `--grid`.
fn parse_grid(spec: &str) -> CliResult<(usize, usize)> {
    super::parse_grid_spec(spec, "46:26")
}

/// The grid counts: from the axes (`NAME:FROM:TO:N`) or `--grid` (not both), else
/// 46 x 26.
fn grid_counts(
    xn: Option<usize>,
    yn: Option<usize>,
    grid: Option<&str>,
) -> CliResult<(usize, usize)> {
    match (xn, yn, grid) {
        (None, None, Some(g)) => parse_grid(g),
        (_, _, Some(_)) => Err(CliError::BadInput(
            "--grid with a point count in --x or --y: give the counts once (NAME:FROM:TO:N, or --grid NX:NY)".into(),
        )),
        (x, y, None) => Ok((x.unwrap_or(46), y.unwrap_or(26))),
    }
}

pub(crate) fn run(a: &ChartArgs) -> CliResult<()> {
    let emit = Emit::of(&a.common, DefaultFormat::Json)?;
    let (case, solver, physical) = setup(&a.common, Some(&a.steady))?;
    crate::render::check_picture(
        a.svg.as_deref(),
        a.png,
        a.common.out.as_deref(),
        &[&a.common.case],
    )?;
    require_damping(&case)?;
    let (xn, x0, x1, nx) = parse_axis("--x", &a.x, &case.params)?;
    let (yn, y0, y1, ny) = parse_axis("--y", &a.y, &case.params)?;
    if xn == yn {
        return Err(CliError::BadInput(format!(
            "--x and --y are both `{xn}`: choose two different parameters"
        )));
    }
    let (nx, ny) = grid_counts(nx, ny, a.grid.as_deref())?;
    let shard = Shard::from_arg(a.shard.as_deref())?;
    emit.json_only_for_shards(shard.is_some())?;
    if a.svg.is_some() && shard.is_some_and(|s| s.n > 1) {
        return Err(CliError::BadInput(
            "--svg with --shard: a shard holds part of the grid; draw the SVG with `geardyn merge --svg`"
                .into(),
        ));
    }
    let x = GridAxis::new(&xn, x0, x1, nx);
    let y = GridAxis::new(&yn, y0, y1, ny);
    check_grid_points(&case.params, &x, &y)
        .map_err(|f| CliError::BadInput(f.message(&x, &y, ["--x", "--y"])))?;
    if a.starts > MAX_STARTS {
        return Err(CliError::BadInput(format!(
            "--starts {}: at most {MAX_STARTS} starting states per cell",
            a.starts
        )));
    }
    if a.basin_starts > MAX_BASIN_STARTS {
        return Err(CliError::BadInput(format!(
            "--basin-starts {}: at most a {MAX_BASIN_STARTS} x {MAX_BASIN_STARTS} grid per cell",
            a.basin_starts
        )));
    }
    let opts = RegimeOptions {
        flow: solver.flow.clone(),
        steady: solver.steady.clone(),
        starts: a.starts,
        basin_starts: a.basin_starts,
        ..RegimeOptions::default()
    };
    let curve_opts = (!a.no_curves).then(|| {
        let mut c = CurveOptions::default();
        c.branch.flow = solver.flow.clone();
        c.branch.steady = solver.steady.clone();
        c.max_period = a.max_period;
        c
    });
    if let Some(c) = &curve_opts {
        c.validate()?;
    }
    let rows = units(shard, ny);
    let bar = progress("chart grid", rows.len() as u64, "grid rows");
    let results = regime_rows(&case.params, &x, &y, &rows, &opts, &|| tick(&bar));
    done(bar);
    let mut doc = ChartDoc {
        schema: DocSchema::new(CHART_SCHEMA, CHART_VERSION),
        case: case.name.clone(),
        model: case.model,
        params: case.params.clone(),
        solver,
        options: ChartOptions {
            same_tol: opts.same_tol,
            starts: opts.starts,
            basin_starts: opts.basin_starts,
            curves: curve_opts.is_some(),
            curve_options: curve_opts.as_ref().map(curve_options_doc).transpose()?,
        },
        x,
        y,
        shard,
        status: "ok".into(),
        failure: None,
        rows: Vec::new(),
        curves: None,
        physical,
    };
    for r in results {
        match r {
            Ok(row) => doc.rows.push(row),
            Err(f) if doc.failure.is_none() => {
                doc.failure = Some(ChartFailure {
                    stage: "grid".into(),
                    row: Some(f.j),
                    reason: format!(
                        "row {} ({} = {}): {} sweep at {} = {}: {}",
                        f.j, doc.y.name, f.y, f.direction, doc.x.name, f.x, f.error
                    ),
                });
            }
            Err(_) => {}
        }
    }
    // the curves are one continuation, not split: shard 1 traces them
    let tracer = shard.is_none_or(|s| s.k == 1);
    if let (Some(c), true, None) = (&curve_opts, tracer, &doc.failure) {
        let (x, y) = (&doc.x, &doc.y);
        let (bar, observer) = watched("chart curves", &x.name);
        let mut c = c.clone();
        c.branch.cont.observer = observer;
        let traced = trace_curves(
            &doc.params,
            (&x.name, x.from, x.to),
            (&y.name, y.from, y.to),
            &c,
        );
        done(bar);
        match traced {
            Ok(set) => doc.curves = Some(serde_json::to_value(&set)?),
            Err(e) if e.is_bad_input() => return Err(e.into()),
            Err(e) => {
                doc.failure = Some(ChartFailure {
                    stage: "curves".into(),
                    row: None,
                    reason: format!("tracing the curves: {e}"),
                });
            }
        }
    }
    if let Some(f) = &doc.failure {
        doc.status = "failed".into();
        let reason = f.reason.clone();
        emit.write(&doc)?;
        return Err(CliError::SolverFailure(format!("chart: {reason}")));
    }
    if let Some(path) = &a.svg {
        crate::render::chart::write_svg(&doc, path, a.png)?;
    }
    emit.write(&doc)
}
