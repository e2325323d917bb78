//! A dead-zone oscillator, the smallest system with a clearance:
//! `x'' + 2 zeta x' + k g(x) = f`, `g(x) = x - b` above `b`, `0` in `|x| <= b`, `x + b`
//! below `-b` (or `g(x) = x` without clearance). Augmented state `[x, v, 1]`.

use geardyn_flow::{state_of, Clearance, PwlSystem, Region, FREE};
use nalgebra::{DMatrix, DVector};

/// The oscillator and its forcing period.
pub struct DeadZone {
    /// Stiffness.
    pub k: f64,
    /// Damping ratio (for `k = 1`).
    pub zeta: f64,
    /// Constant force.
    pub f: f64,
    /// The period the engine marches by.
    pub period: f64,
    /// `[Clearance::symmetric(0, b)]`, or empty for the linear oscillator.
    pub clearances: Vec<Clearance>,
}

impl DeadZone {
    /// The undamped unit spring (`k = 1`) with the gap `|x| <= 1`, force `f`.
    pub fn unit_gap(f: f64, period: f64) -> Self {
        Self {
            k: 1.0,
            zeta: 0.0,
            f,
            period,
            clearances: vec![Clearance::symmetric(0, 1.0)],
        }
    }
}

impl PwlSystem for DeadZone {
    fn dim(&self) -> usize {
        3
    }
    fn n_phys(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn clearances(&self) -> &[Clearance] {
        &self.clearances
    }
    fn matrix(&self, region: Region, _t: f64, a: &mut DMatrix<f64>) {
        a.fill(0.0);
        a[(0, 1)] = 1.0;
        a[(1, 1)] = -2.0 * self.zeta;
        a[(1, 2)] = self.f;
        match self.clearances.first() {
            None => a[(1, 0)] = -self.k,
            Some(c) => {
                let s = state_of(region, 0);
                if s != FREE {
                    a[(1, 0)] = -self.k;
                    a[(1, 2)] += self.k * c.half_gap * f64::from(s);
                }
            }
        }
    }
    fn set_aux(&self, _t: f64, z: &mut DVector<f64>) {
        z[2] = 1.0;
    }
    fn max_frequency(&self) -> f64 {
        self.k.sqrt()
    }
    fn is_time_invariant(&self) -> bool {
        true
    }
}
