//! The homogeneous linear time-varying systems a map is made of, given by their affine
//! parts, and the monodromy of one with a cell count chosen from a tolerance.
//!
//! A system is `x' = (A0 + kappa(t) A1) x` with `kappa(t) = 1 + sum_r e_r cos(r W t +
//! phi_r)` ([`LtvMatrices`] and [`Excitation`]); a map's plane is a [`LtvFamily`]: the
//! system at each point `(x, y)` of two named parameters. The caller builds the parts
//! (e.g. from [`geardyn_flow::PwlSystem::affine_parts`] of one region); this crate only
//! integrates them.

use crate::kernel::{Ltv, NodeTable};
use crate::StabilityError;
use geardyn_flow::count::ceil_count_capped;
use nalgebra::{DMatrix, SMatrix};

/// The matrices of `A(t) = A0 + kappa(t) A1` (`2 n x 2 n`, state `[positions;
/// velocities]` or any other order) and the LTI natural frequencies at `kappa = 1`
/// (ascending; they name the tongues `2 w_i / k`, `(w_i + w_j) / k`).
#[derive(Debug, Clone, PartialEq)]
pub struct LtvMatrices {
    /// `A0`.
    pub a0: DMatrix<f64>,
    /// `A1`.
    pub a1: DMatrix<f64>,
    /// Natural frequencies `w_1 <= w_2 <= ...`, one per degree of freedom.
    pub natural_frequencies: Vec<f64>,
}

/// The frequency `W` and the harmonics of `kappa(t) = 1 + sum_r e_r cos(r W t + phi_r)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// `W` (period `T = 2 pi / W`).
    pub omega: f64,
    /// Amplitudes `e_r`, r = 1, 2, ...
    pub e: Vec<f64>,
    /// Phases `phi_r`, one per amplitude.
    pub phases: Vec<f64>,
}

/// The plane of a map: the homogeneous system at every point `(x, y)` of two
/// parameters (the axes' names are the caller's).
pub trait LtvFamily: Sync {
    /// `A0`, `A1` and the natural frequencies at `(x, y)`.
    ///
    /// # Errors
    /// The caller's: a point where the system cannot be built.
    fn matrices(&self, x: f64, y: f64) -> Result<LtvMatrices, StabilityError>;
    /// `W` and the harmonics of `kappa` at `(x, y)`.
    ///
    /// # Errors
    /// The caller's: a point where the system cannot be built.
    fn excitation(&self, x: f64, y: f64) -> Result<Excitation, StabilityError>;
    /// The matrices at the base parameters (the labels' resonances, the undamped flag).
    ///
    /// # Errors
    /// The caller's.
    fn base(&self) -> Result<LtvMatrices, StabilityError>;
    /// True when `A0`, `A1` are the same at every point (only `W` and `kappa` vary):
    /// the map then builds the kernel once and integrates points together.
    fn fixed_matrices(&self) -> bool;

    /// True for a family that integrates itself ([`LtvFamily::own_monodromy`]): a
    /// system the fixed-size kernels do not take (another size, several stiffness
    /// waveforms, a stiffness that is no Fourier series). Its [`LtvFamily::matrices`]
    /// then only give the natural frequencies (and `A0`, `A1` whose traces say whether
    /// it is undamped), and [`LtvFamily::excitation`] only the period (`omega = 2 pi /
    /// T`, which the tongue labels are relative to). Default: false.
    fn integrates_itself(&self) -> bool {
        false
    }

    /// The monodromy over one period at `(x, y)` to the relative tolerance `tol`, and the
    /// cells it took, for a family that [`LtvFamily::integrates_itself`].
    ///
    /// # Errors
    /// The family's; by default [`StabilityError::UnsupportedDimension`] (the map never
    /// calls it unless `integrates_itself`).
    fn own_monodromy(
        &self,
        x: f64,
        y: f64,
        tol: f64,
    ) -> Result<(DMatrix<f64>, usize), StabilityError> {
        let _ = (x, y, tol);
        Err(StabilityError::UnsupportedDimension { dof: 0 })
    }
}

/// The kernel for the two supported sizes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Kernel {
    Pair(Ltv<2>),
    Rotor(Box<Ltv<6>>),
}

/// A homogeneous LTV system ready to give monodromy matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct Homogeneous {
    pub(crate) kernel: Kernel,
    /// Degrees of freedom `n` (the state has `2 n` entries).
    pub dof: usize,
    /// LTI natural frequencies, ascending.
    pub natural_frequencies: Vec<f64>,
}

fn physical<const D: usize>(a: &DMatrix<f64>) -> SMatrix<f64, D, D> {
    SMatrix::from_fn(|i, j| a[(i, j)])
}

impl Homogeneous {
    /// The system of `parts`.
    ///
    /// # Errors
    /// [`StabilityError::UnsupportedDimension`] unless the matrices are square and
    /// `2 x 2` (one degree of freedom) or `6 x 6` (three), the sizes with a kernel.
    pub fn new(parts: &LtvMatrices) -> Result<Self, StabilityError> {
        let (a0, a1) = (&parts.a0, &parts.a1);
        let m = a0.nrows();
        let square = a0.ncols() == m && a1.shape() == (m, m);
        let kernel = match (square, m) {
            (true, 2) => Kernel::Pair(Ltv::new(physical(a0), physical(a1))),
            (true, 6) => Kernel::Rotor(Box::new(Ltv::new(physical(a0), physical(a1)))),
            _ => return Err(StabilityError::UnsupportedDimension { dof: m / 2 }),
        };
        Ok(Self {
            kernel,
            dof: m / 2,
            natural_frequencies: parts.natural_frequencies.clone(),
        })
    }

    /// `(A0, A1)` of `A(t) = A0 + kappa(t) A1`.
    pub fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        fn dyn_<const D: usize>(a: &SMatrix<f64, D, D>) -> DMatrix<f64> {
            DMatrix::from_fn(D, D, |i, j| a[(i, j)])
        }
        match &self.kernel {
            Kernel::Pair(k) => (dyn_(k.a0()), dyn_(k.a1())),
            Kernel::Rotor(k) => (dyn_(k.a0()), dyn_(k.a1())),
        }
    }

    /// True when the system has no damping (zero trace): the monodromy is then
    /// symplectic (similar to), and multipliers come in pairs `lambda, 1 / lambda`.
    pub fn undamped(&self) -> bool {
        match &self.kernel {
            Kernel::Pair(k) => k.traceless(),
            Kernel::Rotor(k) => k.traceless(),
        }
    }

    pub(crate) fn norm_bound(&self, kmin: f64, kmax: f64) -> f64 {
        match &self.kernel {
            Kernel::Pair(k) => k.norm_bound(kmin, kmax),
            Kernel::Rotor(k) => k.norm_bound(kmin, kmax),
        }
    }

    /// The monodromy under `ex` with exactly `cells` Magnus cells per period.
    pub fn monodromy_cells(&self, ex: &Excitation, cells: usize) -> DMatrix<f64> {
        self.monodromy_with(&NodeTable::new(ex.omega, cells.max(1), &ex.phases), &ex.e)
    }

    pub(crate) fn monodromy_with(&self, table: &NodeTable, e: &[f64]) -> DMatrix<f64> {
        match &self.kernel {
            Kernel::Pair(k) => {
                let m = k.monodromy(table, e);
                DMatrix::from_fn(2, 2, |i, j| m[(i, j)])
            }
            Kernel::Rotor(k) => {
                let m = k.monodromy(table, e);
                DMatrix::from_fn(6, 6, |i, j| m[(i, j)])
            }
        }
    }
}

impl Excitation {
    /// `T = 2 pi / W`.
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega
    }

    /// `(min, max)` bounds of `kappa(t)`.
    pub fn kappa_bounds(&self) -> (f64, f64) {
        let swing: f64 = self.e.iter().map(|e| e.abs()).sum();
        (1.0 - swing, 1.0 + swing)
    }
}

/// Cell-count rule: the smallest count found (from `n0`, growing by the error model of
/// an order-6 method, `err ~ n^-6`) whose monodromy changes by at most `tol` (relative
/// to `max(|M|, 1)`) when the cells are doubled.
pub(crate) fn choose_cells(
    sys: &Homogeneous,
    ex: &Excitation,
    tol: f64,
    min_cells: usize,
    max_cells: usize,
) -> Result<usize, (usize, f64)> {
    let (kmin, kmax) = ex.kappa_bounds();
    let rho = sys.norm_bound(kmin, kmax);
    // start near h |A| = 1
    // a NaN or negative start (a bad input) begins at the least count; the loop then
    // meets the non-finite monodromy or the cell limit
    let start = ceil_count_capped(ex.period() * rho, "cells per period", max_cells);
    let mut n = start.unwrap_or(min_cells).clamp(min_cells, max_cells);
    let mut m_n = sys.monodromy_with(&NodeTable::new(ex.omega, n, &ex.phases), &ex.e);
    let mut last = f64::NAN;
    loop {
        let n2 = 2 * n;
        if n2 > max_cells {
            return Err((n2, last));
        }
        let m_2n = sys.monodromy_with(&NodeTable::new(ex.omega, n2, &ex.phases), &ex.e);
        let change = (&m_2n - &m_n).amax() / m_2n.amax().max(1.0);
        if !change.is_finite() {
            return Err((n2, change));
        }
        if change <= tol {
            return Ok(n);
        }
        last = change;
        // err(n) ~ change; need (n'/n)^6 >= change / tol
        let grow = (change / tol).powf(1.0 / 6.0) * 1.1;
        // finite and positive: `change` is finite here and `tol > 0`
        let next = ceil_count_capped(n as f64 * grow, "cells per period", max_cells)
            .unwrap_or(max_cells)
            .max(n + 1);
        if next >= n2 {
            n = n2;
            m_n = m_2n;
        } else {
            n = next.min(max_cells);
            m_n = sys.monodromy_with(&NodeTable::new(ex.omega, n, &ex.phases), &ex.e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mathieu;

    /// `|A|_1` (largest column sum) of the damped Mathieu matrix `[[0, 1], [-kappa,
    /// -2 zeta]]` is `max(kappa, 1 + 2 zeta)`; the bound over `[kmin, kmax]` is its value
    /// at `kmax`. For three uncoupled modes `w_i` the columns are `kappa w_i^2` and `1 +
    /// 2 zeta w_i`.
    #[test]
    fn the_norm_bound_is_the_largest_column_sum_at_the_stiffest_kappa() {
        let sys = Homogeneous::new(&Mathieu { zeta: 0.05 }.parts()).unwrap();
        assert!((sys.norm_bound(0.7, 1.3) - 1.3).abs() < 1e-15);
        assert!((sys.norm_bound(0.9, 1.05) - 1.1).abs() < 1e-15);
        let w = [1.0, 1.6, 2.3];
        let zeta = 0.02;
        let mut a0 = DMatrix::zeros(6, 6);
        let mut a1 = DMatrix::zeros(6, 6);
        for i in 0..3 {
            a0[(i, 3 + i)] = 1.0;
            a0[(3 + i, 3 + i)] = -2.0 * zeta * w[i];
            a1[(3 + i, i)] = -w[i] * w[i];
        }
        let rotor = Homogeneous::new(&LtvMatrices {
            a0,
            a1,
            natural_frequencies: w.to_vec(),
        })
        .unwrap();
        // columns: kappa 2.3^2 = 5.29 kappa, 1 + 2 zeta 2.3 = 1.092
        assert!((rotor.norm_bound(0.8, 1.2) - 5.29 * 1.2).abs() < 1e-14);
        assert!((rotor.norm_bound(0.1, 0.2) - 1.092).abs() < 1e-15);
    }

    /// The documented cell-count rule: from a start `n0` whose doubling changes the
    /// monodromy by `c = 4 tol`, the error model `err ~ n^-6` with its 10% margin asks
    /// for `ceil(n0 4^(1/6) 1.1)` cells next (23 from 16), not a doubling, and these meet
    /// the tolerance (checked here with the monodromies at 23 and 46 cells).
    #[test]
    fn cells_grow_by_the_sixth_root_of_the_change_over_tol() {
        let sys = Homogeneous::new(&Mathieu { zeta: 0.05 }.parts()).unwrap();
        let ex = Mathieu::excitation(1.0, 0.3);
        // T |A| = 2 pi 1.3 < 16: the start is min_cells
        let change = |n: usize| {
            let (m, m2) = (sys.monodromy_cells(&ex, n), sys.monodromy_cells(&ex, 2 * n));
            (&m2 - &m).amax() / m2.amax().max(1.0)
        };
        let n0 = 16;
        let tol = change(n0) / 4.0;
        assert!(tol > 1e-12, "{tol:e}: above round-off");
        let next = (n0 as f64 * 4f64.powf(1.0 / 6.0) * 1.1).ceil() as usize;
        assert_eq!(next, 23);
        assert!(change(next) <= tol, "{:e} vs {tol:e}", change(next));
        assert_eq!(choose_cells(&sys, &ex, tol, n0, 1 << 12), Ok(next));
    }
}
