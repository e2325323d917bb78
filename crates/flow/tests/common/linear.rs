//! A linear system given by its physical rows, for tests with a closed form: state
//! `[x (n_phys), 1, cos W t, sin W t]` (the forcing pair only with `forcing: Some(W)`);
//! `rows(s, t, a)` writes the physical rows of `A` (`s` the contact state of the first
//! clearance, 0 without one) into a zeroed `a`, this module the constant's and the
//! forcing pair's.

use geardyn_flow::{state_of, Clearance, PwlSystem, Region};
use nalgebra::{DMatrix, DVector};

/// Writes the physical rows of `A` for a contact state and a time.
pub type Rows = Box<dyn Fn(i8, f64, &mut DMatrix<f64>) + Send + Sync>;

pub struct Linear {
    pub n_phys: usize,
    /// The forcing pair's angular frequency.
    pub forcing: Option<f64>,
    pub period: f64,
    pub clearances: Vec<Clearance>,
    pub max_frequency: f64,
    pub time_invariant: bool,
    pub rows: Rows,
}

impl Linear {
    /// Index of the constant 1 (the forcing pair follows it).
    pub fn one(&self) -> usize {
        self.n_phys
    }
}

impl PwlSystem for Linear {
    fn dim(&self) -> usize {
        self.n_phys + 1 + if self.forcing.is_some() { 2 } else { 0 }
    }
    fn n_phys(&self) -> usize {
        self.n_phys
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn clearances(&self) -> &[Clearance] {
        &self.clearances
    }
    fn matrix(&self, region: Region, t: f64, a: &mut DMatrix<f64>) {
        a.fill(0.0);
        let s = if self.clearances.is_empty() {
            0
        } else {
            state_of(region, 0)
        };
        (self.rows)(s, t, a);
        if let Some(w) = self.forcing {
            let c = self.one() + 1;
            a[(c, c + 1)] = -w;
            a[(c + 1, c)] = w;
        }
    }
    fn set_aux(&self, t: f64, z: &mut DVector<f64>) {
        let one = self.one();
        z[one] = 1.0;
        if let Some(w) = self.forcing {
            z[one + 1] = (w * t).cos();
            z[one + 2] = (w * t).sin();
        }
    }
    fn max_frequency(&self) -> f64 {
        self.max_frequency
    }
    fn is_time_invariant(&self) -> bool {
        self.time_invariant
    }
}
