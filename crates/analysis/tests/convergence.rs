//! Fold location converges: halving the integrator tolerance moves W_fold by < 1e-9.

mod common;

use geardyn_analysis::{core_branch, BranchOptions};
use geardyn_cont::SpecialKind;

fn folds(eps: f64, tol: f64) -> Vec<f64> {
    let params = common::fig04(eps);
    let mut opts = BranchOptions::default();
    opts.flow.tol = tol;
    let br = core_branch(&params.clone().into(), "omega", 0.5, 0.9, &opts).unwrap();
    common::kinds(&br, SpecialKind::Fold)
}

#[test]
fn fold_moves_less_than_1e9_when_tolerance_halves() {
    for tol in [1e-10, 1e-12] {
        let a = folds(0.2, tol);
        let b = folds(0.2, tol / 2.0);
        assert_eq!(a.len(), 2, "{a:?}");
        assert_eq!(b.len(), 2, "{b:?}");
        for (x, y) in a.iter().zip(&b) {
            eprintln!(
                "tol {tol:e}: W_fold {x:.14} -> {y:.14} (moved {:.2e})",
                (x - y).abs()
            );
            assert!((x - y).abs() < 1e-9, "tol {tol:e}: {x} vs {y}");
        }
    }
}
