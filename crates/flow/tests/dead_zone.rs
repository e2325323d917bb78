//! The engine on a dead-zone oscillator against its closed-form motion: crossing
//! times and velocities, the state after a period, and the monodromy's multipliers.

mod common;

use common::oscillator::DeadZone;
use geardyn_flow::floquet::Multipliers;
use geardyn_flow::{Clearance, Engine, FlowOptions, Record, BACK, DRIVE, FREE};
use std::f64::consts::PI;

fn record() -> Record {
    Record {
        segments: false,
        monodromy: true,
    }
}

#[test]
fn free_flight_contact_and_release_match_the_closed_form() {
    // x' = 0.5 from x = 0 in the gap |x| <= 1: contact at t = 2, a half oscillation of
    // the unit spring (pi), release at x = 1 with x' = -0.5, then free flight
    let sys = DeadZone::unit_gap(0.0, 2.0 * PI);
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut st = engine.state(&[0.0, 0.5], 0).unwrap();
    let adv = engine.advance(&mut st, 1, record()).unwrap();
    let c = &adv.crossings;
    assert_eq!(c.len(), 2, "{c:?}");
    assert!((c[0].t - 2.0).abs() < 1e-13, "{:?}", c[0]);
    assert_eq!((c[0].from, c[0].to), (FREE, DRIVE));
    assert!((c[0].velocity - 0.5).abs() < 1e-13);
    assert!((c[1].t - (2.0 + PI)).abs() < 1e-12, "{:?}", c[1]);
    assert_eq!((c[1].from, c[1].to), (DRIVE, FREE));
    assert!((c[1].velocity + 0.5).abs() < 1e-12);
    let x_end = 1.0 - 0.5 * (2.0 * PI - 2.0 - PI);
    assert!((st.z[0] - x_end).abs() < 1e-12, "{}", st.z[0]);
    assert!((st.z[1] + 0.5).abs() < 1e-12);
    assert_eq!(st.period_index, 1);
    // x' = -0.5 from x = 0.429: the back boundary at x = -1 after 2.858
    let adv = engine.advance(&mut st, 1, record()).unwrap();
    assert_eq!(adv.crossings[0].to, BACK);
    let t_back = 2.0 * PI + (x_end + 1.0) / 0.5;
    assert!((adv.crossings[0].t - t_back).abs() < 1e-12);
}

#[test]
fn linear_damped_oscillator_multipliers_have_modulus_exp_minus_zeta_t() {
    let (zeta, t) = (0.05, 2.0 * PI / 1.3);
    let sys = DeadZone {
        k: 1.0,
        zeta,
        f: 0.2,
        period: t,
        clearances: Vec::new(),
    };
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut st = engine.state(&[0.3, -0.1], 0).unwrap();
    let adv = engine.advance(&mut st, 3, record()).unwrap();
    assert!(adv.crossings.is_empty());
    // the closed form: x = f + e^{-zeta s} (a cos wd s + b sin wd s)
    let wd = (1.0 - zeta * zeta).sqrt();
    let (a, b) = (0.3 - 0.2, (-0.1 + zeta * (0.3 - 0.2)) / wd);
    let s = 3.0 * t;
    let x = 0.2 + (-zeta * s).exp() * (a * (wd * s).cos() + b * (wd * s).sin());
    assert!((st.z[0] - x).abs() < 1e-13, "{} vs {x}", st.z[0]);
    // the physical block of the three-period monodromy
    let m = adv.monodromy.unwrap().view((0, 0), (2, 2)).into_owned();
    let mu = Multipliers::from_monodromy(&m).unwrap();
    assert!((mu.spectral_radius() - (-zeta * s).exp()).abs() < 1e-13);
    assert!(mu.is_stable());
}

#[test]
fn at_rest_on_the_boundary_it_goes_where_the_force_pushes() {
    // x = b = 1, x' = 0: a force -0.2 pulls it into the gap (free flight
    // x = 1 - 0.1 t^2), a force 0.2 pushes it into contact (x - 1 = 0.2 (1 - cos t)); no
    // spurious crossing at t = 0 from whichever side the state is put in
    let t: f64 = 2.0;
    for (f, region, x, v) in [
        (-0.2, FREE, 1.0 - 0.1 * t * t, -0.2 * t),
        (0.2, DRIVE, 1.0 + 0.2 * (1.0 - t.cos()), 0.2 * t.sin()),
    ] {
        let sys = DeadZone {
            k: 1.0,
            zeta: 0.0,
            f,
            period: t,
            clearances: vec![Clearance::symmetric(0, 1.0)],
        };
        let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
        let mut st = engine.state(&[1.0, 0.0], 0).unwrap();
        let adv = engine.advance(&mut st, 1, record()).unwrap();
        assert!(adv.crossings.len() <= 1, "f = {f}: {:?}", adv.crossings);
        for c in &adv.crossings {
            assert!(c.t.abs() < 1e-12 && c.to == region, "f = {f}: {c:?}");
        }
        assert_eq!(geardyn_flow::state_of(st.region, 0), region, "f = {f}");
        assert!((st.z[0] - x).abs() < 1e-12, "f = {f}: {} vs {x}", st.z[0]);
        assert!((st.z[1] - v).abs() < 1e-12, "f = {f}: {} vs {v}", st.z[1]);
    }
}

#[test]
fn a_state_on_a_boundary_is_in_the_region_its_velocity_enters() {
    // on x = +-1: the side the velocity points to; at rest, the gap
    let sys = DeadZone::unit_gap(0.0, 1.0);
    let engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    for (x, v, want) in [
        (1.0, 0.1, DRIVE),
        (1.0, 0.0, FREE),
        (1.0, -0.1, FREE),
        (-1.0, -0.1, BACK),
        (-1.0, 0.0, FREE),
        (-1.0, 0.1, FREE),
        (1.5, -0.1, DRIVE),
        (-1.5, 0.1, BACK),
    ] {
        let st = engine.state(&[x, v], 0).unwrap();
        assert_eq!(
            geardyn_flow::state_of(st.region, 0),
            want,
            "x = {x}, v = {v}"
        );
    }
}

/// Impacts on both sides at several speeds, against the closed form: from `x = 0` with
/// `x' = v`, contact at `t1 = 1 / v`, a half oscillation of the unit spring (`pi`), free
/// flight across the gap (`2 / v`), the other side's half oscillation, ...; every crossing
/// at speed `v`, each time to rounding of `t` (measured: at most 1.1e-13 at `t` up to 40,
/// velocities to 8e-15 relative).
#[test]
fn impacts_on_both_sides_are_exact_to_rounding() {
    for v in [0.3, 0.5, 0.9, 1.7] {
        let sys = DeadZone::unit_gap(0.0, 40.0);
        let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
        let mut st = engine.state(&[0.0, v], 0).unwrap();
        let adv = engine.advance(&mut st, 1, record()).unwrap();
        // v t covers 2 per flight and the contacts add pi each: 8 at the slowest speed
        assert!(adv.crossings.len() >= 8, "v = {v}: {:?}", adv.crossings);
        let mut t = 1.0 / v;
        for (i, c) in adv.crossings.iter().enumerate() {
            // the drive side at crossings 0, 1, the back side at 2, 3, ...; in, then out
            let side = if (i / 2) % 2 == 0 { DRIVE } else { BACK };
            let (from, to) = if i % 2 == 0 {
                (FREE, side)
            } else {
                (side, FREE)
            };
            let want_v =
                if (i / 2) % 2 == 0 { v } else { -v } * if i % 2 == 0 { 1.0 } else { -1.0 };
            assert_eq!((c.from, c.to), (from, to), "v = {v}, crossing {i}");
            assert!(
                (c.t - t).abs() <= 4e-15 * (1.0 + t),
                "v = {v}, crossing {i}: {} vs {t}",
                c.t
            );
            assert!(
                (c.velocity - want_v).abs() <= 2e-14 * v,
                "v = {v}, crossing {i}: {} vs {want_v}",
                c.velocity
            );
            t += if i % 2 == 0 { PI } else { 2.0 / v };
        }
    }
}

#[test]
fn a_frozen_contact_region_is_the_time_invariant_contact_oscillator() {
    // the drive-contact region kept everywhere: x'' = -(x - 1), no clearance; a region
    // of a time-invariant system has one constant matrix, so the frozen system says so
    use geardyn_flow::{uniform_region, Frozen, PwlSystem};
    let sys = DeadZone::unit_gap(0.0, 2.0);
    let frozen = Frozen {
        sys: &sys,
        region: uniform_region(1, DRIVE),
    };
    assert!(frozen.is_time_invariant());
    assert!(frozen.clearances().is_empty());
    let mut engine = Engine::new(&frozen, FlowOptions::default()).unwrap();
    // from x = 0.5 (inside the gap, but in contact here): x = 1 - 0.5 cos t
    let mut st = engine.state(&[0.5, 0.0], 0).unwrap();
    let adv = engine.advance(&mut st, 1, record()).unwrap();
    assert!(adv.crossings.is_empty());
    assert!(
        (st.z[0] - (1.0 - 0.5 * 2f64.cos())).abs() < 1e-13,
        "{}",
        st.z[0]
    );
    assert!((st.z[1] - 0.5 * 2f64.sin()).abs() < 1e-13, "{}", st.z[1]);
    let m = engine.physical_block(&adv.monodromy.unwrap());
    let (c, s) = (2f64.cos(), 2f64.sin());
    let want = nalgebra::DMatrix::from_row_slice(2, 2, &[c, s, -s, c]);
    assert!((&m - &want).amax() < 1e-13, "{m}");
}

#[test]
fn leaving_the_boundary_inwards_and_coming_back_inside_one_cell_is_one_crossing() {
    // from x = 1 exactly with x' = -0.5, a force 10 in the gap turns it back: free
    // flight x = 1 - 0.5 t + 5 t^2 to x = 1 at t = 0.1 with x' = 0.5, well inside the
    // first of 24 cells (0.26 long); no crossing at t = 0
    let sys = DeadZone {
        k: 1.0,
        zeta: 0.0,
        f: 10.0,
        period: 2.0 * PI,
        clearances: vec![Clearance::symmetric(0, 1.0)],
    };
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut st = engine.state(&[1.0, -0.5], 0).unwrap();
    assert_eq!(geardyn_flow::state_of(st.region, 0), FREE);
    let adv = engine.advance(&mut st, 1, record()).unwrap();
    let c = &adv.crossings[0];
    assert_eq!((c.from, c.to), (FREE, DRIVE), "{c:?}");
    assert!((c.t - 0.1).abs() < 1e-14, "{c:?}");
    assert!((c.velocity - 0.5).abs() < 1e-13, "{c:?}");
}

/// Two uncoupled unit-gap oscillators `[x1, x2, v1, v2, 1]`, clearance `j` on `x_j`.
struct TwoGaps {
    clearances: Vec<Clearance>,
}

impl geardyn_flow::PwlSystem for TwoGaps {
    fn dim(&self) -> usize {
        5
    }
    fn n_phys(&self) -> usize {
        4
    }
    fn period(&self) -> f64 {
        2.0 * PI
    }
    fn clearances(&self) -> &[Clearance] {
        &self.clearances
    }
    fn matrix(&self, region: geardyn_flow::Region, _t: f64, a: &mut nalgebra::DMatrix<f64>) {
        a.fill(0.0);
        for j in 0..2 {
            a[(j, 2 + j)] = 1.0;
            let s = geardyn_flow::state_of(region, j);
            if s != FREE {
                a[(2 + j, j)] = -1.0;
                a[(2 + j, 4)] = f64::from(s);
            }
        }
    }
    fn set_aux(&self, _t: f64, z: &mut nalgebra::DVector<f64>) {
        z[4] = 1.0;
    }
    fn max_frequency(&self) -> f64 {
        1.0
    }
    fn is_time_invariant(&self) -> bool {
        true
    }
}

#[test]
fn two_clearances_reaching_the_same_level_in_one_cell_cross_at_their_own_times() {
    // from x = 0 at speeds 0.5 and 0.5 / 1.01: contact at t = 1 / v (2 and 2.02, in one
    // cell of 0.26), a half oscillation pi, release; the second boundary has the same
    // level x = 1 as the one just crossed, and is not on it
    let sys = TwoGaps {
        clearances: vec![Clearance::symmetric(0, 1.0), Clearance::symmetric(1, 1.0)],
    };
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let v = [0.5, 0.5 / 1.01];
    let mut st = engine.state(&[0.0, 0.0, v[0], v[1]], 0).unwrap();
    let adv = engine.advance(&mut st, 1, record()).unwrap();
    let want = [
        (0, FREE, DRIVE, 1.0 / v[0]),
        (1, FREE, DRIVE, 1.0 / v[1]),
        (0, DRIVE, FREE, 1.0 / v[0] + PI),
        (1, DRIVE, FREE, 1.0 / v[1] + PI),
    ];
    assert_eq!(adv.crossings.len(), 4, "{:?}", adv.crossings);
    for (c, &(j, from, to, t)) in adv.crossings.iter().zip(&want) {
        assert_eq!((c.clearance, c.from, c.to), (j, from, to), "{c:?}");
        assert!((c.t - t).abs() < 1e-13, "{c:?} vs {t}");
    }
}
