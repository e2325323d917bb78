//! The period-map fast path (a period proved crossing-free is one mat-vec) on a
//! dead-zone oscillator in contact, forced near resonance from rest: its beat grows
//! until the motion leaves contact after many clean periods. The first crossing time
//! against the closed-form motion in contact (the fast path must neither miss nor move
//! it), the path used before it; and a damped contact orbit near its boundary, marched
//! by the map once its proof holds.

mod common;

use common::linear::Linear;
use geardyn_flow::{Clearance, Engine, FlowOptions, Record, FREE};
use nalgebra::Complex;
use std::f64::consts::PI;

const ZETA: f64 = 0.002;
const F0: f64 = 0.5;
const F: f64 = 0.015;
const W: f64 = 0.98;

/// `x'' + 2 zeta x' + g(x) = F0 + F cos(W t)`, `g` the dead zone of half gap 1;
/// state `[x, v, 1, cos W t, sin W t]`.
fn forced_dead_zone() -> Linear {
    Linear {
        n_phys: 2,
        forcing: Some(W),
        period: 2.0 * PI / W,
        clearances: vec![Clearance::symmetric(0, 1.0)],
        max_frequency: 1.0,
        time_invariant: true,
        rows: Box::new(|s, _, a| {
            a[(0, 1)] = 1.0;
            a[(1, 1)] = -2.0 * ZETA;
            a[(1, 2)] = F0;
            a[(1, 3)] = F;
            if s != FREE {
                a[(1, 0)] = -1.0;
                a[(1, 2)] += f64::from(s);
            }
        }),
    }
}

/// The motion in contact from rest at the static deflection `x = 1 + F0`:
/// `x = 1 + F0 + Re(H e^{i W t}) + e^{-zeta t} (a cos wd t + b sin wd t)`.
fn in_contact(t: f64) -> f64 {
    let h = Complex::new(F, 0.0) / Complex::new(1.0 - W * W, 2.0 * ZETA * W);
    let wd = (1.0 - ZETA * ZETA).sqrt();
    // x(0) = 1 + F0, x'(0) = 0
    let a = -h.re;
    let b = (-(h * Complex::new(0.0, W)).re + ZETA * a) / wd;
    1.0 + F0
        + (h * Complex::new(0.0, W * t).exp()).re
        + (-ZETA * t).exp() * (a * (wd * t).cos() + b * (wd * t).sin())
}

/// Short cells: the bound's cell margin grows as `tau^4` (the load row makes the matrix
/// bound 2.5), and at the default 24 cells it exceeds the distance to the boundary.
fn opts() -> FlowOptions {
    FlowOptions {
        cells: Some(128),
        ..FlowOptions::default()
    }
}

#[test]
fn the_first_release_after_clean_periods_is_the_closed_forms() {
    // the closed form's first return to x = 1: scan, then bisect
    let mut t = 0.0;
    while in_contact(t + 0.01) > 1.0 {
        t += 0.01;
    }
    let (mut lo, mut hi) = (t, t + 0.01);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if in_contact(mid) > 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let release = 0.5 * (lo + hi);
    let period = 2.0 * PI / W;
    assert!(
        release > 10.0 * period,
        "the beat takes {} periods",
        release / period
    );
    let sys = forced_dead_zone();
    let mut engine = Engine::new(&sys, opts()).unwrap();
    let mut st = engine.state(&[1.0 + F0, 0.0], 0).unwrap();
    let mut first = None;
    let mut mapped_before = 0;
    for _ in 0..200 {
        let mapped = engine.mapped_periods();
        let adv = engine.advance(&mut st, 1, Record::default()).unwrap();
        if let Some(c) = adv.crossings.first() {
            first = Some(c.t);
            mapped_before = mapped;
            break;
        }
        // the map is built only after two clean periods (an impacting march never pays
        // for it)
        if st.period_index <= 2 {
            assert_eq!(engine.mapped_periods(), 0, "period {}", st.period_index);
        }
        // in contact the state is the closed form's at the section
        let t = st.period_index as f64 * period;
        assert!(
            (st.z[0] - in_contact(t)).abs() < 1e-10,
            "t = {t}: {} vs {}",
            st.z[0],
            in_contact(t)
        );
    }
    let first = first.expect("the motion leaves contact");
    assert!(
        (first - release).abs() < 1e-9,
        "first crossing at {first}, closed form {release}"
    );
    assert!(
        mapped_before > 0,
        "no period was marched by the map before the release"
    );
}

#[test]
fn a_contact_orbit_that_stays_near_its_boundary_is_marched_by_the_map() {
    // x'' + 0.1 x' + (x - 1) = 0.5 in contact from x = 1.05 at rest: a damped oscillation
    // about 1.5 that comes within 0.05 of the boundary x = 1 and never reaches it (within
    // 0.23 after the two clean periods before the map is tried). With 48 cells
    // (tau = 0.13, a = 2 |A| = 5.2) the proof's interpolation margin
    // 4 tau^4 / 384 a^4 |P| |z| e^(a tau) is about 0.01, so every later period is one
    // mat-vec; the state is the closed form's
    use common::oscillator::DeadZone;
    let sys = DeadZone {
        k: 1.0,
        zeta: 0.05,
        f: 0.5,
        period: 2.0 * PI,
        clearances: vec![Clearance::symmetric(0, 1.0)],
    };
    let opts = FlowOptions {
        cells: Some(48),
        ..FlowOptions::default()
    };
    let mut engine = Engine::new(&sys, opts).unwrap();
    let mut st = engine.state(&[1.05, 0.0], 0).unwrap();
    let adv = engine.advance(&mut st, 40, Record::default()).unwrap();
    assert!(adv.crossings.is_empty(), "{:?}", adv.crossings);
    assert_eq!(engine.mapped_periods(), 38);
    let (z, wd) = (0.05f64, (1.0 - 0.05f64 * 0.05).sqrt());
    let t = 40.0 * 2.0 * PI;
    let (a, b) = (-0.45, -0.45 * z / wd);
    let e = (-z * t).exp();
    let x = 1.5 + e * (a * (wd * t).cos() + b * (wd * t).sin());
    let v = e * ((b * wd - z * a) * (wd * t).cos() - (a * wd + z * b) * (wd * t).sin());
    assert!((st.z[0] - x).abs() < 1e-10, "{} vs {x}", st.z[0]);
    assert!((st.z[1] - v).abs() < 1e-10, "{} vs {v}", st.z[1]);
}
