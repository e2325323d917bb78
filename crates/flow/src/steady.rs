//! Marching to a steady state on the Poincaré section `t = k T`.

use crate::engine::{Engine, FlowState, Record};
use crate::system::PwlSystem;
use crate::FlowError;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Options of [`march_to_steady`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SteadyOptions {
    /// Section samples repeat when `|x_n - x_(n-k)|_inf <= tol (1 + |x_n|_inf)` (default 1e-10).
    pub tol: f64,
    /// Period budget (default 3000).
    pub max_periods: usize,
    /// Periods always run before testing (default 0).
    pub min_periods: usize,
    /// Largest period k looked for (default 8).
    pub max_subharmonic: usize,
}

impl Default for SteadyOptions {
    fn default() -> Self {
        Self {
            tol: 1e-10,
            max_periods: 3000,
            min_periods: 0,
            max_subharmonic: 8,
        }
    }
}

impl SteadyOptions {
    /// # Errors
    /// [`FlowError::InvalidOption`] naming the option.
    pub fn validate(&self) -> Result<(), FlowError> {
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(FlowError::InvalidOption {
                name: "steady.tol",
                why: "must be a finite number > 0".into(),
            });
        }
        if self.max_periods == 0 || self.max_periods > 10_000_000 {
            return Err(FlowError::InvalidOption {
                name: "steady.max_periods",
                why: "must be between 1 and 10^7".into(),
            });
        }
        if self.max_subharmonic == 0 || self.max_subharmonic > 64 {
            return Err(FlowError::InvalidOption {
                name: "steady.max_subharmonic",
                why: "must be between 1 and 64".into(),
            });
        }
        Ok(())
    }
}

/// What the march found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Periodicity {
    /// The section samples repeat with this period (in mesh periods).
    Periodic {
        /// Number of mesh periods of the orbit.
        period: usize,
    },
    /// The budget was spent without a repeat (quasi-periodic, chaotic, or slow).
    NotPeriodic,
}

/// The end of a march.
#[derive(Debug, Clone)]
pub struct Steady {
    /// The final state (on the section).
    pub state: FlowState,
    /// Periodic with period k, or not.
    pub periodicity: Periodicity,
    /// Periods marched.
    pub periods: usize,
    /// The smallest relative repeat distance of the last test.
    pub residual: f64,
}

/// March `st` period by period until the section samples repeat with some period
/// `k <= max_subharmonic` on two consecutive tests, or the budget is spent.
///
/// A transient with complex Floquet multipliers `r e^{i theta}`, `theta ~ 2 pi / k`, is
/// nearly k-periodic while it decays; so a period `k > 1` is accepted only when every
/// shorter repeat distance `|x_n - x_(n-j)|`, `j < k`, is large (> 10 tol) and itself
/// repeats with period k (to 1e-3 relative) instead of decaying.
///
/// # Errors
/// Any [`FlowError`] of the engine.
pub fn march_to_steady<S: PwlSystem + ?Sized>(
    engine: &mut Engine<'_, S>,
    mut st: FlowState,
    opts: &SteadyOptions,
) -> Result<Steady, FlowError> {
    opts.validate()?;
    let n = engine.system().n_phys();
    let kmax = opts.max_subharmonic;
    let keep = 2 * kmax + 2;
    let mut history: VecDeque<Vec<f64>> = VecDeque::with_capacity(keep + 1);
    history.push_back(st.z.as_slice()[..n].to_vec());
    let mut last_k: Option<usize> = None;
    let mut residual = f64::INFINITY;
    for done in 1..=opts.max_periods {
        engine.advance(&mut st, 1, Record::default())?;
        history.push_back(st.z.as_slice()[..n].to_vec());
        if history.len() > keep {
            history.pop_front();
        }
        if done < opts.min_periods {
            continue;
        }
        let len = history.len();
        let scale = 1.0 + history[len - 1].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // distance between the samples `back` and `back + j` periods before the last
        let dist = |back: usize, j: usize| -> Option<f64> {
            let (a, b) = (
                history.get(len.checked_sub(1 + back)?)?,
                history.get(len.checked_sub(1 + back + j)?)?,
            );
            Some(
                a.iter()
                    .zip(b)
                    .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
                    / scale,
            )
        };
        let mut found = None;
        residual = f64::INFINITY;
        for k in 1..=kmax {
            let Some(dk) = dist(0, k) else { break };
            residual = residual.min(dk);
            if dk > opts.tol {
                continue;
            }
            let genuine = (1..k).all(|j| match (dist(0, j), dist(k, j)) {
                (Some(now), Some(before)) => {
                    now > 10.0 * opts.tol && (now - before).abs() <= 1e-3 * now
                }
                _ => false,
            });
            if genuine {
                found = Some(k);
                break;
            }
        }
        if let Some(period) = found.filter(|_| found == last_k) {
            return Ok(Steady {
                state: st,
                periodicity: Periodicity::Periodic { period },
                periods: done,
                residual,
            });
        }
        last_k = found;
    }
    Ok(Steady {
        state: st,
        periodicity: Periodicity::NotPeriodic,
        periods: opts.max_periods,
        residual,
    })
}
