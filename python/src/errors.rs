//! Errors as Python exceptions: bad input is a `ValueError`, a failure of the
//! computation a `geardyn.SolverError` (a `RuntimeError`), both with the message the
//! CLI prints after `error: `.

use geardyn_analysis::AnalysisError;
use geardyn_model::ModelError;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::PyErr;

pyo3::create_exception!(
    _native,
    SolverError,
    PyRuntimeError,
    "A failure of the computation (not of the input), with where it happened."
);

/// An error of a call: bad input (`ValueError`) or a solver failure (`SolverError`).
#[derive(Debug)]
pub enum Failure {
    /// The input is at fault.
    Input(String),
    /// The computation failed.
    Solver(String),
}

/// The error's text, then each cause in the chain that the text does not already
/// contain (as the CLI prints it).
fn message(err: &dyn std::error::Error) -> String {
    geardyn_analysis::chain_message(err)
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::Flow { .. } => Failure::Solver(message(&e)),
            _ => Failure::Input(message(&e)),
        }
    }
}

impl From<AnalysisError> for Failure {
    fn from(e: AnalysisError) -> Self {
        if e.is_bad_input() {
            Failure::Input(message(&e))
        } else {
            Failure::Solver(message(&e))
        }
    }
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> Self {
        match f {
            Failure::Input(m) => PyValueError::new_err(m),
            Failure::Solver(m) => SolverError::new_err(m),
        }
    }
}
