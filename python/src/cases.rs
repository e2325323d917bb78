//! The shipped paper cases, embedded so that `load_case("fig04")` works outside the
//! checkout, and the resolution of a case argument (name, path or JSON text).

use geardyn_model::{Case, ModelError};

/// `(name, JSON text)` of every case in `data/paper`.
pub const CASES: &[(&str, &str)] = &[
    ("fig03", include_str!("../../data/paper/fig03.json")),
    ("fig04", include_str!("../../data/paper/fig04.json")),
    ("fig05", include_str!("../../data/paper/fig05.json")),
    ("fig06", include_str!("../../data/paper/fig06.json")),
    ("fig07", include_str!("../../data/paper/fig07.json")),
    ("fig09", include_str!("../../data/paper/fig09.json")),
    ("fig10", include_str!("../../data/paper/fig10.json")),
    ("fig11", include_str!("../../data/paper/fig11.json")),
    ("fig12", include_str!("../../data/paper/fig12.json")),
    ("fig13", include_str!("../../data/paper/fig13.json")),
    ("fig14", include_str!("../../data/paper/fig14.json")),
];

/// The case named, read from a path, or parsed from JSON text (starts with `{`), with
/// `sets` applied and validated (the CLI's `--set`).
pub fn resolve(arg: &str, sets: &[(String, f64)]) -> Result<Case, ModelError> {
    let stem = arg.strip_suffix(".json").unwrap_or(arg);
    let mut case = if arg.trim_start().starts_with('{') {
        Case::from_json(arg)?
    } else if let Some((name, text)) = CASES.iter().find(|(n, _)| *n == stem) {
        Case::from_json(text).map_err(|e| match e {
            ModelError::Parse { reason, .. } => ModelError::Parse {
                path: (*name).into(),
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
