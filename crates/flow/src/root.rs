//! One bracketing root finder: the Illinois method (regula falsi that halves the value
//! kept at an end replaced twice in a row on the other side), with a bisection step
//! whenever the secant step leaves the bracket, and a pure-bisection mode for functions
//! that are discrete (a step function has no secant worth following).
//!
//! The caller chooses when to stop (a closure on the current [`Bracket`]) and the most
//! iterations; the result is the final bracket, not one point, so each caller picks
//! its estimate ([`Bracket::best`], [`Bracket::midpoint`]) and can report the width.
//!
//! ```
//! use geardyn_flow::root::{find, Method, Settings};
//! let f = |x: f64| Ok::<_, std::convert::Infallible>(x.cos() - x);
//! let settings = Settings { method: Method::Illinois, max_iter: 100 };
//! let br = find(f, (0.0, 1.0), (1.0, 1f64.cos() - 1.0), &settings, |b| b.width() <= 1e-15)
//!     .unwrap();
//! assert!((br.best() - 0.739_085_133_215_160_6).abs() < 1e-15);
//! ```

/// How each new trial point is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Illinois (modified regula falsi, Dowell & Jarratt 1971): the secant is a step
    /// from the latest trial (at first the end `b`), and the other end's value is halved
    /// whenever a trial lands on the latest trial's side; bisection when the step leaves
    /// the bracket or is not finite. For brackets whose end `b` is the newest point, as
    /// along a continuation step.
    Illinois,
    /// The same halving rule with no latest trial at the start (the first trial never
    /// halves) and the secant written symmetrically in the two ends: for a bracket of
    /// two equal ends, such as a segment of the flow between two samples.
    IllinoisSymmetric,
    /// Plain bisection, for a discrete (piecewise-constant) function.
    Bisection,
}

/// Method and iteration budget of [`find`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Settings {
    /// How trial points are chosen.
    pub method: Method,
    /// Most function evaluations after the two end values.
    pub max_iter: usize,
}

/// Why [`find`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The caller's stop rule holds.
    Converged,
    /// A trial point (or a given end) has the value exactly zero; both ends are that point.
    Exact,
    /// The iteration budget ran out before the stop rule held.
    MaxIterations,
    /// The given end values do not have opposite signs (or one is not finite): the bracket
    /// is returned as given.
    NotBracketed,
}

/// The final bracket of [`find`]: the ends, their values, and how it ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    /// One end.
    pub a: f64,
    /// The function value at `a` (without the Illinois halving).
    pub fa: f64,
    /// The other end.
    pub b: f64,
    /// The function value at `b` (without the Illinois halving).
    pub fb: f64,
    /// Function evaluations made (the two end values not counted).
    pub iterations: usize,
    /// Why the search ended.
    pub status: Status,
}

impl Bracket {
    /// `|b - a|`.
    pub fn width(&self) -> f64 {
        (self.b - self.a).abs()
    }

    /// The midpoint of the bracket.
    pub fn midpoint(&self) -> f64 {
        0.5 * (self.a + self.b)
    }

    /// The end of smaller `|f|` (`a` on a tie; `b` when `fa` is NaN).
    pub fn best(&self) -> f64 {
        if self.fa.abs() <= self.fb.abs() {
            self.a
        } else {
            self.b
        }
    }

    fn exact(x: f64, iterations: usize) -> Self {
        Bracket {
            a: x,
            fa: 0.0,
            b: x,
            fb: 0.0,
            iterations,
            status: Status::Exact,
        }
    }
}

/// A zero of `f` between `a = (x, f(x))` and `b = (x, f(x))`, whose values must have
/// opposite signs (otherwise the bracket comes back unchanged with
/// [`Status::NotBracketed`]). Before each evaluation `stop` is asked whether the current
/// bracket is good enough. A trial value of exactly zero ends the search at that point.
///
/// The Illinois update (Dowell & Jarratt 1971): the secant runs from the latest trial
/// (at first `b`) to the other end; the trial replaces the end whose value has its sign,
/// and when it lands on the same side as the latest trial, the value kept at the other
/// end is halved (for the secant only; the returned values are the function's).
///
/// # Errors
/// The first error of `f`, unchanged.
pub fn find<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (a, fa): (f64, f64),
    (b, fb): (f64, f64),
    settings: &Settings,
    mut stop: impl FnMut(&Bracket) -> bool,
) -> Result<Bracket, E> {
    if fa == 0.0 {
        return Ok(Bracket::exact(a, 0));
    }
    if fb == 0.0 {
        return Ok(Bracket::exact(b, 0));
    }
    let mut br = Bracket {
        a,
        fa,
        b,
        fb,
        iterations: 0,
        status: Status::NotBracketed,
    };
    if !fa.is_finite() || !fb.is_finite() || (fa > 0.0) == (fb > 0.0) {
        return Ok(br);
    }
    // the values the secant uses (halved by the Illinois rule)
    let (mut ga, mut gb) = (fa, fb);
    // which end holds the latest trial: -1 = a, 1 = b, 0 = none yet
    let mut side = if settings.method == Method::Illinois {
        1i8
    } else {
        0
    };
    loop {
        if stop(&br) {
            br.status = Status::Converged;
            return Ok(br);
        }
        if br.iterations >= settings.max_iter {
            br.status = Status::MaxIterations;
            return Ok(br);
        }
        let mid = 0.5 * (br.a + br.b);
        let c = match settings.method {
            Method::Bisection => mid,
            Method::Illinois | Method::IllinoisSymmetric => {
                let c = match side {
                    // the secant as a step from the latest trial
                    1 if settings.method == Method::Illinois => {
                        br.b - gb * (br.b - br.a) / (gb - ga)
                    }
                    -1 if settings.method == Method::Illinois => {
                        br.a - ga * (br.a - br.b) / (ga - gb)
                    }
                    _ => (br.a * gb - br.b * ga) / (gb - ga),
                };
                if c > br.a.min(br.b) && c < br.a.max(br.b) {
                    c
                } else {
                    mid
                }
            }
        };
        let fc = f(c)?;
        br.iterations += 1;
        if fc == 0.0 {
            return Ok(Bracket::exact(c, br.iterations));
        }
        if (fc > 0.0) == (br.fa > 0.0) {
            (br.a, br.fa, ga) = (c, fc, fc);
            if side == -1 && settings.method != Method::Bisection {
                gb *= 0.5;
            }
            side = -1;
        } else {
            (br.b, br.fb, gb) = (c, fc, fc);
            if side == 1 && settings.method != Method::Bisection {
                ga *= 0.5;
            }
            side = 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    const ILLINOIS: Settings = Settings {
        method: Method::Illinois,
        max_iter: 200,
    };

    fn ok(f: impl Fn(f64) -> f64) -> impl FnMut(f64) -> Result<f64, Infallible> {
        move |x| Ok(f(x))
    }

    #[test]
    fn dottie_number() {
        let g = |x: f64| x.cos() - x;
        for method in [Method::Illinois, Method::IllinoisSymmetric] {
            let settings = Settings {
                method,
                max_iter: 200,
            };
            let br = find(ok(g), (0.0, g(0.0)), (1.0, g(1.0)), &settings, |b| {
                b.width() <= 1e-15
            })
            .unwrap();
            assert!(
                matches!(br.status, Status::Converged | Status::Exact),
                "{method:?}: {br:?}"
            );
            assert!((br.best() - 0.739_085_133_215_160_6).abs() <= 2e-16);
            // Illinois converges superlinearly: far fewer steps than bisection's ~50
            assert!(
                br.iterations < 15,
                "{method:?}: {} iterations",
                br.iterations
            );
        }
    }

    #[test]
    fn cubic_from_either_orientation() {
        // x^3 - 2x - 5: Wallis's cubic, root 2.0945514815423265...
        let g = |x: f64| x * x * x - 2.0 * x - 5.0;
        let root = 2.094_551_481_542_326_5;
        for (a, b) in [(2.0, 3.0), (3.0, 2.0)] {
            let br = find(ok(g), (a, g(a)), (b, g(b)), &ILLINOIS, |b| {
                b.width() <= 1e-14
            })
            .unwrap();
            assert!((br.best() - root).abs() <= 1e-14, "{br:?}");
            assert!(br.fa * br.fb <= 0.0);
        }
    }

    #[test]
    fn step_function_by_bisection() {
        // a discrete function: -1 below 0.3, +1 from 0.3 on
        let g = |x: f64| if x < 0.3 { -1.0 } else { 1.0 };
        let settings = Settings {
            method: Method::Bisection,
            max_iter: 200,
        };
        let br = find(ok(g), (0.0, -1.0), (1.0, 1.0), &settings, |b| {
            b.width() <= 1e-12
        })
        .unwrap();
        assert!(br.a < 0.3 && br.b >= 0.3 && br.width() <= 1e-12, "{br:?}");
        // bisection halves every step: 2^-40 < 1e-12 <= 2^-39
        assert_eq!(br.iterations, 40);
    }

    #[test]
    fn exact_zero_and_budget_and_no_bracket() {
        let g = |x: f64| x - 0.5;
        let br = find(ok(g), (0.0, -0.5), (1.0, 0.5), &ILLINOIS, |_| false).unwrap();
        assert_eq!(
            (br.status, br.a, br.b, br.iterations),
            (Status::Exact, 0.5, 0.5, 1)
        );
        let h = |x: f64| x.exp() - 2.0;
        let few = Settings {
            method: Method::Illinois,
            max_iter: 3,
        };
        let br = find(ok(h), (0.0, -1.0), (1.0, h(1.0)), &few, |_| false).unwrap();
        assert_eq!((br.status, br.iterations), (Status::MaxIterations, 3));
        let br = find(ok(h), (1.0, h(1.0)), (2.0, h(2.0)), &ILLINOIS, |_| false).unwrap();
        assert_eq!((br.status, br.a, br.b), (Status::NotBracketed, 1.0, 2.0));
    }

    #[test]
    fn error_of_the_function_is_returned() {
        let mut calls = 0;
        let f = |x: f64| {
            calls += 1;
            if calls == 2 {
                Err(format!("failed at {x}"))
            } else {
                Ok(x * x - 0.3)
            }
        };
        let r = find(f, (0.0, -0.3), (1.0, 0.7), &ILLINOIS, |_| false);
        assert!(r.unwrap_err().starts_with("failed at"));
    }
}
