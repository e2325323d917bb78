//! Curves of period-2 special points in Fig. 4's (W, eps) plane: the boundaries of the
//! subharmonic resonance's cascade. The chart's tracer switches onto the period-2 branch
//! at the doubling of the seed branch (eps = 0.25, W = 1.9206) and traces the fold and
//! the period doubling (2 -> 4) it finds there on the 2-period map. Checked at points
//! of each curve against the brute-force reference of `brute_ref` (fixed RK4 steps,
//! crossings by bisection, its own finite-difference monodromy): the curve's state is a
//! fixed point of the reference's 2-period map and not of its 1-period map, and the
//! reference's multipliers of the 2-period map have one at +1 on the fold curve and at
//! -1 on the doubling curve.

use crate::brute_force_rotor::STEPS;
use crate::brute_ref::{eigenvalues, Model};
use crate::common::case_params;
use geardyn_analysis::{trace_curves, CurveOptions};
use geardyn_cont::curves::CurveKind;

fn amax(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn fig04_period_two_fold_and_doubling_curves_are_the_references_bifurcations() {
    let params = case_params("paper/fig04.json", &[]);
    let opts = CurveOptions {
        kinds: vec![CurveKind::Fold, CurveKind::PeriodDoubling],
        seed_values: vec![0.25],
        max_period: 2,
        sides: false,
        ..CurveOptions::default()
    };
    let set = trace_curves(
        &params.clone().into(),
        ("omega", 0.9, 2.0),
        ("eps", 0.2, 0.45),
        &opts,
    )
    .expect("curves");
    assert!(set.stats.doubled_branches >= 1, "{:?}", set.stats);
    // the doubled branch's fold and grazing at its birth W are not seeds of their own
    assert!(set.stats.births >= 1, "{:?}", set.stats);
    for (kind, critical) in [(CurveKind::Fold, 1.0), (CurveKind::PeriodDoubling, -1.0)] {
        let curve = set
            .curves
            .iter()
            .find(|c| c.kind == kind && c.period == 2)
            .unwrap_or_else(|| panic!("no period-2 {kind:?} curve: {:?}", set.status));
        assert!(
            curve.points.len() >= 10,
            "{kind:?}: {} points",
            curve.points.len()
        );
        let span = curve.points.iter().map(|p| p[1]).fold(f64::NAN, f64::max)
            - curve.points.iter().map(|p| p[1]).fold(f64::NAN, f64::min);
        assert!(span > 0.1, "{kind:?} curve spans eps by {span}");
        // every fifth point, from the seed's neighbourhood to the far end
        let mut checked = 0;
        for (xy, state) in curve.points.iter().zip(&curve.states).step_by(5) {
            let m = Model::of(&case_params(
                "paper/fig04.json",
                &[("omega", xy[0]), ("eps", xy[1])],
            ));
            let size = 1.0 + amax(state.iter().copied());
            let two = amax(m.map(state, 2, STEPS).iter().zip(state).map(|(a, b)| a - b));
            let one = amax(m.map(state, 1, STEPS).iter().zip(state).map(|(a, b)| a - b));
            assert!(
                two < 1e-8 * size,
                "{kind:?} at {xy:?}: |phi_2(x) - x| = {two:e}"
            );
            assert!(
                one > 1e-3 * size,
                "{kind:?} at {xy:?}: period 1 (|phi_1(x) - x| = {one:e})"
            );
            let mu = eigenvalues(&m.monodromy(state, 2, STEPS));
            let nearest = mu
                .iter()
                .map(|z| (z.re - critical).hypot(z.im))
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-5,
                "{kind:?} at {xy:?}: the reference's multipliers {mu:?} miss {critical}"
            );
            checked += 1;
        }
        assert!(checked >= 2, "{kind:?}: {checked} points checked");
    }
}
