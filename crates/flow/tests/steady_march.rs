//! The march to a steady state on the linear oscillator forced at `W = 1 / k` of the
//! marching frequency, `x'' + 2 zeta x' + x = F cos(W t)` with the forcing as two
//! augmented oscillator states: its steady state repeats every `k` periods `T = 2 pi`
//! (not fewer), and at the section it is the closed form
//! `x = Re(F e^{i W t} / (1 - W^2 + 2 i zeta W))`.

use geardyn_flow::{
    march_to_steady, Clearance, Engine, FlowOptions, Periodicity, PwlSystem, Region, SteadyOptions,
};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

const ZETA: f64 = 0.2;
const F: f64 = 0.5;

struct Forced {
    w: f64,
}

impl PwlSystem for Forced {
    fn dim(&self) -> usize {
        4
    }
    fn n_phys(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        2.0 * PI
    }
    fn clearances(&self) -> &[Clearance] {
        &[]
    }
    fn matrix(&self, _: Region, _: f64, a: &mut DMatrix<f64>) {
        a.fill(0.0);
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -1.0;
        a[(1, 1)] = -2.0 * ZETA;
        a[(1, 2)] = F;
        a[(2, 3)] = -self.w;
        a[(3, 2)] = self.w;
    }
    fn set_aux(&self, t: f64, z: &mut DVector<f64>) {
        z[2] = (self.w * t).cos();
        z[3] = (self.w * t).sin();
    }
    fn max_frequency(&self) -> f64 {
        1.0
    }
    fn is_time_invariant(&self) -> bool {
        true
    }
}

#[test]
fn the_march_finds_the_forcing_period_and_the_closed_form_orbit() {
    for k in [1usize, 2, 3, 5] {
        let sys = Forced { w: 1.0 / k as f64 };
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
        let h = Complex::new(F, 0.0) / Complex::new(1.0 - sys.w * sys.w, 2.0 * ZETA * sys.w);
        let e = Complex::new(0.0, sys.w * t).exp();
        let (x, v) = ((h * e).re, (h * e * Complex::new(0.0, sys.w)).re);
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
