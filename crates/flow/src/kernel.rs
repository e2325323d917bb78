//! Fixed-size cell kernels for systems whose region matrices are affine in one scalar,
//! `A_s(t) = A0_s + c(t) A1_s` ([`crate::PwlSystem::affine_parts`]): the one affine
//! Magnus-6 step ([`AffineMagnus`]) and the one fixed-size Padé exponential
//! ([`expm_fixed`]) of the workspace; the engine's cells and the stability maps use them.
//!
//! The sixth-order Magnus step of [`crate::magnus::omega`] then needs one commutator
//! per step instead of three: with `A_i = A0 + c_i A1` at the Gauss nodes, `alpha2` and
//! `alpha3` are multiples of `A1`, so `[alpha1, alpha2] = h d2 P` with `P = [A0, A1]`, and
//! `[alpha1, 2 alpha3 + C1]` only needs the precomputed `P`, `[A0, P]`, `[A1, P]` (the
//! only algebra of it in the workspace). The exponential is Padé scaling and
//! squaring (Higham 2005, the algorithm of [`crate::expm::expm`]) on stack matrices.
//!
//! An augmented state `z = [x; 1]` makes the last row of every region matrix zero, and
//! with it the last row of every Magnus term: matrices `[[X, x], [0, 0]]`, whose products
//! and commutators stay in that form (`[[X1 X2, X1 x2], [0, 0]]`). The block kernel does the
//! whole step on the `K x K` block and the `K`-vector (`K = dim - 1`); its Padé
//! approximant `[[V_B - U_B, .], [0, c0]]^-1 [[V_B + U_B, .], [0, c0]]` is
//! `[[E, 2 (V_B - U_B)^-1 u], [0, 1]]` with `u = Q(B^2) w` the vector part of `U`, and a
//! squaring is `[[E^2, E e + e], [0, 1]]`: the same approximant as the full matrix's, at
//! about half the work for the 1-DOF gear pair (`K = 2`).

use crate::expm::{pade_even, pade_fixed, MAX_SQUARINGS, THETA};
use crate::FlowError;
use nalgebra::{DMatrix, SMatrix, SMatrixView, SVector, SVectorView};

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

/// `out = p z` for column-major `D x D` slices.
fn mul_vec_fixed<const D: usize>(p: &[f64], z: &[f64], out: &mut [f64]) {
    let p = SMatrixView::<f64, D, D>::from_slice(p);
    let z = SVectorView::<f64, D>::from_slice(z);
    out.copy_from_slice((p * z).as_slice());
}

/// `out = p q` for column-major `D x D` slices.
fn mul_mat_fixed<const D: usize>(p: &[f64], q: &[f64], out: &mut [f64]) {
    let p = SMatrixView::<f64, D, D>::from_slice(p);
    let q = SMatrixView::<f64, D, D>::from_slice(q);
    out.copy_from_slice((p * q).as_slice());
}

/// The sixth-order Magnus step of `x' = (A0 + c(t) A1) x` on `D x D` stack matrices:
/// the matrices and their precomputed commutators `P = [A0, A1]`, `Q0 = [A0, P]`,
/// `Q1 = [A1, P]`.
#[derive(Debug, Clone, PartialEq)]
pub struct AffineMagnus<const D: usize> {
    a0: SMatrix<f64, D, D>,
    a1: SMatrix<f64, D, D>,
    p: SMatrix<f64, D, D>,
    q0: SMatrix<f64, D, D>,
    q1: SMatrix<f64, D, D>,
    constant: bool,
}

/// The Gauss–Legendre nodes of the sixth-order step, as fractions of a step.
pub const GAUSS_NODES: [f64; 3] = [
    0.5 - 0.387_298_334_620_741_7,
    0.5,
    0.5 + 0.387_298_334_620_741_7,
];

fn comm<const D: usize>(x: &SMatrix<f64, D, D>, y: &SMatrix<f64, D, D>) -> SMatrix<f64, D, D> {
    x * y - y * x
}

impl<const D: usize> AffineMagnus<D> {
    /// From `D x D` dynamic matrices (column-major copies).
    fn from_dyn(a0: &DMatrix<f64>, a1: &DMatrix<f64>) -> Self {
        Self::new(
            SMatrix::<f64, D, D>::from_iterator(a0.iter().copied()),
            SMatrix::<f64, D, D>::from_iterator(a1.iter().copied()),
        )
    }

    /// The step of `A(t) = A0 + c(t) A1`.
    pub fn new(a0: SMatrix<f64, D, D>, a1: SMatrix<f64, D, D>) -> Self {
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

    /// `A0`.
    pub fn a0(&self) -> &SMatrix<f64, D, D> {
        &self.a0
    }

    /// `A1`.
    pub fn a1(&self) -> &SMatrix<f64, D, D> {
        &self.a1
    }

    /// The commutators `(P, Q0, Q1)` = `([A0, A1], [A0, P], [A1, P])`.
    pub fn commutators(
        &self,
    ) -> (
        &SMatrix<f64, D, D>,
        &SMatrix<f64, D, D>,
        &SMatrix<f64, D, D>,
    ) {
        (&self.p, &self.q0, &self.q1)
    }

    /// `Omega` of one step of length `h` with the coefficient `c` at the three
    /// Gauss–Legendre nodes `(1/2 -+ sqrt(15)/10) h`, `h / 2` ([`GAUSS_NODES`]).
    #[inline]
    pub fn omega(&self, h: f64, c: [f64; 3]) -> SMatrix<f64, D, D> {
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

impl<const D: usize> CellKernel for AffineMagnus<D> {
    fn propagator(&self, h: f64, c: [f64; 3], out: &mut [f64]) -> Result<(), FlowError> {
        let e = expm_fixed(&AffineMagnus::omega(self, h, c))?;
        out.copy_from_slice(e.as_slice());
        Ok(())
    }
    fn apply(&self, h: f64, c: [f64; 3], z0: &[f64], out: &mut [f64]) -> Result<(), FlowError> {
        let e = expm_fixed(&AffineMagnus::omega(self, h, c))?;
        let z = SVectorView::<f64, D>::from_slice(z0);
        out.copy_from_slice((e * z).as_slice());
        Ok(())
    }
    #[cfg(test)]
    fn omega(&self, h: f64, c: [f64; 3], out: &mut DMatrix<f64>) {
        out.as_mut_slice()
            .copy_from_slice(AffineMagnus::omega(self, h, c).as_slice());
    }
    fn is_constant(&self) -> bool {
        self.constant
    }
    fn row_bound(&self, c: f64) -> f64 {
        let a = self.a0 + self.a1 * c;
        a.abs().column_sum().max()
    }
    fn mul_vec(&self, p: &[f64], z: &[f64], out: &mut [f64]) {
        mul_vec_fixed::<D>(p, z, out);
    }
    fn mul_mat(&self, p: &[f64], q: &[f64], out: &mut [f64]) {
        mul_mat_fixed::<D>(p, q, out);
    }
}

/// A matrix `[[X, x], [0, 0]]` (zero last row) as its `K x K` block and `K`-vector.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Block<const K: usize> {
    m: SMatrix<f64, K, K>,
    v: SVector<f64, K>,
}

impl<const K: usize> Block<K> {
    /// The block form of a `(K + 1) x (K + 1)` matrix whose row `r` is zero, with the
    /// other indices in the order `orig` (block index -> index of `a`).
    fn of(a: &DMatrix<f64>, r: usize, orig: &[usize; K]) -> Self {
        Self {
            m: SMatrix::from_fn(|i, j| a[(orig[i], orig[j])]),
            v: SVector::from_fn(|i, _| a[(orig[i], r)]),
        }
    }
    #[inline]
    fn add(&self, o: &Self) -> Self {
        Self {
            m: self.m + o.m,
            v: self.v + o.v,
        }
    }
    #[inline]
    fn scale(&self, s: f64) -> Self {
        Self {
            m: self.m * s,
            v: self.v * s,
        }
    }
    /// `self + s o`.
    #[inline]
    fn axpy(&self, s: f64, o: &Self) -> Self {
        Self {
            m: self.m + o.m * s,
            v: self.v + o.v * s,
        }
    }
    #[inline]
    fn comm(&self, o: &Self) -> Self {
        Self {
            m: self.m * o.m - o.m * self.m,
            v: self.m * o.v - o.m * self.v,
        }
    }
    /// The 1-norm of the full matrix.
    fn norm1(&self) -> f64 {
        let cols = (0..K)
            .map(|j| self.m.column(j).iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        cols.max(self.v.iter().map(|x| x.abs()).sum::<f64>())
    }
    fn is_finite(&self) -> bool {
        self.m.iter().chain(self.v.iter()).all(|x| x.is_finite())
    }
}

/// `exp([[B, w], [0, 0]]) = [[E, e], [0, 1]]` by the Padé approximant of degree `m`
/// without scaling (see the module text): `(E, e)`.
fn pade_block<const K: usize>(o: &Block<K>, m: usize) -> (SMatrix<f64, K, K>, SVector<f64, K>) {
    // U = [[B Q, Q w], [0, 0]], V = [[V_B, .], [0, c0]]
    let (q, v) = pade_even(&o.m, m);
    let u = o.m * q;
    solve_block(v - u, v + u, q * o.v * 2.0)
}

/// `(P^-1 Q, P^-1 r)` by Gaussian elimination with partial pivoting (the Padé
/// denominator is well conditioned for the norms admitted).
fn solve_block<const K: usize>(
    mut p: SMatrix<f64, K, K>,
    mut q: SMatrix<f64, K, K>,
    mut r: SVector<f64, K>,
) -> (SMatrix<f64, K, K>, SVector<f64, K>) {
    for col in 0..K {
        let mut piv = col;
        for i in col + 1..K {
            if p[(i, col)].abs() > p[(piv, col)].abs() {
                piv = i;
            }
        }
        if piv != col {
            p.swap_rows(piv, col);
            q.swap_rows(piv, col);
            r.swap_rows(piv, col);
        }
        let d = p[(col, col)];
        for row in col + 1..K {
            let f = p[(row, col)] / d;
            for j in col..K {
                p[(row, j)] -= f * p[(col, j)];
            }
            for j in 0..K {
                q[(row, j)] -= f * q[(col, j)];
            }
            r[row] -= f * r[col];
        }
    }
    for col in (0..K).rev() {
        let d = p[(col, col)];
        for j in 0..K {
            let mut s = q[(col, j)];
            for k in col + 1..K {
                s -= p[(col, k)] * q[(k, j)];
            }
            q[(col, j)] = s / d;
        }
        let mut s = r[col];
        for k in col + 1..K {
            s -= p[(col, k)] * r[k];
        }
        r[col] = s / d;
    }
    (q, r)
}

/// [`expm_fixed`] of a matrix in block form, with the same degrees, scaling and errors.
fn expm_block<const K: usize>(
    o: &Block<K>,
) -> Result<(SMatrix<f64, K, K>, SVector<f64, K>), FlowError> {
    let norm = o.norm1();
    if !norm.is_finite() || !o.is_finite() {
        return Err(FlowError::NonFinite { t: f64::NAN });
    }
    if norm == 0.0 {
        return Ok((SMatrix::identity(), SVector::zeros()));
    }
    for &(m, theta) in &THETA[..4] {
        if norm <= theta {
            return Ok(pade_block(o, m));
        }
    }
    let s = (norm / THETA[4].1).log2().ceil().max(0.0) as u32;
    if s > MAX_SQUARINGS {
        return Err(FlowError::ExpOverflow { norm, squarings: s });
    }
    let (mut e, mut ev) = pade_block(&o.scale(1.0 / 2f64.powi(s as i32)), 13);
    for _ in 0..s {
        ev = e * ev + ev;
        e = e * e;
    }
    if !e.iter().chain(ev.iter()).all(|x| x.is_finite()) {
        return Err(FlowError::ExpOverflow { norm, squarings: s });
    }
    Ok((e, ev))
}

/// The affine kernel on block form, for matrices with a zero row `r` (the augmented
/// constant; the block holds the other indices, in order); `D = K + 1` is the full size,
/// for the products of full cells.
struct Augmented<const K: usize, const D: usize> {
    r: usize,
    orig: [usize; K],
    a0: Block<K>,
    a1: Block<K>,
    p: Block<K>,
    q0: Block<K>,
    q1: Block<K>,
    constant: bool,
}

impl<const K: usize, const D: usize> Augmented<K, D> {
    fn new(a0: &DMatrix<f64>, a1: &DMatrix<f64>) -> Option<Self> {
        debug_assert_eq!(K + 1, D);
        if a0.nrows() != D || a1.nrows() != D {
            return None;
        }
        // the last row zero in both (the constant's row of an augmented system)
        let zero = |i: usize| a0.row(i).iter().chain(a1.row(i).iter()).all(|x| *x == 0.0);
        let r = (0..D).rev().find(|&i| zero(i))?;
        let orig: [usize; K] = std::array::from_fn(|i| if i < r { i } else { i + 1 });
        let (a0, a1) = (Block::<K>::of(a0, r, &orig), Block::<K>::of(a1, r, &orig));
        let p = a0.comm(&a1);
        Some(Self {
            r,
            orig,
            q0: a0.comm(&p),
            q1: a1.comm(&p),
            p,
            constant: a1.m.iter().chain(a1.v.iter()).all(|x| *x == 0.0),
            a0,
            a1,
        })
    }

    /// [`AffineMagnus::omega`] in block form.
    #[inline]
    fn omega_block(&self, h: f64, c: [f64; 3]) -> Block<K> {
        let alpha1 = self.a0.axpy(c[1], &self.a1).scale(h);
        if self.constant {
            return alpha1;
        }
        let d2 = 15f64.sqrt() * h / 3.0 * (c[2] - c[0]);
        let d3 = 10.0 * h / 3.0 * (c[2] - 2.0 * c[1] + c[0]);
        let c1 = self.p.scale(h * d2);
        let c2 = self
            .p
            .scale(2.0 * h * d3)
            .add(&self.q0.axpy(c[1], &self.q1).scale(h * h * d2))
            .scale(-1.0 / 60.0);
        let x = alpha1.scale(-20.0).axpy(-d3, &self.a1).add(&c1);
        let y = self.a1.scale(d2).add(&c2);
        alpha1
            .axpy(d3 / 12.0, &self.a1)
            .axpy(1.0 / 240.0, &x.comm(&y))
    }
}

impl<const K: usize, const D: usize> CellKernel for Augmented<K, D> {
    fn propagator(&self, h: f64, c: [f64; 3], out: &mut [f64]) -> Result<(), FlowError> {
        let (e, ev) = expm_block(&self.omega_block(h, c))?;
        // column-major D x D: [[E, e], [0, 1]] back in the original order
        let (r, o) = (self.r, &self.orig);
        for j in 0..K {
            for i in 0..K {
                out[o[j] * D + o[i]] = e[(i, j)];
            }
            out[o[j] * D + r] = 0.0;
            out[r * D + o[j]] = ev[j];
        }
        out[r * D + r] = 1.0;
        Ok(())
    }
    fn apply(&self, h: f64, c: [f64; 3], z0: &[f64], out: &mut [f64]) -> Result<(), FlowError> {
        let (e, ev) = expm_block(&self.omega_block(h, c))?;
        let (r, o) = (self.r, &self.orig);
        let x = SVector::<f64, K>::from_fn(|i, _| z0[o[i]]);
        let y = e * x + ev * z0[r];
        for i in 0..K {
            out[o[i]] = y[i];
        }
        out[r] = z0[r];
        Ok(())
    }
    #[cfg(test)]
    fn omega(&self, h: f64, c: [f64; 3], out: &mut DMatrix<f64>) {
        let o = self.omega_block(h, c);
        out.fill(0.0);
        for i in 0..K {
            for j in 0..K {
                out[(self.orig[i], self.orig[j])] = o.m[(i, j)];
            }
            out[(self.orig[i], self.r)] = o.v[i];
        }
    }
    fn is_constant(&self) -> bool {
        self.constant
    }
    fn row_bound(&self, c: f64) -> f64 {
        let a = self.a0.axpy(c, &self.a1);
        (0..K)
            .map(|i| a.m.row(i).iter().map(|x| x.abs()).sum::<f64>() + a.v[i].abs())
            .fold(0.0, f64::max)
    }
    fn mul_vec(&self, p: &[f64], z: &[f64], out: &mut [f64]) {
        mul_vec_fixed::<D>(p, z, out);
    }
    fn mul_mat(&self, p: &[f64], q: &[f64], out: &mut [f64]) {
        mul_mat_fixed::<D>(p, q, out);
    }
}

/// The kernel of a region with matrices `A0`, `A1` (`dim x dim`), for the dimensions
/// with a fixed-size instance (odd `dim` from 3 to 13: `2 n` physical states plus the
/// constant and pairs of forcing oscillators); `None` otherwise. Matrices with a zero
/// row (an augmented constant) get the [`Augmented`] block kernel.
pub(crate) fn affine_kernel(a0: &DMatrix<f64>, a1: &DMatrix<f64>) -> Option<Box<dyn CellKernel>> {
    fn boxed<T: CellKernel + 'static>(k: Option<T>) -> Option<Box<dyn CellKernel>> {
        k.map(|k| Box::new(k) as Box<dyn CellKernel>)
    }
    let aug = match a0.nrows() {
        3 => boxed(Augmented::<2, 3>::new(a0, a1)),
        5 => boxed(Augmented::<4, 5>::new(a0, a1)),
        7 => boxed(Augmented::<6, 7>::new(a0, a1)),
        9 => boxed(Augmented::<8, 9>::new(a0, a1)),
        11 => boxed(Augmented::<10, 11>::new(a0, a1)),
        13 => boxed(Augmented::<12, 13>::new(a0, a1)),
        _ => None,
    };
    aug.or_else(|| full_kernel(a0, a1))
}

/// The [`AffineMagnus`] kernel on full matrices.
fn full_kernel(a0: &DMatrix<f64>, a1: &DMatrix<f64>) -> Option<Box<dyn CellKernel>> {
    let k: Box<dyn CellKernel> = match a0.nrows() {
        3 => Box::new(AffineMagnus::<3>::from_dyn(a0, a1)),
        4 => Box::new(AffineMagnus::<4>::from_dyn(a0, a1)),
        5 => Box::new(AffineMagnus::<5>::from_dyn(a0, a1)),
        6 => Box::new(AffineMagnus::<6>::from_dyn(a0, a1)),
        7 => Box::new(AffineMagnus::<7>::from_dyn(a0, a1)),
        9 => Box::new(AffineMagnus::<9>::from_dyn(a0, a1)),
        11 => Box::new(AffineMagnus::<11>::from_dyn(a0, a1)),
        13 => Box::new(AffineMagnus::<13>::from_dyn(a0, a1)),
        _ => return None,
    };
    Some(k)
}

fn norm1<const D: usize>(a: &SMatrix<f64, D, D>) -> f64 {
    (0..D)
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// [`crate::expm::expm`] on a stack matrix: the same Padé degrees, scaling and errors
/// (non-finite input, too many squarings, overflow).
///
/// # Errors
/// [`FlowError::NonFinite`], [`FlowError::ExpOverflow`].
pub fn expm_fixed<const D: usize>(a: &SMatrix<f64, D, D>) -> Result<SMatrix<f64, D, D>, FlowError> {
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

    /// The published nodes are the ones of the formula, to the bit.
    #[test]
    fn gauss_nodes_are_exact() {
        let s = 15f64.sqrt() / 10.0;
        assert_eq!(GAUSS_NODES, [0.5 - s, 0.5, 0.5 + s]);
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

    /// A nilpotent `N` (`N^2 = 0`) has `exp(N) = I + N` exactly, whatever its size: at
    /// norm 2^58 the scaling takes 56 squarings, within the limit of 60 (each scaled Padé
    /// step and each squaring is exact on it).
    #[test]
    fn a_huge_nilpotent_matrix_has_the_exponential_i_plus_n() {
        let b = 2f64.powi(58);
        let n = SMatrix::<f64, 2, 2>::new(0.0, b, 0.0, 0.0);
        let e = expm_fixed(&n).expect("56 squarings are allowed");
        assert_eq!(e, SMatrix::<f64, 2, 2>::new(1.0, b, 0.0, 1.0));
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

    /// A sample with a zero row `r` (an augmented constant).
    fn augmented_sample(n: usize, seed: usize, r: usize) -> DMatrix<f64> {
        let mut a = sample(n, seed);
        a.row_mut(r).fill(0.0);
        a
    }

    /// The block kernel against the full-matrix kernel on augmented matrices: Omega,
    /// propagators in every Padé band (through squarings), `apply` and the row bound
    /// agree to rounding; `affine_kernel` picks the block kernel for them.
    fn augmented_matches_full<const K: usize, const D: usize>(r: usize) {
        let (a0, a1) = (augmented_sample(D, 2, r), augmented_sample(D, 5, r));
        let aug = Augmented::<K, D>::new(&a0, &a1).expect("zero last rows");
        let full = full_kernel(&a0, &a1).expect("a full kernel");
        let chosen = affine_kernel(&a0, &a1).expect("a kernel");
        let norm = (&a0 + &a1).abs().column_sum().max();
        let (mut pa, mut pf, mut pc) = (vec![0.0; D * D], vec![0.0; D * D], vec![0.0; D * D]);
        let (mut oa, mut of) = (DMatrix::zeros(D, D), DMatrix::zeros(D, D));
        let z: Vec<f64> = (0..D)
            .map(|i| if i == r { 1.0 } else { 0.3 * i as f64 - 0.5 })
            .collect();
        let (mut ya, mut yf) = (vec![0.0; D], vec![0.0; D]);
        let c = [0.9, 0.4, -0.3];
        let mut squarings = 0;
        for target in [1e-6, 0.01, 0.2, 0.9, 2.0, 4.0, 8.0] {
            let h = target / norm;
            aug.omega(h, c, &mut oa);
            full.omega(h, c, &mut of);
            let scale = of.amax().max(1e-300);
            assert!((&oa - &of).amax() <= 1e-14 * scale, "dim {D}, h {h}: Omega");
            if of.abs().column_sum().max() > THETA[4].1 {
                squarings += 1;
            }
            aug.propagator(h, c, &mut pa).unwrap();
            full.propagator(h, c, &mut pf).unwrap();
            chosen.propagator(h, c, &mut pc).unwrap();
            assert_eq!(pa, pc, "dim {D}: affine_kernel chose the full kernel");
            let scale = pf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let err = pa
                .iter()
                .zip(&pf)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(err <= 1e-13 * scale, "dim {D}, norm {target}: {err:e}");
            assert_eq!(pa[r * D + r], 1.0);
            aug.apply(h, c, &z, &mut ya).unwrap();
            full.apply(h, c, &z, &mut yf).unwrap();
            let err = ya
                .iter()
                .zip(&yf)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(
                err <= 1e-13 * scale,
                "dim {D}, norm {target}: apply {err:e}"
            );
        }
        assert!(squarings > 0, "dim {D}: no step reached the squaring band");
        for c in [-1.3, 0.0, 0.7] {
            let (ra, rf) = (aug.row_bound(c), full.row_bound(c));
            assert!((ra - rf).abs() <= 1e-15 * rf, "row bound {ra} vs {rf}");
        }
        assert!(!aug.is_constant());
        let zero = DMatrix::zeros(D, D);
        assert!(Augmented::<K, D>::new(&a0, &zero).unwrap().is_constant());
        // no zero row: not augmented
        assert!(Augmented::<K, D>::new(&sample(D, 2), &a1).is_none());
        let mut bad = a0.clone();
        bad[(0, 0)] = f64::NAN;
        let k = Augmented::<K, D>::new(&bad, &a1).unwrap();
        assert!(k.propagator(0.1, c, &mut pa).is_err());
    }

    #[test]
    fn augmented_kernel_matches_full_kernel() {
        // the constant last, or before forcing oscillators (the gear systems' layout)
        augmented_matches_full::<2, 3>(2);
        augmented_matches_full::<4, 5>(4);
        augmented_matches_full::<4, 5>(2);
        augmented_matches_full::<6, 7>(6);
        augmented_matches_full::<12, 13>(6);
    }

    /// `apply` is `exp(Omega) z0` for any `z0`, also one whose constant entry is not 1
    /// (the block kernel scales the constant's column by it): against the propagator
    /// times `z0`, with the constant 2.5 and 0 (a tangent vector).
    #[test]
    fn augmented_apply_is_the_propagator_times_the_state() {
        const D: usize = 5;
        let (a0, a1) = (augmented_sample(D, 2, 4), augmented_sample(D, 5, 4));
        let aug = Augmented::<4, D>::new(&a0, &a1).unwrap();
        let (h, c) = (0.4, [0.9, 0.4, -0.3]);
        let mut p = vec![0.0; D * D];
        aug.propagator(h, c, &mut p).unwrap();
        let p = DMatrix::from_column_slice(D, D, &p);
        for constant in [2.5, 0.0] {
            let z = DVector::from_row_slice(&[0.3, -0.7, 1.1, 0.2, constant]);
            let want = &p * &z;
            let mut y = vec![0.0; D];
            aug.apply(h, c, z.as_slice(), &mut y).unwrap();
            let err = (DVector::from_vec(y) - &want).amax();
            assert!(err < 1e-14 * want.amax(), "constant {constant}: {err:e}");
        }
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
