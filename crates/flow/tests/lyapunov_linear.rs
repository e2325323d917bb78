//! The largest Lyapunov exponent of the damped linear oscillator `x'' + 2 zeta x' + x = f`
//! is `-zeta` (both eigenvalues `-zeta +- i sqrt(1 - zeta^2)`): a closed form for
//! `lyapunov::largest_lyapunov` in its own crate (a gap found by cargo-mutants,
//! docs/testing.md). The monodromy is `exp(-zeta T)` times a matrix similar to a rotation,
//! so the tangent norm's log departs from `-zeta t` by a bounded amount (`ln` of the
//! eigenvector basis' condition number, about `zeta`); over 400 periods (t = 1900) that
//! moves the fitted slope by `< 1e-4`.

mod common;

use common::oscillator::DeadZone;
use geardyn_flow::lyapunov::{largest_lyapunov, LyapunovOptions};
use geardyn_flow::{Engine, FlowOptions};
use std::f64::consts::PI;

#[test]
fn exponent_of_the_damped_linear_oscillator_is_minus_zeta() {
    let zeta = 0.05;
    let sys = DeadZone {
        k: 1.0,
        zeta,
        f: 0.2,
        period: 2.0 * PI / 1.3,
        clearances: Vec::new(),
    };
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut st = engine.state(&[0.3, -0.1], 0).unwrap();
    let opts = LyapunovOptions {
        transient: 10,
        align: 20,
        periods: 400,
        ..LyapunovOptions::default()
    };
    let ly = largest_lyapunov(&mut engine, &mut st, &opts).unwrap();
    assert!(
        (ly.exponent + zeta).abs() < 1e-4,
        "{} vs {}",
        ly.exponent,
        -zeta
    );
    assert!(
        (ly.mean_rate + zeta).abs() < 1e-4,
        "{} vs {}",
        ly.mean_rate,
        -zeta
    );
    // the half-window slopes agree with the whole to the same bound
    assert!(ly.error < 2e-4, "error {}", ly.error);
    assert_eq!(ly.periods, 400);
    assert!((ly.period - 2.0 * PI / 1.3).abs() < 1e-15);
}

#[test]
fn an_exponent_is_classed_against_three_errors_and_the_zero_tolerance() {
    use geardyn_flow::lyapunov::{class_of, Classification, Lyapunov};
    let l = |exponent: f64, error: f64| Lyapunov {
        exponent,
        error,
        mean_rate: exponent,
        periods: 100,
        period: 1.0,
        growth: Vec::new(),
    };
    // margin = 3 error + zero_tol = 0.004
    assert_eq!(class_of(&l(0.05, 0.001), 1e-3), Classification::Chaotic);
    assert_eq!(
        class_of(&l(0.0035, 0.001), 1e-3),
        Classification::QuasiPeriodic
    );
    assert_eq!(
        class_of(&l(-0.0035, 0.001), 1e-3),
        Classification::QuasiPeriodic
    );
    assert_ne!(
        class_of(&l(-0.05, 0.001), 1e-3),
        Classification::QuasiPeriodic
    );
    assert_ne!(class_of(&l(-0.05, 0.001), 1e-3), Classification::Chaotic);
}
