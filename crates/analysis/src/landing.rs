//! Landing on an attractor: the march from a state to the steady motion, finished by
//! a shot onto the periodic orbit it settles on ([`settle`] for every sweep point,
//! [`land`] for the jumps).

use crate::branch::BranchOptions;
use crate::orbit::measure;
use crate::problem::{GearProblem, GearSummary};

use geardyn_cont::floquet::multipliers;
use geardyn_cont::shooting::{newton, NewtonOptions};
use geardyn_cont::{ContError, PeriodicProblem};
use geardyn_flow::{
    march_to_steady, Engine, Event, FlowError, FlowOptions, FlowState, Marcher, Periodicity,
    PwlSystem, Record, SteadyOptions,
};
use geardyn_model::GearSystem;
use nalgebra::{DMatrix, DVector};

/// Section samples repeating to this (relative) tolerance identify the attractor and its
/// period for [`settle`], which then shoots to the orbit instead of marching on.
const LAND_LOOSE: f64 = 1e-5;

/// Where a march from a state settles ([`settle`]).
#[derive(Debug, Clone)]
pub struct Settled {
    /// The state on the section: the orbit's point when the shot was kept, else where the
    /// march stopped.
    pub state: FlowState,
    /// Periodic with period k, or not (the march spent its budget).
    pub periodicity: Periodicity,
    /// Periods marched, plus one per Newton iteration of the shots tried.
    pub periods: usize,
    /// Relative residual `|x - phi_k(x)|_inf / (1 + |x|_inf)` of the orbit found by the
    /// shot; else the march's last relative repeat distance.
    pub residual: f64,
}

/// March `engine` from `start` to the steady state like
/// [`geardyn_flow::march_to_steady`], but once the section samples `k` periods apart
/// repeat to [`LAND_LOOSE`] (two consecutive tests), shoot: [`newton`] on the
/// `j`-period map (exact monodromy, the march's cells) from the current sample, for each
/// period `j` dividing `k` from the shortest, and past a period doubling (a real
/// multiplier below -1 at the last `j`) on the `2j`-period map. The first stable orbit
/// (Floquet multipliers inside the unit circle) is kept when it has no shorter period
/// (its samples `i < j` periods apart differ by more than `10 steady.tol`) and the march
/// is heading to it: the last three samples `j` periods apart follow the orbit's
/// linearized map, `x_m - x* = Phi (x_(m-j) - x*)` to 10% of `|x_(m-j) - x*|` (so they
/// converge to it; a march settling on a coexisting attractor nearby does not), or the
/// current sample is within `10 steady.tol` of it. A shot that fails lets the march go on, unchanged, and is tried again
/// once the march has run twice as long; a march that meets `steady.tol` or spends its
/// budget ends as `march_to_steady` does (a point that is not periodic keeps the march).
///
/// # Errors
/// Any [`FlowError`] of the march.
pub fn settle(
    engine: &mut Engine<'_, GearSystem>,
    start: FlowState,
    steady: &SteadyOptions,
    newton_opts: &NewtonOptions,
) -> Result<Settled, FlowError> {
    let loose = steady.tol.max(LAND_LOOSE);
    let mut march = Marcher::new(engine, start, steady)?;
    let mut from = 0;
    let mut newton_steps = 0;
    loop {
        match march.run(engine, Some((loose, from)))? {
            Event::Steady(s) => {
                return Ok(Settled {
                    state: s.state,
                    periodicity: s.periodicity,
                    periods: s.periods + newton_steps,
                    residual: s.residual,
                })
            }
            Event::Candidate { k } => {
                let (shot, steps) = shoot(engine, &march, k, steady, newton_opts);
                newton_steps += steps;
                if let Some((x, k, residual)) = shot {
                    let index = march.state().period_index;
                    return Ok(Settled {
                        state: engine.state(x.as_slice(), index)?,
                        periodicity: Periodicity::Periodic { period: k },
                        periods: march.periods() + newton_steps,
                        residual,
                    });
                }
                from = 2 * march.periods().max(8);
            }
        }
    }
}

/// Relative max-norm distance `|a - b|_inf / (1 + |b|_inf)`.
fn rel_dist(a: &[f64], b: &[f64]) -> f64 {
    let scale = 1.0 + b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
        / scale
}

/// The shot of [`settle`] from the march's current sample on the `k`-period map: the
/// orbit's point, its period and relative residual when every test passes, and the
/// Newton iterations spent.
fn shoot(
    engine: &mut Engine<'_, GearSystem>,
    march: &Marcher,
    k: usize,
    steady: &SteadyOptions,
    newton_opts: &NewtonOptions,
) -> (Option<(DVector<f64>, usize, f64)>, usize) {
    let sys = engine.system();
    let omega = sys.omega();
    let n = sys.n_phys();
    // the shot at this W with the march's cell count and cells
    let flow = FlowOptions {
        cells: Some(engine.n_cells()),
        ..engine.options().clone()
    };
    let Ok(mut prob) = GearProblem::new(sys.model(), "omega", flow) else {
        return (None, 0);
    };
    let props = engine.take_propagators();
    prob.held = Some((omega, props.clone()));
    engine.reuse_propagators(props);
    let x0 = DVector::from_column_slice(&march.state().z.as_slice()[..n]);
    let mut steps = 0;
    // the periods dividing k, then doublings past a period doubling
    let mut periods: Vec<usize> = (1..=k).filter(|j| k.is_multiple_of(*j)).collect();
    let mut i = 0;
    // a failed shot (diverged, singular), an unstable orbit or one the march is not
    // heading to leaves the next period to try, then the march to decide
    while i < periods.len() {
        let period = periods[i];
        i += 1;
        let Ok(sol) = newton(&mut prob, &x0, period, newton_opts) else {
            steps += newton_opts.max_iter;
            continue;
        };
        steps += sol.iterations;
        let Ok(mu) = multipliers(&sol.monodromy, omega) else {
            continue;
        };
        if mu.is_stable() {
            if is_attractor(engine, march, &sol.x, period, &sol.monodromy, steady) {
                let residual = sol.residual / (1.0 + sol.x.amax());
                return (Some((sol.x, period, residual)), steps);
            }
            continue;
        }
        // past a period doubling the attractor may be the doubled orbit
        let doubled = mu
            .values()
            .iter()
            .any(|m| m.re < -1.0 && m.im.abs() <= 1e-9);
        if doubled && i == periods.len() && 2 * period <= steady.max_subharmonic {
            periods.push(2 * period);
        }
    }
    (None, steps)
}

/// Whether the stable orbit through `x` (period `period`, monodromy `mono`) is the one
/// the march is settling on: no shorter period, and the march heading there (see
/// [`settle`]).
fn is_attractor(
    engine: &mut Engine<'_, GearSystem>,
    march: &Marcher,
    x: &DVector<f64>,
    period: usize,
    mono: &DMatrix<f64>,
    steady: &SteadyOptions,
) -> bool {
    let n = x.len();
    let scale = 1.0 + x.amax();
    // no shorter period: the orbit's samples over one period, from the engine
    let Ok(mut st) = engine.state(x.as_slice(), 0) else {
        return false;
    };
    for _ in 1..period {
        if engine.advance(&mut st, 1, Record::default()).is_err()
            || rel_dist(&st.z.as_slice()[..n], x.as_slice()) <= 10.0 * steady.tol
        {
            return false;
        }
    }
    // heading there: the last samples `period` apart follow the orbit's linearized map
    // over the last two steps (a march settling on another attractor nearby does not)
    let samples = march.samples();
    let len = samples.len();
    let off =
        |i: usize| DVector::from_iterator(n, samples[i].iter().zip(x.iter()).map(|(a, b)| a - b));
    let floor = 10.0 * steady.tol * scale;
    if off(len - 1).amax() <= floor {
        return true;
    }
    (1..=2).all(|step| {
        let Some(before) = len.checked_sub(1 + step * period) else {
            return false;
        };
        let (e1, e0) = (off(before + period), off(before));
        (&e1 - mono * &e0).amax() <= 0.1 * e0.amax() + floor
    })
}

/// The attractor reached by marching from `x0` (the engine's own choice of cells): its
/// section state, periodicity, and the [`GearSummary`] over its period (over
/// `max_subharmonic` periods when none was found). The march runs until the samples
/// repeat with some period `k` to [`LAND_LOOSE`]; [`newton`] on the `k`-period map
/// (exact monodromy, the march's cells) then converges to the orbit, kept when it is
/// stable (it is the attractor the march was settling on); otherwise the march goes on
/// to `steady.tol`. (The jumps' landings keep this older form of [`settle`], which
/// also marches a second budget when the first finds no period, so that their numbers
/// do not move.)
pub(crate) fn land(
    sys: &GearSystem,
    x0: &[f64],
    opts: &BranchOptions,
) -> Result<(Vec<f64>, Periodicity, GearSummary), ContError> {
    let omega = sys.omega();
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
    let first = march_to_steady(&mut engine, st, &loose).map_err(wrap)?;
    if let Periodicity::Periodic { period: k } = first.periodicity {
        // the shot at this W with the march's cell count and cells
        let flow = FlowOptions {
            cells: Some(engine.n_cells()),
            ..opts.flow.clone()
        };
        let mut prob = GearProblem::new(sys.model(), "omega", flow)?;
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
    let end = march_to_steady(&mut engine, first.state, &opts.steady).map_err(wrap)?;
    let k = match end.periodicity {
        Periodicity::Periodic { period } => period,
        Periodicity::NotPeriodic => opts.steady.max_subharmonic,
    };
    let x = end.state.z.as_slice()[..n].to_vec();
    let info = measure(&mut engine, end.state, k).map_err(wrap)?;
    Ok((x, end.periodicity, info.summary))
}
