//! Two period doublings 2e-3 apart (a multiplier dipping below -1 by 1e-6 and coming
//! back, closed form `r = 1 -+ 1e-3`): both are found and located, although the
//! branch's steps are up to 0.08 long.

use geardyn_cont::palc::branch_from;
use geardyn_cont::samples::{DoublingPair, ScalarAffine};
use geardyn_cont::{ContOptions, SpecialKind, Stop};
use nalgebra::DVector;

fn doublings(from: f64, to: f64, delta: f64) -> (Vec<f64>, usize) {
    let mut p = DoublingPair {
        r: from,
        r0: 1.0,
        delta,
    };
    let x0 = DVector::from_element(1, 0.5);
    let br = branch_from(&mut p, &x0, to, 1, &ContOptions::default()).unwrap();
    assert_eq!(br.stop, Stop::Completed);
    for pt in &br.points {
        // on the branch: x* = 1 / (1 - mu)
        let x = 1.0 / (1.0 - p.multiplier(pt.param));
        assert!((pt.x[0] - x).abs() < 1e-12, "{} vs {x}", pt.x[0]);
    }
    let pd = br
        .specials
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
        .map(|s| s.point.param)
        .collect();
    (pd, br.points.len())
}

#[test]
fn a_pair_of_doublings_inside_one_step_is_found() {
    for (from, to) in [(0.0, 2.0), (2.0, 0.0), (0.3, 1.7)] {
        let (pd, n) = doublings(from, to, 1e-6);
        let exact = DoublingPair {
            r: from,
            r0: 1.0,
            delta: 1e-6,
        }
        .doublings();
        let mut want = exact.to_vec();
        if from > to {
            want.reverse();
        }
        assert_eq!(pd.len(), 2, "{from} -> {to}: {pd:?} ({n} points)");
        for (got, want) in pd.iter().zip(&want) {
            assert!(
                (got - want).abs() <= 1e-10,
                "{from} -> {to}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn a_dip_that_stays_above_minus_one_gives_no_doubling() {
    // the multiplier comes within 1e-6 of -1 and turns back: no special point
    let (pd, _) = doublings(0.0, 2.0, -1e-6);
    assert!(pd.is_empty(), "{pd:?}");
}

#[test]
fn a_pair_of_grazings_inside_one_step_is_found() {
    // the step control watches multipliers only: the dip check alone finds this pair
    for (from, to, r0) in [(0.0, 2.0, 1.0), (2.0, 0.0, 1.0), (0.0, 2.0, 0.731)] {
        let delta = 1e-6;
        // x -> x / 2 + 1 (multiplier 0.5 everywhere: no multiplier to approach) with
        // the margin (r - r0)^2 - delta: two grazings 2 sqrt(delta) apart
        let mut p = ScalarAffine {
            r: from,
            mu: 0.5,
            c: Box::new(|_| 1.0),
            margin: Some(Box::new(move |r| (r - r0).powi(2) - delta)),
        };
        let x0 = DVector::from_element(1, 2.0);
        let br = branch_from(&mut p, &x0, to, 1, &ContOptions::default()).unwrap();
        assert_eq!(br.stop, Stop::Completed);
        let mut got: Vec<f64> = br
            .specials
            .iter()
            .filter(|s| s.kind == SpecialKind::Grazing)
            .map(|s| s.point.param)
            .collect();
        got.sort_by(f64::total_cmp);
        // a straight branch (x* = 2): only the dip cuts are rejected trials, and the
        // arclength of each point is the distance along it, to the end point at `to`
        assert!(br.stats.dips >= 1, "{:?}", br.stats);
        assert_eq!(br.stats.rejected, br.stats.dips, "{:?}", br.stats);
        let last = br.points.last().unwrap();
        assert_eq!(last.param, to);
        for w in br.points.windows(2) {
            let ds = w[1].s - w[0].s;
            let dist = (w[1].param - w[0].param).hypot(w[1].x[0] - w[0].x[0]);
            assert!(
                (ds - dist).abs() <= 1e-9 * (1.0 + dist),
                "{} -> {}: s {ds} vs {dist}",
                w[0].param,
                w[1].param
            );
        }
        let want = [r0 - delta.sqrt(), r0 + delta.sqrt()];
        assert_eq!(
            got.len(),
            2,
            "{from} -> {to}, r0 {r0}: {got:?} ({} points)",
            br.points.len()
        );
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= 1e-9, "{from} -> {to}: {g} vs {w}");
        }
    }
}

#[test]
fn stops_are_equal_exactly_when_every_field_is() {
    let reduced = |period, defect, last_param| Stop::PeriodReduced {
        period,
        defect,
        last_param,
    };
    let base = reduced(1, 1e-9, 0.5);
    assert_eq!(base, reduced(1, 1e-9, 0.5));
    for other in [
        reduced(2, 1e-9, 0.5),
        reduced(1, 2e-9, 0.5),
        reduced(1, 1e-9, 0.6),
    ] {
        assert_ne!(base, other);
        assert_ne!(other, base);
    }
    let unbounded = |norm, last_param| Stop::Unbounded { norm, last_param };
    assert_eq!(unbounded(40.0, 0.9), unbounded(40.0, 0.9));
    assert_ne!(unbounded(40.0, 0.9), unbounded(41.0, 0.9));
    assert_ne!(unbounded(40.0, 0.9), unbounded(40.0, 0.8));
    let closed = |last_param| Stop::Closed { last_param };
    assert_eq!(closed(0.3), closed(0.3));
    assert_ne!(closed(0.3), closed(0.4));
    assert_ne!(Stop::Completed, Stop::MaxSteps);
    assert_ne!(closed(0.5), reduced(1, 0.0, 0.5));
}

#[test]
fn a_branch_that_starts_exactly_on_a_doubling_reports_it_there() {
    // r0 = 0, delta = 1/4: mu(-1/2) = -1 + 1/4 - 1/4 = -1 exactly, so the test function
    // det(M + I) is exactly zero at the first point and positive beyond it: a sign
    // change located at the start, not a step that cannot be taken
    let mut p = DoublingPair {
        r: -0.5,
        r0: 0.0,
        delta: 0.25,
    };
    assert_eq!(p.multiplier(-0.5), -1.0);
    let x0 = DVector::from_element(1, 0.5);
    let br = branch_from(&mut p, &x0, -1.0, 1, &ContOptions::default()).unwrap();
    assert_eq!(br.stop, Stop::Completed);
    let pd: Vec<f64> = br
        .specials
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
        .map(|s| s.point.param)
        .collect();
    assert_eq!(pd, [-0.5]);
}
