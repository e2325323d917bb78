//! One grid axis of a two-parameter computation (Floquet maps here, regime grids in
//! the analysis crate): `n` equally spaced values of a named parameter, parsed from
//! `NAME:FROM:TO:N` (or `FROM:TO:N` with the name given) and validated, every error
//! naming the flag the axis came from.

use serde::{Deserialize, Serialize};

/// One axis: `n` equally spaced values of parameter `name` from `from` to `to` (both
/// included).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The parameter's name (its meaning is the caller's: e.g. `omega`, `eps`).
    pub name: String,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (at least 2).
    pub n: usize,
}

/// What is wrong with an axis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AxisProblem {
    /// The text is not of the expected form.
    #[error("{subject} `{spec}` must be {form}, e.g. {example}")]
    Malformed {
        /// What the text is (`axis`, or `` `omega` range``).
        subject: String,
        /// The text given.
        spec: String,
        /// The expected form (`NAME:FROM:TO:N` or `FROM:TO:N`).
        form: &'static str,
        /// A valid example of the form.
        example: &'static str,
    },
    /// Fewer than two points.
    #[error("axis `{name}` has {n} points: a map needs at least 2 per axis")]
    TooFewPoints {
        /// The parameter.
        name: String,
        /// Points asked for.
        n: usize,
    },
    /// More points than the caller's limit.
    #[error("axis `{name}` has {n} points: at most {max} per axis are allowed")]
    TooManyPoints {
        /// The parameter.
        name: String,
        /// Points asked for.
        n: usize,
        /// The limit.
        max: usize,
    },
    /// A bound is NaN or infinite.
    #[error("axis `{name}` range {from}:{to} must be finite")]
    NonFiniteRange {
        /// The parameter.
        name: String,
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
    },
    /// The range is reversed or empty.
    #[error("axis `{name}` range {from}:{to} must increase (from < to)")]
    ReversedRange {
        /// The parameter.
        name: String,
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
    },
}

/// A bad axis, with the flag (or field) it came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{flag}: {problem}")]
pub struct AxisError {
    /// Where the axis came from (`--omega`, `--x`, `x axis`, ...).
    pub flag: String,
    /// What is wrong.
    pub problem: AxisProblem,
}

const RANGE: (&str, &str) = ("FROM:TO:N", "0.1:3:400");
const NAMED: (&str, &str) = ("NAME:FROM:TO:N", "omega:0.1:3:400");

impl Axis {
    /// An axis (not yet validated).
    pub fn new(name: &str, from: f64, to: f64, n: usize) -> Self {
        Self {
            name: name.to_string(),
            from,
            to,
            n,
        }
    }

    /// Parse `NAME:FROM:TO:N` given with `flag`, then [`Axis::validate`] it.
    ///
    /// # Errors
    /// [`AxisProblem::Malformed`], or as [`Axis::validate`].
    pub fn parse(flag: &str, spec: &str, max_points: usize) -> Result<Self, AxisError> {
        let malformed = || malformed(flag, "axis".into(), spec, NAMED);
        let (name, rest) = spec.split_once(':').ok_or_else(malformed)?;
        let name = name.trim();
        if name.is_empty() || name.parse::<f64>().is_ok() {
            return Err(malformed());
        }
        let (from, to, n) = split_range(rest).ok_or_else(malformed)?;
        let axis = Self::new(name, from, to, n);
        axis.validate(flag, max_points)?;
        Ok(axis)
    }

    /// Parse `FROM:TO:N` for parameter `name` given with `flag`, then
    /// [`Axis::validate`] it.
    ///
    /// # Errors
    /// [`AxisProblem::Malformed`], or as [`Axis::validate`].
    pub fn parse_range(
        flag: &str,
        name: &str,
        spec: &str,
        max_points: usize,
    ) -> Result<Self, AxisError> {
        let (from, to, n) = split_range(spec).ok_or_else(|| {
            let subject = format!("`{name}` range");
            malformed(flag, subject, spec, RANGE)
        })?;
        let axis = Self::new(name, from, to, n);
        axis.validate(flag, max_points)?;
        Ok(axis)
    }

    /// Check the point count (`2 ..= max_points`) and the range (finite, increasing).
    ///
    /// # Errors
    /// [`AxisProblem::TooFewPoints`], [`AxisProblem::TooManyPoints`],
    /// [`AxisProblem::NonFiniteRange`], [`AxisProblem::ReversedRange`], naming `flag`.
    pub fn validate(&self, flag: &str, max_points: usize) -> Result<(), AxisError> {
        let name = self.name.clone();
        let (from, to, n) = (self.from, self.to, self.n);
        let problem = if n < 2 {
            AxisProblem::TooFewPoints { name, n }
        } else if n > max_points {
            AxisProblem::TooManyPoints {
                name,
                n,
                max: max_points,
            }
        } else if !(from.is_finite() && to.is_finite()) {
            AxisProblem::NonFiniteRange { name, from, to }
        } else if from >= to {
            AxisProblem::ReversedRange { name, from, to }
        } else {
            return Ok(());
        };
        Err(AxisError {
            flag: flag.to_string(),
            problem,
        })
    }

    /// The values, `from + (to - from) i / (n - 1)`, with the last exactly `to`.
    pub fn values(&self) -> Vec<f64> {
        let d = self.to - self.from;
        (0..self.n)
            .map(|i| {
                if i + 1 == self.n {
                    self.to
                } else {
                    self.from + d * i as f64 / (self.n - 1) as f64
                }
            })
            .collect()
    }
}

fn malformed(
    flag: &str,
    subject: String,
    spec: &str,
    (form, example): (&'static str, &'static str),
) -> AxisError {
    AxisError {
        flag: flag.to_string(),
        problem: AxisProblem::Malformed {
            subject,
            spec: spec.to_string(),
            form,
            example,
        },
    }
}

/// `FROM:TO:N` as numbers, or `None` when malformed.
fn split_range(spec: &str) -> Option<(f64, f64, usize)> {
    let mut parts = spec.split(':');
    let from = parts.next()?.trim().parse().ok()?;
    let to = parts.next()?.trim().parse().ok()?;
    let n = parts.next()?.trim().parse().ok()?;
    parts.next().is_none().then_some((from, to, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_named_and_range_forms() {
        let a = Axis::parse("--x", "omega:0.5:2.5:5", 100).unwrap();
        assert_eq!(a, Axis::new("omega", 0.5, 2.5, 5));
        assert_eq!(a.values(), vec![0.5, 1.0, 1.5, 2.0, 2.5]);
        let b = Axis::parse_range("--eps", "eps", " 0 : 1 : 3 ", 100).unwrap();
        assert_eq!(b.values(), vec![0.0, 0.5, 1.0]);
    }

    #[test]
    fn every_error_names_the_flag() {
        let cases: [(&str, &str); 8] = [
            ("omega:0.5:2.5", "must be NAME:FROM:TO:N"),
            ("0.5:2.5:3:4", "must be NAME:FROM:TO:N"),
            ("omega:0.5:2.5:3:4", "must be NAME:FROM:TO:N"),
            ("omega:0.5:2.5:-3", "must be NAME:FROM:TO:N"),
            ("omega:0.5:2.5:1", "has 1 points"),
            ("omega:0.5:2.5:101", "at most 100 per axis"),
            ("omega:nan:2.5:10", "must be finite"),
            ("omega:2.5:2.5:10", "must increase"),
        ];
        for (spec, want) in cases {
            let e = Axis::parse("--x", spec, 100).unwrap_err();
            let msg = e.to_string();
            assert!(
                msg.starts_with("--x: ") && msg.contains(want),
                "{spec}: {msg}"
            );
        }
        let e = Axis::parse_range("--omega", "omega", "0.5:2.5", 100).unwrap_err();
        assert_eq!(
            e.to_string(),
            "--omega: `omega` range `0.5:2.5` must be FROM:TO:N, e.g. 0.1:3:400"
        );
    }

    #[test]
    fn last_value_is_exact() {
        let a = Axis::new("eps", 0.1, 0.7, 7);
        assert_eq!(*a.values().last().unwrap(), 0.7);
        assert_eq!(a.values().len(), 7);
    }
}
