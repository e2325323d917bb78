//! `geardyn paper FIG`: a figure of the paper as data and a picture. For every eps of
//! the figure: the up and down frequency sweeps over its W range; for the 1-DOF
//! backlash figures (4, 6, 9) also the W branch of period-1 orbits (stable and
//! unstable parts), its special points and the jumps; Fig. 5: steady time histories at
//! W = 0.5; Fig. 7: time-varying (eq. 12) against constant mesh damping.

use super::{require_damping, setup, Solver};
use crate::args::{CommonArgs, MagnusArg, PaperArgs};
use crate::output::{write_json, InputError, Schema};
use crate::plot::{figure_svg, Panel, Series, Style};
use geardyn_cont::gear::{core_branch, jumps_of, to_branch, Branch, BranchOptions, Jump};
use geardyn_cont::Stop;
use geardyn_flow::measures::sample;
use geardyn_flow::{march_to_steady, Engine, Periodicity, PwlSystem, Record};
use geardyn_model::response::Response;
use geardyn_model::sweep::{grid, sweep, SweepFailure};
use geardyn_model::{Case, GearSystem, MeshDamping, ModelError, Params};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// The figures `paper all` computes, in order.
const FIGURES: [u32; 11] = [3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14];

/// Figures with a continuation branch and its jumps (1-DOF with backlash).
const WITH_BRANCH: [u32; 3] = [4, 6, 9];

/// Samples per mesh period of the Fig. 5 time histories.
const HISTORY_SAMPLES: usize = 200;

#[derive(Serialize)]
struct FailureDoc {
    /// `up`, `down`, `branch` or `history`.
    what: &'static str,
    reason: String,
}

/// One curve family: one eps (and, for Fig. 7, one damping model).
#[derive(Serialize)]
struct Curve {
    label: String,
    eps: f64,
    mesh_damping: MeshDamping,
    up: Vec<Response>,
    down: Vec<Response>,
    #[serde(skip_serializing_if = "Option::is_none")]
    branch: Option<Branch>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    jumps: Vec<Jump>,
    failures: Vec<FailureDoc>,
}

/// A steady time history over one response period (Fig. 5).
#[derive(Serialize)]
struct HistoryCurve {
    label: String,
    eps: f64,
    omega: f64,
    #[serde(flatten)]
    periodicity: Periodicity,
    /// Time in mesh periods from the start of the measured orbit.
    t_over_period: Vec<f64>,
    p: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    failure: Option<String>,
}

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
    #[serde(skip_serializing_if = "Vec::is_empty")]
    curves: Vec<Curve>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    histories: Vec<HistoryCurve>,
}

/// `items` mapped by `f` on up to the available cores, results in order.
fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let workers = std::thread::available_parallelism()
        .map_or(1, std::num::NonZeroUsize::get)
        .min(items.len())
        .max(1);
    let next = AtomicUsize::new(0);
    let mut out: Vec<(usize, R)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                s.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(item) = items.get(i) else { break };
                        done.push((i, f(item)));
                    }
                    done
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| match h.join() {
                Ok(v) => v,
                Err(panic) => std::panic::resume_unwind(panic),
            })
            .collect()
    });
    out.sort_by_key(|(i, _)| *i);
    out.into_iter().map(|(_, r)| r).collect()
}

/// The value of a plotted quantity in a sweep point.
fn of_response(r: &Response, q: &str) -> Option<f64> {
    match q {
        "p_a" => Some(r.p_a),
        "p_m" => Some(r.p_m),
        "p_max" => Some(r.p_max),
        "p_min" => Some(r.p_min),
        "p_rms" => Some(r.p_rms),
        "y1_a" => r.y1.map(|m| m.a),
        "y1_m" => r.y1.map(|m| m.m),
        "y2_a" => r.y2.map(|m| m.a),
        "y2_m" => r.y2.map(|m| m.m),
        "dynamic_factor" => r.dynamic_factor,
        _ => None,
    }
}

/// The value of a plotted quantity on a branch point (p only).
fn of_branch(p: &geardyn_cont::gear::BranchPoint, q: &str) -> Option<f64> {
    match q {
        "p_a" => Some(p.p_a),
        "p_m" => Some(p.p_m),
        "p_max" => Some(p.p_max),
        "p_min" => Some(p.p_min),
        _ => None,
    }
}

/// Axis label of a quantity, in the paper's notation.
fn axis_label(q: &str) -> String {
    match q {
        "p_a" => "p_a (alternating mesh displacement)".into(),
        "p_m" => "p_m (mean mesh displacement)".into(),
        "y1_a" => "y_g1a (alternating transverse displacement)".into(),
        "y2_a" => "y_g2a".into(),
        "dynamic_factor" => "dynamic factor".into(),
        other => other.into(),
    }
}

fn known_plot(q: &str) -> bool {
    matches!(
        q,
        "p_a"
            | "p_m"
            | "p_max"
            | "p_min"
            | "p_rms"
            | "y1_a"
            | "y1_m"
            | "y2_a"
            | "y2_m"
            | "dynamic_factor"
            | "p(t)"
    )
}

/// One curve family to compute.
struct Variant {
    label: String,
    params: Params,
}

enum Job {
    Sweep { variant: usize, up: bool },
    Branch { variant: usize },
}

enum JobOut {
    Sweep(Vec<Response>, Vec<String>),
    Branch(Result<(Branch, Vec<Jump>), String>),
}

fn variants(case: &Case, eps_values: &[f64]) -> Result<Vec<Variant>, ModelError> {
    let fig7 = case.figure.as_ref().is_some_and(|f| f.number == 7);
    let mut out = Vec::new();
    for &eps in eps_values {
        let mut p = case.params.clone();
        p.mesh.eps = eps;
        p.validate()?;
        if fig7 {
            let mut tv = p.clone();
            tv.mesh.mesh_damping = MeshDamping::TimeVarying;
            let mut c = p;
            c.mesh.mesh_damping = MeshDamping::Constant;
            out.push(Variant {
                label: format!("eps = {eps}, time-varying damping, eq. (12)"),
                params: tv,
            });
            out.push(Variant {
                label: format!("eps = {eps}, constant damping, eq. (5)"),
                params: c,
            });
        } else {
            out.push(Variant {
                label: format!("eps = {eps}"),
                params: p,
            });
        }
    }
    Ok(out)
}

/// A sweep over `ws` in the given direction; a point where the solver fails (e.g. a
/// linear system that is parametrically unstable, so the motion grows without bound)
/// is recorded and skipped, and the sweep resumes from the static state.
fn run_sweep(p: &Params, ws: &[f64], up: bool, solver: &Solver) -> JobOut {
    let order: Vec<f64> = if up {
        ws.to_vec()
    } else {
        ws.iter().rev().copied().collect()
    };
    let mut points = Vec::with_capacity(order.len());
    let mut failures = Vec::new();
    let mut rest: &[f64] = &order;
    while !rest.is_empty() {
        match sweep(p, rest, &solver.flow, &solver.steady, None, &mut || {}) {
            Ok(done) => {
                points.extend(done);
                break;
            }
            Err(SweepFailure {
                points: done,
                error,
            }) => {
                let skip = done.len() + 1;
                points.extend(done);
                failures.push(error.to_string());
                // skip the failed point and restart from the static state
                rest = &rest[skip.min(rest.len())..];
            }
        }
    }
    JobOut::Sweep(points, failures)
}

fn run_branch(p: &Params, range: [f64; 2], max_steps: usize, solver: &Solver) -> JobOut {
    let mut opts = BranchOptions {
        flow: solver.flow.clone(),
        steady: solver.steady.clone(),
        period: 1,
        ..BranchOptions::default()
    };
    opts.cont.max_steps = max_steps;
    let res = core_branch(p, "omega", range[0], range[1], &opts).and_then(|core| {
        let jumps = jumps_of(p, &core, &opts)?;
        Ok((
            to_branch("omega", range[0], range[1], &core, opts.cont.newton.tol),
            jumps,
        ))
    });
    JobOut::Branch(res.map_err(|e| e.to_string()))
}

/// The steady time history of `p` over one response period.
fn history(label: String, p: &Params, solver: &Solver) -> HistoryCurve {
    let (eps, omega) = (p.mesh.eps, p.mesh.omega);
    let run = || -> Result<(Periodicity, Vec<f64>, Vec<f64>), ModelError> {
        let sys = GearSystem::new(p)?;
        let wrap = |source| ModelError::Flow { omega, source };
        let mut engine = Engine::new(&sys, solver.flow.clone()).map_err(wrap)?;
        let start = engine.state(&sys.static_state(), 0).map_err(wrap)?;
        let end = march_to_steady(&mut engine, start, &solver.steady).map_err(wrap)?;
        let k = match end.periodicity {
            Periodicity::Periodic { period } => period,
            Periodicity::NotPeriodic => solver.steady.max_subharmonic,
        };
        let mut s = end.state.clone();
        let t0 = s.period_index as f64 * sys.period();
        let adv = engine
            .advance(
                &mut s,
                k,
                Record {
                    segments: true,
                    monodromy: false,
                },
            )
            .map_err(wrap)?;
        let n = k * HISTORY_SAMPLES;
        let rel: Vec<f64> = (0..=n).map(|i| i as f64 / HISTORY_SAMPLES as f64).collect();
        let times: Vec<f64> = rel.iter().map(|r| t0 + r * sys.period()).collect();
        let states = sample(&mut engine, &adv.segments, &times).map_err(wrap)?;
        let pc = sys.mesh_coord();
        Ok((end.periodicity, rel, states.iter().map(|z| z[pc]).collect()))
    };
    match run() {
        Ok((periodicity, t, pv)) => HistoryCurve {
            label,
            eps,
            omega,
            periodicity,
            t_over_period: t,
            p: pv,
            failure: None,
        },
        Err(e) => HistoryCurve {
            label,
            eps,
            omega,
            periodicity: Periodicity::NotPeriodic,
            t_over_period: Vec::new(),
            p: Vec::new(),
            failure: Some(e.to_string()),
        },
    }
}

/// Split a branch into runs of equal stability, each run sharing its end point with the
/// next so the drawn curve is continuous.
fn stability_runs(b: &Branch, q: &str) -> Vec<(bool, Vec<(f64, f64)>)> {
    let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
    for pt in &b.points {
        let Some(v) = of_branch(pt, q) else { continue };
        let xy = (pt.value, v);
        match runs.last_mut() {
            Some((st, pts)) if *st == pt.stable => pts.push(xy),
            Some((_, pts)) => {
                let last = pts.last().copied();
                let mut fresh = Vec::new();
                fresh.extend(last);
                fresh.push(xy);
                runs.push((pt.stable, fresh));
            }
            None => runs.push((pt.stable, vec![xy])),
        }
    }
    runs
}

fn sweep_panels(doc: &PaperDoc<'_>) -> Vec<Panel> {
    doc.plots
        .iter()
        .map(|q| {
            let mut series = Vec::new();
            for (i, c) in doc.curves.iter().enumerate() {
                let pts = |rs: &[Response]| -> Vec<(f64, f64)> {
                    rs.iter()
                        .filter_map(|r| of_response(r, q).map(|v| (r.omega, v)))
                        .collect()
                };
                let mut label = Some(c.label.clone());
                if let Some(b) = &c.branch {
                    for (stable, run) in stability_runs(b, q) {
                        series.push(Series {
                            points: run,
                            colour: i,
                            style: if stable { Style::Solid } else { Style::Dashed },
                            label: label.take(),
                        });
                    }
                    series.push(Series {
                        points: b
                            .special_points
                            .iter()
                            .filter_map(|sp| of_branch(&sp.data, q).map(|v| (sp.data.value, v)))
                            .collect(),
                        colour: i,
                        style: Style::Crosses,
                        label: None,
                    });
                    if q == "p_a" {
                        for j in &c.jumps {
                            series.push(Series {
                                points: vec![(j.omega, j.p_a_before), (j.omega, j.p_a_after)],
                                colour: i,
                                style: Style::Jump,
                                label: None,
                            });
                        }
                    }
                    series.push(Series {
                        points: pts(&c.up),
                        colour: i,
                        style: Style::Dots,
                        label: label.take(),
                    });
                } else {
                    series.push(Series {
                        points: pts(&c.up),
                        colour: i,
                        style: Style::Solid,
                        label: label.take(),
                    });
                }
                series.push(Series {
                    points: pts(&c.down),
                    colour: i,
                    style: Style::Circles,
                    label: label.take(),
                });
            }
            Panel {
                x_label: "Omega_h (dimensionless mesh frequency)".into(),
                y_label: axis_label(q),
                series,
            }
        })
        .collect()
}

fn history_panel(doc: &PaperDoc<'_>) -> Panel {
    Panel {
        x_label: "t / T_h (mesh periods)".into(),
        y_label: "p(t)".into(),
        series: doc
            .histories
            .iter()
            .enumerate()
            .map(|(i, h)| Series {
                points: h
                    .t_over_period
                    .iter()
                    .copied()
                    .zip(h.p.iter().copied())
                    .collect(),
                colour: i,
                style: Style::Solid,
                label: Some(h.label.clone()),
            })
            .collect(),
    }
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
    if let Some(q) = fig.plots.iter().find(|q| !known_plot(q)) {
        return Err(InputError(format!("case {}: unknown plot {q:?}", case.name)).into());
    }
    require_damping(case)?;
    let variants = variants(case, &fig.eps_values)?;
    let mut doc = PaperDoc {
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
        status: "ok",
        omega_range: fig.omega_range,
        step,
        plots: &fig.plots,
        curves: Vec::new(),
        histories: Vec::new(),
    };
    let key;
    let panels = if fig.plots.iter().any(|q| q == "p(t)") {
        doc.histories = par_map(&variants, |v| history(v.label.clone(), &v.params, solver));
        key = format!(
            "steady p(t) over one response period at Omega_h = {}",
            case.params.mesh.omega
        );
        vec![history_panel(&doc)]
    } else {
        let ws = grid(fig.omega_range[0], fig.omega_range[1], step)?;
        let with_branch = WITH_BRANCH.contains(&fig.number);
        let mut jobs = Vec::new();
        for i in 0..variants.len() {
            if with_branch {
                jobs.push(Job::Branch { variant: i });
            }
            jobs.push(Job::Sweep {
                variant: i,
                up: true,
            });
            jobs.push(Job::Sweep {
                variant: i,
                up: false,
            });
        }
        let results = par_map(&jobs, |j| match *j {
            Job::Sweep { variant, up } => run_sweep(&variants[variant].params, &ws, up, solver),
            Job::Branch { variant } => run_branch(
                &variants[variant].params,
                fig.omega_range,
                max_steps,
                solver,
            ),
        });
        doc.curves = variants
            .iter()
            .map(|v| Curve {
                label: v.label.clone(),
                eps: v.params.mesh.eps,
                mesh_damping: v.params.mesh.mesh_damping,
                up: Vec::new(),
                down: Vec::new(),
                branch: None,
                jumps: Vec::new(),
                failures: Vec::new(),
            })
            .collect();
        for (job, res) in jobs.iter().zip(results) {
            match (job, res) {
                (Job::Sweep { variant, up }, JobOut::Sweep(points, fail)) => {
                    let c = &mut doc.curves[*variant];
                    let what = if *up { "up" } else { "down" };
                    c.failures
                        .extend(fail.into_iter().map(|reason| FailureDoc { what, reason }));
                    if *up {
                        c.up = points;
                    } else {
                        c.down = points;
                    }
                }
                (Job::Branch { variant }, JobOut::Branch(res)) => {
                    let c = &mut doc.curves[*variant];
                    match res {
                        Ok((b, jumps)) => {
                            let last = b.points.last().map_or(f64::NAN, |p| p.value);
                            match &b.status {
                                Stop::Failed { reason, last_param } => {
                                    c.failures.push(FailureDoc {
                                        what: "branch",
                                        reason: format!("{reason} (last point at {last_param})"),
                                    });
                                }
                                Stop::MaxSteps => c.failures.push(FailureDoc {
                                    what: "branch",
                                    reason: format!(
                                        "the step budget ({max_steps}) ran out before the end \
                                         of the range (last point at {last})"
                                    ),
                                }),
                                Stop::Completed => {}
                            }
                            c.branch = Some(b);
                            c.jumps = jumps;
                        }
                        Err(reason) => c.failures.push(FailureDoc {
                            what: "branch",
                            reason,
                        }),
                    }
                }
                _ => unreachable!("each job yields its own kind of result"),
            }
        }
        key = if with_branch {
            "branch: solid stable, dashed unstable; crosses: special points; \
             black dashed verticals: jumps; dots: up sweep, circles: down sweep"
                .to_string()
        } else {
            "line: up sweep; circles: down sweep".to_string()
        };
        sweep_panels(&doc)
    };
    let failures = doc.curves.iter().map(|c| c.failures.len()).sum::<usize>()
        + doc.histories.iter().filter(|h| h.failure.is_some()).count();
    if failures > 0 {
        doc.status = "partial";
    }
    let svg = figure_svg(&case.title, &key, &panels, 900, 380)?;
    let stem = format!("fig{:02}", fig.number);
    write_json(&doc, Some(&out.join(format!("{stem}.json"))))?;
    let svg_path = out.join(format!("{stem}.svg"));
    std::fs::write(&svg_path, svg)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", svg_path.display()))?;
    Ok(failures)
}

pub(crate) fn run(a: &PaperArgs) -> anyhow::Result<()> {
    let numbers: Vec<u32> = if a.fig.eq_ignore_ascii_case("all") {
        FIGURES.to_vec()
    } else {
        let n: u32 = a.fig.trim().parse().map_err(|_| {
            InputError(format!(
                "FIG {:?}: expected a figure number or `all`",
                a.fig
            ))
        })?;
        if !FIGURES.contains(&n) {
            return Err(InputError(format!(
                "FIG {n}: geardyn reproduces figures {FIGURES:?} (or `all`)"
            ))
            .into());
        }
        vec![n]
    };
    if !(a.step.is_finite() && a.step > 0.0) {
        return Err(InputError(format!("--step {}: must be > 0", a.step)).into());
    }
    if a.max_steps == 0 {
        return Err(InputError("--max-steps: must be >= 1".into()).into());
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| InputError(format!("--out {}: {e}", a.out.display())))?;
    for n in numbers {
        let common = CommonArgs {
            case: a.data.join(format!("fig{n:02}.json")),
            sets: Vec::new(),
            out: None,
            order: MagnusArg::Six,
            tol: a.tol,
            cells: None,
            steady_tol: a.steady_tol,
            max_periods: a.max_periods,
        };
        let (case, solver) = setup(&common)?;
        let t = Instant::now();
        let failures = figure(&case, &solver, a.step, a.max_steps, &a.out)?;
        let note = if failures > 0 {
            format!(" ({failures} failed computations recorded in the JSON)")
        } else {
            String::new()
        };
        eprintln!(
            "fig{n:02}: {:.1} s -> {}{note}",
            t.elapsed().as_secs_f64(),
            a.out.join(format!("fig{n:02}.{{json,svg}}")).display()
        );
    }
    Ok(())
}
