//! The natural-parameter corrector (`ContOptions::natural_min`) against pseudo-arclength
//! alone on Fig. 4 (eps = 0.2): the same special points, every point a shooting solution
//! when recomputed independently, and a fold-safe threshold enforced.

mod common;

use geardyn_analysis::{core_branch, AnalysisError, BranchOptions, GearProblem};
use geardyn_cont::{ContError, PeriodicProblem, SpecialKind};
use nalgebra::DVector;

#[test]
fn natural_steps_find_the_pseudo_arclength_special_points() {
    let params = common::fig04(0.2);
    let natural = BranchOptions::default();
    let mut palc = BranchOptions::default();
    palc.cont.natural_min = 2.0;
    let a = core_branch(&params.clone().into(), "omega", 0.2, 2.0, &natural).expect("natural");
    let b = core_branch(&params.clone().into(), "omega", 0.2, 2.0, &palc).expect("palc");
    assert!(
        a.stats.natural > a.stats.accepted / 2,
        "natural steps taken: {:?}",
        a.stats
    );
    assert_eq!(b.stats.natural, 0, "{:?}", b.stats);
    let kinds = |br: &geardyn_cont::CoreBranch<_>| -> Vec<SpecialKind> {
        br.specials.iter().map(|s| s.kind).collect()
    };
    assert_eq!(kinds(&a), kinds(&b));
    assert_eq!(common::kinds(&a, SpecialKind::Fold).len(), 2);
    for (sa, sb) in a.specials.iter().zip(&b.specials) {
        // both locate to 1e-11; the cell counts (chosen along different point sequences)
        // differ, which moves the points by the integrator's tolerance
        let d = (sa.point.param - sb.point.param).abs();
        assert!(
            d < 1e-10,
            "{:?}: {} vs {} ({d:e})",
            sa.kind,
            sa.point.param,
            sb.point.param
        );
    }
    // every accepted point of the natural branch solves the shooting problem, recomputed
    // by a fresh problem (its own cell count) at the point's parameter
    let tol = natural.cont.newton.tol;
    for pt in &a.points {
        let mut prob =
            GearProblem::new(&params.clone().into(), "omega", natural.flow.clone()).unwrap();
        prob.set_param(pt.param).unwrap();
        prob.adapt().unwrap();
        let x = DVector::from_column_slice(pt.x.as_slice());
        let end = prob.propagate(&x, 1, false).unwrap();
        let r = (&end.x - &x).amax();
        assert!(
            r <= 10.0 * tol * (1.0 + x.amax()),
            "W {}: residual {r:e}",
            pt.param
        );
    }
}

#[test]
fn natural_threshold_must_keep_folds_for_pseudo_arclength() {
    let params = common::fig04(0.2);
    let mut opts = BranchOptions::default();
    // a step may turn the tangent by acos(0.97) = 14 degrees: sin of that is 0.243
    opts.cont.natural_min = 0.2;
    match core_branch(&params.clone().into(), "omega", 0.2, 2.0, &opts) {
        Err(AnalysisError::Cont(ContError::InvalidOption { name, .. })) => {
            assert_eq!(name, "natural_min")
        }
        other => panic!("expected an invalid natural_min, got {other:?}"),
    }
    opts.cont.natural_min = 0.25;
    assert!(core_branch(&params.clone().into(), "omega", 0.6, 0.7, &opts).is_ok());
}
