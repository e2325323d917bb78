//! The JSON envelope (schema, case, parameters, solver settings), where it goes, and
//! exit codes.

use anyhow::Context;
use geardyn_model::ModelError;
use serde::Serialize;
use std::path::Path;

/// `{"name": ..., "version": ...}` of an output document.
#[derive(Debug, Clone, Serialize)]
pub struct Schema {
    /// e.g. `geardyn.sweep`.
    pub name: &'static str,
    /// Bumped on any incompatible change.
    pub version: u32,
}

/// An input error: exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// A solver failure after partial output was written: exit code 1.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct SolverFailure(pub String);

/// Exit code for an error: 2 for bad input, 1 for a solver failure.
pub fn exit_code(err: &anyhow::Error) -> u8 {
    if err.downcast_ref::<InputError>().is_some() {
        return 2;
    }
    if let Some(geardyn_cont::ContError::InvalidOption { .. }) = err.downcast_ref() {
        return 2;
    }
    if let Some(e) = err.downcast_ref::<geardyn_analysis::AnalysisError>() {
        return if e.is_bad_input() { 2 } else { 1 };
    }
    match err.downcast_ref::<ModelError>() {
        Some(ModelError::Flow { .. }) | None => 1,
        Some(_) => 2,
    }
}

/// The one-line message of an error: its text, then each cause in the chain that the
/// text does not already contain (error types that print their source inline would
/// otherwise show it twice).
pub fn message(err: &anyhow::Error) -> String {
    let mut msg = err.to_string();
    for cause in err.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg.push_str(": ");
            msg.push_str(&c);
        }
    }
    msg
}

/// Write `doc` as pretty JSON to `out` or stdout.
///
/// # Errors
/// Serialization or I/O failure.
pub fn write_json<T: Serialize>(doc: &T, out: Option<&Path>) -> anyhow::Result<()> {
    let mut text = serde_json::to_string_pretty(doc).context("serializing the output")?;
    text.push('\n');
    match out {
        Some(p) => std::fs::write(p, text).with_context(|| format!("writing {}", p.display())),
        None => {
            use std::io::Write;
            let mut so = std::io::stdout().lock();
            so.write_all(text.as_bytes()).context("writing to stdout")
        }
    }
}
