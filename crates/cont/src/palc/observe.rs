//! A hook for watching long computations (a progress bar): [`Observer`] is handed the
//! work done as it happens. It is carried in the options ([`ContOptions::observer`],
//! [`TraceOptions::observer`](crate::curves::TraceOptions::observer)) but is not a
//! setting: it is never serialised, two observers compare equal, and it changes no
//! number.
//!
//! [`ContOptions::observer`]: super::ContOptions::observer

use std::fmt;
use std::sync::Arc;

/// A unit of work done, as told to an [`Observer`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// A continuation step was accepted: the branch now has `points` points, the last
    /// at the parameter value `param`.
    Step {
        /// Points of the branch so far.
        points: usize,
        /// Parameter of the last point.
        param: f64,
    },
    /// A point was added to a two-parameter curve (one direction of it): `points` so far.
    CurvePoint {
        /// Points of this direction of the curve so far.
        points: usize,
    },
    /// `done` of `total` units of a phase named by the caller (e.g. the seed branches
    /// or the curves of a regime chart).
    Count {
        /// What is counted.
        phase: &'static str,
        /// Units done.
        done: usize,
        /// Units in all.
        total: usize,
    },
}

/// The function told of each [`Progress`] (none by default). Cloning shares it; it
/// may be called from several threads at once.
#[derive(Clone, Default)]
pub struct Observer(Option<Arc<dyn Fn(Progress) + Send + Sync>>);

impl Observer {
    /// An observer calling `f`.
    pub fn new(f: impl Fn(Progress) + Send + Sync + 'static) -> Self {
        Self(Some(Arc::new(f)))
    }

    /// Tell the observer (if any) of `p`.
    pub fn notify(&self, p: Progress) {
        if let Some(f) = &self.0 {
            f(p);
        }
    }

    /// Whether a function is set.
    pub fn is_set(&self) -> bool {
        self.0.is_some()
    }
}

impl fmt::Debug for Observer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.is_set() {
            "Observer(set)"
        } else {
            "Observer(none)"
        })
    }
}

/// Not a setting: any two observers are equal (options compare by their settings).
impl PartialEq for Observer {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn an_observer_is_told_and_the_default_is_silent() {
        let seen = Arc::new(AtomicUsize::new(0));
        let s = seen.clone();
        let o = Observer::new(move |p| {
            if let Progress::Step { points, .. } = p {
                s.fetch_add(points, Ordering::Relaxed);
            }
        });
        o.notify(Progress::Step {
            points: 3,
            param: 0.5,
        });
        o.clone().notify(Progress::CurvePoint { points: 9 });
        assert_eq!(seen.load(Ordering::Relaxed), 3);
        assert!(o.is_set() && !Observer::default().is_set());
        Observer::default().notify(Progress::CurvePoint { points: 1 });
        assert_eq!(o, Observer::default());
    }
}
