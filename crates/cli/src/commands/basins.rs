//! `geardyn basins`: basins of attraction at one W. The grid of initial states (rows
//! in parallel) and the grouping into distinct attractors come from
//! `geardyn_analysis::basins`; the window, when `--x`/`--y` are not given, from the
//! period-1 branch through W. JSON, and an SVG drawn from the JSON document (so
//! `geardyn merge --svg` draws the same picture from shards).

use super::{done, progress, require_damping, setup, tick, Solver};
use crate::args::BasinsArgs;
use crate::error::{CliError, CliResult};
use crate::output::{DefaultFormat, Emit};
use crate::shard::{units, DocSchema, Shard};
use geardyn_analysis::basins::{
    basin_rows, group, orbits_at, window, BasinAttractor, BasinOptions, BasinRow, OrbitAt,
};
use geardyn_analysis::regime::GridAxis;
use geardyn_cont::shooting::NewtonOptions;
use geardyn_model::{show, GearSystem, Model, ModelKind};
use serde::{Deserialize, Serialize};

/// Schema name of the basins output.
pub(crate) const BASINS_SCHEMA: &str = "geardyn.basins";

/// Settings of the basin map beyond the solver's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct BasinSettings {
    /// Relative tolerance for two orbits to be the same attractor (from `steady.tol`).
    pub same_tol: f64,
    /// The confirming Newton shot.
    pub newton: NewtonOptions,
    /// `given` (`--x`, `--y`) or `branch` (around the stable orbits of the branch).
    pub window: String,
}

/// The basins document (written by `basins`, read back by `merge`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct BasinsDoc {
    pub schema: DocSchema,
    pub case: String,
    pub model: ModelKind,
    /// The parameters, W included.
    pub params: Model,
    pub solver: Solver,
    pub options: BasinSettings,
    /// The mesh frequency W.
    pub omega: f64,
    /// Horizontal axis: a state coordinate (`p`, `dp`, `y1`, ...).
    pub x: GridAxis,
    /// Vertical axis: a state coordinate.
    pub y: GridAxis,
    /// The period-1 orbits at W on the branch the window was chosen from (window
    /// `branch` only).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub branch_orbits: Option<Vec<OrbitAt>>,
    /// This document's part of a sharded run (absent for a whole run).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub shard: Option<Shard>,
    /// `ok`, or `failed` with `failure`.
    pub status: String,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub failure: Option<String>,
    /// The grid rows computed, in increasing j: `rows[j].points[i]` started at
    /// `(x_i, y_j)`.
    pub rows: Vec<BasinRow>,
    /// The distinct attractors with their basin fractions (`null` on a shard: the
    /// grouping needs the whole grid, `geardyn merge` does it).
    pub attractors: Option<Vec<BasinAttractor>>,
    /// `grid[j][i]`: the attractor of the point `(x_i, y_j)` (`null` on a shard).
    pub grid: Option<Vec<Vec<usize>>>,
    /// How a physical-unit case was made dimensionless.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub physical: Option<crate::cases::Physical>,
}

impl BasinsDoc {
    /// The analysis options of the document.
    pub fn basin_options(&self) -> BasinOptions {
        BasinOptions {
            flow: self.solver.flow.clone(),
            steady: self.solver.steady.clone(),
            same_tol: self.options.same_tol,
            newton: self.options.newton.clone(),
        }
    }

    /// Group the (complete) rows into attractors.
    pub fn group(&mut self) -> CliResult<()> {
        let b = group(&self.params, &self.rows, &self.basin_options()).map_err(|e| {
            CliError::SolverFailure(format!(
                "basins: grouping the attractors: {}",
                geardyn_analysis::chain_message(&e)
            ))
        })?;
        self.attractors = Some(b.attractors);
        self.grid = Some(b.grid);
        Ok(())
    }
}

/// An axis of `--x` / `--y`: coordinate name, range and the point count if given.
pub(crate) type AxisSpec = (String, f64, f64, Option<usize>);

/// `NAME:FROM:TO:N` (or `NAME:FROM:TO`, the count then from `--grid`) of `--x` / `--y`,
/// `NAME` a coordinate of the model's state.
pub(crate) fn parse_axis(flag: &str, spec: &str, sys: &GearSystem) -> CliResult<AxisSpec> {
    let (name, from, to, count) = super::parse_axis_spec(flag, spec, "p:-1:1:41")?;
    let names = sys.state_names();
    let idx = sys.state_index(&name).ok_or_else(|| {
        CliError::BadInput(format!(
            "{flag} {spec:?}: unknown coordinate `{name}`: the {}-DOF model's state has {}",
            sys.dof(),
            names.join(", ")
        ))
    })?;
    Ok((names[idx].clone(), from, to, count))
}

/// `NX:NY` of `--grid`.
pub(crate) fn parse_grid(spec: &str) -> CliResult<(usize, usize)> {
    super::parse_grid_spec(spec, "41:41")
}

pub(crate) fn run(a: &BasinsArgs) -> CliResult<()> {
    let emit = Emit::of(&a.common, DefaultFormat::Json)?;
    let (mut case, solver, physical) = setup(&a.common, Some(&a.steady))?;
    crate::render::check_picture(
        a.svg.as_deref(),
        a.png,
        a.common.out.as_deref(),
        &[&a.common.case],
    )?;
    case.params = case
        .params
        .with("omega", a.omega)
        .map_err(|e| CliError::BadInput(format!("--omega {}: {e}", show(a.omega))))?;
    require_damping(&case)?;
    let sys = GearSystem::new(&case.params)?;
    let (nx, ny) = parse_grid(&a.grid)?;
    let shard = Shard::from_arg(a.shard.as_deref())?;
    emit.json_only_for_shards(shard.is_some())?;
    if a.svg.is_some() && shard.is_some_and(|s| s.n > 1) {
        return Err(CliError::BadInput(
            "--svg with --shard: a shard holds part of the grid; draw the SVG with `geardyn merge --svg`"
                .into(),
        ));
    }
    let opts = BasinOptions::new(solver.flow.clone(), solver.steady.clone());
    let given = match (&a.x, &a.y) {
        (Some(x), Some(y)) => Some((parse_axis("--x", x, &sys)?, parse_axis("--y", y, &sys)?)),
        (None, None) => None,
        _ => {
            return Err(CliError::BadInput(
                "--x and --y go together: give both, or neither (a window around the branch's stable orbits)"
                    .into(),
            ))
        }
    };
    let (x, y, branch_orbits) = match given {
        Some(((xn, x0, x1, cx), (yn, y0, y1, cy))) => {
            if xn == yn {
                return Err(CliError::BadInput(format!(
                    "--x and --y are both `{xn}`: choose two different coordinates"
                )));
            }
            (
                GridAxis::new(&xn, x0, x1, cx.unwrap_or(nx)),
                GridAxis::new(&yn, y0, y1, cy.unwrap_or(ny)),
                None,
            )
        }
        None => {
            let names = sys.state_names();
            // the mesh coordinate p and its velocity dp
            let (ix, iy) = (sys.mesh_coord(), sys.dof() + sys.mesh_coord());
            let range = case.default_omega_range().ok_or_else(|| {
                CliError::BadInput(
                    "--x and --y are required: the case has no omega_range (or figure.omega_range) for the branch that picks the window"
                        .into(),
                )
            })?;
            let range = (range[0].min(a.omega), range[1].max(a.omega));
            let orbits = orbits_at(&case.params, range, &opts).map_err(|e| {
                CliError::SolverFailure(format!(
                    "basins: the branch that picks the window (give --x and --y instead): {}",
                    geardyn_analysis::chain_message(&e)
                ))
            })?;
            let [(x0, x1), (y0, y1)] = window(&orbits, ix, iy).ok_or_else(|| {
                CliError::SolverFailure(format!(
                    "basins: no stable period-1 orbit at W = {} on the branch over {}..{}: give --x and --y",
                    show(a.omega),
                    show(range.0),
                    show(range.1)
                ))
            })?;
            (
                GridAxis::new(&names[ix], x0, x1, nx),
                GridAxis::new(&names[iy], y0, y1, ny),
                Some(orbits),
            )
        }
    };
    let rows = units(shard, y.n);
    let bar = progress("basins", rows.len() as u64, "grid rows");
    let results = basin_rows(&case.params, &x, &y, &rows, &opts, &|| tick(&bar));
    done(bar);
    let mut doc = BasinsDoc {
        schema: DocSchema::new(BASINS_SCHEMA, 1),
        case: case.name.clone(),
        model: case.model,
        params: case.params.clone(),
        solver,
        options: BasinSettings {
            same_tol: opts.same_tol,
            newton: opts.newton.clone(),
            window: if branch_orbits.is_some() {
                "branch".into()
            } else {
                "given".into()
            },
        },
        omega: a.omega,
        x,
        y,
        branch_orbits,
        shard,
        status: "ok".into(),
        failure: None,
        rows: Vec::new(),
        attractors: None,
        grid: None,
        physical,
    };
    for r in results {
        match r {
            Ok(row) => doc.rows.push(row),
            Err(f) if f.error.is_bad_input() => return Err((*f.error).into()),
            Err(f) if doc.failure.is_none() => {
                doc.failure = Some(format!(
                    "grid point (i = {}, j = {}) at {} = {}, {} = {}: {}",
                    f.i,
                    f.j,
                    doc.x.name,
                    show(f.x),
                    doc.y.name,
                    show(f.y),
                    geardyn_analysis::chain_message(&*f.error)
                ));
            }
            Err(_) => {}
        }
    }
    if let Some(reason) = doc.failure.clone() {
        doc.status = "failed".into();
        emit.write(&doc)?;
        return Err(CliError::SolverFailure(format!("basins: {reason}")));
    }
    if shard.is_none() {
        if let Err(e) = doc.group() {
            doc.status = "failed".into();
            doc.failure = Some(e.message());
            emit.write(&doc)?;
            return Err(e);
        }
    }
    emit.write(&doc)?;
    if let Some(path) = &a.svg {
        crate::render::basins::write_svg(&doc, path, a.png)?;
    }
    Ok(())
}
