//! The fold that ends Fig. 4's stable period-2 branch (eps = 0.2, the down sweep's jump
//! near W = 1.04): located by continuation of the 2-period map, and checked by direct
//! simulation with a fresh engine 1e-5 on either side: above it the march from the
//! fold's orbit settles on a period-2 orbit next to it, below it the orbit is gone.

mod common;

use geardyn_analysis::{core_branch, BranchOptions};
use geardyn_cont::SpecialKind;
use geardyn_flow::{FlowOptions, Periodicity, SteadyOptions};
use geardyn_model::GearSystem;

#[test]
fn period_two_fold_matches_direct_simulation_to_1e5() {
    let params = common::fig04(0.2);
    let opts = BranchOptions {
        period: 2,
        ..BranchOptions::default()
    };
    let br = core_branch(&params.clone().into(), "omega", 1.98, 1.0, &opts).unwrap();
    assert_eq!(br.period, 2);
    let folds: Vec<_> = br
        .specials
        .iter()
        .filter(|s| s.kind == SpecialKind::Fold)
        .collect();
    assert_eq!(
        folds.len(),
        1,
        "{:?}",
        common::kinds(&br, SpecialKind::Fold)
    );
    let fold = &folds[0].point;
    let wf = fold.param;
    assert!(wf > 1.0 && wf < 1.1, "{wf}");
    // the stable side: the branch points just before the fold
    let before = &br.points[folds[0].after];
    assert!(before.stable && before.param > wf);

    let steady = SteadyOptions {
        max_periods: 40_000,
        ..SteadyOptions::default()
    };
    let march = |w: f64| {
        let mut p = params.clone();
        p.mesh.omega = w;
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        geardyn_analysis::response::steady_response(
            &sys,
            fold.x.as_slice(),
            &FlowOptions::default(),
            &steady,
        )
        .unwrap()
    };
    let above = march(wf + 1e-5);
    assert_eq!(above.periodicity, Periodicity::Periodic { period: 2 });
    assert!(
        (above.p_a - fold.info.summary.p_a).abs() < 2e-2,
        "{} vs {}",
        above.p_a,
        fold.info.summary.p_a
    );
    let below = march(wf - 1e-5);
    let same = below.periodicity == Periodicity::Periodic { period: 2 }
        && (below.p_a - fold.info.summary.p_a).abs() < 5e-2;
    assert!(
        !same,
        "W = {}: still on the period-2 orbit ({:?}, p_a {})",
        wf - 1e-5,
        below.periodicity,
        below.p_a
    );
}
