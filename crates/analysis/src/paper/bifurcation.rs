//! `paper 11 --bifurcation`: the chaos check of Fig. 11. For every eps > 0 of a figure
//! and two starts: classification, largest Lyapunov exponent (non-periodic points) and
//! Poincaré samples of p over a W grid.

use crate::sweep::grid;
use crate::Solver;
use geardyn_flow::lyapunov::{
    bifurcation_diagram, BifurcationPoint, Classification, DiagramOptions, LyapunovOptions,
};
use geardyn_model::{Case, Figure, GearSystem, ModelError};
use rayon::prelude::*;
use serde::Serialize;

/// Starts of the bifurcation diagram: the static state, and a large-amplitude kick
/// (p + 3, p' + 3) that reaches the attractors coexisting with the period-1 orbit.
pub const BIF_STARTS: [(&str, f64, f64); 2] = [
    ("static state", 0.0, 0.0),
    ("kick (p + 3, p' + 3)", 3.0, 3.0),
];

/// Section samples of p per W in the diagram.
pub const BIF_SAMPLES: usize = 100;

/// The diagram of one eps from one start.
#[derive(Debug, Clone, Serialize)]
pub struct Diagram {
    /// The eps.
    pub eps: f64,
    /// Which start (of [`BIF_STARTS`]).
    pub start: &'static str,
    /// One point per W.
    pub points: Vec<BifurcationPoint>,
    /// W of the points that are not periodic, with their class.
    pub not_periodic: Vec<(f64, Classification)>,
    /// Points that failed.
    pub failures: Vec<String>,
}

/// The diagrams of a figure.
#[derive(Debug, Clone)]
pub struct Bifurcation {
    /// The W grid.
    pub omega: Vec<f64>,
    /// The eps values (> 0) of the figure.
    pub eps_values: Vec<f64>,
    /// Options of the exponents.
    pub lyapunov: LyapunovOptions,
    /// Per eps, per start (start fastest).
    pub diagrams: Vec<Diagram>,
}

impl Bifurcation {
    /// Failed points recorded.
    pub fn failures(&self) -> usize {
        self.diagrams.iter().map(|d| d.failures.len()).sum()
    }
}

/// The diagrams of `figure` over W = `from, from + step, ..., to`, each point from its
/// own start (no carry), all points in parallel.
///
/// # Errors
/// An invalid W grid; solver failures are recorded in the diagrams.
pub fn bifurcation(
    case: &Case,
    figure: &Figure,
    solver: &Solver,
    range: (f64, f64, f64),
) -> Result<Bifurcation, ModelError> {
    bifurcation_with(case, figure, solver, range, &|_, _| {})
}

/// [`bifurcation`], telling `progress(done, total)` after each diagram point (a
/// progress bar; called from the worker threads).
///
/// # Errors
/// As [`bifurcation`].
pub fn bifurcation_with(
    case: &Case,
    figure: &Figure,
    solver: &Solver,
    (from, to, step): (f64, f64, f64),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Bifurcation, ModelError> {
    let ws = grid(from, to, step)?;
    let eps_values: Vec<f64> = figure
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
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<Result<BifurcationPoint, String>> = items
        .par_iter()
        .map(|&(_, s, eps, w)| {
            let _tell = super::Tell(&done, items.len(), progress);
            let mut p = super::paper_params(case)
                .map_err(|e| e.to_string())?
                .clone();
            p.mesh.eps = eps;
            p.mesh.omega = w;
            let sys = GearSystem::paper(&p).map_err(|e| e.to_string())?;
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
        })
        .collect();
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
    Ok(Bifurcation {
        omega: ws,
        eps_values,
        lyapunov: opts,
        diagrams,
    })
}
