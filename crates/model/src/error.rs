//! Errors of the model layer: bad case files, bad parameters, and engine failures.

use geardyn_flow::FlowError;

/// A model or case failure; every variant names what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The case file could not be read.
    #[error("cannot read case file {path}: {reason}")]
    Io { path: String, reason: String },
    /// The case file is not valid JSON or does not match the case schema.
    #[error("case file {path}: {reason}")]
    Parse { path: String, reason: String },
    /// A parameter breaks its rule.
    #[error("invalid parameter `{field}` = {value}: {rule}")]
    InvalidField {
        field: String,
        value: String,
        rule: String,
    },
    /// `--set` named a parameter this model does not have.
    #[error("unknown parameter `{name}` for model {model} (known: {known})")]
    UnknownParameter {
        name: String,
        model: String,
        known: String,
    },
    /// The engine failed.
    #[error("solver failure at omega = {omega}: {source}")]
    Flow { omega: f64, source: FlowError },
}

impl ModelError {
    pub(crate) fn field(field: &str, value: f64, rule: &str) -> Self {
        ModelError::InvalidField {
            field: field.to_string(),
            value: value.to_string(),
            rule: rule.to_string(),
        }
    }
}
