//! The two-parameter runs behind `floquet_map` and `chart`: the CLI's checks of the
//! axes (every grid value through `Model::with`, named by the keyword it came from),
//! then the analysis, returning the CLI's document layout as JSON text.

use crate::errors::Failure;
use crate::runs::{head, merge, solver, steady_case};
use crate::{Opts, Sets};
use geardyn_analysis::floquet_map::{check_axes, floquet_map as run_map};
use geardyn_analysis::regime::{
    check_grid_points, regime_rows, RegimeOptions, MAX_BASIN_STARTS, MAX_GRID_POINTS, MAX_STARTS,
};
use geardyn_analysis::{trace_curves, CurveOptions};
use geardyn_model::Model;
use geardyn_stability::{Axis, MapOptions, MAX_AXIS_POINTS};
use serde_json::json;

/// `(name, from, to, n)` of one axis, as the Python layer passes it.
pub type AxisArg = (String, f64, f64, usize);

fn input(msg: String) -> Failure {
    Failure::Input(msg)
}

/// The axis of keyword `flag`, validated (points, finite and increasing range) and its
/// name checked to be a parameter of the case.
fn axis(flag: &str, a: &AxisArg, params: &Model, max: usize) -> Result<Axis, Failure> {
    let ax = Axis::new(&a.0, a.1, a.2, a.3);
    ax.validate(flag, max).map_err(|e| input(e.to_string()))?;
    params
        .get(&ax.name)
        .map_err(|e| input(format!("{flag}: {e}")))?;
    Ok(ax)
}

fn two_names(x: &Axis, y: &Axis) -> Result<(), Failure> {
    if x.name == y.name {
        return Err(input(format!(
            "x and y are both `{}`: choose two different parameters",
            x.name
        )));
    }
    Ok(())
}

/// The Floquet map of the case's linear time-varying system over `x` × `y`.
pub fn floquet_map(
    case: &str,
    sets: &Sets,
    x: &AxisArg,
    y: &AxisArg,
    boundaries: bool,
) -> Result<String, Failure> {
    let case = crate::cases::resolve(case, sets)?;
    let xa = axis("x", x, &case.params, MAX_AXIS_POINTS)?;
    let ya = axis("y", y, &case.params, MAX_AXIS_POINTS)?;
    two_names(&xa, &ya)?;
    check_axes(&case.params, [("x", &xa), ("y", &ya)])?;
    let opts = MapOptions {
        boundaries,
        ..MapOptions::default()
    };
    let map = run_map(&case.params, &xa, &ya, &opts)?;
    let doc = json!({
        "schema": {"name": "geardyn.floquet_map", "version": 1},
        "case": case.name,
        "model": case.model,
        "params": case.params,
        "options": opts,
    });
    let serde_json::Value::Object(mut doc) = doc else {
        return Err(Failure::Solver("document head is not an object".into()));
    };
    let mut fields = match serde_json::to_value(&map) {
        Ok(serde_json::Value::Object(m)) => m,
        _ => return Err(Failure::Solver("serialising the map".into())),
    };
    fields.remove("schema");
    doc.extend(fields);
    crate::to_json(&doc)
}

/// The regime chart: the regime grid by sweeps and (with `curves`) the curves of
/// special points; `seeds` and `levels` as in [`CurveOptions`] (empty: the defaults);
/// `starts` as [`RegimeOptions::starts`] and [`RegimeOptions::basin_starts`];
/// `max_period` as [`CurveOptions::max_period`].
#[allow(clippy::too_many_arguments)]
pub fn chart(
    case: &str,
    sets: &Sets,
    opts: Opts,
    x: &AxisArg,
    y: &AxisArg,
    curves: bool,
    seeds: Vec<f64>,
    levels: Vec<f64>,
    starts: usize,
    basin_starts: usize,
    max_period: usize,
) -> Result<String, Failure> {
    let case = steady_case(case, sets)?;
    let xa = axis("x", x, &case.params, MAX_GRID_POINTS)?;
    let ya = axis("y", y, &case.params, MAX_GRID_POINTS)?;
    two_names(&xa, &ya)?;
    check_grid_points(&case.params, &xa, &ya)
        .map_err(|f| input(f.message(&xa, &ya, ["x", "y"])))?;
    let solver = solver(opts)?;
    if starts > MAX_STARTS {
        return Err(input(format!(
            "starts {starts}: at most {MAX_STARTS} starting states per cell"
        )));
    }
    if basin_starts > MAX_BASIN_STARTS {
        return Err(input(format!(
            "basin_starts {basin_starts}: at most a {MAX_BASIN_STARTS} x {MAX_BASIN_STARTS} grid per cell"
        )));
    }
    let ropts = RegimeOptions {
        flow: solver.flow.clone(),
        steady: solver.steady.clone(),
        starts,
        basin_starts,
        ..RegimeOptions::default()
    };
    let copts = curves.then(|| {
        let mut c = CurveOptions::default();
        c.branch.flow = solver.flow.clone();
        c.branch.steady = solver.steady.clone();
        c.seed_values = seeds;
        c.levels = levels;
        c.max_period = max_period;
        c
    });
    if let Some(c) = &copts {
        c.validate()
            .map_err(|e| input(geardyn_analysis::chain_message(&e)))?;
    }
    let all: Vec<usize> = (0..ya.n).collect();
    let mut rows = Vec::new();
    let mut failure = None;
    for r in regime_rows(&case.params, &xa, &ya, &all, &ropts, &|| {}) {
        match r {
            Ok(row) => rows.push(row),
            Err(f) if failure.is_none() => {
                failure = Some(json!({
                    "stage": "grid",
                    "row": f.j,
                    "reason": format!(
                        "row {} ({} = {}): {} sweep at {} = {}: {}",
                        f.j, ya.name, f.y, f.direction, xa.name, f.x,
                        geardyn_analysis::chain_message(&f.error)
                    ),
                }));
            }
            Err(_) => {}
        }
    }
    let mut set = None;
    if let (Some(c), None) = (&copts, &failure) {
        match trace_curves(
            &case.params,
            (&xa.name, xa.from, xa.to),
            (&ya.name, ya.from, ya.to),
            c,
        ) {
            Ok(s) => set = Some(s),
            Err(e) if e.is_bad_input() => return Err(e.into()),
            Err(e) => {
                failure = Some(json!({
                    "stage": "curves",
                    "reason": format!("tracing the curves: {}", geardyn_analysis::chain_message(&e)),
                }));
            }
        }
    }
    let mut doc = head("geardyn.chart", &case, &solver)?;
    doc.insert(
        "options".into(),
        json!({"same_tol": ropts.same_tol, "starts": ropts.starts, "basin_starts": ropts.basin_starts, "curves": copts.is_some(), "curve_options": copts}),
    );
    let rest = json!({
        "x": xa,
        "y": ya,
        "status": if failure.is_some() { "failed" } else { "ok" },
        "failure": failure,
        "rows": rows,
        "curves": set,
    });
    merge(doc, &rest)
}
