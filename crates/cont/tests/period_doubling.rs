//! Period doubling on the logistic map (closed form: doubling at r = 3, period-2 orbit
//! known): detected, located, and the switched branch has period 2.

use geardyn_cont::palc::branch_from;
use geardyn_cont::samples::LogisticMap;
use geardyn_cont::switching::switch_period_doubling;
use geardyn_cont::{continuation, ContOptions, SpecialKind};
use nalgebra::DVector;

#[test]
fn logistic_map_doubling_and_switch() {
    let mut p = LogisticMap { r: 2.5 };
    let x0 = DVector::from_element(1, 0.6);
    let opts = ContOptions::default();
    let br = branch_from(&mut p, &x0, 3.4, 1, &opts).unwrap();
    for pt in &br.points {
        assert!((pt.x[0] - (1.0 - 1.0 / pt.param)).abs() < 1e-12);
        assert!((pt.multipliers[0][0] - (2.0 - pt.param)).abs() < 1e-9);
    }
    let pd: Vec<_> = br
        .specials
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
        .collect();
    assert_eq!(pd.len(), 1);
    assert!(
        (pd[0].point.param - 3.0).abs() <= 1e-10,
        "{}",
        pd[0].point.param
    );
    let sw = switch_period_doubling(&mut p, &pd[0].point.x, 3.0, 1, 1e-2, &opts.newton).unwrap();
    let br2 = continuation(&mut p, sw.solution, &sw.guide, (2.5, 3.4), 2, &opts);
    assert_eq!(br2.period, 2);
    assert!(br2.points.len() > 3);
    for pt in &br2.points {
        let (lo, hi) = LogisticMap::period_two(pt.param);
        let d = (pt.x[0] - lo).abs().min((pt.x[0] - hi).abs());
        // the state error is the residual over the distance of (Phi^2 - I) from
        // singular, which vanishes at the doubling: tight away from it
        let bound = if pt.param > 3.05 { 1e-10 } else { 1e-7 };
        assert!(d < bound, "r = {}: {} vs {lo}, {hi}", pt.param, pt.x[0]);
        assert!(pt.residual <= 1e-11 * (1.0 + pt.x[0].abs()));
        assert!(pt.param >= 3.0 - 1e-12);
    }
}
