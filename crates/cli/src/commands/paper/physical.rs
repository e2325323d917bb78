//! `paper 15` ... `paper 19`: the physical figures' output document and picture.

use super::{status, write_figure};
use crate::commands::Solver;
use crate::error::CliResult;
use crate::output::Schema;
use crate::render;
use geardyn_analysis::paper::physical::{physical_figure_with, PhysCurve, PHYSICAL_RANGE};
use geardyn_model::physical::{Comparison, Conversion, PhysicalCase};
use geardyn_model::Params;
use serde::Serialize;
use std::path::Path;

#[derive(Serialize)]
struct PhysDoc<'a> {
    schema: Schema,
    figure: u32,
    case: &'a str,
    title: &'a str,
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
    assumptions: &'a [String],
    experiment: &'static str,
    /// The converted parameters (eps = 0; each curve sets its harmonics).
    params: &'a Params,
    solver: &'a Solver,
    status: &'static str,
    omega_range: [f64; 2],
    step: f64,
    curves: &'a [PhysCurve],
}

/// Compute physical figure `number` from `pc` and write `figNN.json` and `figNN.svg`.
pub(super) fn physical(
    number: u32,
    pc: &PhysicalCase,
    solver: &Solver,
    step: f64,
    out: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> CliResult<usize> {
    let fig = physical_figure_with(number, pc, solver, step, progress)?;
    let failures = fig.failures();
    let doc = PhysDoc {
        schema: Schema {
            name: "geardyn.paper",
            version: 1,
        },
        figure: number,
        case: &pc.name,
        title: &fig.title,
        source: &pc.source,
        model: pc.model(),
        x_axis: if fig.rpm {
            "speed_rpm"
        } else {
            "mesh_frequency_hz"
        },
        y_axis: if fig.rpm {
            "dynamic_factor"
        } else {
            "dte_a_um"
        },
        conversion: &fig.conversion,
        comparison: &fig.comparison,
        assumptions: &fig.assumptions,
        experiment: "not drawn: the measured curves are not in the paper's text",
        params: &fig.params,
        solver,
        status: status(failures),
        omega_range: PHYSICAL_RANGE,
        step,
        curves: &fig.curves,
    };
    let svg = render::paper::physical(&fig)?;
    write_figure(out, &format!("fig{number:02}"), &doc, &svg)?;
    Ok(failures)
}
