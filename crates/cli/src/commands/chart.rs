//! `geardyn chart`: regime chart over two parameters. The regime grid (by sweeps up
//! and down along x, one row per y value, rows in parallel) comes from
//! `geardyn_analysis::regime`; the curves of special points from
//! `geardyn_analysis::trace_curves`. JSON, and an SVG drawn from the JSON document
//! (so `geardyn merge --svg` draws the same picture from shards).

use super::{progress, require_damping, setup, Solver};
use crate::args::ChartArgs;
use crate::error::{CliError, CliResult};
use crate::output::write_json;
use crate::shard::{units, DocSchema, Shard};
use geardyn_analysis::regime::{
    regime_rows, CellPeriodicity, GridAxis, RegimeOptions, Row, MAX_GRID_POINTS,
};
use geardyn_analysis::{trace_curves, CurveOptions};
use geardyn_model::{Contact, ModelKind, Params};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Schema name of the chart output.
pub(crate) const CHART_SCHEMA: &str = "geardyn.chart";

/// Settings of the chart beyond the solver's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ChartOptions {
    /// Relative tolerance for up and down sweeps to have reached the same attractor.
    pub same_tol: f64,
    /// Whether the curves are traced (by the whole run, or by shard 1).
    pub curves: bool,
    /// The options of the curve tracing (with the run's solver settings).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub curve_options: Option<CurveOptions>,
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
    pub params: Params,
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
}

/// `NAME:FROM:TO` of `--x` / `--y`.
fn parse_axis(flag: &str, spec: &str, params: &Params) -> CliResult<(String, f64, f64)> {
    let bad = |why: String| CliError::BadInput(format!("{flag} {spec:?}: {why}"));
    let parts: Vec<&str> = spec.split(':').collect();
    if parts.len() != 3 {
        return Err(bad("expected NAME:FROM:TO, e.g. omega:0.2:2".into()));
    }
    let name = parts[0].trim().to_string();
    params
        .get(&name)
        .map_err(|e| CliError::BadInput(format!("{flag}: {e}")))?;
    let num = |s: &str| -> CliResult<f64> {
        s.trim()
            .parse::<f64>()
            .map_err(|_| bad(format!("{:?} is not a number", s.trim())))
    };
    let (from, to) = (num(parts[1])?, num(parts[2])?);
    if !(from.is_finite() && to.is_finite()) {
        return Err(bad("FROM and TO must be finite".into()));
    }
    if from >= to {
        return Err(bad(format!("FROM = {from} must be < TO = {to}")));
    }
    Ok((name, from, to))
}

/// `NX:NY` of `--grid`.
fn parse_grid(spec: &str) -> CliResult<(usize, usize)> {
    let bad = |why: &str| CliError::BadInput(format!("--grid {spec:?}: {why}"));
    let (a, b) = spec
        .split_once(':')
        .ok_or_else(|| bad("expected NX:NY, e.g. 46:26"))?;
    let n = |s: &str, which: &str| -> CliResult<usize> {
        let v: usize = s
            .trim()
            .parse()
            .map_err(|_| bad(&format!("{which} must be a whole number")))?;
        if !(2..=MAX_GRID_POINTS).contains(&v) {
            return Err(bad(&format!(
                "{which} = {v} must be between 2 and {MAX_GRID_POINTS}"
            )));
        }
        Ok(v)
    };
    Ok((n(a, "NX")?, n(b, "NY")?))
}

/// Every grid value through [`Params::with`], and positive damping (a chart needs steady
/// states): each axis's values with the other axis at its first value, then every point.
fn check_points(params: &Params, x: &GridAxis, y: &GridAxis) -> CliResult<()> {
    let point = |sets: [(&str, f64); 2]| -> Result<(), String> {
        let p = params
            .with(sets[0].0, sets[0].1)
            .and_then(|p| p.with(sets[1].0, sets[1].1))
            .map_err(|e| e.to_string())?;
        if p.mesh.zeta <= 0.0 {
            return Err(format!(
                "invalid parameter `zeta` = {}: must be > 0 for a steady state (an undamped system never settles)",
                p.mesh.zeta
            ));
        }
        Ok(())
    };
    for (flag, ax, other) in [("--x", x, y), ("--y", y, x)] {
        for v in ax.values() {
            point([(&other.name, other.from), (&ax.name, v)]).map_err(|e| {
                CliError::BadInput(format!(
                    "{flag} {}:{}:{}: at {} = {v}: {e}",
                    ax.name, ax.from, ax.to, ax.name
                ))
            })?;
        }
    }
    for xv in x.values() {
        for yv in y.values() {
            point([(&x.name, xv), (&y.name, yv)]).map_err(|e| {
                CliError::BadInput(format!(
                    "--x/--y: grid point {} = {xv}, {} = {yv}: {e}",
                    x.name, y.name
                ))
            })?;
        }
    }
    Ok(())
}

pub(crate) fn run(a: &ChartArgs) -> CliResult<()> {
    let (case, solver) = setup(&a.common)?;
    if let Some(svg) = &a.svg {
        crate::output::check_svg(svg, a.common.out.as_deref(), &[&a.common.case])?;
    }
    require_damping(&case)?;
    let (xn, x0, x1) = parse_axis("--x", &a.x, &case.params)?;
    let (yn, y0, y1) = parse_axis("--y", &a.y, &case.params)?;
    if xn == yn {
        return Err(CliError::BadInput(format!(
            "--x and --y are both `{xn}`: choose two different parameters"
        )));
    }
    let (nx, ny) = parse_grid(&a.grid)?;
    let shard = Shard::from_arg(a.shard.as_deref())?;
    if a.svg.is_some() && shard.is_some_and(|s| s.n > 1) {
        return Err(CliError::BadInput(
            "--svg with --shard: a shard holds part of the grid; draw the SVG with `geardyn merge --svg`"
                .into(),
        ));
    }
    let x = GridAxis::new(&xn, x0, x1, nx);
    let y = GridAxis::new(&yn, y0, y1, ny);
    check_points(&case.params, &x, &y)?;
    let opts = RegimeOptions {
        flow: solver.flow.clone(),
        steady: solver.steady.clone(),
        ..RegimeOptions::default()
    };
    let curve_opts = (!a.no_curves).then(|| {
        let mut c = CurveOptions::default();
        c.branch.flow = solver.flow.clone();
        c.branch.steady = solver.steady.clone();
        c
    });
    if let Some(c) = &curve_opts {
        c.validate()?;
    }
    let rows = units(shard, ny);
    let bar = progress(rows.len() as u64);
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let results = regime_rows(&case.params, &x, &y, &rows, &opts, &tick);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut doc = ChartDoc {
        schema: DocSchema::new(CHART_SCHEMA, 1),
        case: case.name.clone(),
        model: case.model,
        params: case.params.clone(),
        solver,
        options: ChartOptions {
            same_tol: opts.same_tol,
            curves: curve_opts.is_some(),
            curve_options: curve_opts.clone(),
        },
        x,
        y,
        shard,
        status: "ok".into(),
        failure: None,
        rows: Vec::new(),
        curves: None,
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
        match trace_curves(
            &doc.params,
            (&x.name, x.from, x.to),
            (&y.name, y.from, y.to),
            c,
        ) {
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
        write_json(&doc, a.common.out.as_deref())?;
        return Err(CliError::SolverFailure(format!("chart: {reason}")));
    }
    if let Some(path) = &a.svg {
        write_svg(&doc, path)?;
    }
    write_json(&doc, a.common.out.as_deref())
}

/// Write the SVG of a chart document.
pub(crate) fn write_svg(doc: &ChartDoc, path: &Path) -> CliResult<()> {
    crate::output::write_picture(path, &chart_svg(doc)?)
}

/// Axis label of a parameter name.
fn label(name: &str) -> String {
    match name {
        "omega" | "w" => "Omega_h (dimensionless mesh frequency)".into(),
        "eps" => "eps_1 (mesh stiffness variation)".into(),
        "fm" => "F_m (mean load)".into(),
        "fah" => "F_ah1 (alternating load)".into(),
        "zeta" => "zeta (mesh damping ratio)".into(),
        "b" => "b (half backlash)".into(),
        other => other.to_string(),
    }
}

use plotters::prelude::*;

/// Fill colour of a cell: by contact, darker where multi-valued.
fn fill(contact: Contact, multi: bool) -> RGBColor {
    let base = match contact {
        Contact::NoImpact => RGBColor(198, 219, 239),
        Contact::SingleSided => RGBColor(253, 208, 162),
        Contact::NoContact => RGBColor(218, 218, 235),
        Contact::DoubleSided => RGBColor(252, 146, 114),
    };
    if multi {
        let d = |c: u8| (f64::from(c) * 0.62) as u8;
        RGBColor(d(base.0), d(base.1), d(base.2))
    } else {
        base
    }
}

/// Legend order of the contact patterns.
fn rank(c: Contact) -> u8 {
    match c {
        Contact::NoImpact => 0,
        Contact::SingleSided => 1,
        Contact::NoContact => 2,
        Contact::DoubleSided => 3,
    }
}

fn contact_name(c: Contact) -> &'static str {
    match c {
        Contact::NoImpact => "no impact",
        Contact::SingleSided => "single-sided impact",
        Contact::NoContact => "no contact",
        Contact::DoubleSided => "double-sided impact",
    }
}

/// The curves of the document: (kind, polyline) and (kind, x, y) of the codim-2 points.
type Polylines = Vec<(String, Vec<(f64, f64)>)>;
type Marks = Vec<(String, f64, f64)>;

fn curves_of(doc: &ChartDoc) -> (Polylines, Marks) {
    let Some(c) = &doc.curves else {
        return (Vec::new(), Vec::new());
    };
    let s = |v: &serde_json::Value| v.as_str().unwrap_or("?").to_string();
    let lines = c["curves"]
        .as_array()
        .map(|cs| {
            cs.iter()
                .map(|cv| {
                    let pts = cv["points"]
                        .as_array()
                        .map(|ps| {
                            ps.iter()
                                .filter_map(|p| Some((p[0].as_f64()?, p[1].as_f64()?)))
                                .collect()
                        })
                        .unwrap_or_default();
                    (s(&cv["kind"]), pts)
                })
                .collect()
        })
        .unwrap_or_default();
    let marks = c["codim2"]
        .as_array()
        .map(|ps| {
            ps.iter()
                .filter_map(|p| Some((s(&p["kind"]), p["x"].as_f64()?, p["y"].as_f64()?)))
                .collect()
        })
        .unwrap_or_default();
    (lines, marks)
}

fn curve_colour(kind: &str) -> (RGBColor, bool) {
    match kind {
        "fold" => (RGBColor(0, 0, 0), false),
        "period_doubling" => (RGBColor(31, 119, 180), false),
        "neimark_sacker" => (RGBColor(44, 160, 44), false),
        "grazing" => (RGBColor(148, 103, 189), true),
        _ => (RGBColor(120, 120, 120), true),
    }
}

/// Render the chart: shaded cells, curves, codim-2 points, a legend on the right.
///
/// # Errors
/// A drawing failure of the backend.
pub(crate) fn chart_svg(doc: &ChartDoc) -> CliResult<String> {
    let draw = |e: &dyn std::fmt::Display| crate::error::CliError::Draw(e.to_string());
    let (width, height, legend_w) = (1000u32, 640u32, 250u32);
    let (x, y) = (&doc.x, &doc.y);
    let (dx, dy) = (
        (x.to - x.from) / (x.n - 1) as f64,
        (y.to - y.from) / (y.n - 1) as f64,
    );
    let (lines, marks) = curves_of(doc);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let (plot, side) = root.split_horizontally(width - legend_w);
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                format!("{}: regime chart ({} x {} grid)", doc.case, x.n, y.n),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x.from..x.to, y.from..y.to)
            .map_err(|e| draw(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(label(&x.name))
            .y_desc(label(&y.name))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(|e| draw(&e))?;
        let roomy = x.n <= 60 && y.n <= 40;
        let mut classes: Vec<(Contact, bool)> = Vec::new();
        let (mut period_k, mut chaotic) = (false, false);
        for row in &doc.rows {
            for c in &row.cells {
                let multi = c.multi_valued == Some(true);
                if !classes.contains(&(c.contact, multi)) {
                    classes.push((c.contact, multi));
                }
                // each cell is centred on its grid point, cut at the rectangle's edges
                let rect = Rectangle::new(
                    [
                        ((c.x - 0.5 * dx).max(x.from), (row.y - 0.5 * dy).max(y.from)),
                        ((c.x + 0.5 * dx).min(x.to), (row.y + 0.5 * dy).min(y.to)),
                    ],
                    fill(c.contact, multi).filled(),
                );
                chart.draw_series([rect]).map_err(|e| draw(&e))?;
                match c.periodicity {
                    // the period as a number where a cell has room for it, else a ring
                    CellPeriodicity::PeriodK { k } if roomy => {
                        period_k = true;
                        chart
                            .draw_series([Text::new(
                                k.to_string(),
                                (c.x - 0.2 * dx, row.y + 0.3 * dy),
                                ("sans-serif", 11).into_font(),
                            )])
                            .map_err(|e| draw(&e))?;
                    }
                    CellPeriodicity::PeriodK { .. } => {
                        period_k = true;
                        chart
                            .draw_series([Circle::new((c.x, row.y), 2, BLACK.stroke_width(1))])
                            .map_err(|e| draw(&e))?;
                    }
                    CellPeriodicity::NotPeriodic => {
                        chaotic = true;
                        chart
                            .draw_series([Circle::new((c.x, row.y), 2, BLACK.filled())])
                            .map_err(|e| draw(&e))?;
                    }
                    CellPeriodicity::Period1Stable => {}
                }
            }
        }
        let mut kinds: Vec<String> = Vec::new();
        for (kind, pts) in &lines {
            let (c, dashed) = curve_colour(kind);
            if !kinds.contains(kind) {
                kinds.push(kind.clone());
            }
            let pts: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .collect();
            if dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))
                    .map_err(|e| draw(&e))?;
            } else {
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(|e| draw(&e))?;
            }
        }
        let red = RGBColor(200, 0, 0);
        for (kind, mx, my) in &marks {
            chart
                .draw_series([Cross::new((*mx, *my), 6, red.stroke_width(2))])
                .map_err(|e| draw(&e))?;
            chart
                .draw_series([Text::new(
                    kind.clone(),
                    (*mx, *my),
                    ("sans-serif", 12).into_font().color(&red),
                )])
                .map_err(|e| draw(&e))?;
        }
        // the legend, drawn by hand in the side panel
        let font = ("sans-serif", 13).into_font();
        let mut yy = 60i32;
        let mut entry = |e: &dyn Fn(i32) -> CliResult<()>, text: String| {
            e(yy)?;
            side.draw(&Text::new(text, (40, yy - 6), font.clone()))
                .map_err(|e| draw(&e))?;
            yy += 24;
            Ok::<(), CliError>(())
        };
        classes.sort_by_key(|&(c, m)| (rank(c), m));
        for &(c, m) in &classes {
            let text = format!(
                "{}{}",
                contact_name(c),
                if m { ", multi-valued" } else { "" }
            );
            entry(
                &|yy| {
                    side.draw(&Rectangle::new(
                        [(10, yy - 8), (30, yy + 6)],
                        fill(c, m).filled(),
                    ))
                    .map_err(|e| draw(&e))
                },
                text,
            )?;
        }
        if period_k && roomy {
            entry(
                &|yy| {
                    side.draw(&Text::new("k", (16, yy - 7), font.clone()))
                        .map_err(|e| draw(&e))
                },
                "period k (k > 1)".into(),
            )?;
        } else if period_k {
            entry(
                &|yy| {
                    side.draw(&Circle::new((20, yy), 3, BLACK.stroke_width(1)))
                        .map_err(|e| draw(&e))
                },
                "period k > 1".into(),
            )?;
        }
        if chaotic {
            entry(
                &|yy| {
                    side.draw(&Circle::new((20, yy), 3, BLACK.filled()))
                        .map_err(|e| draw(&e))
                },
                "not periodic".into(),
            )?;
        }
        for kind in &kinds {
            let (c, _) = curve_colour(kind);
            entry(
                &|yy| {
                    side.draw(&PathElement::new(
                        vec![(8, yy), (32, yy)],
                        c.stroke_width(2),
                    ))
                    .map_err(|e| draw(&e))
                },
                format!("{} curve", kind.replace('_', " ")),
            )?;
        }
        if !marks.is_empty() {
            entry(
                &|yy| {
                    side.draw(&Cross::new((20, yy), 6, red.stroke_width(2)))
                        .map_err(|e| draw(&e))
                },
                "codimension-two point".into(),
            )?;
        }
        root.present().map_err(|e| draw(&e))?;
    }
    Ok(out)
}
