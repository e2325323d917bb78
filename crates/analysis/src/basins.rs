//! Basins of attraction at one parameter point: a grid of initial states in two
//! coordinates of the physical state `[q; q']` (the others at their static values),
//! each marched to its attractor by [`steady_on`] (the classification of `sweep`:
//! periodicity, contact pattern, `p_a`), then the grid points grouped into distinct
//! attractors.
//!
//! **When two points reached the same attractor.** Both periodic with the same period
//! `k` and the same contact pattern, and their orbits' `k` section states equal up to a
//! cyclic shift (a period-`k` orbit visits its `k` section points in turn; a march may
//! stop at any of them): there is a shift `s` with
//! `|a_i - b_(i+s mod k)|_inf <= same_tol (1 + |b|_inf)` for every `i`. The march stops
//! when the section samples repeat to `steady.tol`; with a contraction `rho < 1` per
//! period the last sample is then within `steady.tol / (1 - rho)` of the orbit, so
//! [`same_tol_of`] takes `same_tol = min(1e4 steady.tol, 1e-3)` (1e-6 with the
//! defaults, the `same_tol` of the regime grids): two samples of one orbit agree to it
//! while `rho < 0.9998`, and coexisting orbits lie far further apart. Points that did
//! not become periodic within the budget form one class of their own, `not periodic`
//! (two samples of a non-periodic attractor differ anyway).
//!
//! The grouping runs over the points in grid order (row `j`, then column `i`): the first
//! point of a class is its representative, so the list of attractors depends only on
//! the grid, not on how the rows were computed or split. Each periodic attractor is
//! then confirmed by a Newton shot on its `k`-period map from the representative's
//! section state ([`newton`], exact monodromy): confirmed when the shot converges to a
//! stable orbit within `same_tol` of the marched state; its multipliers and the
//! polished section state are reported then.
//!
//! Rows run in parallel (rayon), one engine per row; a point depends only on its own
//! initial state, so the result does not depend on the thread count or on sharding.

use crate::branch::{branch, BranchOptions};
use crate::problem::GearProblem;
use crate::regime::GridAxis;
use crate::response::{steady_on, Contact};
use crate::AnalysisError;
use geardyn_cont::floquet::multipliers;
use geardyn_cont::palc::solve_at;
use geardyn_cont::shooting::{newton, NewtonOptions};
use geardyn_cont::ContError;
use geardyn_flow::{Engine, FlowOptions, Periodicity, PwlSystem, Record, SteadyOptions};
use geardyn_model::{GearSystem, Model};
use nalgebra::DVector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Settings of a basin map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinOptions {
    /// Engine options of every march.
    pub flow: FlowOptions,
    /// Steady-state detection of every march.
    pub steady: SteadyOptions,
    /// Relative tolerance for two orbits to be the same attractor ([`same_tol_of`]).
    pub same_tol: f64,
    /// The confirming Newton shot.
    pub newton: NewtonOptions,
}

impl BasinOptions {
    /// The options of a run with these solver settings, `same_tol` derived from
    /// `steady.tol`.
    pub fn new(flow: FlowOptions, steady: SteadyOptions) -> Self {
        let same_tol = same_tol_of(steady.tol);
        Self {
            flow,
            steady,
            same_tol,
            newton: NewtonOptions::default(),
        }
    }
}

/// `min(1e4 steady_tol, 1e-3)`: see the module documentation.
pub fn same_tol_of(steady_tol: f64) -> f64 {
    (1e4 * steady_tol).min(1e-3)
}

/// What the march from one grid point reached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinPoint {
    /// `periodic` (with `period`) or `not_periodic`.
    #[serde(flatten)]
    pub periodicity: Periodicity,
    /// Contact pattern of the measured orbit.
    pub contact: Contact,
    /// Amplitude of p over the measured orbit.
    pub p_a: f64,
    /// Mean of p.
    pub p_m: f64,
    /// The section states of the orbit, in the order visited (`k` of them for period
    /// `k`; the last state of the march when not periodic).
    pub orbit: Vec<Vec<f64>>,
}

/// One grid row: `y = y_j`, every x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinRow {
    /// Row index j.
    pub j: usize,
    /// The y value.
    pub y: f64,
    /// The points in increasing x.
    pub points: Vec<BasinPoint>,
}

/// A grid point whose march failed.
#[derive(Debug)]
pub struct PointFailure {
    /// Column index.
    pub i: usize,
    /// Row index.
    pub j: usize,
    /// The x value.
    pub x: f64,
    /// The y value.
    pub y: f64,
    /// Why (boxed: one failure per row, kept small).
    pub error: Box<AnalysisError>,
}

impl std::fmt::Display for PointFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "grid point (i = {}, j = {}) at x = {}, y = {}: {}",
            self.i,
            self.j,
            self.x,
            self.y,
            crate::chain_message(&*self.error)
        )
    }
}

/// The coordinate indices of the two axes in the state of `sys`.
///
/// # Errors
/// [`ContError::InvalidOption`] (bad input) for an unknown name or the same
/// coordinate twice.
pub fn axis_indices(
    sys: &GearSystem,
    x: &GridAxis,
    y: &GridAxis,
) -> Result<(usize, usize), AnalysisError> {
    let names = sys.state_names().join(", ");
    let idx = |ax: &GridAxis, which: &'static str| {
        sys.state_index(&ax.name)
            .ok_or_else(|| ContError::InvalidOption {
                name: which,
                why: format!("unknown coordinate `{}`: the model has {names}", ax.name),
            })
    };
    let (ix, iy) = (idx(x, "x")?, idx(y, "y")?);
    if ix == iy {
        return Err(ContError::InvalidOption {
            name: "x/y",
            why: format!("both axes are coordinate `{}`", x.name),
        }
        .into());
    }
    Ok((ix, iy))
}

/// The initial state at grid point `(xv, yv)`: the static state with the two axis
/// coordinates replaced.
pub fn initial_state(sys: &GearSystem, (ix, iy): (usize, usize), xv: f64, yv: f64) -> Vec<f64> {
    let mut x0 = sys.static_state();
    x0[ix] = xv;
    x0[iy] = yv;
    x0
}

/// The basin row `y = ys[j]` at `params` (W included): every point marched to its
/// attractor on one engine.
///
/// # Errors
/// [`PointFailure`] for the first point that fails (or for the row's setup, at `i = 0`).
pub fn basin_row(
    params: &Model,
    x: &GridAxis,
    y: &GridAxis,
    j: usize,
    opts: &BasinOptions,
) -> Result<BasinRow, PointFailure> {
    let xs = x.values();
    let Some(&yv) = y.values().get(j) else {
        return Err(PointFailure {
            i: 0,
            j,
            x: x.from,
            y: y.to,
            error: Box::new(
                ContError::InvalidOption {
                    name: "rows",
                    why: format!("row {j} is beyond the y axis of {} points", y.n),
                }
                .into(),
            ),
        });
    };
    let fail = |i: usize, error: AnalysisError| PointFailure {
        i,
        j,
        x: xs[i],
        y: yv,
        error: Box::new(error),
    };
    let sys = GearSystem::new(params).map_err(|e| fail(0, e.into()))?;
    let axes = axis_indices(&sys, x, y).map_err(|e| fail(0, e))?;
    let wrap = AnalysisError::flow(params.omega());
    let mut engine = Engine::new(&sys, opts.flow.clone()).map_err(|e| fail(0, wrap(e)))?;
    let mut points = Vec::with_capacity(xs.len());
    for (i, &xv) in xs.iter().enumerate() {
        let x0 = initial_state(&sys, axes, xv, yv);
        let point = march_point(&mut engine, &x0, &opts.steady).map_err(|e| fail(i, wrap(e)))?;
        points.push(point);
    }
    Ok(BasinRow { j, y: yv, points })
}

/// March from `x0` to the attractor and record its orbit's section states.
fn march_point(
    engine: &mut Engine<'_, GearSystem>,
    x0: &[f64],
    steady: &SteadyOptions,
) -> Result<BasinPoint, geardyn_flow::FlowError> {
    let n = engine.system().n_phys();
    let st = engine.state(x0, 0)?;
    let (r, end) = steady_on(engine, st, steady)?;
    let mut orbit = vec![end.z.as_slice()[..n].to_vec()];
    if let Periodicity::Periodic { period } = r.periodicity {
        let mut s = end;
        for _ in 1..period {
            engine.advance(&mut s, 1, Record::default())?;
            orbit.push(s.z.as_slice()[..n].to_vec());
        }
    }
    Ok(BasinPoint {
        periodicity: r.periodicity,
        contact: r.contact,
        p_a: r.p_a,
        p_m: r.p_m,
        orbit,
    })
}

/// The rows `rows` of the basin grid, in parallel (rayon), in the order given;
/// `progress` is called after each row.
pub fn basin_rows(
    params: &Model,
    x: &GridAxis,
    y: &GridAxis,
    rows: &[usize],
    opts: &BasinOptions,
    progress: &(dyn Fn() + Sync),
) -> Vec<Result<BasinRow, PointFailure>> {
    rows.par_iter()
        .map(|&j| {
            let r = basin_row(params, x, y, j, opts);
            progress();
            r
        })
        .collect()
}

/// One distinct attractor of a basin map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinAttractor {
    /// `periodic` (with `period`) or `not_periodic` (the class of every point that did
    /// not become periodic).
    #[serde(flatten)]
    pub periodicity: Periodicity,
    /// Contact pattern (of the representative, for the not-periodic class).
    pub contact: Contact,
    /// Amplitude of p (of the representative).
    pub p_a: f64,
    /// Mean of p (of the representative).
    pub p_m: f64,
    /// Section state of the orbit: the Newton shot's when confirmed, else the march's.
    pub state: Vec<f64>,
    /// The orbit's section states as marched from the representative, in the order
    /// visited.
    pub orbit: Vec<Vec<f64>>,
    /// The Newton shot converged to a stable orbit within `same_tol` of the march.
    pub confirmed: bool,
    /// Floquet multipliers `[re, im]` of the confirmed orbit, largest modulus first.
    pub multipliers: Option<Vec<[f64; 2]>>,
    /// Why the shot did not confirm the orbit (absent when confirmed or not periodic).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub shot: Option<String>,
    /// The representative: the first grid point `[i, j]` (grid order) of the class.
    pub first: [usize; 2],
    /// Grid points that reached it.
    pub count: usize,
    /// `count` over the number of grid points.
    pub fraction: f64,
}

/// The attractors of a basin map and the attractor of each grid point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Basins {
    /// The distinct attractors, in the order first met in grid order.
    pub attractors: Vec<BasinAttractor>,
    /// `grid[j][i]`: the index in `attractors` of the point `(x_i, y_j)`.
    pub grid: Vec<Vec<usize>>,
}

/// `max_i |a_i - b_(i+s)|_inf` minimised over the cyclic shifts `s`, relative to
/// `1 + |b|_inf`; infinite for orbits of different lengths.
pub fn orbit_distance(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let k = b.len();
    if a.len() != k || k == 0 {
        return f64::INFINITY;
    }
    let scale = 1.0 + b.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    (0..k)
        .map(|s| {
            a.iter()
                .enumerate()
                .map(|(i, ai)| {
                    ai.iter()
                        .zip(&b[(i + s) % k])
                        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
                })
                .fold(0.0f64, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
        / scale
}

fn same_class(p: &BasinPoint, a: &BasinAttractor, tol: f64) -> bool {
    match (p.periodicity, a.periodicity) {
        (Periodicity::NotPeriodic, Periodicity::NotPeriodic) => true,
        (Periodicity::Periodic { period: k }, Periodicity::Periodic { period: m }) => {
            k == m && p.contact == a.contact && orbit_distance(&p.orbit, &a.orbit) <= tol
        }
        _ => false,
    }
}

/// Group the points of the complete grid `rows` (every row `j = 0..ny` once, in
/// order) into distinct attractors, and confirm each periodic one by a Newton shot.
///
/// # Errors
/// [`ContError::InvalidOption`] when the rows are not a complete grid; model errors.
pub fn group(
    params: &Model,
    rows: &[BasinRow],
    opts: &BasinOptions,
) -> Result<Basins, AnalysisError> {
    let nx = rows.first().map_or(0, |r| r.points.len());
    if rows
        .iter()
        .enumerate()
        .any(|(j, r)| r.j != j || r.points.len() != nx)
        || nx == 0
    {
        return Err(ContError::InvalidOption {
            name: "rows",
            why: "not a complete grid: rows 0..ny in order, each with the same number of points"
                .into(),
        }
        .into());
    }
    let mut attractors: Vec<BasinAttractor> = Vec::new();
    let mut grid = Vec::with_capacity(rows.len());
    for row in rows {
        let mut line = Vec::with_capacity(nx);
        for (i, p) in row.points.iter().enumerate() {
            let found = attractors
                .iter()
                .position(|a| same_class(p, a, opts.same_tol));
            let idx = found.unwrap_or_else(|| {
                attractors.push(BasinAttractor {
                    periodicity: p.periodicity,
                    contact: p.contact,
                    p_a: p.p_a,
                    p_m: p.p_m,
                    state: p.orbit[0].clone(),
                    orbit: p.orbit.clone(),
                    confirmed: false,
                    multipliers: None,
                    shot: None,
                    first: [i, row.j],
                    count: 0,
                    fraction: 0.0,
                });
                attractors.len() - 1
            });
            attractors[idx].count += 1;
            line.push(idx);
        }
        grid.push(line);
    }
    let total = (nx * rows.len()) as f64;
    for a in &mut attractors {
        a.fraction = a.count as f64 / total;
        if let Periodicity::Periodic { period } = a.periodicity {
            confirm(params, a, period, opts)?;
        }
    }
    Ok(Basins { attractors, grid })
}

/// The Newton shot on the `k`-period map from the attractor's marched state.
fn confirm(
    params: &Model,
    a: &mut BasinAttractor,
    k: usize,
    opts: &BasinOptions,
) -> Result<(), AnalysisError> {
    let omega = params.omega();
    let mut prob = GearProblem::new(params, "omega", opts.flow.clone())?;
    let x = DVector::from_column_slice(&a.orbit[0]);
    let sol = match newton(&mut prob, &x, k, &opts.newton) {
        Ok(sol) => sol,
        Err(e) => {
            a.shot = Some(format!("the shot failed: {e}"));
            return Ok(());
        }
    };
    let mu = match multipliers(&sol.monodromy, omega) {
        Ok(mu) => mu,
        Err(e) => {
            a.shot = Some(format!("no multipliers: {e}"));
            return Ok(());
        }
    };
    let d = orbit_distance(&[sol.x.as_slice().to_vec()], &a.orbit[..1]);
    if !mu.is_stable() {
        a.shot = Some(format!(
            "the shot converged to an unstable orbit (spectral radius {})",
            mu.spectral_radius()
        ));
    } else if d > opts.same_tol {
        a.shot = Some(format!(
            "the shot converged {d:e} (relative) away from the marched state"
        ));
    } else {
        a.confirmed = true;
        a.state = sol.x.as_slice().to_vec();
        a.multipliers = Some(mu.pairs());
    }
    Ok(())
}

/// A period-1 orbit at one W, from a continuation branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitAt {
    /// Section state.
    pub state: Vec<f64>,
    /// Every multiplier inside the unit circle.
    pub stable: bool,
    /// Floquet multipliers `[re, im]`.
    pub multipliers: Vec<[f64; 2]>,
}

/// The period-1 orbits at `params.omega()` on the branch in W over `range` (which
/// must contain it): wherever two consecutive branch points straddle W, the state
/// interpolated linearly between them is corrected by Newton at W. Orbits found twice
/// (a branch point at W exactly, or two brackets converging to one orbit) are kept
/// once.
///
/// # Errors
/// Bad parameters or options, no starting orbit, a failed correction.
pub fn orbits_at(
    params: &Model,
    range: (f64, f64),
    opts: &BasinOptions,
) -> Result<Vec<OrbitAt>, AnalysisError> {
    let omega = params.omega();
    let bopts = BranchOptions {
        flow: opts.flow.clone(),
        steady: opts.steady.clone(),
        ..BranchOptions::default()
    };
    let b = branch(params, "omega", range.0, range.1, &bopts)?;
    let mut prob = GearProblem::new(params, "omega", opts.flow.clone())?;
    let mut out: Vec<OrbitAt> = Vec::new();
    for w in b.points.windows(2) {
        let (p, q) = (&w[0], &w[1]);
        if (p.value - omega) * (q.value - omega) > 0.0 || p.value == q.value {
            continue;
        }
        let t = (omega - p.value) / (q.value - p.value);
        let x = DVector::from_iterator(
            p.state.len(),
            p.state.iter().zip(&q.state).map(|(a, b)| a + t * (b - a)),
        );
        let sol = solve_at(&mut prob, &x, 1, &bopts.cont.newton)?;
        let mu = multipliers(&sol.monodromy, omega)?;
        let state = sol.x.as_slice().to_vec();
        let seen = out.iter().any(|o| {
            orbit_distance(std::slice::from_ref(&state), std::slice::from_ref(&o.state))
                <= opts.same_tol
        });
        if !seen {
            out.push(OrbitAt {
                state,
                stable: mu.is_stable(),
                multipliers: mu.pairs(),
            });
        }
    }
    Ok(out)
}

/// A window `(from, to)` for each of the state coordinates `ix`, `iy` around the stable
/// orbits of `orbits` ([`window_of_states`] of their section states). `None` when no
/// orbit is stable.
pub fn window(orbits: &[OrbitAt], ix: usize, iy: usize) -> Option<[(f64, f64); 2]> {
    let stable: Vec<&[f64]> = orbits
        .iter()
        .filter(|o| o.stable)
        .map(|o| o.state.as_slice())
        .collect();
    window_of_states(&stable, ix, iy)
}

/// A window `(from, to)` for each of the state coordinates `ix`, `iy` around the
/// states: for each coordinate, the range of their values widened to 1.5 times its
/// spread, plus a margin on each side of `max(spread, scale, 1e-3)` with `scale` = 0.5
/// `|value|` at the largest (a single state gets a window of its own size around it).
/// `None` for no state.
pub fn window_of_states(states: &[&[f64]], ix: usize, iy: usize) -> Option<[(f64, f64); 2]> {
    if states.is_empty() {
        return None;
    }
    let range = |c: usize| {
        let (lo, hi) = states
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |r, x| {
                (r.0.min(x[c]), r.1.max(x[c]))
            });
        let spread = hi - lo;
        let scale = 0.5 * lo.abs().max(hi.abs());
        let margin = spread.max(scale).max(1e-3);
        (lo - 0.25 * spread - margin, hi + 0.25 * spread + margin)
    };
    Some([range(ix), range(iy)])
}
