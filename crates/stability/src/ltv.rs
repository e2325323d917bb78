//! The homogeneous linear time-varying system of one region of a [`GearSystem`], and its
//! monodromy matrix with a cell count chosen from a tolerance.
//!
//! Inside a region the physical block of the engine's matrix is affine in the mesh
//! stiffness: `A_s(t) = A0 + kappa(t) A1` (stiffness `K0 + kappa K1`, and for eq. (12)
//! damping `C0 + kappa [contact] C1`). The forcing, the mean load and the clearance
//! offsets live in the auxiliary columns and do not affect stability. `A0`, `A1` are read
//! from [`GearSystem`]'s own matrix at two stiffness values (a test checks the
//! reconstruction against the engine at arbitrary times).

use crate::kernel::{Ltv, NodeTable};
use crate::StabilityError;
use geardyn_flow::count::ceil_count_capped;
use geardyn_flow::{uniform_region, PwlSystem, Region, DRIVE};
use geardyn_model::{GearSystem, Params};
use nalgebra::{DMatrix, SMatrix};

/// The kernel for the two model sizes.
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
    /// LTI natural frequencies at mean stiffness, all clearances closed, ascending.
    pub natural_frequencies: Vec<f64>,
}

/// The parameters that only change the period or `kappa(t)` (or the forcing): the
/// matrices `A0`, `A1` do not depend on them.
pub(crate) fn keeps_matrices(name: &str) -> bool {
    let base = name.trim_end_matches(|c: char| c.is_ascii_digit());
    matches!(
        base,
        "omega" | "w" | "eps" | "fm" | "fah" | "fat" | "omega_t"
    )
}

fn physical<const D: usize>(a: &DMatrix<f64>) -> SMatrix<f64, D, D> {
    SMatrix::from_fn(|i, j| a[(i, j)])
}

impl Homogeneous {
    /// The homogeneous system of `region` (default: every clearance in drive contact,
    /// i.e. the linear time-varying system of the paper's b = 0 cases).
    ///
    /// # Errors
    /// Invalid parameters (other than the stiffness harmonics, which may make `kappa`
    /// change sign: the Ince–Strutt chart extends there), a region out of range.
    pub fn new(params: &Params, region: Option<Region>) -> Result<Self, StabilityError> {
        // probe: kappa(t) = 1 + 0.5 cos t, so kappa(0) = 1.5 and kappa(pi) = 0.5 exactly
        let mut probe = params.clone();
        probe.mesh.omega = 1.0;
        probe.mesh.eps = 0.5;
        probe.mesh.eps_ratios = vec![1.0];
        probe.mesh.eps_phases = vec![0.0];
        let sys = GearSystem::new(&probe)?;
        let region = match region {
            Some(r) if r >= sys.n_regions() => {
                return Err(StabilityError::InvalidRegion {
                    region: r,
                    n_regions: sys.n_regions(),
                })
            }
            Some(r) => r,
            None => uniform_region(sys.clearances().len(), DRIVE),
        };
        let m = sys.dim();
        let mut hi = DMatrix::zeros(m, m);
        let mut lo = DMatrix::zeros(m, m);
        sys.matrix(region, 0.0, &mut hi);
        sys.matrix(region, std::f64::consts::PI, &mut lo);
        debug_assert_eq!(sys.kappa(0.0), 1.5);
        debug_assert_eq!(sys.kappa(std::f64::consts::PI), 0.5);
        // A(k) = A0 + k A1: A1 = A(1.5) - A(0.5), A0 = 1.5 A(0.5) - 0.5 A(1.5)
        let a1 = &hi - &lo;
        let a0 = &lo * 1.5 - &hi * 0.5;
        let kernel = match sys.dof() {
            1 => Kernel::Pair(Ltv::new(physical(&a0), physical(&a1))),
            3 => Kernel::Rotor(Box::new(Ltv::new(physical(&a0), physical(&a1)))),
            dof => return Err(StabilityError::UnsupportedDimension { dof }),
        };
        Ok(Self {
            kernel,
            dof: sys.dof(),
            natural_frequencies: sys.natural_frequencies(),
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

    /// The monodromy at the mesh frequency and stiffness harmonics of `params` (its other
    /// fields are not read: they are fixed in `A0`, `A1`) with exactly `cells` Magnus
    /// cells per period.
    pub fn monodromy_cells(&self, params: &Params, cells: usize) -> DMatrix<f64> {
        let ex = Excitation::of(params);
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

/// The stiffness harmonics `(e_r, phi_r)` and the mesh frequency of `params`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Excitation {
    pub omega: f64,
    pub e: Vec<f64>,
    pub phases: Vec<f64>,
}

impl Excitation {
    pub fn of(params: &Params) -> Self {
        let (e, phases) = params.stiffness_harmonics().unzip();
        Self {
            omega: params.mesh.omega,
            e,
            phases,
        }
    }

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
