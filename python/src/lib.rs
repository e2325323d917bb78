//! `geardyn._native`: the Rust side of the `geardyn` Python package.
//!
//! Each function takes a case (a shipped name such as `fig04`, a path, or JSON text)
//! with `NAME=VALUE` overrides, runs the analysis with the GIL released, and returns
//! the result as JSON text in the layout of the CLI's documents; the Python layer
//! (`geardyn/__init__.py`) turns series into numpy arrays.

mod basin_map;
mod cases;
mod errors;
mod maps;
mod runs;

use errors::{Failure, SolverError};
use pyo3::prelude::*;
use serde::Serialize;

type Sets = Vec<(String, f64)>;
/// `(tol, steady_tol, max_periods)`.
type Opts = (f64, f64, usize);

fn to_json<T: Serialize>(v: &T) -> Result<String, Failure> {
    serde_json::to_string(v).map_err(|e| Failure::Solver(format!("serialising the result: {e}")))
}

/// Run `f` without the GIL, so other Python threads go on meanwhile.
fn detached<F>(py: Python<'_>, f: F) -> PyResult<String>
where
    F: FnOnce() -> Result<String, Failure> + Send,
{
    py.detach(f).map_err(PyErr::from)
}

/// Names of the shipped cases.
#[pyfunction]
fn case_names() -> Vec<&'static str> {
    cases::cases().into_iter().map(|(n, _)| n).collect()
}

/// The case (name, path or JSON text) with `sets` applied, as JSON text.
#[pyfunction]
fn load_case(py: Python<'_>, case: String, sets: Sets) -> PyResult<String> {
    detached(py, || to_json(&cases::resolve(&case, &sets)?))
}

/// Steady state and a sampled history at the case's W.
#[pyfunction]
fn simulate(
    py: Python<'_>,
    case: String,
    sets: Sets,
    opts: Opts,
    periods: usize,
    samples: usize,
    transient: bool,
) -> PyResult<String> {
    detached(py, || {
        runs::simulate(&case, &sets, opts, periods, samples, transient)
    })
}

/// Carry-sweeps in W: `direction` is `up`, `down` or `both`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    case: String,
    sets: Sets,
    opts: Opts,
    from: Option<f64>,
    to: Option<f64>,
    step: f64,
    direction: String,
) -> PyResult<String> {
    detached(py, || {
        runs::sweep(&case, &sets, opts, from, to, step, &direction)
    })
}

/// The branch of periodic orbits in `param` over `[from, to]`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn branch(
    py: Python<'_>,
    case: String,
    sets: Sets,
    opts: Opts,
    from: Option<f64>,
    to: Option<f64>,
    param: String,
    period: usize,
) -> PyResult<String> {
    detached(py, || {
        runs::branch(&case, &sets, opts, from, to, &param, period)
    })
}

/// The period-doubling cascade in `param` over `[from, to]` down to `depth` levels.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn cascade(
    py: Python<'_>,
    case: String,
    sets: Sets,
    opts: Opts,
    from: Option<f64>,
    to: Option<f64>,
    param: String,
    period: usize,
    depth: usize,
) -> PyResult<String> {
    detached(py, || {
        runs::cascade(&case, &sets, opts, from, to, &param, period, depth)
    })
}

/// The jumps of the W range (the figure's range by default).
#[pyfunction]
fn jumps(
    py: Python<'_>,
    case: String,
    sets: Sets,
    opts: Opts,
    from: Option<f64>,
    to: Option<f64>,
) -> PyResult<String> {
    detached(py, || runs::jumps(&case, &sets, opts, from, to))
}

/// The Floquet map of the case's linear time-varying system over the axes
/// `(name, from, to, n)`.
#[pyfunction]
fn floquet_map(
    py: Python<'_>,
    case: String,
    sets: Sets,
    x: maps::AxisArg,
    y: maps::AxisArg,
    boundaries: bool,
) -> PyResult<String> {
    detached(py, || maps::floquet_map(&case, &sets, &x, &y, boundaries))
}

/// The regime chart over the axes `(name, from, to, n)`: grid and curves.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn chart(
    py: Python<'_>,
    case: String,
    sets: Sets,
    opts: Opts,
    x: maps::AxisArg,
    y: maps::AxisArg,
    curves: bool,
    seeds: Vec<f64>,
    levels: Vec<f64>,
    starts: usize,
    basin_starts: usize,
    max_period: usize,
) -> PyResult<String> {
    detached(py, || {
        maps::chart(
            &case,
            &sets,
            opts,
            &x,
            &y,
            curves,
            seeds,
            levels,
            starts,
            basin_starts,
            max_period,
        )
    })
}

/// Basins of attraction at the case's W over two state coordinates `(name, from, to, n)`.
#[pyfunction]
fn basins(
    py: Python<'_>,
    case: String,
    sets: Sets,
    opts: Opts,
    x: maps::AxisArg,
    y: maps::AxisArg,
) -> PyResult<String> {
    detached(py, || basin_map::basins(&case, &sets, opts, &x, &y))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SolverError", m.py().get_type::<SolverError>())?;
    m.add_function(wrap_pyfunction!(case_names, m)?)?;
    m.add_function(wrap_pyfunction!(load_case, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(branch, m)?)?;
    m.add_function(wrap_pyfunction!(cascade, m)?)?;
    m.add_function(wrap_pyfunction!(jumps, m)?)?;
    m.add_function(wrap_pyfunction!(floquet_map, m)?)?;
    m.add_function(wrap_pyfunction!(chart, m)?)?;
    m.add_function(wrap_pyfunction!(basins, m)?)?;
    Ok(())
}
