//! The run behind `basins`: the CLI's checks of the two state axes, the basin grid at
//! the case's W, and the grouping into distinct attractors (`geardyn_analysis::basins`),
//! returned in the layout of the CLI's `geardyn.basins` document as JSON text.

use crate::errors::Failure;
use crate::maps::AxisArg;
use crate::runs::{head, merge, solver, steady_case};
use crate::{Opts, Sets};
use geardyn_analysis::basins::{axis_indices, basin_rows, group, BasinOptions};
use geardyn_analysis::regime::{GridAxis, MAX_GRID_POINTS};
use geardyn_model::GearSystem;
use serde_json::json;

/// Basins of attraction at the case's W over the state coordinates `x` × `y`.
pub fn basins(
    case: &str,
    sets: &Sets,
    opts: Opts,
    x: &AxisArg,
    y: &AxisArg,
) -> Result<String, Failure> {
    let case = steady_case(case, sets)?;
    let solver = solver(opts)?;
    let xa = GridAxis::new(&x.0, x.1, x.2, x.3);
    let ya = GridAxis::new(&y.0, y.1, y.2, y.3);
    for (flag, ax) in [("x", &xa), ("y", &ya)] {
        ax.validate(flag, MAX_GRID_POINTS)
            .map_err(|e| Failure::Input(e.to_string()))?;
    }
    axis_indices(&GearSystem::new(&case.params)?, &xa, &ya)?;
    let bopts = BasinOptions::new(solver.flow.clone(), solver.steady.clone());
    let all: Vec<usize> = (0..ya.n).collect();
    let mut rows = Vec::with_capacity(ya.n);
    for r in basin_rows(&case.params, &xa, &ya, &all, &bopts, &|| {}) {
        match r {
            Ok(row) => rows.push(row),
            Err(f) if f.error.is_bad_input() => return Err((*f.error).into()),
            Err(f) => {
                return Err(Failure::Solver(format!(
                    "basins: grid point (i = {}, j = {}) at {} = {}, {} = {}: {}",
                    f.i,
                    f.j,
                    xa.name,
                    f.x,
                    ya.name,
                    f.y,
                    geardyn_analysis::chain_message(&*f.error)
                )))
            }
        }
    }
    let b = group(&case.params, &rows, &bopts)?;
    let doc = head("geardyn.basins", &case, &solver)?;
    let rest = json!({
        "options": bopts,
        "omega": case.params.omega(),
        "x": xa,
        "y": ya,
        "status": "ok",
        "attractors": b.attractors,
        "grid": b.grid,
    });
    merge(doc, &rest)
}
