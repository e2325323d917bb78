//! Steady-state response of a gear model: march to the steady state, then measure one
//! orbit exactly (`p_a`, `p_m`, `p_max`, `p_min`, `p_rms`, the same for `y1`, `y2`;
//! dynamic factor; crossings per period; contact pattern), and sampled time histories.

use crate::landing::settle;
use crate::AnalysisError;
use geardyn_cont::shooting::NewtonOptions;
use geardyn_flow::measures::{coordinate_stats, sample};
use geardyn_flow::{
    march_to_steady, Crossing, Engine, FlowError, FlowOptions, FlowState, Periodicity, PwlSystem,
    Record, Steady, SteadyOptions,
};
use geardyn_model::GearSystem;
pub use geardyn_model::{contact_of, Contact};
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Amplitude, mean, extremes and rms of one coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measures {
    /// `(max - min) / 2`.
    pub a: f64,
    /// Time average.
    pub m: f64,
    /// Largest value.
    pub max: f64,
    /// Smallest value.
    pub min: f64,
    /// Root mean square.
    pub rms: f64,
}

/// The measured steady state at one parameter point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Response {
    /// Mesh frequency W.
    pub omega: f64,
    /// `periodic` (with `period`) or `not_periodic`.
    #[serde(flatten)]
    pub periodicity: Periodicity,
    /// Periods marched to reach it.
    pub periods_run: usize,
    /// Relative repeat distance of the section samples at the end of the march.
    pub residual: f64,
    /// Mesh coordinate p.
    pub p_a: f64,
    /// Mean of p.
    pub p_m: f64,
    /// Max of p.
    pub p_max: f64,
    /// Min of p.
    pub p_min: f64,
    /// RMS of p.
    pub p_rms: f64,
    /// Transverse coordinates (3-DOF only), in the same order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y1: Option<Measures>,
    /// See `y1`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub y2: Option<Measures>,
    /// Max over the orbit of the elastic mesh force `kappa(t) f_h(p)` over F_m
    /// (null when F_m = 0).
    pub dynamic_factor: Option<f64>,
    /// Backlash boundary crossings per mesh period on the measured orbit.
    pub crossings_per_period: f64,
    /// Contact pattern of the orbit.
    pub contact: Contact,
    /// Physical state `[q; q']` on the section at the start of the measured orbit.
    pub state: Vec<f64>,
}

/// Everything recorded over `periods` periods from `st`.
pub struct Orbit {
    /// Coordinate stats of q (in coordinate order), dynamic factor.
    pub stats: Vec<geardyn_flow::measures::CoordStats>,
    /// Max elastic mesh force over F_m.
    pub dynamic_factor: Option<f64>,
    /// Crossings.
    pub crossings: Vec<Crossing>,
    /// Contact pattern.
    pub contact: Contact,
}

/// Measure `periods` periods from `st` (left unchanged).
///
/// # Errors
/// Engine failures.
pub fn measure_orbit(
    engine: &mut Engine<'_, GearSystem>,
    st: &FlowState,
    periods: usize,
) -> Result<Orbit, FlowError> {
    let sys = engine.system();
    let mut s = st.clone();
    let adv = engine.advance(
        &mut s,
        periods,
        Record {
            segments: true,
            monodromy: false,
        },
    )?;
    let coords: Vec<usize> = (0..sys.dof()).collect();
    let fm = sys.mean_mesh_force();
    let force = |t: f64, q: &[f64]| sys.mesh_force(t, q);
    let (stats, fmax) = coordinate_stats(engine, &adv.segments, &coords, Some(&force))?;
    let contact = contact_of(sys, adv.segments.iter().map(|s| s.region));
    Ok(Orbit {
        stats,
        dynamic_factor: fmax.filter(|_| fm != 0.0).map(|f| f / fm),
        crossings: adv.crossings,
        contact,
    })
}

/// March from `x0` (physical state on the section t = 0) to the steady state, finished
/// by Newton on the periodic orbit the march settles on ([`settled_on`]), and measure
/// it.
///
/// # Errors
/// [`AnalysisError::FlowAt`] with the frequency, for any engine failure.
pub fn steady_response(
    sys: &GearSystem,
    x0: &[f64],
    flow: &FlowOptions,
    steady: &SteadyOptions,
) -> Result<Response, AnalysisError> {
    Ok(steady_response_near(sys, x0, flow, steady, None)?.0)
}

/// [`steady_response`] with the cell-count search started from `hint` (the count chosen
/// at a nearby parameter value, [`Engine::new_near`]: the same tolerance met by the same
/// estimate); also returns the count chosen, the hint of the next point of a sweep.
///
/// # Errors
/// As [`steady_response`].
pub fn steady_response_near(
    sys: &GearSystem,
    x0: &[f64],
    flow: &FlowOptions,
    steady: &SteadyOptions,
    hint: Option<usize>,
) -> Result<(Response, usize), AnalysisError> {
    let wrap = AnalysisError::flow(sys.omega());
    let mut engine = engine_near(sys, flow, hint).map_err(&wrap)?;
    let st = engine.state(x0, 0).map_err(&wrap)?;
    let r = settled_on(&mut engine, st, steady).map_err(&wrap)?.0;
    Ok((r, engine.n_cells()))
}

/// An engine whose cell-count search starts from `hint` when there is one
/// ([`Engine::new_near`]), else from the oscillation floor ([`Engine::new`]).
///
/// # Errors
/// As [`Engine::new`].
pub(crate) fn engine_near<'s>(
    sys: &'s GearSystem,
    flow: &FlowOptions,
    hint: Option<usize>,
) -> Result<Engine<'s, GearSystem>, FlowError> {
    match hint {
        Some(h) => Engine::new_near(sys, flow.clone(), h, None),
        None => Engine::new(sys, flow.clone()),
    }
}

/// March `engine` from `start` to the steady state and measure it; also returns the
/// steady state reached (on the section), from which the measured orbit starts. The
/// march runs to `steady.tol` ([`march_to_steady`]); [`settled_on`] finishes it by Newton.
///
/// # Errors
/// Engine failures.
pub fn steady_on(
    engine: &mut Engine<'_, GearSystem>,
    start: FlowState,
    steady: &SteadyOptions,
) -> Result<(Response, FlowState), FlowError> {
    let end = march_to_steady(engine, start, steady)?;
    measured(
        engine,
        end.state,
        end.periodicity,
        end.periods,
        end.residual,
        steady,
    )
}

/// [`steady_on`] with the march finished by Newton on the periodic orbit it settles on
/// (the march and shot of `land`, default [`NewtonOptions`]): the state is the orbit's
/// point on the section, `periods_run` the periods marched plus the Newton iterations,
/// `residual` the orbit's relative fixed-point residual. A point that is not periodic
/// (or whose shot fails a test) keeps the march.
///
/// # Errors
/// Engine failures.
pub fn settled_on(
    engine: &mut Engine<'_, GearSystem>,
    start: FlowState,
    steady: &SteadyOptions,
) -> Result<(Response, FlowState), FlowError> {
    let end = settle(engine, start, steady, &NewtonOptions::default())?;
    measured(
        engine,
        end.state,
        end.periodicity,
        end.periods,
        end.residual,
        steady,
    )
}

/// Measure the orbit from `state` and assemble its [`Response`].
fn measured(
    engine: &mut Engine<'_, GearSystem>,
    state: FlowState,
    periodicity: Periodicity,
    periods_run: usize,
    residual: f64,
    steady: &SteadyOptions,
) -> Result<(Response, FlowState), FlowError> {
    let end = Steady {
        state,
        periodicity,
        periods: periods_run,
        residual,
    };
    let k = periods_of(end.periodicity, steady);
    let orbit = measure_orbit(engine, &end.state, k)?;
    let r = response_of(
        engine.system(),
        &end.state,
        end.periodicity,
        end.periods,
        end.residual,
        &orbit,
        k,
    );
    if !r.is_finite() {
        // finite states whose squares or ratios overflowed (a motion near 1e300, a
        // subnormal mean load): an explicit failure, never an `inf` or `null` measure
        return Err(FlowError::NonFinite { t: f64::NAN });
    }
    Ok((r, end.state))
}

impl Response {
    /// Whether every measure, the dynamic factor and the state are finite.
    pub fn is_finite(&self) -> bool {
        let m = |x: &Option<Measures>| {
            x.as_ref().is_none_or(|m| {
                [m.a, m.m, m.max, m.min, m.rms]
                    .iter()
                    .all(|v| v.is_finite())
            })
        };
        [
            self.residual,
            self.p_a,
            self.p_m,
            self.p_max,
            self.p_min,
            self.p_rms,
            self.crossings_per_period,
        ]
        .iter()
        .all(|v| v.is_finite())
            && m(&self.y1)
            && m(&self.y2)
            && self.dynamic_factor.is_none_or(f64::is_finite)
            && self.state.iter().all(|v| v.is_finite())
    }
}

/// Mesh periods of one response period: the period found, else the longest looked for.
pub fn periods_of(periodicity: Periodicity, steady: &SteadyOptions) -> usize {
    match periodicity {
        Periodicity::Periodic { period } => period,
        Periodicity::NotPeriodic => steady.max_subharmonic,
    }
}

/// A sampled time history: the flow state at each time.
pub struct History {
    /// The sample times.
    pub times: Vec<f64>,
    /// The augmented state at each time.
    pub states: Vec<DVector<f64>>,
    /// Every boundary crossing of the advance.
    pub crossings: Vec<Crossing>,
}

/// Advance a copy of `from` by `periods` mesh periods and sample the state at the times
/// `times(t0, T)` gives, `t0` the time of `from` and `T` the mesh period (each caller
/// keeps its own spelling of the sample times, so its numbers do not move).
///
/// # Errors
/// Engine failures.
pub fn history(
    engine: &mut Engine<'_, GearSystem>,
    from: &FlowState,
    periods: usize,
    times: impl FnOnce(f64, f64) -> Vec<f64>,
) -> Result<History, FlowError> {
    let period = engine.system().period();
    let mut s = from.clone();
    let t0 = s.period_index as f64 * period;
    let adv = engine.advance(
        &mut s,
        periods,
        Record {
            segments: true,
            monodromy: false,
        },
    )?;
    let times = times(t0, period);
    let states = sample(engine, &adv.segments, &times)?;
    Ok(History {
        times,
        states,
        crossings: adv.crossings,
    })
}

fn pack(s: &geardyn_flow::measures::CoordStats) -> Measures {
    Measures {
        a: s.amplitude(),
        m: s.mean,
        max: s.max,
        min: s.min,
        rms: s.rms,
    }
}

/// Assemble a [`Response`] from a measured orbit.
pub fn response_of(
    sys: &GearSystem,
    st: &FlowState,
    periodicity: Periodicity,
    periods_run: usize,
    residual: f64,
    orbit: &Orbit,
    periods: usize,
) -> Response {
    let p = pack(&orbit.stats[sys.mesh_coord()]);
    let (y1, y2) = if sys.dof() == 3 {
        (Some(pack(&orbit.stats[0])), Some(pack(&orbit.stats[1])))
    } else {
        (None, None)
    };
    Response {
        omega: sys.omega(),
        periodicity,
        periods_run,
        residual,
        p_a: p.a,
        p_m: p.m,
        p_max: p.max,
        p_min: p.min,
        p_rms: p.rms,
        y1,
        y2,
        dynamic_factor: orbit.dynamic_factor,
        crossings_per_period: orbit
            .crossings
            .iter()
            .filter(|c| Some(c.clearance) == sys.mesh_clearance())
            .count() as f64
            / periods as f64,
        contact: orbit.contact,
        state: st.z.as_slice()[..sys.n_phys()].to_vec(),
    }
}
