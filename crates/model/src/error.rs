//! Errors of the model layer: bad case files, bad parameters, and engine failures.

use geardyn_flow::FlowError;
use std::sync::Arc;

/// A model or case failure; every variant names what is wrong.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The case file could not be read (missing, a directory or special file, too big,
    /// not UTF-8); the I/O error is the source.
    #[error("cannot read case file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Shared so that the error stays `Clone`.
        source: Arc<std::io::Error>,
    },
    /// The case file is not valid JSON or does not match the case schema.
    #[error("case file {path}: {reason}")]
    Parse {
        /// The file.
        path: String,
        /// What the parser said, with the line and column.
        reason: String,
    },
    /// A parameter breaks its rule.
    #[error("invalid parameter `{field}` = {value}: {rule}")]
    InvalidField {
        /// The parameter's name.
        field: String,
        /// Its value, printed short.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A parameter name that cannot be right for any value (a harmonic index too large).
    #[error("invalid parameter name `{name}`: {rule}")]
    InvalidName {
        /// The name given.
        name: String,
        /// Why no value can make it right.
        rule: String,
    },
    /// `--set` named a parameter this model does not have.
    #[error("unknown parameter `{name}` for model {model} (known: {known})")]
    UnknownParameter {
        /// The name given.
        name: String,
        /// The model of the case.
        model: String,
        /// The names this model knows.
        known: String,
    },
    /// An analysis that exists for other models only (e.g. the paper's figures).
    #[error("{what} is not available for a {model} case: {why}")]
    NotForModel {
        /// The analysis or option.
        what: String,
        /// The model of the case.
        model: String,
        /// Why, and what to use instead.
        why: String,
    },
    /// The engine failed.
    #[error("solver failure at omega = {omega}: {source}")]
    Flow {
        /// Mesh frequency W of the system.
        omega: f64,
        /// The engine's error.
        source: FlowError,
    },
}

/// Equal variants with equal fields; two I/O errors are equal when their kind and text are
/// (`std::io::Error` has no `PartialEq`).
impl PartialEq for ModelError {
    fn eq(&self, other: &Self) -> bool {
        use ModelError::*;
        match (self, other) {
            (Io { path: a, source: x }, Io { path: b, source: y }) => {
                a == b && x.kind() == y.kind() && x.to_string() == y.to_string()
            }
            (Parse { path: a, reason: x }, Parse { path: b, reason: y }) => a == b && x == y,
            (
                InvalidField {
                    field: a,
                    value: x,
                    rule: r,
                },
                InvalidField {
                    field: b,
                    value: y,
                    rule: s,
                },
            ) => a == b && x == y && r == s,
            (
                UnknownParameter {
                    name: a,
                    model: x,
                    known: r,
                },
                UnknownParameter {
                    name: b,
                    model: y,
                    known: s,
                },
            ) => a == b && x == y && r == s,
            (InvalidName { name: a, rule: x }, InvalidName { name: b, rule: y }) => {
                a == b && x == y
            }
            (
                NotForModel {
                    what: a,
                    model: x,
                    why: r,
                },
                NotForModel {
                    what: b,
                    model: y,
                    why: s,
                },
            ) => a == b && x == y && r == s,
            (
                Flow {
                    omega: a,
                    source: x,
                },
                Flow {
                    omega: b,
                    source: y,
                },
            ) => a == b && x == y,
            _ => false,
        }
    }
}

impl ModelError {
    /// True when the input is at fault (a case file, a parameter or its name), false for
    /// an engine failure.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, ModelError::Flow { .. })
    }

    pub(crate) fn field(field: &str, value: f64, rule: &str) -> Self {
        ModelError::InvalidField {
            field: field.to_string(),
            value: show(value),
            rule: rule.to_string(),
        }
    }
}

/// A number as messages show it: the shortest text that reads back to the same f64,
/// in exponent form when the plain one is long and the exponent form shorter (`1e300`,
/// not 301 digits; `1e-9`; but `20000`).
pub fn show(v: f64) -> String {
    let plain = v.to_string();
    let exp = format!("{v:e}");
    if plain.len() > 10 && exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}
