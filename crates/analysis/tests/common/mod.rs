//! Shared helpers of the integration tests.
#![allow(dead_code)]

use geardyn_analysis::{core_branch, BranchOptions, GearSummary};
use geardyn_cont::{CoreBranch, SpecialKind};
use geardyn_model::{Case, Params};

/// Fig. 4's case with `eps` set.
pub fn fig04(eps: f64) -> Params {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json");
    let mut case = Case::load(path).expect("fig04 case");
    case.apply_sets(&[("eps".into(), eps)]).expect("eps");
    case.params.into_paper().unwrap()
}

/// The W branch over [from, to] with default options.
pub fn w_branch(params: &Params, from: f64, to: f64) -> CoreBranch<GearSummary> {
    core_branch(
        &params.clone().into(),
        "omega",
        from,
        to,
        &BranchOptions::default(),
    )
    .expect("branch")
}

/// Parameter values of the special points of one kind.
pub fn kinds<S>(br: &CoreBranch<S>, kind: SpecialKind) -> Vec<f64> {
    br.specials
        .iter()
        .filter(|s| s.kind == kind)
        .map(|s| s.point.param)
        .collect()
}
