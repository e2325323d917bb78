//! The paper's figure jobs (numbers, not pictures). For every eps of a figure: the up
//! and down frequency sweeps over its W range; for the 1-DOF backlash figures (4, 6, 9)
//! also the W branch of period-1 orbits (stable and unstable parts), its special points
//! and the jumps; Fig. 5: steady time histories; Fig. 7: time-varying (eq. 12) against
//! constant mesh damping; Figs 15–19 from the physical cases ([`physical`]); the chaos
//! check of Fig. 11 ([`bifurcation`]).
//!
//! A job is built from a validated case (bad parameters fail there, as
//! [`ModelError`]), then run: every solver failure is recorded in the result, never
//! returned. Independent parts run in parallel (rayon); the results keep their order.

pub mod bifurcation;
mod branch;
mod history;
pub mod physical;
mod sweeps;

pub use history::HistoryCurve;
pub use sweeps::Unbounded;

use crate::response::Response;
use crate::sweep::grid;
use crate::Solver;
use crate::{Branch, Jump};
use geardyn_cont::Stop;
use geardyn_model::{Case, Figure, MeshDamping, ModelError, Params};
use rayon::prelude::*;
use serde::Serialize;

/// The figures `paper all` computes, in order.
pub const FIGURES: [u32; 16] = [3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19];

/// Figures with a continuation branch and its jumps (1-DOF with backlash).
pub const WITH_BRANCH: [u32; 3] = [4, 6, 9];

/// The quantities a figure can plot: the fields of a sweep point, and `p(t)` (a time
/// history, Fig. 5).
pub const PLOTS: [&str; 11] = [
    "p_a",
    "p_m",
    "p_max",
    "p_min",
    "p_rms",
    "y1_a",
    "y1_m",
    "y2_a",
    "y2_m",
    "dynamic_factor",
    "p(t)",
];

/// A computation of a figure that failed, recorded beside the results.
#[derive(Debug, Clone, Serialize)]
pub struct Failure {
    /// `up`, `down`, `branch` or `history`.
    pub what: &'static str,
    /// Why.
    pub reason: String,
}

/// Tells `progress(done, total)` of one more job done when dropped (however the job
/// ended): the progress of a figure's parallel jobs.
pub(crate) struct Tell<'a>(
    pub &'a std::sync::atomic::AtomicUsize,
    pub usize,
    pub &'a (dyn Fn(usize, usize) + Sync),
);

impl Drop for Tell<'_> {
    fn drop(&mut self) {
        let done = self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        (self.2)(done, self.1);
    }
}

/// One curve family: one eps (and, for Fig. 7, one damping model).
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// The curve's eps.
    pub eps: f64,
    /// The curve's mesh damping model.
    pub mesh_damping: MeshDamping,
    /// The up sweep.
    pub up: Vec<Response>,
    /// The down sweep, in decreasing W.
    pub down: Vec<Response>,
    /// The W branch of period-1 orbits (Figs 4, 6, 9).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub branch: Option<Branch>,
    /// The jumps of the branch.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub jumps: Vec<Jump>,
    /// The down sweep is the up sweep reversed, not computed: a linear system (no
    /// clearance) has one periodic orbit, so both sweeps find the same.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub down_is_up: bool,
    /// W values with no bounded response (linear system inside an instability tongue).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub unbounded: Vec<Unbounded>,
    /// What failed.
    pub failures: Vec<Failure>,
}

/// One curve family to compute.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Legend text.
    pub label: String,
    /// Its parameters, validated.
    pub params: Params,
}

/// The curve families of a figure: one per eps (two for Fig. 7: time-varying and
/// constant mesh damping).
///
/// # Errors
/// A parameter set that does not validate.
pub fn variants(case: &Case, eps_values: &[f64]) -> Result<Vec<Variant>, ModelError> {
    let fig7 = case.figure.as_ref().is_some_and(|f| f.number == 7);
    let base = paper_params(case)?;
    let mut out = Vec::new();
    for &eps in eps_values {
        let mut p = base.clone();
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

/// The paper's parameters of a figure's case.
///
/// # Errors
/// A case that is not one of the paper's models.
pub fn paper_params(case: &Case) -> Result<&Params, ModelError> {
    case.params.require_paper(
        "a paper figure",
        "figures are drawn for the paper's gear_pair and rotor_bearing cases",
    )
}

/// No clearance anywhere: eq. (6) or the LTV form of eq. (3a).
pub fn is_linear(p: &Params) -> bool {
    p.mesh.b == 0.0
        && p.bearings
            .as_ref()
            .is_none_or(|b| b.bb1 == 0.0 && b.bb2 == 0.0)
}

/// The numbers of one figure of Figs 3–14.
#[derive(Debug, Clone)]
pub struct FigureData {
    /// Sweeps (and branches) per curve family; empty for a time-history figure.
    pub curves: Vec<Curve>,
    /// Time histories per curve family (Fig. 5); else empty.
    pub histories: Vec<HistoryCurve>,
}

impl FigureData {
    /// Failed computations recorded.
    pub fn failures(&self) -> usize {
        self.curves.iter().map(|c| c.failures.len()).sum::<usize>()
            + self
                .histories
                .iter()
                .filter(|h| h.failure.is_some())
                .count()
    }
}

/// A figure of Figs 3–14, ready to run.
#[derive(Debug, Clone)]
pub struct FigureJob<'a> {
    figure: &'a Figure,
    solver: &'a Solver,
    variants: Vec<Variant>,
    /// The W grid of the sweeps (empty for a time-history figure).
    ws: Vec<f64>,
    max_steps: usize,
}

enum Job {
    Sweep { variant: usize, up: bool },
    Branch { variant: usize },
}

enum JobOut {
    Sweep(sweeps::SweepOut),
    Branch(Result<(Branch, Vec<Jump>), String>),
}

impl<'a> FigureJob<'a> {
    /// The job of `figure` (the case's figure block) with sweeps in W steps of `step`
    /// and at most `max_steps` continuation steps per branch.
    ///
    /// # Errors
    /// A curve family's parameters or the W grid are invalid.
    pub fn new(
        case: &Case,
        figure: &'a Figure,
        solver: &'a Solver,
        step: f64,
        max_steps: usize,
    ) -> Result<Self, ModelError> {
        let variants = variants(case, &figure.eps_values)?;
        let ws = if figure.plots.iter().any(|q| q == "p(t)") {
            Vec::new()
        } else {
            grid(figure.omega_range[0], figure.omega_range[1], step)?
        };
        Ok(Self {
            figure,
            solver,
            variants,
            ws,
            max_steps,
        })
    }

    /// Whether the figure has continuation branches.
    pub fn with_branch(&self) -> bool {
        WITH_BRANCH.contains(&self.figure.number)
    }

    /// The number of computations of [`FigureJob::run`]: a sweep (up or down), a
    /// branch or a time history each (the count of `progress` calls of
    /// [`FigureJob::run_with`]).
    pub fn jobs(&self) -> usize {
        if self.ws.is_empty() {
            return self.variants.len();
        }
        self.jobs_list().len()
    }

    fn jobs_list(&self) -> Vec<Job> {
        let with_branch = self.with_branch();
        let mut jobs = Vec::new();
        for (i, v) in self.variants.iter().enumerate() {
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
        jobs
    }

    /// Compute the figure.
    pub fn run(&self) -> FigureData {
        self.run_with(&|| {})
    }

    /// Compute the figure, calling `progress` after each of its [`FigureJob::jobs`]
    /// computations (from any thread).
    pub fn run_with(&self, progress: &(dyn Fn() + Sync)) -> FigureData {
        let solver = self.solver;
        if self.ws.is_empty() {
            let histories = self
                .variants
                .par_iter()
                .map(|v| {
                    let h = history::history(v.label.clone(), &v.params, solver);
                    progress();
                    h
                })
                .collect();
            return FigureData {
                curves: Vec::new(),
                histories,
            };
        }
        let jobs = self.jobs_list();
        let results: Vec<JobOut> = jobs
            .par_iter()
            .map(|j| {
                let out = match *j {
                    Job::Sweep { variant, up } => JobOut::Sweep(sweeps::figure_sweep(
                        &self.variants[variant].params,
                        &self.ws,
                        up,
                        solver,
                    )),
                    Job::Branch { variant } => JobOut::Branch(branch::figure_branch(
                        &self.variants[variant].params,
                        self.figure.omega_range,
                        self.max_steps,
                        solver,
                    )),
                };
                progress();
                out
            })
            .collect();
        let mut curves: Vec<Curve> = self
            .variants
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
                (Job::Sweep { variant, up }, JobOut::Sweep(out)) => {
                    let c = &mut curves[*variant];
                    let what = if *up { "up" } else { "down" };
                    if *up {
                        c.unbounded = out.unbounded;
                    }
                    c.failures.extend(
                        out.failures
                            .into_iter()
                            .map(|reason| Failure { what, reason }),
                    );
                    if *up {
                        c.up = out.points;
                    } else {
                        c.down = out.points;
                    }
                }
                (Job::Branch { variant }, JobOut::Branch(res)) => {
                    add_branch(&mut curves[*variant], res, self.max_steps);
                }
                _ => unreachable!("each job yields its own kind of result"),
            }
        }
        for (c, v) in curves.iter_mut().zip(&self.variants) {
            if is_linear(&v.params) {
                c.down = c.up.iter().rev().cloned().collect();
                c.down_is_up = true;
            }
        }
        FigureData {
            curves,
            histories: Vec::new(),
        }
    }
}

/// Record a branch job's result in its curve: the branch and jumps, and as failures a
/// failed continuation or a step budget that ran out.
fn add_branch(c: &mut Curve, res: Result<(Branch, Vec<Jump>), String>, max_steps: usize) {
    match res {
        Ok((b, jumps)) => {
            let last = b.points.last().map_or(f64::NAN, |p| p.value);
            match &b.status {
                Stop::Failed { error, last_param } => {
                    c.failures.push(Failure {
                        what: "branch",
                        reason: format!("{error} (last point at {last_param})"),
                    });
                }
                Stop::MaxSteps => c.failures.push(Failure {
                    what: "branch",
                    reason: format!(
                        "the step budget ({max_steps}) ran out before the end \
                         of the range (last point at {last})"
                    ),
                }),
                // reported in the branch's status, not a failure
                Stop::Completed
                | Stop::Unbounded { .. }
                | Stop::PeriodReduced { .. }
                | Stop::Closed { .. } => {}
            }
            c.branch = Some(b);
            c.jumps = jumps;
        }
        Err(reason) => c.failures.push(Failure {
            what: "branch",
            reason,
        }),
    }
}
