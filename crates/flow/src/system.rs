//! The piecewise-linear time-varying system seen by the engine.
//!
//! The state is augmented, `z = [x; aux]`: `x` is the physical state (positions then
//! velocities), `aux` holds the constant 1 that carries affine terms and, optionally,
//! forcing oscillators (`cos r W t`, `sin r W t`). In a region the motion is then linear:
//!
//! ```text
//! z' = A_s(t) z,   A_s(t + T) = A_s(t)
//! ```
//!
//! so a region whose stiffness is constant is integrated exactly by one exponential.

use nalgebra::{DMatrix, DVector};

/// A region: the contact state of every clearance, encoded in base 3
/// (digit `state + 1` for clearance `j` at place `3^j`).
pub type Region = usize;

/// Contact state of one clearance coordinate.
pub const BACK: i8 = -1;
/// Separated (inside the dead zone).
pub const FREE: i8 = 0;
/// Drive-side contact.
pub const DRIVE: i8 = 1;

/// A dead-zone clearance on one position coordinate: boundaries at `center ± half_gap`
/// (drive contact above, back contact below). An asymmetric backlash (drive-side
/// clearance `b_d`, coast-side `b_c`) is `center = (b_d - b_c) / 2`,
/// `half_gap = (b_d + b_c) / 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// Index of the position coordinate in `x`.
    pub coord: usize,
    /// Half clearance `b_j > 0`.
    pub half_gap: f64,
    /// The middle of the dead zone (0 for a symmetric clearance).
    pub center: f64,
}

impl Clearance {
    /// The symmetric clearance `±half_gap` on `coord`.
    pub fn symmetric(coord: usize, half_gap: f64) -> Self {
        Self {
            coord,
            half_gap,
            center: 0.0,
        }
    }

    /// The drive-side boundary `center + half_gap`.
    pub fn upper(&self) -> f64 {
        self.center + self.half_gap
    }

    /// The back-side boundary `center - half_gap`.
    pub fn lower(&self) -> f64 {
        self.center - self.half_gap
    }
}

/// State of clearance `j` in `region`.
pub fn state_of(region: Region, j: usize) -> i8 {
    ((region / 3usize.pow(j as u32)) % 3) as i8 - 1
}

/// `region` with clearance `j` set to `state`.
pub fn with_state(region: Region, j: usize, state: i8) -> Region {
    let p = 3usize.pow(j as u32);
    region - (state_of(region, j) + 1) as usize * p + (state + 1) as usize * p
}

/// The region whose every clearance is in `state`.
pub fn uniform_region(n_clearances: usize, state: i8) -> Region {
    (0..n_clearances).fold(0, |r, j| with_state(r, j, state))
}

/// A linear time-varying system switched by dead-zone clearances.
pub trait PwlSystem: Sync {
    /// Length of the augmented state `z`.
    fn dim(&self) -> usize;
    /// Length of the physical state `x` (the leading part of `z`): `2 n`.
    fn n_phys(&self) -> usize;
    /// The period `T` of `A_s(t)`.
    fn period(&self) -> f64;
    /// The dead-zone clearances (empty for a linear system).
    fn clearances(&self) -> &[Clearance];
    /// Write `A_s(t)` (augmented, `dim x dim`) into `a`.
    fn matrix(&self, region: Region, t: f64, a: &mut DMatrix<f64>);
    /// Set the auxiliary part of `z` (constant, oscillators) to its exact value at `t`.
    fn set_aux(&self, t: f64, z: &mut DVector<f64>);
    /// An upper bound on the angular frequencies of the free motion, used to keep cells
    /// short against the fastest oscillation (so that no double crossing hides in a cell).
    fn max_frequency(&self) -> f64;
    /// True when `A_s` does not depend on `t` in any region (then the flow is exact).
    fn is_time_invariant(&self) -> bool;

    /// The times in `[0, period)` where `A_s(t)` is not smooth: the jumps of a
    /// piecewise-constant stiffness, the nodes of a tabulated one. The engine makes each
    /// a cell boundary, so that no Magnus step straddles one (a constant piece is then
    /// integrated exactly by its exponentials). Sorted and distinct; default: none.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    /// When every region's matrix is affine in one scalar of time,
    /// `A_s(t) = A0_s + c(t) A1_s` with `c` = [`PwlSystem::affine_coefficient`], write
    /// `A0_s`, `A1_s` of `region` and return true: the engine then builds its sixth-order
    /// cells with one commutator on fixed-size matrices (it checks the split against
    /// [`PwlSystem::matrix`] first). Default: false (the general Magnus formula).
    fn affine_parts(&self, region: Region, a0: &mut DMatrix<f64>, a1: &mut DMatrix<f64>) -> bool {
        let _ = (region, a0, a1);
        false
    }

    /// The scalar `c(t)` of [`PwlSystem::affine_parts`].
    fn affine_coefficient(&self, t: f64) -> f64 {
        let _ = t;
        0.0
    }

    /// The scaled Taylor coefficients of `c` = [`PwlSystem::affine_coefficient`] at `t`:
    /// `out[j] = c^(j)(t) h^j / j!` for every `j < out.len()`, so that
    /// `c(t + u h) = sum_j out[j] u^j`. Return false when `c` has no such closed form
    /// (the default): measures then evaluate the flow by one Magnus step per point.
    fn affine_coefficient_taylor(&self, t: f64, h: f64, out: &mut [f64]) -> bool {
        let _ = (t, h, out);
        false
    }

    /// Number of regions: `3^(number of clearances)`.
    fn n_regions(&self) -> usize {
        3usize.pow(self.clearances().len() as u32)
    }

    /// The region containing `x`; a coordinate exactly on a boundary goes to the side its
    /// velocity points to.
    fn region_of(&self, x: &[f64]) -> Region {
        let n = self.n_phys() / 2;
        let mut r = 0;
        for (j, c) in self.clearances().iter().enumerate() {
            let (q, v) = (x[c.coord], x[n + c.coord]);
            let (hi, lo) = (c.upper(), c.lower());
            let s = if q > hi || (q == hi && v > 0.0) {
                DRIVE
            } else if q < lo || (q == lo && v < 0.0) {
                BACK
            } else {
                FREE
            };
            r = with_state(r, j, s);
        }
        r
    }
}

/// One region of a system as a linear time-varying system of its own: no clearances,
/// `A(t) = A_region(t)` everywhere (the homogeneous part of its monodromy is the
/// region's Floquet matrix, e.g. for a stability map of the contact regime).
#[derive(Debug, Clone, Copy)]
pub struct Frozen<'a, S: PwlSystem + ?Sized> {
    /// The system.
    pub sys: &'a S,
    /// The region kept.
    pub region: Region,
}

impl<S: PwlSystem + ?Sized> PwlSystem for Frozen<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn n_phys(&self) -> usize {
        self.sys.n_phys()
    }
    fn period(&self) -> f64 {
        self.sys.period()
    }
    fn clearances(&self) -> &[Clearance] {
        &[]
    }
    fn matrix(&self, _: Region, t: f64, a: &mut DMatrix<f64>) {
        self.sys.matrix(self.region, t, a);
    }
    fn set_aux(&self, t: f64, z: &mut DVector<f64>) {
        self.sys.set_aux(t, z);
    }
    fn max_frequency(&self) -> f64 {
        self.sys.max_frequency()
    }
    fn is_time_invariant(&self) -> bool {
        self.sys.is_time_invariant()
    }
    fn breakpoints(&self) -> Vec<f64> {
        self.sys.breakpoints()
    }
    fn affine_parts(&self, _: Region, a0: &mut DMatrix<f64>, a1: &mut DMatrix<f64>) -> bool {
        self.sys.affine_parts(self.region, a0, a1)
    }
    fn affine_coefficient(&self, t: f64) -> f64 {
        self.sys.affine_coefficient(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn region_encoding_round_trips() {
        for r in 0..27 {
            for j in 0..3 {
                for s in [BACK, FREE, DRIVE] {
                    let r2 = with_state(r, j, s);
                    assert_eq!(state_of(r2, j), s);
                    for k in (0..3).filter(|&k| k != j) {
                        assert_eq!(state_of(r2, k), state_of(r, k));
                    }
                }
            }
        }
        assert_eq!(uniform_region(2, DRIVE), 8);
        assert_eq!(uniform_region(1, FREE), 1);
    }
}
