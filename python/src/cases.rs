//! The shipped cases, embedded so that `load_case("fig04")` works outside the
//! checkout, and the resolution of a case argument (name, path or JSON text).

use geardyn_model::{Case, ModelError};

/// `(full name, JSON text)` of every shipped case: the list the binary builds in
/// (`paper/fig04`, `systems/two-stage`, ...).
const BUILTIN: &[(&str, &str)] = &include!("../../data/builtin.rs");

/// The shipped cases Python reads, `(name, JSON text)`: the paper's and the user-defined
/// systems (the physical-unit experiments are converted by the CLI only). A name is the
/// short form (`fig04`, `two-stage`), or the full one where two folders share it
/// (`systems/fig04`; the short name is the paper's).
pub fn cases() -> Vec<(&'static str, &'static str)> {
    let kept = BUILTIN
        .iter()
        .filter(|(full, _)| full.starts_with("paper/") || full.starts_with("systems/"));
    let mut out: Vec<(&'static str, &'static str)> = Vec::new();
    for (full, text) in kept {
        let short = full.split_once('/').map_or(*full, |(_, s)| s);
        let name = if out.iter().any(|(n, _)| *n == short) {
            *full
        } else {
            short
        };
        out.push((name, text));
    }
    out
}

/// The case named, read from a path, or parsed from JSON text (starts with `{`), with
/// `sets` applied and validated (the CLI's `--set`).
pub fn resolve(arg: &str, sets: &[(String, f64)]) -> Result<Case, ModelError> {
    let stem = arg.strip_suffix(".json").unwrap_or(arg);
    let mut case = if arg.trim_start().starts_with('{') {
        Case::from_json(arg)?
    } else if let Some((name, text)) = cases().into_iter().find(|(n, _)| *n == stem) {
        Case::from_json(text).map_err(|e| match e {
            ModelError::Parse { reason, .. } => ModelError::Parse {
                path: name.into(),
                reason,
            },
            other => other,
        })?
    } else {
        Case::load(arg)?
    };
    case.apply_sets(sets)?;
    Ok(case)
}
