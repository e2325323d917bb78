//! Landing on an attractor: the march from a state to the steady motion, finished by
//! a shot onto the periodic orbit it settles on.

use crate::branch::BranchOptions;
use crate::orbit::measure;
use crate::problem::{GearProblem, GearSummary};
use geardyn_cont::floquet::multipliers;
use geardyn_cont::shooting::newton;
use geardyn_cont::{ContError, PeriodicProblem};
use geardyn_flow::{Engine, FlowOptions, PwlSystem, SteadyOptions};
use geardyn_model::GearSystem;
use nalgebra::DVector;

/// Section samples repeating to this (relative) tolerance identify the attractor and its
/// period for [`land`], which then shoots to the orbit instead of marching on.
const LAND_LOOSE: f64 = 1e-5;

/// The attractor reached by marching from `x0` (the engine's own choice of cells): its
/// section state, periodicity, and the [`GearSummary`] over its period (over
/// `max_subharmonic` periods when none was found). The march runs until the samples
/// repeat with some period `k` to [`LAND_LOOSE`]; [`newton`] on the `k`-period map
/// (exact monodromy, the march's cells) then converges to the orbit, kept when it is
/// stable (it is the attractor the march was settling on); otherwise the march goes on
/// to `steady.tol`.
pub(crate) fn land(
    sys: &GearSystem,
    x0: &[f64],
    opts: &BranchOptions,
) -> Result<(Vec<f64>, geardyn_flow::Periodicity, GearSummary), ContError> {
    use geardyn_flow::Periodicity;
    let omega = sys.params().mesh.omega;
    let wrap = |source| ContError::Flow {
        param: omega,
        source,
    };
    let n = sys.n_phys();
    let mut engine = Engine::new(sys, opts.flow.clone()).map_err(wrap)?;
    let st = engine.state(x0, 0).map_err(wrap)?;
    let loose = SteadyOptions {
        tol: opts.steady.tol.max(LAND_LOOSE),
        ..opts.steady.clone()
    };
    let first = geardyn_flow::march_to_steady(&mut engine, st, &loose).map_err(wrap)?;
    if let Periodicity::Periodic { period: k } = first.periodicity {
        // the shot at this W with the march's cell count and cells
        let flow = FlowOptions {
            cells: Some(engine.n_cells()),
            ..opts.flow.clone()
        };
        let mut prob = GearProblem::new(sys.params(), "omega", flow)?;
        let props = engine.take_propagators();
        prob.held = Some((omega, props.clone()));
        engine.reuse_propagators(props);
        let x = DVector::from_column_slice(&first.state.z.as_slice()[..n]);
        // a failed shot (diverged, singular) or an unstable orbit leaves the march to decide
        if let Ok(sol) = newton(&mut prob, &x, k, &opts.cont.newton) {
            if multipliers(&sol.monodromy, omega).is_ok_and(|mu| mu.is_stable()) {
                let info = prob.orbit_info(&sol.x, k)?;
                return Ok((sol.x.as_slice().to_vec(), first.periodicity, info.summary));
            }
        }
    }
    let end =
        geardyn_flow::march_to_steady(&mut engine, first.state, &opts.steady).map_err(wrap)?;
    let k = match end.periodicity {
        Periodicity::Periodic { period } => period,
        Periodicity::NotPeriodic => opts.steady.max_subharmonic,
    };
    let x = end.state.z.as_slice()[..n].to_vec();
    let info = measure(&mut engine, end.state, k).map_err(wrap)?;
    Ok((x, end.periodicity, info.summary))
}
