//! `geardyn paper FIG`: a figure of the paper as data and a picture. For every eps of
//! the figure: the up and down frequency sweeps over its W range; for the 1-DOF
//! backlash figures (4, 6, 9) also the W branch of period-1 orbits (stable and
//! unstable parts), its special points and the jumps; Fig. 5: steady time histories at
//! W = 0.5; Fig. 7: time-varying (eq. 12) against constant mesh damping.

use super::{require_damping, setup, solver_of, Solver};
use crate::args::{CommonArgs, MagnusArg, PaperArgs};
use crate::output::{write_json, InputError, Schema};
use crate::plot::{figure_svg, Panel, Series, Style};
use geardyn_analysis::{core_branch, jumps_of, to_branch, Branch, BranchOptions, Jump};
use geardyn_cont::Stop;
use geardyn_flow::lyapunov::{
    bifurcation_diagram, BifurcationPoint, Classification, DiagramOptions, LyapunovOptions,
};
use geardyn_flow::measures::sample;
use geardyn_flow::{march_to_steady, Engine, Periodicity, PwlSystem, Record};
use geardyn_model::physical::{Comparison, Conversion, PhysicalCase};
use geardyn_model::response::{measure_orbit, response_of, Response};
use geardyn_model::sweep::{grid, sweep, SweepFailure};
use geardyn_model::{Case, GearSystem, MeshDamping, ModelError, Params};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// The figures `paper all` computes, in order.
const FIGURES: [u32; 16] = [3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19];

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
    /// The down sweep is the up sweep reversed, not computed: a linear system (no
    /// clearance) has one periodic orbit, so both sweeps find the same.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    down_is_up: bool,
    /// W values with no bounded response (linear system inside an instability tongue).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    unbounded: Vec<Unbounded>,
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
fn of_branch(p: &geardyn_analysis::BranchPoint, q: &str) -> Option<f64> {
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
    Sweep(Vec<Response>, Vec<String>, Vec<Unbounded>),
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

/// A W where the linear time-varying system (no clearance) is parametrically unstable:
/// the response grows without bound, so there is no steady state to measure.
#[derive(Serialize, Clone, Copy)]
struct Unbounded {
    omega: f64,
    /// Spectral radius of the one-period monodromy of the homogeneous system (> 1).
    spectral_radius: f64,
}

/// No clearance anywhere: eq. (6) or the LTV form of eq. (3a).
fn is_linear(p: &Params) -> bool {
    p.mesh.b == 0.0
        && p.bearings
            .as_ref()
            .is_none_or(|b| b.bb1 == 0.0 && b.bb2 == 0.0)
}

/// A sweep over `ws` in the given direction; a point where the solver fails is recorded
/// and skipped, and the sweep resumes from the static state. For a linear system the
/// points inside an instability tongue (Floquet spectral radius > 1) are not marched
/// (the motion would grow until it overflows) but listed as unbounded.
fn run_sweep(p: &Params, ws: &[f64], up: bool, solver: &Solver) -> JobOut {
    let order: Vec<f64> = if up {
        ws.to_vec()
    } else {
        ws.iter().rev().copied().collect()
    };
    let mut points = Vec::with_capacity(order.len());
    let mut failures = Vec::new();
    let mut unbounded = Vec::new();
    let mut runs: Vec<Vec<f64>> = vec![Vec::new()];
    for &w in &order {
        if is_linear(p) {
            let mut q = p.clone();
            q.mesh.omega = w;
            // a failed monodromy leaves the point to the sweep, which reports its own error
            if let Ok(m) = geardyn_stability::monodromy(&q, None, solver.flow.tol) {
                if m.spectral_radius > 1.0 {
                    unbounded.push(Unbounded {
                        omega: w,
                        spectral_radius: m.spectral_radius,
                    });
                    runs.push(Vec::new());
                    continue;
                }
            }
        }
        if let Some(run) = runs.last_mut() {
            run.push(w);
        }
    }
    if is_linear(p) {
        // a linear system has one periodic orbit, the attractor when the spectral radius
        // is < 1: start each point on it and let the march confirm it
        for &w in runs.iter().flatten() {
            let mut q = p.clone();
            q.mesh.omega = w;
            match linear_response(&q, solver) {
                Ok(r) => points.push(r),
                Err(error) => failures.push(error.to_string()),
            }
        }
        return JobOut::Sweep(points, failures, unbounded);
    }
    for run in &runs {
        let mut rest: &[f64] = run;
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
    }
    JobOut::Sweep(points, failures, unbounded)
}

/// The steady response of the linear system `p`, marched from its periodic orbit: the
/// fixed point `x = (I - Phi_xx)^-1 Phi_xa aux(0)` of the engine's one-period augmented
/// map `z(T) = Phi z(0)`, `z = [x; aux]` (from the static state if that solve fails).
/// The march still has to find the section samples repeating.
fn linear_response(p: &Params, solver: &Solver) -> Result<Response, ModelError> {
    let omega = p.mesh.omega;
    let wrap = |source| ModelError::Flow { omega, source };
    let sys = GearSystem::new(p)?;
    let mut engine = Engine::new(&sys, solver.flow.clone()).map_err(wrap)?;
    let st0 = engine.state(&sys.static_state(), 0).map_err(wrap)?;
    let mut st = st0.clone();
    let rec = Record {
        segments: false,
        monodromy: true,
    };
    let phi = engine.advance(&mut st, 1, rec).map_err(wrap)?.monodromy;
    let n = sys.n_phys();
    let fixed = phi.and_then(|phi| {
        let dim = phi.nrows();
        let a = nalgebra::DMatrix::<f64>::identity(n, n) - phi.view((0, 0), (n, n));
        let rhs = phi.view((0, n), (n, dim - n)) * st0.z.rows(n, dim - n);
        a.lu()
            .solve(&rhs)
            .filter(|x| x.iter().all(|v| v.is_finite()))
    });
    let start = match fixed {
        Some(x) => engine.state(x.as_slice(), 0).map_err(wrap)?,
        None => st0,
    };
    let end = march_to_steady(&mut engine, start, &solver.steady).map_err(wrap)?;
    let k = match end.periodicity {
        Periodicity::Periodic { period } => period,
        Periodicity::NotPeriodic => solver.steady.max_subharmonic,
    };
    let orbit = measure_orbit(&mut engine, &end.state, k).map_err(wrap)?;
    Ok(response_of(
        &sys,
        &end.state,
        end.periodicity,
        end.periods,
        end.residual,
        &orbit,
        k,
    ))
}

/// A figure's branch ends as `unbounded` once its section state exceeds this times
/// `1 + b`.
const UNBOUNDED_NORM: f64 = 20.0;

fn run_branch(p: &Params, range: [f64; 2], max_steps: usize, solver: &Solver) -> JobOut {
    let mut opts = BranchOptions {
        flow: solver.flow.clone(),
        steady: solver.steady.clone(),
        period: 1,
        ..BranchOptions::default()
    };
    opts.cont.max_steps = max_steps;
    // a branch climbing to infinite amplitude (towards a parametric instability of the
    // linear system with both flanks in contact) ends far beyond any plotted amplitude
    opts.cont.max_norm = Some(UNBOUNDED_NORM * (1.0 + p.mesh.b));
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
                x_range: None,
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
        x_range: None,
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
        for (i, v) in variants.iter().enumerate() {
            if with_branch {
                jobs.push(Job::Branch { variant: i });
            }
            jobs.push(Job::Sweep {
                variant: i,
                up: true,
            });
            // a linear system has one periodic orbit: its down sweep is its up sweep
            if !is_linear(&v.params) {
                jobs.push(Job::Sweep {
                    variant: i,
                    up: false,
                });
            }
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
                down_is_up: false,
                unbounded: Vec::new(),
                failures: Vec::new(),
            })
            .collect();
        for (job, res) in jobs.iter().zip(results) {
            match (job, res) {
                (Job::Sweep { variant, up }, JobOut::Sweep(points, fail, unb)) => {
                    let c = &mut doc.curves[*variant];
                    let what = if *up { "up" } else { "down" };
                    if *up {
                        c.unbounded = unb;
                    }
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
                                Stop::Failed { error, last_param } => {
                                    c.failures.push(FailureDoc {
                                        what: "branch",
                                        reason: format!("{error} (last point at {last_param})"),
                                    });
                                }
                                Stop::MaxSteps => c.failures.push(FailureDoc {
                                    what: "branch",
                                    reason: format!(
                                        "the step budget ({max_steps}) ran out before the end \
                                         of the range (last point at {last})"
                                    ),
                                }),
                                // reported in the branch's status, not a failure
                                Stop::Completed | Stop::Unbounded { .. } => {}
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
        for (c, v) in doc.curves.iter_mut().zip(&variants) {
            if is_linear(&v.params) {
                c.down = c.up.iter().rev().cloned().collect();
                c.down_is_up = true;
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
        if let Some((_, stem)) = PHYSICAL_FIGURES.iter().find(|(f, _)| *f == n) {
            let common = CommonArgs {
                case: a.experiments.join(format!("{stem}.json")),
                sets: Vec::new(),
                out: None,
                order: MagnusArg::Six,
                tol: a.tol,
                cells: None,
                steady_tol: a.steady_tol,
                max_periods: a.max_periods,
            };
            let solver = solver_of(&common)?;
            let pc = PhysicalCase::load(&common.case)?;
            let t = Instant::now();
            let failures = physical_figure(n, &pc, &solver, a.step, &a.out)?;
            report(&format!("fig{n:02}"), t, failures, &a.out);
            continue;
        }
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
        if let Some(spec) = &a.bifurcation {
            let failures = bifurcation(&case, &solver, spec, &a.out)?;
            report(&format!("fig{n:02}-bifurcation"), t, failures, &a.out);
            continue;
        }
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

// ---------------------------------------------------------------------------------
// Figs 15–19: the experimental validation, computed from the physical cases.

/// Figures computed from a physical case in `--experiments` (Tables 2 and 3).
const PHYSICAL_FIGURES: [(u32, &str); 5] = [
    (15, "kubo"),
    (16, "munro-100"),
    (17, "munro-75"),
    (18, "munro-50"),
    (19, "munro-25"),
];

/// eps_1 of the time-varying predictions of Figs 15–19. The text does not give it (the
/// paper took k_h(t) from an elastic gear model [36]); 0.2 is the middle of the range
/// its own parameter studies use (Figs 3–14: 0.1, 0.2, 0.4).
pub const PHYSICAL_EPS: f64 = 0.2;

/// `eps_r / eps_1` of the periodic mesh stiffness, as in the paper's periodic studies
/// (Figs 9 and 14: eps_1 / eps_2 = 2, eps_1 / eps_3 = 4).
const PERIODIC_EPS_RATIOS: [f64; 3] = [1.0, 0.5, 0.25];

/// `e_r / e_1` of Kubo's periodic transmission error, as in Fig. 9
/// (F_ah = 0.05, 0.02, 0.01).
const PERIODIC_E_RATIOS: [f64; 3] = [1.0, 0.4, 0.2];

/// W range of Figs 15–19 (the paper's axis ranges are not in the text): both LTI
/// coupled modes of Munro's rig (W = 0.70, 1.39) and Kubo's resonance (W = 1).
const PHYSICAL_RANGE: [f64; 2] = [0.3, 2.0];

/// Samples per response period for the DTE amplitude (the sampled extremes are within
/// about (pi / 720)^2 / 2 = 1e-5 of the exact ones, relative).
const DTE_SAMPLES: usize = 720;

/// One sweep point of a physical figure: the dimensionless response and its values in
/// physical units.
#[derive(Serialize)]
struct PhysPoint {
    #[serde(flatten)]
    response: Response,
    /// Pinion speed (rpm) at this W: mesh frequency = teeth_1 rpm / 60.
    speed_rpm: f64,
    /// Mesh frequency (Hz): W omega_n / 2 pi.
    mesh_frequency_hz: f64,
    /// `p_a b_c` in micrometres (p: dynamic minus static transmission error, eq. 2b).
    p_a_um: f64,
    /// Alternating amplitude (max - min) / 2 of the dynamic transmission error
    /// `p + e(t)` in micrometres (null when its evaluation failed).
    dte_a_um: Option<f64>,
}

/// The largest value of a curve.
#[derive(Serialize, Clone, Copy)]
struct Peak {
    omega: f64,
    /// In the figure's horizontal unit (rpm or Hz).
    x: f64,
    value: f64,
}

#[derive(Serialize)]
struct PhysSummary {
    peak_up: Option<Peak>,
    peak_down: Option<Peak>,
    /// Intervals `[x_from, x_to]` (figure units) where the up and down sweeps differ by
    /// more than 1% in the plotted quantity: the multi-valued regions bounded by the
    /// jumps (a non-periodic point can also differ).
    dual_valued: Vec<[f64; 2]>,
}

#[derive(Serialize)]
struct PhysCurve {
    label: String,
    eps: f64,
    eps_ratios: Vec<f64>,
    fah: Vec<f64>,
    up: Vec<PhysPoint>,
    down: Vec<PhysPoint>,
    summary: PhysSummary,
    failures: Vec<FailureDoc>,
}

#[derive(Serialize)]
struct PhysDoc<'a> {
    schema: Schema,
    figure: u32,
    case: &'a str,
    title: String,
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
    assumptions: Vec<String>,
    experiment: &'static str,
    /// The converted parameters (eps = 0; each curve sets its harmonics).
    params: &'a Params,
    solver: &'a Solver,
    status: &'static str,
    omega_range: [f64; 2],
    step: f64,
    curves: Vec<PhysCurve>,
}

/// The curve families of a physical figure: the paper's predictions.
fn physical_variants(number: u32, base: &Params) -> Result<Vec<Variant>, ModelError> {
    let with = |eps: f64, ratios: &[f64], e_ratios: &[f64]| -> Result<Params, ModelError> {
        let mut p = base.clone();
        p.mesh.eps = eps;
        p.mesh.eps_ratios = ratios.to_vec();
        p.mesh.eps_phases = vec![std::f64::consts::PI; ratios.len()];
        let e1 = base.mesh.fah[0];
        p.mesh.fah = e_ratios.iter().map(|r| r * e1).collect();
        p.mesh.fah_phases = vec![0.0; e_ratios.len()];
        p.validate()?;
        Ok(p)
    };
    let e = PHYSICAL_EPS;
    let out = if number == 15 {
        vec![
            Variant {
                label: "k_h constant, sinusoidal e(t)".into(),
                params: with(0.0, &[1.0], &[1.0])?,
            },
            Variant {
                label: format!("sinusoidal k_h(t) (eps = {e}) and e(t)"),
                params: with(e, &[1.0], &[1.0])?,
            },
            Variant {
                label: format!(
                    "periodic k_h(t) (eps_r = {e}, {}, {}) and e(t) (e_r / e_1 = 1, 0.4, 0.2)",
                    e / 2.0,
                    e / 4.0
                ),
                params: with(e, &PERIODIC_EPS_RATIOS, &PERIODIC_E_RATIOS)?,
            },
        ]
    } else {
        vec![
            Variant {
                label: format!(
                    "time-varying k_h(t) (eps_r = {e}, {}, {})",
                    e / 2.0,
                    e / 4.0
                ),
                params: with(e, &PERIODIC_EPS_RATIOS, &[1.0])?,
            },
            Variant {
                label: "time-invariant k_h".into(),
                params: with(0.0, &[1.0], &[1.0])?,
            },
        ]
    };
    Ok(out)
}

/// The alternating amplitude of the dynamic transmission error `p + e(t) / b_c`
/// (dimensionless) over the response period of `r`, sampled.
fn dte_amplitude(p: &Params, r: &Response, solver: &Solver) -> Result<f64, ModelError> {
    let mut p = p.clone();
    p.mesh.omega = r.omega;
    let sys = GearSystem::new(&p)?;
    let wrap = |source| ModelError::Flow {
        omega: r.omega,
        source,
    };
    let mut engine = Engine::new(&sys, solver.flow.clone()).map_err(wrap)?;
    let mut s = engine.state(&r.state, 0).map_err(wrap)?;
    let k = match r.periodicity {
        Periodicity::Periodic { period } => period,
        Periodicity::NotPeriodic => solver.steady.max_subharmonic,
    };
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
    let t_end = k as f64 * sys.period();
    let n = k * DTE_SAMPLES;
    let times: Vec<f64> = (0..=n).map(|i| t_end * i as f64 / n as f64).collect();
    let states = sample(&mut engine, &adv.segments, &times).map_err(wrap)?;
    let pc = sys.mesh_coord();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (t, z) in times.iter().zip(&states) {
        // e(t) / b_c = sum_r F_ahr cos(r W t + phi_er), eq. (3b, c)
        let e: f64 = p
            .forcing_harmonics()
            .enumerate()
            .map(|(i, (a, ph))| a * ((i + 1) as f64 * r.omega * t + ph).cos())
            .sum();
        let v = z[pc] + e;
        lo = lo.min(v);
        hi = hi.max(v);
    }
    Ok(0.5 * (hi - lo))
}

fn phys_point(
    p: &Params,
    r: Response,
    conv: &Conversion,
    solver: &Solver,
) -> (PhysPoint, Option<String>) {
    let (dte, fail) = match dte_amplitude(p, &r, solver) {
        Ok(a) => (Some(conv.micrometres(a)), None),
        Err(e) => (None, Some(format!("DTE at omega = {}: {e}", r.omega))),
    };
    let point = PhysPoint {
        speed_rpm: conv.speed_rpm(r.omega),
        mesh_frequency_hz: conv.mesh_frequency_hz(r.omega),
        p_a_um: conv.micrometres(r.p_a),
        dte_a_um: dte,
        response: r,
    };
    (point, fail)
}

fn phys_x(pt: &PhysPoint, rpm: bool) -> f64 {
    if rpm {
        pt.speed_rpm
    } else {
        pt.mesh_frequency_hz
    }
}

fn phys_y(pt: &PhysPoint, rpm: bool) -> Option<f64> {
    if rpm {
        pt.response.dynamic_factor
    } else {
        pt.dte_a_um
    }
}

fn peak(pts: &[PhysPoint], rpm: bool) -> Option<Peak> {
    pts.iter()
        .filter_map(|pt| {
            phys_y(pt, rpm).filter(|v| v.is_finite()).map(|value| Peak {
                omega: pt.response.omega,
                x: phys_x(pt, rpm),
                value,
            })
        })
        .max_by(|a, b| a.value.total_cmp(&b.value))
}

/// Where the up and down sweeps differ by more than 1 %, as intervals of x.
fn dual_valued(up: &[PhysPoint], down: &[PhysPoint], rpm: bool) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    let mut open = false;
    for u in up {
        let d = down
            .iter()
            .find(|d| (d.response.omega - u.response.omega).abs() < 1e-9);
        let differ = match (phys_y(u, rpm), d.and_then(|d| phys_y(d, rpm))) {
            (Some(a), Some(b)) => (a - b).abs() > 0.01 * a.abs().max(b.abs()),
            _ => false,
        };
        let x = phys_x(u, rpm);
        match (differ, open, out.last_mut()) {
            (true, true, Some(last)) => last[1] = x,
            (true, _, _) => out.push([x, x]),
            _ => {}
        }
        open = differ;
    }
    out
}

/// Compute physical figure `number` from `pc` and write `figNN.json` and `figNN.svg`.
fn physical_figure(
    number: u32,
    pc: &PhysicalCase,
    solver: &Solver,
    step: f64,
    out: &Path,
) -> anyhow::Result<usize> {
    let conv = pc.convert()?;
    let comparison = pc.compare()?;
    let base = pc.to_params(1.0)?;
    let variants = physical_variants(number, &base)?;
    let rpm = number == 15;
    let ws = grid(PHYSICAL_RANGE[0], PHYSICAL_RANGE[1], step)?;
    let jobs: Vec<(usize, bool)> = (0..variants.len())
        .flat_map(|i| [(i, true), (i, false)])
        .collect();
    let results = par_map(&jobs, |&(i, up)| {
        let p = &variants[i].params;
        let JobOut::Sweep(points, mut fail, _) = run_sweep(p, &ws, up, solver) else {
            unreachable!("a sweep yields a sweep")
        };
        let mut pts = Vec::with_capacity(points.len());
        for r in points {
            let (pt, f) = phys_point(p, r, &conv, solver);
            fail.extend(f);
            pts.push(pt);
        }
        (pts, fail)
    });
    let mut curves: Vec<PhysCurve> = variants
        .iter()
        .map(|v| PhysCurve {
            label: v.label.clone(),
            eps: v.params.mesh.eps,
            eps_ratios: v.params.mesh.eps_ratios.clone(),
            fah: v.params.mesh.fah.clone(),
            up: Vec::new(),
            down: Vec::new(),
            summary: PhysSummary {
                peak_up: None,
                peak_down: None,
                dual_valued: Vec::new(),
            },
            failures: Vec::new(),
        })
        .collect();
    for (&(i, up), (pts, fail)) in jobs.iter().zip(results) {
        let c = &mut curves[i];
        let what = if up { "up" } else { "down" };
        c.failures
            .extend(fail.into_iter().map(|reason| FailureDoc { what, reason }));
        if up {
            c.up = pts;
        } else {
            c.down = pts;
        }
    }
    for c in &mut curves {
        c.summary = PhysSummary {
            peak_up: peak(&c.up, rpm),
            peak_down: peak(&c.down, rpm),
            dual_valued: dual_valued(&c.up, &c.down, rpm),
        };
    }
    let failures: usize = curves.iter().map(|c| c.failures.len()).sum();
    let figure_title = if rpm {
        format!("Fig. {number}: {} - predicted dynamic factor", pc.title)
    } else {
        format!(
            "Fig. {number}: {} - predicted dynamic transmission error",
            pc.title
        )
    };
    let mut assumptions = vec![
        format!(
            "eps_1 = {PHYSICAL_EPS} for the time-varying predictions (the text does not give k_h(t) of the rig)"
        ),
        "periodic k_h(t): eps_1 / eps_2 = 2, eps_1 / eps_3 = 4 (as in Figs 9 and 14), phases pi".into(),
        format!(
            "W from {} to {} (the paper's axis ranges are not in the text)",
            PHYSICAL_RANGE[0], PHYSICAL_RANGE[1]
        ),
    ];
    if rpm {
        assumptions.push(
            "periodic e(t): e_2 / e_1 = 0.4, e_3 / e_1 = 0.2 (as in Fig. 9), phases 0".into(),
        );
        assumptions.push(
            "dynamic factor: max over the orbit of the elastic mesh force kappa(t) f_h(p) over F_m"
                .into(),
        );
    } else {
        assumptions.push("e(t) sinusoidal (Table 3 lists one e)".into());
        assumptions.push(
            "DTE: the dynamic transmission error p + e(t) (eq. 2b), alternating amplitude (max - min) / 2; p_a_um is p alone".into(),
        );
    }
    let doc = PhysDoc {
        schema: Schema {
            name: "geardyn.paper",
            version: 1,
        },
        figure: number,
        case: &pc.name,
        title: figure_title.clone(),
        source: &pc.source,
        model: pc.model(),
        x_axis: if rpm {
            "speed_rpm"
        } else {
            "mesh_frequency_hz"
        },
        y_axis: if rpm { "dynamic_factor" } else { "dte_a_um" },
        conversion: &conv,
        comparison: &comparison,
        assumptions,
        experiment: "not drawn: the measured curves are not in the paper's text",
        params: &base,
        solver,
        status: if failures > 0 { "partial" } else { "ok" },
        omega_range: PHYSICAL_RANGE,
        step,
        curves,
    };
    let mut series = Vec::new();
    for (i, c) in doc.curves.iter().enumerate() {
        let pts = |v: &[PhysPoint]| -> Vec<(f64, f64)> {
            v.iter()
                .filter_map(|pt| phys_y(pt, rpm).map(|y| (phys_x(pt, rpm), y)))
                .collect()
        };
        series.push(Series {
            points: pts(&c.up),
            colour: i,
            style: Style::Solid,
            label: Some(c.label.clone()),
        });
        series.push(Series {
            points: pts(&c.down),
            colour: i,
            style: Style::Circles,
            label: None,
        });
    }
    let panel = Panel {
        x_label: if rpm {
            "pinion speed (rpm)".into()
        } else {
            "mesh frequency (Hz)".into()
        },
        y_label: if rpm {
            "dynamic factor".into()
        } else {
            "dynamic transmission error (um)".into()
        },
        series,
        x_range: None,
    };
    let key = "line: up sweep; circles: down sweep; the experiment is not drawn (not in the paper's text)";
    let svg = figure_svg(&figure_title, key, &[panel], 900, 480)?;
    let stem = format!("fig{number:02}");
    write_json(&doc, Some(&out.join(format!("{stem}.json"))))?;
    let svg_path = out.join(format!("{stem}.svg"));
    std::fs::write(&svg_path, svg)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", svg_path.display()))?;
    Ok(failures)
}

// ---------------------------------------------------------------------------------
// `paper 11 --bifurcation FROM:TO:STEP`: the chaos check of Fig. 11.

/// Starts of the bifurcation diagram: the static state, and a large-amplitude kick
/// (p + 3, p' + 3) that reaches the attractors coexisting with the period-1 orbit.
const BIF_STARTS: [(&str, f64, f64); 2] = [
    ("static state", 0.0, 0.0),
    ("kick (p + 3, p' + 3)", 3.0, 3.0),
];

/// Section samples of p per W in the diagram.
const BIF_SAMPLES: usize = 100;

#[derive(Serialize)]
struct Diagram {
    eps: f64,
    start: &'static str,
    points: Vec<BifurcationPoint>,
    /// W of the points that are not periodic, with their class.
    not_periodic: Vec<(f64, Classification)>,
    failures: Vec<String>,
}

#[derive(Serialize)]
struct BifurcationDoc<'a> {
    schema: Schema,
    figure: u32,
    case: &'a str,
    title: String,
    params: &'a Params,
    solver: &'a Solver,
    lyapunov: LyapunovOptions,
    samples_per_point: usize,
    omega: Vec<f64>,
    diagrams: Vec<Diagram>,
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

/// For every eps > 0 of the figure and both starts: classification, largest Lyapunov
/// exponent (non-periodic points) and Poincaré samples of p over the W grid; writes
/// `figNN-bifurcation.{json,svg}`.
fn bifurcation(case: &Case, solver: &Solver, spec: &str, out: &Path) -> anyhow::Result<usize> {
    let fig = case
        .figure
        .as_ref()
        .ok_or_else(|| InputError(format!("case {}: no `figure` block", case.name)))?;
    let (from, to, step) = parse_range(spec)?;
    let ws = grid(from, to, step)?;
    let eps_values: Vec<f64> = fig
        .eps_values
        .iter()
        .copied()
        .filter(|e| *e > 0.0)
        .collect();
    let opts = LyapunovOptions::default();
    let mut items = Vec::new();
    for (d, &eps) in eps_values.iter().enumerate() {
        for s in 0..BIF_STARTS.len() {
            for &w in &ws {
                items.push((d, s, eps, w));
            }
        }
    }
    let results = par_map(
        &items,
        |&(_, s, eps, w)| -> Result<BifurcationPoint, String> {
            let mut p = case.params.clone();
            p.mesh.eps = eps;
            p.mesh.omega = w;
            let sys = GearSystem::new(&p).map_err(|e| e.to_string())?;
            let pc = sys.mesh_coord();
            let mut x0 = sys.static_state();
            x0[pc] += BIF_STARTS[s].1;
            x0[sys.dof() + pc] += BIF_STARTS[s].2;
            let dopts = DiagramOptions {
                coord: pc,
                samples: BIF_SAMPLES,
                carry: false,
                flow: solver.flow.clone(),
                steady: solver.steady.clone(),
                lyapunov: opts.clone(),
            };
            let pts = bifurcation_diagram(&[w], |_| sys.clone(), &x0, &dopts)
                .map_err(|e| format!("eps = {eps}, omega = {w}: {e}"))?;
            pts.into_iter()
                .next()
                .ok_or_else(|| format!("eps = {eps}, omega = {w}: no diagram point"))
        },
    );
    let mut diagrams: Vec<Diagram> = eps_values
        .iter()
        .flat_map(|&eps| {
            BIF_STARTS.iter().map(move |st| Diagram {
                eps,
                start: st.0,
                points: Vec::new(),
                not_periodic: Vec::new(),
                failures: Vec::new(),
            })
        })
        .collect();
    for (&(d, s, _, _), r) in items.iter().zip(results) {
        let dg = &mut diagrams[d * BIF_STARTS.len() + s];
        match r {
            Ok(pt) => {
                if !matches!(pt.classification, Classification::Periodic { .. }) {
                    dg.not_periodic.push((pt.parameter, pt.classification));
                }
                dg.points.push(pt);
            }
            Err(e) => dg.failures.push(e),
        }
    }
    let failures = diagrams.iter().map(|d| d.failures.len()).sum();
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
        title: title.clone(),
        params: &case.params,
        solver,
        lyapunov: opts,
        samples_per_point: BIF_SAMPLES,
        omega: ws,
        diagrams,
    };
    let axis = "Omega_h (dimensionless mesh frequency)";
    let mut panels = Vec::new();
    let mut exponents = Vec::new();
    for &eps in &eps_values {
        let mut series = Vec::new();
        for (i, d) in doc.diagrams.iter().enumerate() {
            if d.eps != eps {
                continue;
            }
            let colour = i % BIF_STARTS.len();
            series.push(Series {
                points: d
                    .points
                    .iter()
                    .flat_map(|pt| pt.samples.iter().map(move |v| (pt.parameter, *v)))
                    .collect(),
                colour,
                style: Style::Dots,
                label: Some(format!("from the {}", d.start)),
            });
            exponents.push(Series {
                points: d
                    .points
                    .iter()
                    .filter_map(|pt| pt.exponent.map(|e| (pt.parameter, e[0])))
                    .collect(),
                colour: i,
                style: Style::Circles,
                label: Some(format!("eps = {eps}, from the {}", d.start)),
            });
        }
        panels.push(Panel {
            x_label: axis.into(),
            y_label: format!("p(kT), eps = {eps}"),
            series,
            x_range: Some((from, to)),
        });
    }
    panels.push(Panel {
        x_label: axis.into(),
        y_label: "largest Lyapunov exponent".into(),
        series: exponents,
        x_range: Some((from, to)),
    });
    let key = "dots: 100 section samples per W after the steady state; circles: exponent of the non-periodic points";
    let svg = figure_svg(&title, key, &panels, 900, 300)?;
    let stem = format!("fig{:02}-bifurcation", fig.number);
    write_json(&doc, Some(&out.join(format!("{stem}.json"))))?;
    let svg_path = out.join(format!("{stem}.svg"));
    std::fs::write(&svg_path, svg)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", svg_path.display()))?;
    Ok(failures)
}
