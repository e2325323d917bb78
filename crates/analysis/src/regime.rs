//! Regime grids: the response regime of every cell of a two-parameter grid, by brute
//! force. For each row `y = y_j`, the parameter `x` is swept up and down over the grid
//! values, each point marched to its steady state from the previous point's final state
//! (the paper's sweep method, for any parameter name of [`Model::set`]). Each cell then
//! marches [`RegimeOptions::starts`] more starting states of its own ([`start_state`]: the
//! static state, then kicks of the mesh velocity), so attractors that neither sweep
//! meets are found too. The distinct attractors found at a cell are listed in
//! [`Cell::attractors`]; two are the same when both are periodic with the same period
//! and their `p_max`, `p_min`, `p_m` agree to `same_tol (1 + |p|)`, and every march that
//! did not become periodic is one class, `not_periodic` (two samples of one non-periodic
//! attractor differ anyway). A cell is classified by its attractors:
//!
//! - **contact**: the most severe contact pattern of them (`no_impact` <
//!   `single_sided` < `no_contact` < `double_sided`);
//! - **multi-valued**: more than one distinct attractor; unknown (`None`) when the only
//!   class is `not_periodic`; **sweeps differ**: the up and down sweeps' attractors
//!   differ (the paper's hysteresis between the jumps), unknown when neither is
//!   periodic;
//! - **periodicity**: `not_periodic` if one is not periodic, else `period_k` with the
//!   longest period, else `period_1_stable` (a marched steady state is an attractor,
//!   hence stable).
//!
//! Rows run in parallel (rayon); a row depends only on its own inputs, so the result does
//! not depend on the thread count.

use crate::basins::{initial_state, window_of_states};
use crate::response::{engine_near, settled_on, Contact, Response};
use crate::sweep::{sweep, SweepFailure, SweepSpec};
use crate::AnalysisError;
use geardyn_flow::{FlowOptions, Periodicity, PwlSystem, SteadyOptions};
use geardyn_model::{GearSystem, Model};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Most points per grid axis.
pub const MAX_GRID_POINTS: usize = 2000;

/// One grid axis: the workspace's one axis type ([`geardyn_stability::Axis`]: `n`
/// equally spaced values of parameter `name` from `from` to `to`, both included), here
/// with `name` a parameter of [`Model::set`] and `n` in 2 ..= [`MAX_GRID_POINTS`].
pub type GridAxis = geardyn_stability::Axis;

/// Settings of a regime grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimeOptions {
    /// Engine options of every march.
    pub flow: FlowOptions,
    /// Steady-state detection of every march.
    pub steady: SteadyOptions,
    /// Relative tolerance for two steady states to be the same attractor (default 1e-6:
    /// well above the march's repeat tolerance, far below the distance of coexisting
    /// orbits).
    pub same_tol: f64,
    /// Starting states marched at every cell beyond the two sweeps' ([`start_state`]:
    /// 0 = the sweeps only; default [`DEFAULT_STARTS`]: the static state and one kick
    /// each way).
    #[serde(default)]
    pub starts: usize,
    /// Side `n` of an `n x n` grid of starting states marched at every cell beyond the
    /// starts: the mesh displacement and velocity over the window that `basins` picks
    /// around the sweeps' attractors at the cell ([`window_of_states`]), the other
    /// coordinates static ([`basin_start_name`]; 0 = none, the default). A cell where
    /// neither sweep's attractor is periodic has no window and no basin starts.
    #[serde(default)]
    pub basin_starts: usize,
}

/// The starts of a cell by default: the static state and the mesh velocity kicked each
/// way ([`start_state`] 0, 1, 2).
pub const DEFAULT_STARTS: usize = 3;

/// Most starts per cell.
pub const MAX_STARTS: usize = 64;

/// Largest side of a cell's grid of basin starts ([`RegimeOptions::basin_starts`]).
pub const MAX_BASIN_STARTS: usize = 8;

/// The name of the basin start at `(i, j)` of a cell's grid: `basin i,j` (`i` along the
/// mesh displacement).
pub fn basin_start_name(i: usize, j: usize) -> String {
    format!("basin {i},{j}")
}

impl Default for RegimeOptions {
    fn default() -> Self {
        Self {
            flow: FlowOptions::default(),
            steady: SteadyOptions::default(),
            same_tol: 1e-6,
            starts: DEFAULT_STARTS,
            basin_starts: 0,
        }
    }
}

/// The name of start `k` ([`start_state`]): `rest`, `kick +1`, `kick -1`, `kick +2`, ...
pub fn start_name(k: usize) -> String {
    match k {
        0 => "rest".into(),
        _ => format!(
            "kick {}{}",
            if k % 2 == 1 { '+' } else { '-' },
            k.div_ceil(2)
        ),
    }
}

/// Start `k` of a cell: the static state, then (`k >= 1`) the static state with the mesh
/// velocity set to `+v, -v, +2v, -2v, ...` (`kick +m` is `+m v`), where
/// `v = W max(a, largest clearance half gap)` and `a` the larger amplitude of p of the
/// two sweeps' attractors at the cell: the velocity of a harmonic motion as large as
/// the larger orbit found (or as the gap), so the kicks reach the impacts on both
/// sides.
pub fn start_state(sys: &GearSystem, k: usize, amplitude: f64) -> Vec<f64> {
    let mut x = sys.static_state();
    if k > 0 {
        let gap = sys
            .clearances()
            .iter()
            .map(|c| c.half_gap)
            .fold(0.0, f64::max);
        let v = sys.omega() * amplitude.max(gap);
        let m = k.div_ceil(2) as f64;
        let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
        x[sys.dof() + sys.mesh_coord()] = sign * m * v;
    }
    x
}

/// The periodicity class of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CellPeriodicity {
    /// Every attractor found is a period-1 orbit.
    #[serde(rename = "period_1_stable")]
    Period1Stable,
    /// The longest period found is `k > 1` mesh periods.
    PeriodK {
        /// The period in mesh periods.
        k: usize,
    },
    /// An attractor did not repeat within the march budget.
    NotPeriodic,
}

/// One attractor reached at a cell (by the up or the down sweep).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attractor {
    /// `periodic` (with `period`) or `not_periodic`.
    #[serde(flatten)]
    pub periodicity: Periodicity,
    /// Contact pattern.
    pub contact: Contact,
    /// Amplitude of p.
    pub p_a: f64,
    /// Mean of p.
    pub p_m: f64,
    /// Max of p.
    pub p_max: f64,
    /// Min of p.
    pub p_min: f64,
}

impl Attractor {
    fn of(r: &Response) -> Self {
        Self {
            periodicity: r.periodicity,
            contact: r.contact,
            p_a: r.p_a,
            p_m: r.p_m,
            p_max: r.p_max,
            p_min: r.p_min,
        }
    }

    /// Same attractor, to `tol` relative (every non-periodic one is one class).
    fn same(&self, o: &Self, tol: f64) -> bool {
        if self.periodicity == Periodicity::NotPeriodic {
            return o.periodicity == Periodicity::NotPeriodic;
        }
        let scale = 1.0 + self.p_max.abs().max(self.p_min.abs());
        self.periodicity == o.periodicity
            && [
                (self.p_max, o.p_max),
                (self.p_min, o.p_min),
                (self.p_m, o.p_m),
            ]
            .iter()
            .all(|(a, b)| (a - b).abs() <= tol * scale)
    }
}

fn severity(c: Contact) -> u8 {
    match c {
        Contact::NoImpact => 0,
        Contact::SingleSided => 1,
        Contact::NoContact => 2,
        Contact::DoubleSided => 3,
    }
}

/// One distinct attractor of a cell and the starting states that reached it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellAttractor {
    /// The attractor (the first march that reached it).
    #[serde(flatten)]
    pub attractor: Attractor,
    /// The starting states that reached it, in the order marched: `up`, `down` (the
    /// sweeps), then the starts by [`start_name`].
    pub reached_from: Vec<String>,
}

/// The regime of one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The x value.
    pub x: f64,
    /// The most severe contact pattern of the attractors.
    pub contact: Contact,
    /// More than one distinct attractor was found (`null`: none periodic, so
    /// undecided).
    pub multi_valued: Option<bool>,
    /// The up and down sweeps reached different attractors: the hysteresis of the
    /// paper's sweeps, bounded by the jumps (`null`: neither periodic, so undecided).
    pub sweeps_differ: Option<bool>,
    /// Periodicity class.
    pub periodicity: CellPeriodicity,
    /// Reached by the up sweep.
    pub up: Attractor,
    /// Reached by the down sweep.
    pub down: Attractor,
    /// Every distinct attractor found (the up sweep's first), with the starting
    /// states that reached it.
    pub attractors: Vec<CellAttractor>,
}

/// Classify a cell from the steady states reached at it, `(name, response)` in the order
/// marched: the up sweep's, the down sweep's, then the starts'.
///
/// # Panics
/// When `reached` holds fewer than two responses (the up and the down sweep's come
/// first).
pub fn classify(x: f64, reached: &[(String, &Response)], opts: &RegimeOptions) -> Cell {
    let mut attractors: Vec<CellAttractor> = Vec::new();
    for (name, r) in reached {
        let a = Attractor::of(r);
        match attractors
            .iter_mut()
            .find(|c| c.attractor.same(&a, opts.same_tol))
        {
            Some(c) => c.reached_from.push(name.clone()),
            None => attractors.push(CellAttractor {
                attractor: a,
                reached_from: vec![name.clone()],
            }),
        }
    }
    let contact = attractors
        .iter()
        .map(|c| c.attractor.contact)
        .max_by_key(|&c| severity(c))
        .unwrap_or(Contact::NoImpact);
    let periods: Option<Vec<usize>> = attractors
        .iter()
        .map(|c| match c.attractor.periodicity {
            Periodicity::Periodic { period } => Some(period),
            Periodicity::NotPeriodic => None,
        })
        .collect();
    let multi_valued = match periods.as_deref() {
        None if attractors.len() == 1 => None,
        _ => Some(attractors.len() > 1),
    };
    let periodicity = match periods.and_then(|p| p.into_iter().max()) {
        Some(1) => CellPeriodicity::Period1Stable,
        Some(k) => CellPeriodicity::PeriodK { k },
        None => CellPeriodicity::NotPeriodic,
    };
    let (up, down) = (Attractor::of(reached[0].1), Attractor::of(reached[1].1));
    let sweeps_differ = match (up.periodicity, down.periodicity) {
        (Periodicity::NotPeriodic, Periodicity::NotPeriodic) => None,
        _ => Some(!up.same(&down, opts.same_tol)),
    };
    Cell {
        x,
        contact,
        multi_valued,
        sweeps_differ,
        periodicity,
        up,
        down,
        attractors,
    }
}

/// One grid row: `y = y_j`, every x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Row index j.
    pub j: usize,
    /// The y value.
    pub y: f64,
    /// The cells in increasing x.
    pub cells: Vec<Cell>,
}

/// A row that failed: which, and why.
#[derive(Debug)]
pub struct RowFailure {
    /// Row index.
    pub j: usize,
    /// The y value.
    pub y: f64,
    /// `up` or `down` (a sweep), or the start's name ([`start_name`]).
    pub direction: String,
    /// The x value of the failed point.
    pub x: f64,
    /// The failure at that point.
    pub error: AnalysisError,
}

/// The regime row `y = ys[j]`: sweep x up, then down, march the starts at each cell,
/// and classify each cell.
///
/// # Errors
/// [`RowFailure`] for the first point that fails.
// the failure carries the row's sweeps so far; one per row, so its size costs nothing
#[allow(clippy::result_large_err)]
pub fn regime_row(
    params: &Model,
    x: &GridAxis,
    y: &GridAxis,
    j: usize,
    opts: &RegimeOptions,
) -> Result<Row, RowFailure> {
    let (flow, steady) = (&opts.flow, &opts.steady);
    let yv = y.values()[j];
    let xs = x.values();
    // the row failure names the point itself: keep the point's own error
    let fail = |direction: &str, f: SweepFailure, order: &[f64]| RowFailure {
        j,
        y: yv,
        direction: direction.into(),
        x: order[f.points.len().min(order.len() - 1)],
        error: match f.error {
            AnalysisError::SweepPoint { source, .. } => *source,
            e => e,
        },
    };
    let mut base = params.clone();
    if let Err(error) = base.set(&y.name, yv) {
        return Err(RowFailure {
            j,
            y: yv,
            direction: "up".into(),
            x: xs[0],
            error: error.into(),
        });
    }
    let spec = SweepSpec {
        params: &base,
        param: &x.name,
        flow,
        steady,
    };
    let up = sweep(&spec, &xs, None, &mut || {}).map_err(|f| fail("up", f, &xs))?;
    let rev: Vec<f64> = xs.iter().rev().copied().collect();
    let mut down = sweep(&spec, &rev, None, &mut || {}).map_err(|f| fail("down", f, &rev))?;
    down.reverse();
    let mut cells = Vec::with_capacity(xs.len());
    let mut hint = None;
    for (&xv, (u, d)) in xs.iter().zip(up.iter().zip(&down)) {
        let started = starts_at(&base, (&x.name, xv), [u, d], opts, &mut hint).map_err(
            |(direction, error)| RowFailure {
                j,
                y: yv,
                direction,
                x: xv,
                error,
            },
        )?;
        let mut reached = vec![("up".to_string(), u), ("down".to_string(), d)];
        reached.extend(started.iter().map(|(k, r)| (k.clone(), r)));
        cells.push(classify(xv, &reached, opts));
    }
    Ok(Row { j, y: yv, cells })
}

/// The steady states reached from the starts `0..opts.starts` and the basin starts at
/// `name = value` ([`RegimeOptions`]), named, on one engine whose cell-count search
/// starts from `hint` (the last cell's count, which it then holds); `sweeps` are the up
/// and down sweeps' attractors at the cell; a failure names its start.
// one failure ends the row: its size costs nothing
#[allow(clippy::result_large_err)]
fn starts_at(
    base: &Model,
    (name, value): (&str, f64),
    sweeps: [&Response; 2],
    opts: &RegimeOptions,
    hint: &mut Option<usize>,
) -> Result<Vec<(String, Response)>, (String, AnalysisError)> {
    if opts.starts == 0 && opts.basin_starts == 0 {
        return Ok(Vec::new());
    }
    // a failure before the first march is the first start's
    let first = if opts.starts > 0 {
        start_name(0)
    } else {
        basin_start_name(0, 0)
    };
    let setup = |e: AnalysisError| (first.clone(), e);
    let p = base.with(name, value).map_err(|e| setup(e.into()))?;
    let sys = GearSystem::new(&p).map_err(|e| setup(e.into()))?;
    let wrap = AnalysisError::flow(sys.omega());
    let mut engine = engine_near(&sys, &opts.flow, *hint).map_err(|e| setup(wrap(e)))?;
    *hint = Some(engine.n_cells());
    let amplitude = sweeps[0].p_a.max(sweeps[1].p_a);
    let mut states: Vec<(String, Vec<f64>)> = (0..opts.starts)
        .map(|k| (start_name(k), start_state(&sys, k, amplitude)))
        .collect();
    let (ix, iy) = (sys.mesh_coord(), sys.dof() + sys.mesh_coord());
    let periodic: Vec<&[f64]> = sweeps
        .iter()
        .filter(|r| r.periodicity != Periodicity::NotPeriodic)
        .map(|r| r.state.as_slice())
        .collect();
    let n = opts.basin_starts;
    if let (true, Some([wx, wy])) = (n > 0, window_of_states(&periodic, ix, iy)) {
        let at = |(lo, hi): (f64, f64), i: usize| {
            if n == 1 {
                0.5 * (lo + hi)
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        };
        for j in 0..n {
            for i in 0..n {
                let x0 = initial_state(&sys, (ix, iy), at(wx, i), at(wy, j));
                states.push((basin_start_name(i, j), x0));
            }
        }
    }
    states
        .into_iter()
        .map(|(start, x0)| {
            match engine
                .state(&x0, 0)
                .and_then(|st| settled_on(&mut engine, st, &opts.steady))
            {
                Ok(r) => Ok((start, r.0)),
                Err(e) => Err((start, wrap(e))),
            }
        })
        .collect()
}

/// The rows `rows` of the regime grid, in parallel (rayon), in the order given;
/// `progress` is called after each row.
pub fn regime_rows(
    params: &Model,
    x: &GridAxis,
    y: &GridAxis,
    rows: &[usize],
    opts: &RegimeOptions,
    progress: &(dyn Fn() + Sync),
) -> Vec<Result<Row, RowFailure>> {
    rows.par_iter()
        // see regime_row: one failure per row
        .map(
            #[allow(clippy::result_large_err)]
            |&j| {
                let r = regime_row(params, x, y, j, opts);
                progress();
                r
            },
        )
        .collect()
}

/// Where [`check_grid_points`] found a grid value that is not a valid steady-state
/// case.
#[derive(Debug, Clone, PartialEq)]
pub enum GridCheckFailure {
    /// A value of the x axis (`on_x`) or of the y axis, with the other axis at its first
    /// value.
    Axis {
        /// The failing value is on the x axis (else on the y axis).
        on_x: bool,
        /// The failing value.
        value: f64,
        /// Why.
        why: String,
    },
    /// The grid point `(x, y)`.
    Point {
        /// Its x value.
        x: f64,
        /// Its y value.
        y: f64,
        /// Why.
        why: String,
    },
}

/// Every grid value through [`Model::with`], and positive damping (a regime grid needs
/// steady states): each axis's values with the other axis at its first value, then every
/// point. The front ends name the failure with their own flags.
///
/// # Errors
/// The first [`GridCheckFailure`].
pub fn check_grid_points(
    params: &Model,
    x: &GridAxis,
    y: &GridAxis,
) -> Result<(), GridCheckFailure> {
    let point = |sets: [(&str, f64); 2]| -> Result<(), String> {
        let p = params
            .with(sets[0].0, sets[0].1)
            .and_then(|p| p.with(sets[1].0, sets[1].1))
            .map_err(|e| e.to_string())?;
        p.check_damped().map_err(|e| e.to_string())
    };
    for (on_x, ax, other) in [(true, x, y), (false, y, x)] {
        for value in ax.values() {
            point([(&other.name, other.from), (&ax.name, value)])
                .map_err(|why| GridCheckFailure::Axis { on_x, value, why })?;
        }
    }
    for xv in x.values() {
        for yv in y.values() {
            point([(&x.name, xv), (&y.name, yv)]).map_err(|why| GridCheckFailure::Point {
                x: xv,
                y: yv,
                why,
            })?;
        }
    }
    Ok(())
}

impl GridCheckFailure {
    /// The message, naming the axes by `flags` (`["--x", "--y"]` on the command line).
    pub fn message(&self, x: &GridAxis, y: &GridAxis, flags: [&str; 2]) -> String {
        match self {
            Self::Axis { on_x, value, why } => {
                let (flag, ax) = if *on_x { (flags[0], x) } else { (flags[1], y) };
                format!(
                    "{flag} {}:{}:{}: at {} = {value}: {why}",
                    ax.name, ax.from, ax.to, ax.name
                )
            }
            Self::Point { x: xv, y: yv, why } => format!(
                "{}/{}: grid point {} = {xv}, {} = {yv}: {why}",
                flags[0], flags[1], x.name, y.name
            ),
        }
    }
}
