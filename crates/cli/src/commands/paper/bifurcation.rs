//! `paper FIG --bifurcation FROM:TO:STEP`: the diagrams' output document and picture.

use super::write_figure;
use crate::commands::Solver;
use crate::error::{CliError, CliResult};
use crate::output::Schema;
use crate::render;
use geardyn_analysis::paper::bifurcation::{bifurcation_with, Diagram, BIF_SAMPLES};
use geardyn_flow::lyapunov::LyapunovOptions;
use geardyn_model::{Case, Model};
use serde::Serialize;
use std::path::Path;

#[derive(Serialize)]
struct BifurcationDoc<'a> {
    schema: Schema,
    figure: u32,
    case: &'a str,
    title: &'a str,
    params: &'a Model,
    solver: &'a Solver,
    lyapunov: &'a LyapunovOptions,
    samples_per_point: usize,
    omega: &'a [f64],
    diagrams: &'a [Diagram],
}

/// Parse `FROM:TO:STEP`.
fn parse_range(spec: &str) -> CliResult<(f64, f64, f64)> {
    let bad = || {
        CliError::BadInput(format!(
            "--bifurcation {spec:?}: expected FROM:TO:STEP, e.g. 1.2:1.8:0.02"
        ))
    };
    let v: Vec<f64> = spec
        .split(':')
        .map(|x| x.trim().parse::<f64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [a, b, s] if a.is_finite() && b.is_finite() && a < b && s.is_finite() && s > 0.0 => {
            Ok((a, b, s))
        }
        _ => Err(bad()),
    }
}

/// The bifurcation diagrams of the figure of `case`: `figNN-bifurcation.{json,svg}`.
pub(super) fn diagrams(
    case: &Case,
    solver: &Solver,
    spec: &str,
    out: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> CliResult<usize> {
    let fig = case
        .figure
        .as_ref()
        .ok_or_else(|| CliError::BadInput(format!("case {}: no `figure` block", case.name)))?;
    let range = parse_range(spec)?;
    // the grid's rules (the point count above all) before any work, naming the flag
    geardyn_analysis::sweep::grid(range.0, range.1, range.2)
        .map_err(|e| CliError::BadInput(format!("--bifurcation {spec:?}: {e}")))?;
    let b = bifurcation_with(case, fig, solver, range, progress)?;
    let title = format!(
        "Fig. {}: Poincare samples of p and largest Lyapunov exponent",
        fig.number
    );
    let doc = BifurcationDoc {
        schema: Schema {
            name: "geardyn.bifurcation",
            version: 1,
        },
        figure: fig.number,
        case: &case.name,
        title: &title,
        params: &case.params,
        solver,
        lyapunov: &b.lyapunov,
        samples_per_point: BIF_SAMPLES,
        omega: &b.omega,
        diagrams: &b.diagrams,
    };
    let svg = render::paper::bifurcation(&title, &b, (range.0, range.1))?;
    write_figure(
        out,
        &format!("fig{:02}-bifurcation", fig.number),
        &doc,
        &svg,
    )?;
    Ok(b.failures())
}
