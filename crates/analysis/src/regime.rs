//! Regime grids: the response regime of every cell of a two-parameter grid, by brute
//! force. For each row `y = y_j`, the parameter `x` is swept up and down over the grid
//! values, each point marched to its steady state from the previous point's final state
//! (the paper's sweep method, for any parameter name of [`Model::set`]). A cell is
//! classified by the two attractors reached at it:
//!
//! - **contact**: the most severe contact pattern of the two (`no_impact` <
//!   `single_sided` < `no_contact` < `double_sided`);
//! - **multi-valued**: the up and down sweeps reached different attractors (different
//!   periodicity, or `p_max`, `p_min`, `p_m` differing by more than `same_tol (1 + |p|)`);
//!   unknown (`None`) when neither is periodic, since two samples of one non-periodic
//!   attractor differ anyway;
//! - **periodicity**: `not_periodic` if either is not periodic, else `period_k` with the
//!   larger period, else `period_1_stable` (a marched steady state is an attractor,
//!   hence stable).
//!
//! Rows run in parallel (rayon); a row depends only on its own inputs, so the result does
//! not depend on the thread count.

use crate::response::{Contact, Response};
use crate::sweep::{sweep, SweepFailure, SweepSpec};
use crate::AnalysisError;
use geardyn_flow::{FlowOptions, Periodicity, SteadyOptions};
use geardyn_model::Model;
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
}

impl Default for RegimeOptions {
    fn default() -> Self {
        Self {
            flow: FlowOptions::default(),
            steady: SteadyOptions::default(),
            same_tol: 1e-6,
        }
    }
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

    /// Same attractor, to `tol` relative.
    fn same(&self, o: &Self, tol: f64) -> bool {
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

/// The regime of one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The x value.
    pub x: f64,
    /// The most severe contact pattern of the attractors.
    pub contact: Contact,
    /// Up and down sweeps reached different attractors (`null`: both not periodic, so
    /// undecided).
    pub multi_valued: Option<bool>,
    /// Periodicity class.
    pub periodicity: CellPeriodicity,
    /// Reached by the up sweep.
    pub up: Attractor,
    /// Reached by the down sweep.
    pub down: Attractor,
}

/// Classify a cell from its up- and down-sweep steady states.
pub fn classify(x: f64, up: &Response, down: &Response, opts: &RegimeOptions) -> Cell {
    let (u, d) = (Attractor::of(up), Attractor::of(down));
    let contact = if severity(d.contact) > severity(u.contact) {
        d.contact
    } else {
        u.contact
    };
    let periodic = |a: &Attractor| match a.periodicity {
        Periodicity::Periodic { period } => Some(period),
        Periodicity::NotPeriodic => None,
    };
    let multi_valued = match (periodic(&u), periodic(&d)) {
        (None, None) => None,
        _ => Some(!u.same(&d, opts.same_tol)),
    };
    let periodicity = match (periodic(&u), periodic(&d)) {
        (Some(a), Some(b)) if a.max(b) == 1 => CellPeriodicity::Period1Stable,
        (Some(a), Some(b)) => CellPeriodicity::PeriodK { k: a.max(b) },
        _ => CellPeriodicity::NotPeriodic,
    };
    Cell {
        x,
        contact,
        multi_valued,
        periodicity,
        up: u,
        down: d,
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
    /// `up` or `down`.
    pub direction: &'static str,
    /// The x value of the failed point.
    pub x: f64,
    /// The failure at that point.
    pub error: AnalysisError,
}

/// The regime row `y = ys[j]`: sweep x up, then down, and classify each cell.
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
    let fail = |direction, f: SweepFailure, order: &[f64]| RowFailure {
        j,
        y: yv,
        direction,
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
            direction: "up",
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
    let cells = xs
        .iter()
        .zip(up.iter().zip(&down))
        .map(|(&xv, (u, d))| classify(xv, u, d, opts))
        .collect();
    Ok(Row { j, y: yv, cells })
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
