//! Eq. (5) with Fig. 4's parameters (eps = 0.2, b = 1) against an independent
//! brute-force integrator (fixed-step RK4, crossings located by bisection): the state at
//! the end of every period and every crossing time agree to 1e-8.

use crate::common::case_params;
use crate::reference::{brute_force, Eq5};
use geardyn_analysis::response::steady_response;
use geardyn_flow::SteadyOptions;
use geardyn_flow::{Engine, FlowOptions, Record};
use geardyn_model::{Contact, GearSystem};

const PERIODS: usize = 20;
/// RK4 steps per period of the brute-force run.
const STEPS: usize = 16384;

fn compare(w: f64, x0: (f64, f64), expect_impacts: bool) -> f64 {
    let p = case_params("paper/fig04.json", &[("eps", 0.2), ("omega", w)]);
    let sys = GearSystem::new(&p.clone().into()).unwrap();
    let e5 = Eq5::of(&p);
    assert_eq!((e5.eps, e5.b), (0.2, 1.0));
    let (ends, want) = brute_force(&e5, x0, PERIODS, STEPS);
    // the brute force against itself at half the steps: its own error is far below 1e-8
    let (ends_coarse, _) = brute_force(&e5, x0, PERIODS, STEPS / 2);
    let self_err = ends
        .iter()
        .zip(&ends_coarse)
        .map(|(a, b)| (a.0 - b.0).abs().max((a.1 - b.1).abs()))
        .fold(0.0, f64::max);
    assert!(
        self_err < 1e-9,
        "W {w}: brute force not converged ({self_err:e})"
    );

    let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut st = eng.state(&[x0.0, x0.1], 0).unwrap();
    let mut got = Vec::new();
    let mut worst = 0.0f64;
    for end in &ends {
        let adv = eng.advance(&mut st, 1, Record::default()).unwrap();
        got.extend(adv.crossings);
        let err = (st.z[0] - end.0).abs().max((st.z[1] - end.1).abs());
        worst = worst.max(err);
    }
    assert_eq!(
        got.len(),
        want.len(),
        "W {w}: {} engine crossings vs {} brute-force",
        got.len(),
        want.len()
    );
    if expect_impacts {
        // separations, and contacts regained by impact (drive or back side)
        let impacts = want.iter().filter(|c| c.1 == 0).count();
        assert!(
            impacts >= 4,
            "W {w}: expected an impacting orbit, brute force has {} crossings",
            want.len()
        );
    } else {
        assert!(
            want.is_empty(),
            "W {w}: expected no crossings, found {want:?}"
        );
    }
    // A crossing time is defined to (state error) / |velocity|: shallow crossings are
    // checked by the position mismatch |dt v| they imply, brisk ones (|v| > 0.01) by dt.
    let (mut worst_t, mut worst_dx) = (0.0f64, 0.0f64);
    for (g, &(t, from, to)) in got.iter().zip(&want) {
        assert_eq!((g.from, g.to), (from, to), "W {w}: crossing at {t}");
        let dt = (g.t - t).abs();
        worst_dx = worst_dx.max(dt * g.velocity.abs());
        if g.velocity.abs() > 0.01 {
            worst_t = worst_t.max(dt);
        }
        assert!(
            dt * g.velocity.abs() < 1e-8 && dt < 1e-6,
            "W {w}: crossing at {} vs {t} with velocity {}",
            g.t,
            g.velocity
        );
    }
    eprintln!(
        "W {w}, x0 {x0:?}: {} crossings in {PERIODS} periods; max |state error| {worst:.2e}, \
         max |crossing time error| {worst_t:.2e} (|v| > 0.01), max |dt v| {worst_dx:.1e} \
         (brute force self-error {self_err:.1e})",
        want.len()
    );
    assert!(worst < 1e-8, "W {w}: state error {worst:e}");
    assert!(worst_t < 1e-8, "W {w}: crossing time error {worst_t:e}");
    worst.max(worst_t)
}

/// The steady state at `w` reached from the static state (a starting point only), whose
/// contact pattern must be `contact`.
fn steady_state(w: f64, contact: Contact) -> (f64, f64) {
    let p = case_params("paper/fig04.json", &[("eps", 0.2), ("omega", w)]);
    let sys = GearSystem::new(&p.clone().into()).unwrap();
    let r = steady_response(
        &sys,
        &sys.static_state(),
        &FlowOptions::default(),
        &SteadyOptions::default(),
    )
    .unwrap();
    assert_eq!(r.contact, contact, "W {w}");
    (r.state[0], r.state[1])
}

#[test]
fn eq5_agrees_with_brute_force_no_impact() {
    // from the steady state, at frequencies where the teeth stay in contact
    for w in [0.3, 0.7] {
        let x0 = steady_state(w, Contact::NoImpact);
        compare(w, x0, false);
    }
}

#[test]
fn eq5_agrees_with_brute_force_impacting() {
    // started with a large velocity, so that the teeth separate and impact
    compare(0.5, (1.1, 0.8), true);
    compare(0.9, (1.1, 0.0), true);
    compare(0.9, (0.0, 1.2), true);
}

#[test]
fn eq5_agrees_with_brute_force_impacting_high() {
    compare(1.2, (1.1, 1.5), true);
    compare(1.6, (-1.5, 2.0), true);
    // from the static equilibrium: separations grow out of the transient
    compare(2.0, (1.1, 0.0), true);
    // on the single-sided impacting steady state
    compare(1.4, steady_state(1.4, Contact::SingleSided), true);
}
