//! The W branch of period-1 orbits of a figure, and its jumps.

use crate::Solver;
use crate::{core_branch, jumps_of, to_branch, Branch, BranchOptions, Jump};
use geardyn_model::{Model, Params};

/// A figure's branch ends as `unbounded` once its section state exceeds this times
/// `1 + b`.
const UNBOUNDED_NORM: f64 = 20.0;

/// The branch of `p` over W in `range` and its jumps, or why it failed.
pub(super) fn figure_branch(
    p: &Params,
    range: [f64; 2],
    max_steps: usize,
    solver: &Solver,
) -> Result<(Branch, Vec<Jump>), String> {
    let mut opts = BranchOptions {
        flow: solver.flow.clone(),
        steady: solver.steady.clone(),
        period: 1,
        ..BranchOptions::default()
    };
    opts.cont.max_steps = max_steps;
    // a branch climbing to infinite amplitude (towards a parametric instability of the
    // linear system with both flanks in contact) ends far beyond any plotted amplitude
    opts.cont.max_norm = Some(UNBOUNDED_NORM * (1.0 + p.mesh.b));
    let model = Model::from(p);
    let res = core_branch(&model, "omega", range[0], range[1], &opts).and_then(|core| {
        let jumps = jumps_of(&model, &core, &opts)?;
        Ok((
            to_branch("omega", range[0], range[1], &core, opts.cont.newton.tol),
            jumps,
        ))
    });
    res.map_err(|e| e.to_string())
}
