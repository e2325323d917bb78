//! Fixed-size cell kernels for systems whose region matrices are affine in one scalar,
//! `A_s(t) = A0_s + c(t) A1_s` ([`crate::PwlSystem::affine_parts`]).
//!
//! The sixth-order Magnus step of [`crate::magnus::omega`] then needs one commutator
//! per step instead of three: with `A_i = A0 + c_i A1` at the Gauss nodes, `alpha2` and
//! `alpha3` are multiples of `A1`, so `[alpha1, alpha2] = h d2 P` with `P = [A0, A1]`, and
//! `[alpha1, 2 alpha3 + C1]` only needs the precomputed `P`, `[A0, P]`, `[A1, P]` (the
//! same algebra as the stability crate's kernel). The exponential is Padé scaling and
//! squaring (Higham 2005, the algorithm of [`crate::expm::expm`]) on stack matrices.

use crate::expm::{pade_fixed, MAX_SQUARINGS, THETA};
use crate::FlowError;
use nalgebra::{DMatrix, SMatrix, SMatrixView, SVectorView};

/// One region's affine kernel, behind a size-erased interface. Matrices are
/// column-major `dim x dim` slices (the engine stores its cells contiguously).
pub(crate) trait CellKernel: Send + Sync {
    /// `exp(Omega)` of the step `h` with the coefficient `c` at the three Gauss nodes.
    fn propagator(&self, h: f64, c: [f64; 3], out: &mut [f64]) -> Result<(), FlowError>;
    /// `out = exp(Omega) z0`.
    fn apply(&self, h: f64, c: [f64; 3], z0: &[f64], out: &mut [f64]) -> Result<(), FlowError>;
    /// `Omega` itself (for tests).
    #[cfg(test)]
    fn omega(&self, h: f64, c: [f64; 3], out: &mut DMatrix<f64>);
    /// `A1 = 0`: the region's matrix does not depend on time.
    fn is_constant(&self) -> bool;
    /// `max_i sum_j |A0 + c A1|_ij`, the infinity norm of the matrix at coefficient `c`.
    fn row_bound(&self, c: f64) -> f64;
    /// `out = p z`, at the kernel's fixed size.
    fn mul_vec(&self, p: &[f64], z: &[f64], out: &mut [f64]);
    /// `out = p q`, at the kernel's fixed size.
    fn mul_mat(&self, p: &[f64], q: &[f64], out: &mut [f64]);
}

/// The matrices of one region and their commutators.
struct Affine<const D: usize> {
    a0: SMatrix<f64, D, D>,
    a1: SMatrix<f64, D, D>,
    p: SMatrix<f64, D, D>,
    q0: SMatrix<f64, D, D>,
    q1: SMatrix<f64, D, D>,
    constant: bool,
}

fn comm<const D: usize>(x: &SMatrix<f64, D, D>, y: &SMatrix<f64, D, D>) -> SMatrix<f64, D, D> {
    x * y - y * x
}

impl<const D: usize> Affine<D> {
    fn new(a0: &DMatrix<f64>, a1: &DMatrix<f64>) -> Self {
        let a0 = SMatrix::<f64, D, D>::from_iterator(a0.iter().copied());
        let a1 = SMatrix::<f64, D, D>::from_iterator(a1.iter().copied());
        let p = comm(&a0, &a1);
        Self {
            q0: comm(&a0, &p),
            q1: comm(&a1, &p),
            p,
            a0,
            a1,
            constant: a1.iter().all(|x| *x == 0.0),
        }
    }

    #[inline]
    fn omega_fixed(&self, h: f64, c: [f64; 3]) -> SMatrix<f64, D, D> {
        let alpha1 = (self.a0 + self.a1 * c[1]) * h;
        if self.constant {
            return alpha1;
        }
        let d2 = 15f64.sqrt() * h / 3.0 * (c[2] - c[0]);
        let d3 = 10.0 * h / 3.0 * (c[2] - 2.0 * c[1] + c[0]);
        // C1 = [alpha1, alpha2] = h d2 P
        let c1 = self.p * (h * d2);
        // C2 = -1/60 [alpha1, 2 alpha3 + C1] = -1/60 (2 h d3 P + h^2 d2 (Q0 + c2 Q1))
        let c2 =
            (self.p * (2.0 * h * d3) + (self.q0 + self.q1 * c[1]) * (h * h * d2)) * (-1.0 / 60.0);
        // Omega = alpha1 + alpha3 / 12 + 1/240 [-20 alpha1 - alpha3 + C1, alpha2 + C2]
        let x = alpha1 * -20.0 - self.a1 * d3 + c1;
        let y = self.a1 * d2 + c2;
        alpha1 + self.a1 * (d3 / 12.0) + comm(&x, &y) * (1.0 / 240.0)
    }
}

impl<const D: usize> CellKernel for Affine<D> {
    fn propagator(&self, h: f64, c: [f64; 3], out: &mut [f64]) -> Result<(), FlowError> {
        let e = expm_fixed(&self.omega_fixed(h, c))?;
        out.copy_from_slice(e.as_slice());
        Ok(())
    }
    fn apply(&self, h: f64, c: [f64; 3], z0: &[f64], out: &mut [f64]) -> Result<(), FlowError> {
        let e = expm_fixed(&self.omega_fixed(h, c))?;
        let z = SVectorView::<f64, D>::from_slice(z0);
        out.copy_from_slice((e * z).as_slice());
        Ok(())
    }
    #[cfg(test)]
    fn omega(&self, h: f64, c: [f64; 3], out: &mut DMatrix<f64>) {
        out.as_mut_slice()
            .copy_from_slice(self.omega_fixed(h, c).as_slice());
    }
    fn is_constant(&self) -> bool {
        self.constant
    }
    fn row_bound(&self, c: f64) -> f64 {
        let a = self.a0 + self.a1 * c;
        a.abs().column_sum().max()
    }
    fn mul_vec(&self, p: &[f64], z: &[f64], out: &mut [f64]) {
        let p = SMatrixView::<f64, D, D>::from_slice(p);
        let z = SVectorView::<f64, D>::from_slice(z);
        out.copy_from_slice((p * z).as_slice());
    }
    fn mul_mat(&self, p: &[f64], q: &[f64], out: &mut [f64]) {
        let p = SMatrixView::<f64, D, D>::from_slice(p);
        let q = SMatrixView::<f64, D, D>::from_slice(q);
        out.copy_from_slice((p * q).as_slice());
    }
}

/// The kernel of a region with matrices `A0`, `A1` (`dim x dim`), for the dimensions
/// with a fixed-size instance (odd `dim` from 3 to 13: `2 n` physical states plus the
/// constant and pairs of forcing oscillators); `None` otherwise.
pub(crate) fn affine_kernel(a0: &DMatrix<f64>, a1: &DMatrix<f64>) -> Option<Box<dyn CellKernel>> {
    let k: Box<dyn CellKernel> = match a0.nrows() {
        3 => Box::new(Affine::<3>::new(a0, a1)),
        4 => Box::new(Affine::<4>::new(a0, a1)),
        5 => Box::new(Affine::<5>::new(a0, a1)),
        6 => Box::new(Affine::<6>::new(a0, a1)),
        7 => Box::new(Affine::<7>::new(a0, a1)),
        9 => Box::new(Affine::<9>::new(a0, a1)),
        11 => Box::new(Affine::<11>::new(a0, a1)),
        13 => Box::new(Affine::<13>::new(a0, a1)),
        _ => return None,
    };
    Some(k)
}

fn norm1<const D: usize>(a: &SMatrix<f64, D, D>) -> f64 {
    (0..D)
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// [`crate::expm::expm`] on a stack matrix, with the same errors.
pub(crate) fn expm_fixed<const D: usize>(
    a: &SMatrix<f64, D, D>,
) -> Result<SMatrix<f64, D, D>, FlowError> {
    let norm = norm1(a);
    if !norm.is_finite() || a.iter().any(|x| !x.is_finite()) {
        return Err(FlowError::NonFinite { t: f64::NAN });
    }
    if norm == 0.0 {
        return Ok(SMatrix::identity());
    }
    for &(m, theta) in &THETA[..4] {
        if norm <= theta {
            return Ok(pade_fixed(a, m));
        }
    }
    let s = (norm / THETA[4].1).log2().ceil().max(0.0) as u32;
    if s > MAX_SQUARINGS {
        return Err(FlowError::ExpOverflow { norm, squarings: s });
    }
    let mut r = pade_fixed(&(a / 2f64.powi(s as i32)), 13);
    for _ in 0..s {
        r = r * r;
    }
    if r.iter().any(|x| !x.is_finite()) {
        return Err(FlowError::ExpOverflow { norm, squarings: s });
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    fn sample(n: usize, seed: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            (((i * 7 + j * 3 + seed * 5) % 11) as f64 / 7.0 - 0.6) * 0.8
        })
    }

    /// The fixed-size exponential equals the dynamic one at every Padé degree.
    #[test]
    fn fixed_expm_matches_dynamic() {
        let a = sample(5, 1);
        for s in [1e-3, 0.05, 0.3, 1.0, 2.5, 9.0] {
            let sa = &a * s;
            let f = expm_fixed(&SMatrix::<f64, 5, 5>::from_iterator(sa.iter().copied())).unwrap();
            let d = crate::expm::expm(&sa).unwrap();
            let err = (DMatrix::from_column_slice(5, 5, f.as_slice()) - &d).amax();
            assert!(err < 1e-13 * d.amax(), "scale {s}: {err:e}");
        }
        let bad = SMatrix::<f64, 3, 3>::from_element(f64::NAN);
        assert!(expm_fixed(&bad).is_err());
    }

    /// The fixed-size exponential against the dynamic one in every Padé band (degree 3,
    /// 5, 7, 9, and 13 with 0 to 3 squarings), at every kernel size.
    fn bands_match_dynamic<const D: usize>() {
        let a = sample(D, D);
        let norm = norm1(&SMatrix::<f64, D, D>::from_iterator(a.iter().copied()));
        let mut targets: Vec<f64> = THETA.iter().map(|&(_, t)| 0.9 * t).collect();
        targets.extend([1e-6, 0.02, 8.0, 15.0, 40.0]);
        for target in targets {
            let sa = &a * (target / norm);
            let f = expm_fixed(&SMatrix::<f64, D, D>::from_iterator(sa.iter().copied())).unwrap();
            let d = crate::expm::expm(&sa).unwrap();
            let err = (DMatrix::from_column_slice(D, D, f.as_slice()) - &d).amax();
            assert!(err < 1e-13 * d.amax(), "dim {D}, norm {target}: {err:e}");
        }
    }

    #[test]
    fn fixed_expm_matches_dynamic_in_every_band() {
        bands_match_dynamic::<3>();
        bands_match_dynamic::<5>();
        bands_match_dynamic::<9>();
        bands_match_dynamic::<13>();
    }

    /// The kernel's slice products give the dynamic products' bits.
    #[test]
    fn fixed_products_equal_nalgebra() {
        let (a, b) = (sample(5, 4), sample(5, 6));
        let k = affine_kernel(&a, &b).unwrap();
        let mut out = DMatrix::zeros(5, 5);
        k.mul_mat(a.as_slice(), b.as_slice(), out.as_mut_slice());
        assert_eq!(out, &a * &b);
        let z = DVector::from_fn(5, |i, _| i as f64 * 0.3 - 0.7);
        let mut y = DVector::zeros(5);
        k.mul_vec(a.as_slice(), z.as_slice(), y.as_mut_slice());
        assert_eq!(y, &a * &z);
    }

    /// The infinity norm from the split equals that of the assembled matrix.
    #[test]
    fn row_bound_is_the_infinity_norm() {
        let (a0, a1) = (sample(5, 7), sample(5, 8));
        let k = affine_kernel(&a0, &a1).unwrap();
        for c in [-1.3, 0.0, 0.4, 2.0] {
            let a = &a0 + &a1 * c;
            let want = (0..5)
                .map(|i| a.row(i).iter().map(|x| x.abs()).sum::<f64>())
                .fold(0.0, f64::max);
            assert!((k.row_bound(c) - want).abs() <= 1e-15 * want, "c {c}");
        }
    }

    /// The one-commutator affine Omega equals the general sixth-order formula on
    /// `A(t) = A0 + cos(t) A1`.
    #[test]
    fn affine_omega_matches_general_formula() {
        use crate::magnus::{omega, MagnusOrder, MagnusWork};
        use crate::system::{Clearance, PwlSystem, Region};
        struct Sys(DMatrix<f64>, DMatrix<f64>);
        impl PwlSystem for Sys {
            fn dim(&self) -> usize {
                5
            }
            fn n_phys(&self) -> usize {
                2
            }
            fn period(&self) -> f64 {
                std::f64::consts::TAU
            }
            fn clearances(&self) -> &[Clearance] {
                &[]
            }
            fn matrix(&self, _: Region, t: f64, a: &mut DMatrix<f64>) {
                a.copy_from(&(&self.0 + &self.1 * t.cos()));
            }
            fn set_aux(&self, _: f64, _: &mut DVector<f64>) {}
            fn max_frequency(&self) -> f64 {
                1.0
            }
            fn is_time_invariant(&self) -> bool {
                false
            }
        }
        let sys = Sys(sample(5, 2), sample(5, 3));
        let k = affine_kernel(&sys.0, &sys.1).unwrap();
        let (mut w, mut general, mut fixed) = (
            MagnusWork::new(5),
            DMatrix::zeros(5, 5),
            DMatrix::zeros(5, 5),
        );
        let s = 15f64.sqrt() / 10.0;
        for (t0, h) in [(0.0, 0.1), (1.3, 0.4), (4.0, 0.9)] {
            omega(&sys, 0, t0, h, MagnusOrder::Six, &mut w, &mut general);
            let c = [0.5 - s, 0.5, 0.5 + s].map(|f| (t0 + f * h).cos());
            k.omega(h, c, &mut fixed);
            let err = (&fixed - &general).amax();
            assert!(err < 1e-14, "t0 {t0}, h {h}: {err:e}");
        }
        assert!(!k.is_constant());
        assert!(affine_kernel(&sys.0, &DMatrix::zeros(5, 5))
            .unwrap()
            .is_constant());
        assert!(affine_kernel(&DMatrix::zeros(8, 8), &DMatrix::zeros(8, 8)).is_none());
    }
}
