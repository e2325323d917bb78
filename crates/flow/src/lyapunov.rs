//! The largest Lyapunov exponent from the exact variational flow, a classification of
//! non-periodic responses, and Poincaré-section records.
//!
//! Inside each region the flow is linear, so the variational equations are solved
//! exactly by the same propagators; at a boundary crossing the saltation matrix carries
//! the perturbation across. [`Engine::advance`] with `Record { monodromy: true }` gives
//! their product over one period, `Phi_k = dx((k+1)T) / dx(kT)` (its physical block).
//! Benettin's method then renormalizes one tangent vector each period:
//!
//! ```text
//! w = Phi_k v_k,   g_k = |w|,   v_(k+1) = w / g_k,   L_n = sum_(k<n) ln g_k
//! lambda_1 = lim L_n / (n T)
//! ```
//!
//! The plain mean `L_n / (n T)` converges only as `1/n` when the dominant Floquet
//! multipliers are a complex pair (the norm of the rotating tangent vector oscillates by a
//! bounded factor), so the returned [`Lyapunov::exponent`] is the least-squares slope of
//! `L_n` against time, which removes a bounded oscillation to `O(1/n^2)`; the plain
//! mean is kept as [`Lyapunov::mean_rate`]. The convergence estimate
//! [`Lyapunov::error`] is the largest difference between the slope over the whole
//! window and the slope over either half of it (the halves are less accurate than the
//! whole, so this errs on the large side).

use crate::engine::{Engine, FlowState, Record};
use crate::steady::{march_to_steady, Periodicity, SteadyOptions};
use crate::system::PwlSystem;
use crate::FlowError;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Options of [`largest_lyapunov`] and [`classify`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LyapunovOptions {
    /// Periods advanced first, without the tangent vector (default 200).
    pub transient: usize,
    /// Periods that align the tangent vector with the most expanding direction before
    /// the growth is recorded (default 50).
    pub align: usize,
    /// Periods over which the growth is recorded (default 2000).
    pub periods: usize,
    /// An exponent with `|lambda| <= 3 error + zero_tol` is zero (quasi-periodic); one
    /// with `lambda - 3 error > zero_tol` is positive (chaotic). Per unit dimensionless
    /// time (default 1e-4).
    pub zero_tol: f64,
}

impl Default for LyapunovOptions {
    fn default() -> Self {
        Self {
            transient: 200,
            align: 50,
            periods: 2000,
            zero_tol: 1e-4,
        }
    }
}

impl LyapunovOptions {
    /// # Errors
    /// [`FlowError::InvalidOption`] naming the option.
    pub fn validate(&self) -> Result<(), FlowError> {
        if self.periods < 8 {
            return Err(FlowError::InvalidOption {
                name: "lyapunov.periods",
                why: "must be >= 8 (the error estimate splits the window in halves)".into(),
            });
        }
        if !(self.zero_tol.is_finite() && self.zero_tol >= 0.0) {
            return Err(FlowError::InvalidOption {
                name: "lyapunov.zero_tol",
                why: "must be a finite number >= 0".into(),
            });
        }
        Ok(())
    }
}

/// The largest Lyapunov exponent of a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lyapunov {
    /// Least-squares slope of the accumulated log growth against time (per unit
    /// dimensionless time).
    pub exponent: f64,
    /// Convergence estimate: the largest difference between `exponent` and the slope
    /// over either half of the window.
    pub error: f64,
    /// Classic Benettin mean, total log growth over total time.
    pub mean_rate: f64,
    /// Periods recorded.
    pub periods: usize,
    /// Length of one period `T`.
    pub period: f64,
    /// `ln g_k`, the log growth of each recorded period.
    pub growth: Vec<f64>,
}

/// Least-squares slope of `y_k` (k = 0..len) against `k dt`.
fn slope(y: &[f64], dt: f64) -> f64 {
    let n = y.len() as f64;
    let tm = 0.5 * (n - 1.0);
    let ym = y.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, v) in y.iter().enumerate() {
        let d = k as f64 - tm;
        sxy += d * (v - ym);
        sxx += d * d;
    }
    sxy / sxx / dt
}

/// The largest Lyapunov exponent from `st`: `transient` periods, `align` periods of
/// tangent alignment, then `periods` recorded periods (Benettin, one tangent vector
/// renormalized every period). `st` is left at the end of the run.
///
/// # Errors
/// Invalid options, engine failures, a tangent vector that vanishes or overflows
/// ([`FlowError::NonFinite`]).
pub fn largest_lyapunov<S: PwlSystem + ?Sized>(
    engine: &mut Engine<'_, S>,
    st: &mut FlowState,
    opts: &LyapunovOptions,
) -> Result<Lyapunov, FlowError> {
    opts.validate()?;
    let sys = engine.system();
    let n = sys.n_phys();
    let period = sys.period();
    if opts.transient > 0 {
        engine.advance(st, opts.transient, Record::default())?;
    }
    // a generic start direction
    let mut v = DVector::from_fn(n, |i, _| 1.0 + i as f64 / n as f64);
    v /= v.norm();
    let mono = Record {
        segments: false,
        monodromy: true,
    };
    let mut growth = Vec::with_capacity(opts.periods);
    for k in 0..opts.align + opts.periods {
        let adv = engine.advance(st, 1, mono)?;
        let phi = engine.physical_block(adv.monodromy.as_ref().expect("monodromy recorded"));
        let w = &phi * &v;
        let g = w.norm();
        if !(g.is_finite() && g > 0.0) {
            return Err(FlowError::NonFinite {
                t: st.period_index as f64 * period,
            });
        }
        v = w / g;
        if k >= opts.align {
            growth.push(g.ln());
        }
    }
    let mut cum = Vec::with_capacity(growth.len() + 1);
    cum.push(0.0);
    let mut acc = 0.0;
    for g in &growth {
        acc += g;
        cum.push(acc);
    }
    let exponent = slope(&cum, period);
    let half = cum.len() / 2;
    let first = slope(&cum[..=half], period);
    let second = slope(&cum[half..], period);
    let error = (exponent - first).abs().max((exponent - second).abs());
    Ok(Lyapunov {
        exponent,
        error,
        mean_rate: acc / (opts.periods as f64 * period),
        periods: opts.periods,
        period,
        growth,
    })
}

/// What kind of steady response a trajectory settles on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Classification {
    /// The section samples repeat with `period` mesh periods ([`march_to_steady`]).
    Periodic {
        /// Mesh periods of the orbit.
        period: usize,
    },
    /// Not periodic, largest exponent zero within its error (an invariant torus).
    QuasiPeriodic,
    /// Not periodic, largest exponent clearly positive.
    Chaotic,
    /// Not periodic within the budget, but the exponent is clearly negative (a slowly
    /// converging transient, or a period longer than `max_subharmonic`), or positive
    /// without being clearly so.
    Unresolved,
}

/// A classified response: the class, the exponent when it was computed (non-periodic
/// responses), and the state at the end.
#[derive(Debug, Clone)]
pub struct Classified {
    /// The class.
    pub classification: Classification,
    /// The largest exponent (not computed for a periodic response).
    pub lyapunov: Option<Lyapunov>,
    /// Periods marched by [`march_to_steady`].
    pub steady_periods: usize,
    /// The state at the end.
    pub state: FlowState,
}

/// The class of an exponent (see [`LyapunovOptions::zero_tol`]).
pub fn class_of(l: &Lyapunov, zero_tol: f64) -> Classification {
    let margin = 3.0 * l.error + zero_tol;
    if l.exponent.abs() <= margin {
        Classification::QuasiPeriodic
    } else if l.exponent > margin {
        Classification::Chaotic
    } else {
        Classification::Unresolved
    }
}

/// March to the steady state; if it is not periodic, compute the largest Lyapunov
/// exponent from there and classify it.
///
/// # Errors
/// Invalid options, engine failures.
pub fn classify<S: PwlSystem + ?Sized>(
    engine: &mut Engine<'_, S>,
    st: FlowState,
    steady: &SteadyOptions,
    opts: &LyapunovOptions,
) -> Result<Classified, FlowError> {
    opts.validate()?;
    let end = march_to_steady(engine, st, steady)?;
    let mut state = end.state;
    match end.periodicity {
        Periodicity::Periodic { period } => Ok(Classified {
            classification: Classification::Periodic { period },
            lyapunov: None,
            steady_periods: end.periods,
            state,
        }),
        Periodicity::NotPeriodic => {
            let l = largest_lyapunov(engine, &mut state, opts)?;
            Ok(Classified {
                classification: class_of(&l, opts.zero_tol),
                lyapunov: Some(l),
                steady_periods: end.periods,
                state,
            })
        }
    }
}

/// Section samples for a Poincaré map or a bifurcation diagram: the physical state
/// `x(kT)` at the start of each of `periods` periods from `st` (advanced past them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionRecord {
    /// Index of the first sampled period (`t = first_period T`).
    pub first_period: i64,
    /// Period length T.
    pub period: f64,
    /// `x(kT)`, one physical state `[q; q']` per period.
    pub samples: Vec<Vec<f64>>,
}

impl SectionRecord {
    /// The samples of one coordinate of `x`.
    pub fn coordinate(&self, i: usize) -> Vec<f64> {
        self.samples.iter().map(|s| s[i]).collect()
    }
}

/// Record `periods` section samples from `st`.
///
/// # Errors
/// Engine failures.
pub fn section_record<S: PwlSystem + ?Sized>(
    engine: &mut Engine<'_, S>,
    st: &mut FlowState,
    periods: usize,
) -> Result<SectionRecord, FlowError> {
    let n = engine.system().n_phys();
    let first_period = st.period_index;
    let mut samples = Vec::with_capacity(periods);
    for _ in 0..periods {
        samples.push(st.z.as_slice()[..n].to_vec());
        engine.advance(st, 1, Record::default())?;
    }
    Ok(SectionRecord {
        first_period,
        period: engine.system().period(),
        samples,
    })
}

/// One parameter value of a bifurcation diagram.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BifurcationPoint {
    /// The swept parameter (e.g. W).
    pub parameter: f64,
    /// Periodic (with its period), quasi-periodic, chaotic or unresolved.
    pub classification: Classification,
    /// Largest exponent and its error, for non-periodic responses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exponent: Option<[f64; 2]>,
    /// Section samples of the chosen coordinate, `x_coord(kT)`, after the steady state.
    pub samples: Vec<f64>,
}

/// What [`bifurcation_diagram`] does at each parameter value.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramOptions {
    /// Physical-state coordinate sampled (e.g. the index of p).
    pub coord: usize,
    /// Section samples per parameter value.
    pub samples: usize,
    /// Start each point from the last state of the previous one (a sweep) instead of
    /// from `x0`.
    pub carry: bool,
    /// Engine options.
    pub flow: crate::FlowOptions,
    /// Steady-state options.
    pub steady: SteadyOptions,
    /// Exponent options.
    pub lyapunov: LyapunovOptions,
}

/// A bifurcation diagram: for each parameter value, build the system with `make`,
/// classify the response from `x0` (or from the previous point's final state with
/// `carry`), and record `samples` section samples of `coord`.
///
/// # Errors
/// Engine failures (the first one ends the diagram).
pub fn bifurcation_diagram<S: PwlSystem, F: FnMut(f64) -> S>(
    parameters: &[f64],
    mut make: F,
    x0: &[f64],
    opts: &DiagramOptions,
) -> Result<Vec<BifurcationPoint>, FlowError> {
    let point = |lambda: f64, start: &Vec<f64>| {
        let sys = make(lambda);
        let mut engine = Engine::new(&sys, opts.flow.clone())?;
        let st = engine.state(start, 0)?;
        let c = classify(&mut engine, st, &opts.steady, &opts.lyapunov)?;
        let mut s = c.state;
        let rec = section_record(&mut engine, &mut s, opts.samples)?;
        let end = s.z.as_slice()[..sys.n_phys()].to_vec();
        let p = BifurcationPoint {
            parameter: lambda,
            classification: c.classification,
            exponent: c.lyapunov.map(|l| [l.exponent, l.error]),
            samples: rec.coordinate(opts.coord),
        };
        Ok((p, end))
    };
    crate::sweep::carry(
        parameters.iter().copied(),
        x0.to_vec(),
        opts.carry,
        point,
        || {},
    )
    .map_err(|f| f.error)
}

#[cfg(test)]
mod tests {
    use super::slope;

    #[test]
    fn slope_of_a_line_with_bounded_oscillation() {
        let dt = 0.5;
        let y: Vec<f64> = (0..2001)
            .map(|k| -0.3 * k as f64 * dt + 0.7 * (1.3 * k as f64).cos())
            .collect();
        let s = slope(&y, dt);
        // the bounded oscillation biases the slope by O(1/n^2)
        assert!((s + 0.3).abs() < 1e-5, "{s}");
        let exact: Vec<f64> = (0..11).map(|k| 2.0 + 0.25 * k as f64).collect();
        assert!((slope(&exact, 1.0) - 0.25).abs() < 1e-14);
    }
}
