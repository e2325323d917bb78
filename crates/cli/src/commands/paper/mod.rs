//! `geardyn paper FIG`: a figure of the paper as data and a picture. The numbers are
//! the figure jobs of `geardyn_analysis::paper`; this shell validates the arguments,
//! runs the job, wraps its result in the output document and draws it.

mod bifurcation;
mod physical;

use super::{done, progress, solver_of, RunConfig, Solver};
use crate::args::{CommonArgs, MagnusArg, PaperArgs};
use crate::error::{CliError, CliResult};
use crate::output::{write_json, Schema};
use crate::render;
use geardyn_analysis::paper::physical::PHYSICAL_FIGURES;
use geardyn_analysis::paper::{Curve, FigureJob, HistoryCurve, FIGURES, PLOTS};
use geardyn_model::{Case, Model};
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
    params: &'a Model,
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

fn status(failures: usize) -> &'static str {
    if failures > 0 {
        "partial"
    } else {
        "ok"
    }
}

/// Write `stem.json` and `stem.svg` (and with `--png` `stem.png`) into `out`.
fn write_figure<T: Serialize>(
    out: &Path,
    stem: &str,
    doc: &T,
    svg: &render::plot::Figure,
) -> CliResult<()> {
    write_json(doc, Some(&out.join(format!("{stem}.json"))))?;
    let svg_path = out.join(format!("{stem}.svg"));
    render::write_beside(svg, &svg_path)
}

/// Compute figure `number` from `case` with sweeps in W steps of `step` and branches of
/// at most `max_steps`, and write `figNN.json` and `figNN.svg` into `out` (with a
/// progress bar when `bars`).
fn figure(
    case: &Case,
    solver: &Solver,
    (step, max_steps): (f64, usize),
    out: &Path,
    bars: bool,
) -> CliResult<usize> {
    let fig = case
        .figure
        .as_ref()
        .ok_or_else(|| CliError::BadInput(format!("case {}: no `figure` block", case.name)))?;
    if let Some(q) = fig.plots.iter().find(|q| !PLOTS.contains(&q.as_str())) {
        return Err(CliError::BadInput(format!(
            "case {}: unknown plot {q:?}",
            case.name
        )));
    }
    let job = FigureJob::new(case, fig, solver, step, max_steps)?;
    let unit = if fig.plots.iter().any(|q| q == "p(t)") {
        "time histories"
    } else if job.with_branch() {
        "curves (sweeps up, down, branches)"
    } else {
        "sweeps (up, down)"
    };
    let bar = bars
        .then(|| progress(&format!("fig{:02}", fig.number), job.jobs() as u64, unit))
        .flatten();
    let data = job.run_with(&|| {
        if let Some(b) = &bar {
            b.inc(1);
        }
    });
    done(bar);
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
        case.params.omega(),
    )?;
    write_figure(out, &format!("fig{:02}", fig.number), &doc, &svg)?;
    Ok(failures)
}

/// The figure numbers of `FIG` (a number or `all`).
fn numbers(fig: &str) -> CliResult<Vec<u32>> {
    if fig.eq_ignore_ascii_case("all") {
        return Ok(FIGURES.to_vec());
    }
    let n: u32 = fig.trim().parse().map_err(|_| {
        CliError::BadInput(format!("FIG {fig:?}: expected a figure number or `all`"))
    })?;
    if !FIGURES.contains(&n) {
        return Err(CliError::BadInput(format!(
            "FIG {n}: geardyn reproduces figures {FIGURES:?} (or `all`)"
        )));
    }
    Ok(vec![n])
}

/// The solver arguments of `paper` for the case `case` (a file or a built-in name).
fn common(a: &PaperArgs, case: PathBuf) -> CommonArgs {
    CommonArgs {
        case,
        sets: Vec::new(),
        out: None,
        order: MagnusArg::Six,
        tol: a.tol,
        cells: None,
        format: None,
        compact: false,
    }
}

/// The case `file` of folder `dir` if given, else the built-in `builtin/file`.
fn case_path(dir: Option<&Path>, builtin: &str, file: &str) -> PathBuf {
    match dir {
        Some(d) => d.join(file),
        None => PathBuf::from(format!("{builtin}/{file}")),
    }
}

pub(crate) fn run(a: &PaperArgs) -> CliResult<()> {
    let numbers = numbers(&a.fig)?;
    render::set_png_beside(a.png);
    if !(a.step.is_finite() && a.step > 0.0) {
        return Err(CliError::BadInput(format!(
            "--step {}: must be > 0",
            a.step
        )));
    }
    if a.max_steps == 0 {
        return Err(CliError::BadInput("--max-steps: must be >= 1".into()));
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| CliError::BadInput(format!("--out {}: {e}", a.out.display())))?;
    if let [n] = numbers[..] {
        let t = Instant::now();
        let (stem, failures) = one_figure(a, n, true)?;
        eprintln!("{}", report(&stem, t, failures, &a.out));
        return Ok(());
    }
    // several figures run side by side (each also runs its sweeps in parallel): one bar
    // counts the figures, and each figure's line is printed when it is done
    use rayon::prelude::*;
    let bar = progress("paper", numbers.len() as u64, "figures");
    let results: Vec<CliResult<()>> = numbers
        .par_iter()
        .map(|&n| {
            let t = Instant::now();
            let r = one_figure(a, n, false);
            if let Ok((stem, failures)) = &r {
                let line = report(stem, t, *failures, &a.out);
                match &bar {
                    Some(b) => b.println(line),
                    None => eprintln!("{line}"),
                }
            }
            if let Some(b) = &bar {
                b.inc(1);
            }
            r.map(|_| ())
        })
        .collect();
    done(bar);
    // the first failure in figure order; the other figures are written
    results.into_iter().collect()
}

/// Compute and write figure `n` (with its own progress bar when `bars`): the stem of its
/// files and its failed computations.
fn one_figure(a: &PaperArgs, n: u32, bars: bool) -> CliResult<(String, usize)> {
    let bar_of = |phase: &str, unit: &str| bars.then(|| progress(phase, 0, unit)).flatten();
    if let Some((_, stem)) = PHYSICAL_FIGURES.iter().find(|(f, _)| *f == n) {
        let file = format!("{stem}.json");
        let c = common(a, case_path(a.experiments.as_deref(), "experiments", &file));
        let solver = solver_of(&c, Some(&a.steady))?;
        let pc = crate::cases::load_physical(&c.case)?;
        let bar = bar_of(&format!("fig{n:02}: {stem}"), "sweeps (up, down) done");
        let failures = physical::physical(n, &pc, &solver, a.step, &a.out, &|k, of| {
            counted(&bar, k, of)
        });
        done(bar);
        return Ok((format!("fig{n:02}"), failures?));
    }
    let file = format!("fig{n:02}.json");
    let c = common(a, case_path(a.data.as_deref(), "paper", &file));
    if let Some(spec) = &a.bifurcation {
        let RunConfig { case, solver, .. } = RunConfig::load(&c, Some(&a.steady))?;
        let bar = bar_of(
            &format!("fig{n:02}: bifurcation diagrams"),
            "(eps, start, W) points",
        );
        let failures =
            bifurcation::diagrams(&case, &solver, spec, &a.out, &|k, of| counted(&bar, k, of));
        done(bar);
        return Ok((format!("fig{n:02}-bifurcation"), failures?));
    }
    let RunConfig { case, solver, .. } = RunConfig::steady(&c, &a.steady)?;
    let failures = figure(&case, &solver, (a.step, a.max_steps), &a.out, bars)?;
    Ok((format!("fig{n:02}"), failures))
}

/// Set a bar (if any) to `k` of `of`.
fn counted(bar: &Option<indicatif::ProgressBar>, k: usize, of: usize) {
    if let Some(b) = bar {
        b.set_length(of as u64);
        b.set_position(k as u64);
    }
}

fn report(stem: &str, t: Instant, failures: usize, out: &Path) -> String {
    let note = if failures > 0 {
        format!(" ({failures} failed computations recorded in the JSON)")
    } else {
        String::new()
    };
    format!(
        "{stem}: {:.1} s -> {}{note}",
        t.elapsed().as_secs_f64(),
        out.join(format!("{stem}.{{json,svg}}")).display()
    )
}
