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
    st: FlowState,
    opts: &SteadyOptions,
) -> Result<Steady, FlowError> {
    let mut m = Marcher::new(engine, st, opts)?;
    // without a loose tolerance `run` ends only on `Event::Steady`
    loop {
        if let Event::Steady(s) = m.run(engine, None)? {
            return Ok(s);
        }
    }
}

/// What [`Marcher::run`] stopped on.
#[derive(Debug, Clone)]
pub enum Event {
    /// The end of the march, exactly as [`march_to_steady`] ends.
    Steady(Steady),
    /// The samples `k` periods apart repeat to the loose tolerance on two consecutive
    /// tests, `k` the smallest such period (the test of [`march_to_steady`] at that
    /// tolerance without its check of the shorter repeats: the orbit may have any period
    /// dividing `k`): a candidate for a solver that finishes the march (e.g. Newton on
    /// the periodic map); the march can be resumed.
    Candidate {
        /// The period found.
        k: usize,
    },
}

/// A resumable [`march_to_steady`]: the same iterates and the same test at
/// `opts.tol`, which can also stop early where the samples repeat to a looser
/// tolerance ([`Marcher::run`]) and then go on as if it had not stopped.
#[derive(Debug, Clone)]
pub struct Marcher {
    opts: SteadyOptions,
    st: FlowState,
    history: VecDeque<Vec<f64>>,
    last_k: Option<usize>,
    last_loose: Option<usize>,
    residual: f64,
    done: usize,
}

/// The section sample period `k` found by the test of [`march_to_steady`] at `tol`
/// (without the test that shorter repeats are large and steady when `!genuine`: the
/// smallest `k` whose repeat distance is `<= tol`), and the smallest repeat distance seen.
fn repeat_period(
    history: &VecDeque<Vec<f64>>,
    kmax: usize,
    tol: f64,
    genuine: bool,
) -> (Option<usize>, f64) {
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
    let mut residual = f64::INFINITY;
    for k in 1..=kmax {
        let Some(dk) = dist(0, k) else { break };
        residual = residual.min(dk);
        if dk > tol {
            continue;
        }
        let shorter = !genuine
            || (1..k).all(|j| match (dist(0, j), dist(k, j)) {
                (Some(now), Some(before)) => now > 10.0 * tol && (now - before).abs() <= 1e-3 * now,
                _ => false,
            });
        if shorter {
            return (Some(k), residual);
        }
    }
    (None, residual)
}

impl Marcher {
    /// A march from `st`.
    ///
    /// # Errors
    /// Invalid options.
    pub fn new<S: PwlSystem + ?Sized>(
        engine: &Engine<'_, S>,
        st: FlowState,
        opts: &SteadyOptions,
    ) -> Result<Self, FlowError> {
        opts.validate()?;
        let n = engine.system().n_phys();
        let keep = 2 * opts.max_subharmonic + 2;
        let mut history = VecDeque::with_capacity(keep + 1);
        history.push_back(st.z.as_slice()[..n].to_vec());
        Ok(Self {
            opts: opts.clone(),
            st,
            history,
            last_k: None,
            last_loose: None,
            residual: f64::INFINITY,
            done: 0,
        })
    }

    /// Periods marched so far.
    pub fn periods(&self) -> usize {
        self.done
    }

    /// The current state (on the section).
    pub fn state(&self) -> &FlowState {
        &self.st
    }

    /// The last section samples (physical part), oldest first; the last is the current
    /// state's (at most `2 max_subharmonic + 2` of them).
    pub fn samples(&self) -> &VecDeque<Vec<f64>> {
        &self.history
    }

    /// March on until the end of [`march_to_steady`] ([`Event::Steady`]) or, with
    /// `loose = Some((tol, from))`, until the samples repeat to `tol` on two consecutive
    /// tests at a period count `>= from` ([`Event::Candidate`]; call `run` again to go
    /// on). The test at `opts.tol` comes first: a march that meets it ends as
    /// [`march_to_steady`] would.
    ///
    /// # Errors
    /// Any [`FlowError`] of the engine.
    pub fn run<S: PwlSystem + ?Sized>(
        &mut self,
        engine: &mut Engine<'_, S>,
        loose: Option<(f64, usize)>,
    ) -> Result<Event, FlowError> {
        let n = engine.system().n_phys();
        let kmax = self.opts.max_subharmonic;
        let keep = 2 * kmax + 2;
        while self.done < self.opts.max_periods {
            self.done += 1;
            let done = self.done;
            engine.advance(&mut self.st, 1, Record::default())?;
            self.history.push_back(self.st.z.as_slice()[..n].to_vec());
            if self.history.len() > keep {
                self.history.pop_front();
            }
            if done < self.opts.min_periods {
                continue;
            }
            let (found, residual) = repeat_period(&self.history, kmax, self.opts.tol, true);
            self.residual = residual;
            if let Some(period) = found.filter(|_| found == self.last_k) {
                return Ok(Event::Steady(Steady {
                    state: self.st.clone(),
                    periodicity: Periodicity::Periodic { period },
                    periods: done,
                    residual,
                }));
            }
            self.last_k = found;
            if let Some((tol, from)) = loose {
                let (candidate, _) = repeat_period(&self.history, kmax, tol, false);
                let again = candidate.filter(|_| candidate == self.last_loose);
                self.last_loose = candidate;
                if let Some(k) = again.filter(|_| done >= from) {
                    return Ok(Event::Candidate { k });
                }
            }
        }
        Ok(Event::Steady(Steady {
            state: self.st.clone(),
            periodicity: Periodicity::NotPeriodic,
            periods: self.opts.max_periods,
            residual: self.residual,
        }))
    }
}
