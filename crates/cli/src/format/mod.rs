//! The output documents as tidy CSV ([`csv`]) and as short human summaries
//! ([`table`]), rendered from the JSON document itself, so every format says the same
//! numbers. The layouts are documented in docs/output.md.

mod csv;
mod table;

use crate::error::{CliError, CliResult};
use serde_json::Value;

/// A field the renderer needs is missing from a document (a bug, never bad input).
#[derive(Debug)]
struct DocError(&'static str);

impl From<DocError> for CliError {
    fn from(e: DocError) -> Self {
        CliError::Serialize(serde::ser::Error::custom(format!(
            "the document has no usable field `{}`",
            e.0
        )))
    }
}

/// `doc[key]`, or the error naming `key`.
fn field<'a>(doc: &'a Value, key: &'static str) -> Result<&'a Value, DocError> {
    doc.get(key).ok_or(DocError(key))
}

/// `doc[key]` as a list.
fn items<'a>(doc: &'a Value, key: &'static str) -> Result<&'a [Value], DocError> {
    doc.get(key)
        .and_then(Value::as_array)
        .map(Vec::as_slice)
        .ok_or(DocError(key))
}

/// `doc[key]` for a key known only at run time (a parameter name).
fn items_named<'a>(doc: &'a Value, key: &str) -> Result<&'a [Value], DocError> {
    doc.get(key)
        .and_then(Value::as_array)
        .map(Vec::as_slice)
        .ok_or(DocError("the axis values"))
}

/// The schema name of a document (`geardyn.sweep`, ...).
fn schema_name(doc: &Value) -> &str {
    doc["schema"]["name"].as_str().unwrap_or("")
}

/// The document as tidy CSV.
///
/// # Errors
/// A document without a CSV layout, or one missing a field (a bug).
pub(crate) fn csv(doc: &Value) -> CliResult<String> {
    let text = match schema_name(doc) {
        "geardyn.simulate" => csv::simulate(doc)?,
        "geardyn.sweep" => csv::sweep(doc)?,
        "geardyn.branch" => csv::branch(doc)?,
        "geardyn.cascade" => csv::cascade(doc)?,
        "geardyn.jumps" => csv::jumps(doc)?,
        "geardyn.floquet_map" => csv::floquet_map(doc)?,
        "geardyn.chart" => csv::chart(doc)?,
        "geardyn.basins" => csv::basins(doc)?,
        other => return Err(unsupported("csv", other)),
    };
    Ok(text)
}

/// The document as a short human summary in aligned columns.
///
/// # Errors
/// A document without a table layout, or one missing a field (a bug).
pub(crate) fn table(doc: &Value) -> CliResult<String> {
    let text = match schema_name(doc) {
        "geardyn.simulate" => table::simulate(doc)?,
        "geardyn.sweep" => table::sweep(doc)?,
        "geardyn.branch" => table::branch(doc)?,
        "geardyn.cascade" => table::cascade(doc)?,
        "geardyn.jumps" => table::jumps(doc)?,
        "geardyn.floquet_map" => table::floquet_map(doc)?,
        "geardyn.chart" => table::chart(doc)?,
        "geardyn.basins" => table::basins(doc)?,
        other => return Err(unsupported("table", other)),
    };
    Ok(text)
}

fn unsupported(format: &str, schema: &str) -> CliError {
    CliError::BadInput(format!(
        "--format {format}: the {schema} document has no {format} layout (use --format json)"
    ))
}
