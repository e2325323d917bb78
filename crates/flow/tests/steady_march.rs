//! The march to a steady state on the linear oscillator forced at `W = 1 / k` of the
//! marching frequency, `x'' + 2 zeta x' + x = F cos(W t)` with the forcing as two
//! augmented oscillator states: its steady state repeats every `k` periods `T = 2 pi`
//! (not fewer), and at the section it is the closed form
//! `x = Re(F e^{i W t} / (1 - W^2 + 2 i zeta W))`.

mod common;

use common::linear::Linear;
use geardyn_flow::{march_to_steady, Engine, FlowOptions, Periodicity, SteadyOptions};
use nalgebra::Complex;
use std::f64::consts::PI;

const ZETA: f64 = 0.2;
const F: f64 = 0.5;

/// State `[x, v, 1, cos w t, sin w t]`.
fn forced(w: f64) -> Linear {
    Linear {
        n_phys: 2,
        forcing: Some(w),
        period: 2.0 * PI,
        clearances: Vec::new(),
        max_frequency: 1.0,
        time_invariant: true,
        rows: Box::new(|_, _, a| {
            a[(0, 1)] = 1.0;
            a[(1, 0)] = -1.0;
            a[(1, 1)] = -2.0 * ZETA;
            a[(1, 3)] = F;
        }),
    }
}

#[test]
fn the_march_finds_the_forcing_period_and_the_closed_form_orbit() {
    for k in [1usize, 2, 3, 5] {
        let w = 1.0 / k as f64;
        let sys = forced(w);
        let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
        let st = engine.state(&[0.0, 0.0], 0).unwrap();
        let s = march_to_steady(&mut engine, st, &SteadyOptions::default()).unwrap();
        assert_eq!(
            s.periodicity,
            Periodicity::Periodic { period: k },
            "k = {k}"
        );
        assert!(s.periods < 100, "k = {k}: {} periods", s.periods);
        // the closed form at t = periods * T
        let t = s.state.period_index as f64 * 2.0 * PI;
        let h = Complex::new(F, 0.0) / Complex::new(1.0 - w * w, 2.0 * ZETA * w);
        let e = Complex::new(0.0, w * t).exp();
        let (x, v) = ((h * e).re, (h * e * Complex::new(0.0, w)).re);
        assert!(
            (s.state.z[0] - x).abs() < 1e-9,
            "k = {k}: x {} vs {x}",
            s.state.z[0]
        );
        assert!(
            (s.state.z[1] - v).abs() < 1e-9,
            "k = {k}: v {} vs {v}",
            s.state.z[1]
        );
    }
}
