//! `geardyn paper FIG`: a figure of the paper as data and a picture. The numbers are
//! the figure jobs of `geardyn_analysis::paper`; this shell validates the arguments,
//! runs the job, wraps its result in the output document and draws it.

use super::{solver_of, RunConfig, Solver};
use crate::args::{CommonArgs, MagnusArg, PaperArgs};
use crate::output::{write_json, InputError, Schema};
use crate::render;
use geardyn_analysis::paper::bifurcation::{bifurcation, Diagram, BIF_SAMPLES};
use geardyn_analysis::paper::physical::{
    physical_figure, PhysCurve, PHYSICAL_FIGURES, PHYSICAL_RANGE,
};
use geardyn_analysis::paper::{Curve, FigureJob, HistoryCurve, FIGURES, PLOTS};
use geardyn_flow::lyapunov::LyapunovOptions;
use geardyn_model::physical::{Comparison, Conversion, PhysicalCase};
use geardyn_model::{Case, Params};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Serialize)]
struct PaperDoc<'a> {
    schema: Schema,
    figure: u32,
    case: &'a str,
    title: &'a str,
    model: geardyn_model::ModelKind,
    /// The case's parameters (each curve sets its own eps, and Fig. 7 its damping).
    params: &'a Params,
    solver: &'a Solver,
    /// `ok`, or `partial` when some curve has failures.
    status: &'static str,
    omega_range: [f64; 2],
    step: f64,
    plots: &'a [String],
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    curves: &'a [Curve],
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    histories: &'a [HistoryCurve],
}

#[derive(Serialize)]
struct PhysDoc<'a> {
    schema: Schema,
    figure: u32,
    case: &'a str,
    title: &'a str,
    source: &'a str,
    model: geardyn_model::ModelKind,
    /// `speed_rpm` (Fig. 15) or `mesh_frequency_hz` (Figs 16–19).
    x_axis: &'static str,
    /// `dynamic_factor` (Fig. 15) or `dte_a_um` (Figs 16–19).
    y_axis: &'static str,
    /// The physical-to-dimensionless conversion (eq. 2c–e, 3b–3o).
    conversion: &'a Conversion,
    /// Computed beside listed values (Tables 2, 3).
    comparison: &'a Comparison,
    /// What the paper does not state and geardyn assumed.
    assumptions: &'a [String],
    experiment: &'static str,
    /// The converted parameters (eps = 0; each curve sets its harmonics).
    params: &'a Params,
    solver: &'a Solver,
    status: &'static str,
    omega_range: [f64; 2],
    step: f64,
    curves: &'a [PhysCurve],
}

#[derive(Serialize)]
struct BifurcationDoc<'a> {
    schema: Schema,
    figure: u32,
    case: &'a str,
    title: &'a str,
    params: &'a Params,
    solver: &'a Solver,
    lyapunov: &'a LyapunovOptions,
    samples_per_point: usize,
    omega: &'a [f64],
    diagrams: &'a [Diagram],
}

fn status(failures: usize) -> &'static str {
    if failures > 0 {
        "partial"
    } else {
        "ok"
    }
}

/// Write `stem.json` and `stem.svg` into `out`.
fn write_figure<T: Serialize>(out: &Path, stem: &str, doc: &T, svg: &str) -> anyhow::Result<()> {
    write_json(doc, Some(&out.join(format!("{stem}.json"))))?;
    let svg_path = out.join(format!("{stem}.svg"));
    std::fs::write(&svg_path, svg)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", svg_path.display()))
}

/// Compute figure `number` from `case` and write `figNN.json` and `figNN.svg` into `out`.
fn figure(
    case: &Case,
    solver: &Solver,
    step: f64,
    max_steps: usize,
    out: &Path,
) -> anyhow::Result<usize> {
    let fig = case
        .figure
        .as_ref()
        .ok_or_else(|| InputError(format!("case {}: no `figure` block", case.name)))?;
    if let Some(q) = fig.plots.iter().find(|q| !PLOTS.contains(&q.as_str())) {
        return Err(InputError(format!("case {}: unknown plot {q:?}", case.name)).into());
    }
    let job = FigureJob::new(case, fig, solver, step, max_steps)?;
    let data = job.run();
    let failures = data.failures();
    let doc = PaperDoc {
        schema: Schema {
            name: "geardyn.paper",
            version: 1,
        },
        figure: fig.number,
        case: &case.name,
        title: &case.title,
        model: case.model,
        params: &case.params,
        solver,
        status: status(failures),
        omega_range: fig.omega_range,
        step,
        plots: &fig.plots,
        curves: &data.curves,
        histories: &data.histories,
    };
    let svg = render::paper::figure(
        &case.title,
        &data,
        &fig.plots,
        job.with_branch(),
        case.params.mesh.omega,
    )?;
    write_figure(out, &format!("fig{:02}", fig.number), &doc, &svg)?;
    Ok(failures)
}

/// Compute physical figure `number` from `pc` and write `figNN.json` and `figNN.svg`.
fn physical(
    number: u32,
    pc: &PhysicalCase,
    solver: &Solver,
    step: f64,
    out: &Path,
) -> anyhow::Result<usize> {
    let fig = physical_figure(number, pc, solver, step)?;
    let failures = fig.failures();
    let doc = PhysDoc {
        schema: Schema {
            name: "geardyn.paper",
            version: 1,
        },
        figure: number,
        case: &pc.name,
        title: &fig.title,
        source: &pc.source,
        model: pc.model(),
        x_axis: if fig.rpm {
            "speed_rpm"
        } else {
            "mesh_frequency_hz"
        },
        y_axis: if fig.rpm {
            "dynamic_factor"
        } else {
            "dte_a_um"
        },
        conversion: &fig.conversion,
        comparison: &fig.comparison,
        assumptions: &fig.assumptions,
        experiment: "not drawn: the measured curves are not in the paper's text",
        params: &fig.params,
        solver,
        status: status(failures),
        omega_range: PHYSICAL_RANGE,
        step,
        curves: &fig.curves,
    };
    let svg = render::paper::physical(&fig)?;
    write_figure(out, &format!("fig{number:02}"), &doc, &svg)?;
    Ok(failures)
}

/// Parse `FROM:TO:STEP`.
fn parse_range(spec: &str) -> Result<(f64, f64, f64), InputError> {
    let bad = || {
        InputError(format!(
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
fn diagrams(case: &Case, solver: &Solver, spec: &str, out: &Path) -> anyhow::Result<usize> {
    let fig = case
        .figure
        .as_ref()
        .ok_or_else(|| InputError(format!("case {}: no `figure` block", case.name)))?;
    let range = parse_range(spec)?;
    let b = bifurcation(case, fig, solver, range)?;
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

/// The figure numbers of `FIG` (a number or `all`).
fn numbers(fig: &str) -> Result<Vec<u32>, InputError> {
    if fig.eq_ignore_ascii_case("all") {
        return Ok(FIGURES.to_vec());
    }
    let n: u32 = fig
        .trim()
        .parse()
        .map_err(|_| InputError(format!("FIG {fig:?}: expected a figure number or `all`")))?;
    if !FIGURES.contains(&n) {
        return Err(InputError(format!(
            "FIG {n}: geardyn reproduces figures {FIGURES:?} (or `all`)"
        )));
    }
    Ok(vec![n])
}

/// The solver arguments of `paper` for the case file `case`.
fn common(a: &PaperArgs, case: PathBuf) -> CommonArgs {
    CommonArgs {
        case,
        sets: Vec::new(),
        out: None,
        order: MagnusArg::Six,
        tol: a.tol,
        cells: None,
        steady_tol: a.steady_tol,
        max_periods: a.max_periods,
    }
}

pub(crate) fn run(a: &PaperArgs) -> anyhow::Result<()> {
    let numbers = numbers(&a.fig)?;
    if !(a.step.is_finite() && a.step > 0.0) {
        return Err(InputError(format!("--step {}: must be > 0", a.step)).into());
    }
    if a.max_steps == 0 {
        return Err(InputError("--max-steps: must be >= 1".into()).into());
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| InputError(format!("--out {}: {e}", a.out.display())))?;
    for n in numbers {
        let t = Instant::now();
        if let Some((_, stem)) = PHYSICAL_FIGURES.iter().find(|(f, _)| *f == n) {
            let c = common(a, a.experiments.join(format!("{stem}.json")));
            let solver = solver_of(&c)?;
            let pc = PhysicalCase::load(&c.case)?;
            let failures = physical(n, &pc, &solver, a.step, &a.out)?;
            report(&format!("fig{n:02}"), t, failures, &a.out);
            continue;
        }
        let c = common(a, a.data.join(format!("fig{n:02}.json")));
        if let Some(spec) = &a.bifurcation {
            let RunConfig { case, solver } = RunConfig::load(&c)?;
            let failures = diagrams(&case, &solver, spec, &a.out)?;
            report(&format!("fig{n:02}-bifurcation"), t, failures, &a.out);
            continue;
        }
        let RunConfig { case, solver } = RunConfig::steady(&c)?;
        let failures = figure(&case, &solver, a.step, a.max_steps, &a.out)?;
        report(&format!("fig{n:02}"), t, failures, &a.out);
    }
    Ok(())
}

fn report(stem: &str, t: Instant, failures: usize, out: &Path) {
    let note = if failures > 0 {
        format!(" ({failures} failed computations recorded in the JSON)")
    } else {
        String::new()
    };
    eprintln!(
        "{stem}: {:.1} s -> {}{note}",
        t.elapsed().as_secs_f64(),
        out.join(format!("{stem}.{{json,svg}}")).display()
    );
}
