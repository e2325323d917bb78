//! Matrix exponential by scaling and squaring with Padé approximants (Higham 2005,
//! "The scaling and squaring method for the matrix exponential revisited", SIAM J. Matrix
//! Anal. Appl. 26), and the action `exp(A) v` by a truncated Taylor series with scaling
//! (used inside a cell, where `|A|` is small and only a vector is needed).

use crate::FlowError;
use nalgebra::{DMatrix, DVector, SMatrix};

/// Largest number of squarings allowed before the exponential is declared to overflow.
pub const MAX_SQUARINGS: u32 = 60;

/// Padé degrees `m` and the largest 1-norm `theta_m` each is accurate for (Higham 2005,
/// Table 2.3), in increasing order.
pub const THETA: [(usize, f64); 5] = [
    (3, 1.495_585_217_958_292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504_178_996_162_932e-1),
    (9, 2.097_847_961_257_068),
    (13, 5.371_920_351_148_152),
];

/// Coefficients `b_0 .. b_m` of the `[m/m]` Padé approximant of `exp` (m = 3, 5, 7, 9, 13).
pub fn pade_coefficients(m: usize) -> &'static [f64] {
    match m {
        3 => &[120.0, 60.0, 12.0, 1.0],
        5 => &[30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0],
        7 => &[
            17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
        ],
        9 => &[
            17643225600.0,
            8821612800.0,
            2075673600.0,
            302702400.0,
            30270240.0,
            2162160.0,
            110880.0,
            3960.0,
            90.0,
            1.0,
        ],
        _ => &[
            64764752532480000.0,
            32382376266240000.0,
            7771770303897600.0,
            1187353796428800.0,
            129060195264000.0,
            10559470521600.0,
            670442572800.0,
            33522128640.0,
            1323241920.0,
            40840800.0,
            960960.0,
            16380.0,
            182.0,
            1.0,
        ],
    }
}

fn norm1(a: &DMatrix<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `exp(A)` for a square matrix.
///
/// # Errors
/// [`FlowError::NonFinite`] for a NaN/inf entry, [`FlowError::ExpOverflow`] when the
/// scaling would need more than [`MAX_SQUARINGS`] squarings.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>, FlowError> {
    let n = a.nrows();
    let norm = norm1(a);
    if !norm.is_finite() || a.iter().any(|x| !x.is_finite()) {
        return Err(FlowError::NonFinite { t: f64::NAN });
    }
    let id = DMatrix::<f64>::identity(n, n);
    if norm == 0.0 {
        return Ok(id);
    }
    for &(m, theta) in &THETA[..4] {
        if norm <= theta {
            return pade(a, m, &id);
        }
    }
    let theta13 = THETA[4].1;
    let s = (norm / theta13).log2().ceil().max(0.0) as u32;
    if s > MAX_SQUARINGS {
        return Err(FlowError::ExpOverflow { norm, squarings: s });
    }
    let scaled = a / 2f64.powi(s as i32);
    let mut r = pade(&scaled, 13, &id)?;
    for _ in 0..s {
        r = &r * &r;
    }
    if r.iter().any(|x| !x.is_finite()) {
        return Err(FlowError::ExpOverflow { norm, squarings: s });
    }
    Ok(r)
}

fn pade(a: &DMatrix<f64>, m: usize, id: &DMatrix<f64>) -> Result<DMatrix<f64>, FlowError> {
    let c = pade_coefficients(m);
    let a2 = a * a;
    let (u, v) = if m < 13 {
        // U = A * sum c_{2k+1} A^{2k}, V = sum c_{2k} A^{2k}
        let mut pow = id.clone();
        let mut u_even = id * c[1];
        let mut v = id * c[0];
        for k in 1..=m / 2 {
            pow = &pow * &a2;
            u_even += &pow * c[2 * k + 1];
            v += &pow * c[2 * k];
        }
        (a * u_even, v)
    } else {
        let a4 = &a2 * &a2;
        let a6 = &a4 * &a2;
        let u_inner = &a6 * c[13] + &a4 * c[11] + &a2 * c[9];
        let u = a * (&a6 * u_inner + &a6 * c[7] + &a4 * c[5] + &a2 * c[3] + id * c[1]);
        let v_inner = &a6 * c[12] + &a4 * c[10] + &a2 * c[8];
        let v = &a6 * v_inner + &a6 * c[6] + &a4 * c[4] + &a2 * c[2] + id * c[0];
        (u, v)
    };
    let p = &v + &u;
    let q = &v - &u;
    q.lu().solve(&p).ok_or(FlowError::NonFinite { t: f64::NAN })
}

/// Reusable buffers for [`expmv`].
#[derive(Debug, Clone)]
pub struct ExpmvWork {
    term: DVector<f64>,
    next: DVector<f64>,
}

impl ExpmvWork {
    /// Buffers for vectors of length `n`.
    pub fn new(n: usize) -> Self {
        Self {
            term: DVector::zeros(n),
            next: DVector::zeros(n),
        }
    }
}

/// `out = exp(A) v` by a Taylor series, scaled into steps of norm <= 1/2, summed until
/// the terms fall below the unit roundoff relative to the sum.
///
/// # Errors
/// [`FlowError::NonFinite`] on NaN/inf, [`FlowError::ExpOverflow`] for a huge norm.
pub fn expmv(
    a: &DMatrix<f64>,
    v: &DVector<f64>,
    out: &mut DVector<f64>,
    work: &mut ExpmvWork,
) -> Result<(), FlowError> {
    let norm = norm1(a);
    if !norm.is_finite() || a.iter().any(|x| !x.is_finite()) {
        return Err(FlowError::NonFinite { t: f64::NAN });
    }
    let steps = (2.0 * norm).ceil().max(1.0);
    if steps > 1e6 {
        return Err(FlowError::ExpOverflow {
            norm,
            squarings: steps.log2() as u32,
        });
    }
    let steps = crate::count::ceil_count(steps, "exp(A) v substeps", 1_000_000)?;
    let scale = 1.0 / steps as f64;
    out.copy_from(v);
    for _ in 0..steps {
        work.term.copy_from(out);
        let mut k = 1.0;
        loop {
            work.next.gemv(scale / k, a, &work.term, 0.0);
            std::mem::swap(&mut work.term, &mut work.next);
            *out += &work.term;
            let t = work.term.amax();
            if t <= 1e-18 * out.amax().max(f64::MIN_POSITIVE) || k > 40.0 {
                break;
            }
            k += 1.0;
        }
    }
    if out.iter().any(|x| !x.is_finite()) {
        return Err(FlowError::NonFinite { t: f64::NAN });
    }
    Ok(())
}

/// The Padé approximant `r_m(A) = (V - U)^-1 (V + U)` of degree `m` (3, 5, 7, 9 or 13) on
/// a stack matrix, without scaling: the core of the fixed-size exponentials of the flow
/// and stability kernels.
pub fn pade_fixed<const D: usize>(a: &SMatrix<f64, D, D>, m: usize) -> SMatrix<f64, D, D> {
    let (q, v) = pade_even(a, m);
    let u = a * q;
    solve(v - u, v + u)
}

/// The even polynomials of the degree-`m` Padé approximant at `A`: `(Q, V)` with
/// `Q = sum c_{2k+1} A^{2k}` (so `U = A Q`) and `V = sum c_{2k} A^{2k}`, shared by the
/// full and the block (augmented) exponentials.
pub(crate) fn pade_even<const D: usize>(
    a: &SMatrix<f64, D, D>,
    m: usize,
) -> (SMatrix<f64, D, D>, SMatrix<f64, D, D>) {
    let c = pade_coefficients(m);
    let id = SMatrix::<f64, D, D>::identity();
    let a2 = a * a;
    if m < 13 {
        let mut pow = a2;
        let mut q = id * c[1] + a2 * c[3];
        let mut v = id * c[0] + a2 * c[2];
        for k in 2..=m / 2 {
            pow *= a2;
            q += pow * c[2 * k + 1];
            v += pow * c[2 * k];
        }
        (q, v)
    } else {
        let a4 = a2 * a2;
        let a6 = a4 * a2;
        let u_inner = a6 * c[13] + a4 * c[11] + a2 * c[9];
        let q = a6 * u_inner + a6 * c[7] + a4 * c[5] + a2 * c[3] + id * c[1];
        let v_inner = a6 * c[12] + a4 * c[10] + a2 * c[8];
        let v = a6 * v_inner + a6 * c[6] + a4 * c[4] + a2 * c[2] + id * c[0];
        (q, v)
    }
}

/// `X = P^-1 Q` by Gaussian elimination with partial pivoting (the Padé denominator is
/// well conditioned for the norms admitted above).
fn solve<const D: usize>(
    mut p: SMatrix<f64, D, D>,
    mut q: SMatrix<f64, D, D>,
) -> SMatrix<f64, D, D> {
    for col in 0..D {
        let piv = (col..D)
            .max_by(|&i, &j| p[(i, col)].abs().total_cmp(&p[(j, col)].abs()))
            .unwrap_or(col);
        if piv != col {
            p.swap_rows(piv, col);
            q.swap_rows(piv, col);
        }
        let d = p[(col, col)];
        for row in col + 1..D {
            let f = p[(row, col)] / d;
            if f != 0.0 {
                for j in col..D {
                    p[(row, j)] -= f * p[(col, j)];
                }
                for j in 0..D {
                    q[(row, j)] -= f * q[(col, j)];
                }
            }
        }
    }
    for col in (0..D).rev() {
        let d = p[(col, col)];
        for j in 0..D {
            let mut s = q[(col, j)];
            for k in col + 1..D {
                s -= p[(col, k)] * q[(k, j)];
            }
            q[(col, j)] = s / d;
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    /// exp of the 2x2 rotation generator [[0, w], [-w, 0]] is [[cos, sin], [-sin, cos]].
    #[test]
    fn rotation_closed_form_at_all_pade_degrees() {
        for &w in &[1e-3, 0.1, 0.5, 1.5, 4.0, 30.0, 200.0] {
            let a = DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]);
            let e = expm(&a).unwrap();
            let want = DMatrix::from_row_slice(2, 2, &[w.cos(), w.sin(), -w.sin(), w.cos()]);
            let err = (&e - &want).amax();
            assert!(err < 1e-13 * (1.0 + w), "w = {w}: err {err:e}");
        }
    }

    /// A Jordan block: exp([[l, 1], [0, l]]) = e^l [[1, 1], [0, 1]].
    #[test]
    fn jordan_block_closed_form() {
        for &l in &[-3.0, -0.2, 0.01, 1.0, 7.0] {
            let a = DMatrix::from_row_slice(2, 2, &[l, 1.0, 0.0, l]);
            let e = expm(&a).unwrap();
            let el: f64 = f64::exp(l);
            let want = DMatrix::from_row_slice(2, 2, &[el, el, 0.0, el]);
            assert!((&e - &want).amax() < 1e-13 * el.max(1.0));
        }
    }

    #[test]
    fn expmv_matches_expm() {
        let a = DMatrix::from_fn(5, 5, |i, j| ((i * 7 + j * 3) % 11) as f64 / 7.0 - 0.6);
        let v = DVector::from_fn(5, |i, _| i as f64 - 1.5);
        let mut out = DVector::zeros(5);
        let mut w = ExpmvWork::new(5);
        for s in [0.01, 0.3, 1.0, 4.0] {
            let sa = &a * s;
            expmv(&sa, &v, &mut out, &mut w).unwrap();
            let want = expm(&sa).unwrap() * &v;
            assert!((&out - &want).amax() < 1e-13 * want.amax(), "scale {s}");
        }
    }

    /// `exp(A) v` is linear in `v`: a vector of size 1e-12 gets the rotation's closed
    /// form to the same relative accuracy as a unit vector (the series stops relative to
    /// the sum, not at an absolute size).
    #[test]
    fn expmv_of_a_tiny_vector_is_as_accurate_as_of_a_unit_one() {
        let w = 1.3;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]);
        let mut out = DVector::zeros(2);
        let mut work = ExpmvWork::new(2);
        for scale in [1.0, 1e-12] {
            let v = DVector::from_row_slice(&[scale, 0.0]);
            expmv(&a, &v, &mut out, &mut work).unwrap();
            let want = DVector::from_row_slice(&[w.cos(), -w.sin()]) * scale;
            let err = (&out - &want).amax() / scale;
            assert!(err < 1e-14, "|v| = {scale}: relative error {err:e}");
        }
    }

    /// The fixed-size Padé approximant of each degree, unscaled, at the largest norm its
    /// degree is admitted for (`THETA`): the rotation's closed form to rounding (the
    /// degree-13 polynomials are evaluated in the nested form, the others by powers).
    #[test]
    fn pade_fixed_is_the_exponential_up_to_each_degrees_theta() {
        for &(m, theta) in &THETA {
            for w in [0.5 * theta, theta] {
                let a = SMatrix::<f64, 2, 2>::new(0.0, w, -w, 0.0);
                let e = pade_fixed(&a, m);
                let want = SMatrix::<f64, 2, 2>::new(w.cos(), w.sin(), -w.sin(), w.cos());
                let err = (e - want).amax();
                assert!(err < 1e-14, "degree {m}, w = {w}: err {err:e}");
            }
        }
    }

    #[test]
    fn nan_is_an_error_not_a_result() {
        let a = DMatrix::from_row_slice(1, 1, &[f64::NAN]);
        assert!(expm(&a).is_err());
    }
}
