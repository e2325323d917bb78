//! Shared helpers of the integration tests.

use geardyn_model::{Case, Params};
use std::path::PathBuf;

/// Path of a shipped data file.
pub fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(path)
}

/// The parameters of a shipped case with overrides.
pub fn case_params(path: &str, sets: &[(&str, f64)]) -> Params {
    let mut case = Case::load(data(path)).expect("shipped case loads");
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    case.apply_sets(&sets).expect("valid overrides");
    case.params.into_paper().unwrap()
}
