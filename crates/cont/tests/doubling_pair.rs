//! Two period doublings 2e-3 apart (a multiplier dipping below -1 by 1e-6 and coming
//! back, closed form `r = 1 -+ 1e-3`): both are found and located, although the
//! branch's steps are up to 0.08 long.

use geardyn_cont::palc::branch_from;
use geardyn_cont::samples::DoublingPair;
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
