//! The hot kernel: the monodromy of a homogeneous linear time-varying system
//!
//! ```text
//! x' = (A0 + kappa(t) A1) x,   kappa(t) = 1 + sum_r e_r cos(r W t + phi_r),   T = 2 pi / W
//! ```
//!
//! over one period, on fixed-size matrices (`D = 2 n`, no allocation per step).
//!
//! Each cell is one step of the sixth-order Magnus integrator on three Gauss–Legendre
//! nodes (Blanes, Casas & Ros, BIT 40, 2000): geardyn-flow's one affine step
//! [`AffineMagnus`]. The exponential is the closed form for `D = 2` (deliberately
//! specialised: no Padé solve for the gear pair's 2 x 2 cells) and flow's fixed-size Padé
//! scaling and squaring [`expm_fixed`] otherwise. [`Ltv::monodromy_lanes`] is a
//! deliberately specialised 2 x 2 kernel: the same step and closed form written out for
//! several points at once.

use geardyn_flow::kernel::{expm_fixed, AffineMagnus, GAUSS_NODES};
use nalgebra::SMatrix;

/// The Magnus step of one homogeneous LTV system `x' = (A0 + kappa(t) A1) x`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ltv<const D: usize> {
    step: AffineMagnus<D>,
}

/// `kappa` at the three nodes of every cell, for `n` cells over the period of `omega`.
/// `cos_table[r][3 k + i] = cos((r + 1) W t_ki + phi_r)`; `kappa = 1 + sum_r e_r cos`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NodeTable {
    pub omega: f64,
    pub n: usize,
    pub phases: Vec<f64>,
    pub cos: Vec<Vec<f64>>,
}

impl NodeTable {
    pub fn new(omega: f64, n: usize, phases: &[f64]) -> Self {
        let h = 2.0 * std::f64::consts::PI / omega / n as f64;
        let c = GAUSS_NODES;
        let cos = phases
            .iter()
            .enumerate()
            .map(|(r, ph)| {
                let rw = (r + 1) as f64 * omega;
                (0..n)
                    .flat_map(|k| c.map(|ci| (rw * (k as f64 + ci) * h + ph).cos()))
                    .collect()
            })
            .collect();
        Self {
            omega,
            n,
            phases: phases.to_vec(),
            cos,
        }
    }

    pub fn matches(&self, omega: f64, n: usize, phases: &[f64]) -> bool {
        self.omega == omega && self.n == n && self.phases == phases
    }
}

impl<const D: usize> Ltv<D> {
    pub fn new(a0: SMatrix<f64, D, D>, a1: SMatrix<f64, D, D>) -> Self {
        Self {
            step: AffineMagnus::new(a0, a1),
        }
    }

    /// `A0`.
    pub fn a0(&self) -> &SMatrix<f64, D, D> {
        self.step.a0()
    }

    /// `A1`.
    pub fn a1(&self) -> &SMatrix<f64, D, D> {
        self.step.a1()
    }

    /// The monodromy over one period with the cells of `table` and stiffness harmonic
    /// amplitudes `e` (one per phase of the table).
    pub fn monodromy(&self, table: &NodeTable, e: &[f64]) -> SMatrix<f64, D, D> {
        let h = 2.0 * std::f64::consts::PI / table.omega / table.n as f64;
        let mut m = SMatrix::<f64, D, D>::identity();
        let mut k = [0.0; 3];
        for cell in 0..table.n {
            for (i, ki) in k.iter_mut().enumerate() {
                let j = 3 * cell + i;
                *ki = match e {
                    [e1] => 1.0 + e1 * table.cos[0][j],
                    _ => 1.0 + e.iter().zip(&table.cos).map(|(e, c)| e * c[j]).sum::<f64>(),
                };
            }
            m = expm(&self.step.omega(h, k)) * m;
        }
        m
    }

    /// A bound on `|A(t)|_1` for `kappa` in `[kmin, kmax]`.
    pub fn norm_bound(&self, kmin: f64, kmax: f64) -> f64 {
        [kmin, kmax]
            .iter()
            .map(|k| norm1(&(self.a0() + self.a1() * *k)))
            .fold(0.0, f64::max)
    }

    /// True when every trace is zero: no damping, the flow preserves volume exactly.
    pub fn traceless(&self) -> bool {
        self.a0().trace() == 0.0 && self.a1().trace() == 0.0
    }
}

fn norm1<const D: usize>(a: &SMatrix<f64, D, D>) -> f64 {
    (0..D)
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `exp(A)`: closed form for `D = 2`, flow's Padé scaling and squaring otherwise (NaN
/// out where that refuses: non-finite input or overflow; the map reports it).
#[inline]
pub(crate) fn expm<const D: usize>(a: &SMatrix<f64, D, D>) -> SMatrix<f64, D, D> {
    if D == 2 {
        expm2(a)
    } else {
        expm_fixed(a).unwrap_or_else(|_| SMatrix::from_element(f64::NAN))
    }
}

/// `1 / k!` for k = 0..=19.
const INV_FACT: [f64; 20] = {
    let mut t = [1.0; 20];
    let mut k = 1;
    while k < 20 {
        t[k] = t[k - 1] / k as f64;
        k += 1;
    }
    t
};

/// `exp(A) = e^mu (c I + s B)` with `mu = tr A / 2`, `B = A - mu I`, `B^2 = delta I`:
/// `c = cosh sqrt(delta)`, `s = sinh sqrt(delta) / sqrt(delta)` (cos / sin for delta < 0).
#[inline]
fn expm2<const D: usize>(a: &SMatrix<f64, D, D>) -> SMatrix<f64, D, D> {
    let mu = 0.5 * (a[(0, 0)] + a[(1, 1)]);
    let b00 = 0.5 * (a[(0, 0)] - a[(1, 1)]);
    let delta = b00 * b00 + a[(0, 1)] * a[(1, 0)];
    let (c, s) = if delta.abs() <= 1.0 {
        // c = sum delta^k / (2k)!, s = sum delta^k / (2k+1)!: both signs of delta, no
        // branch; the first omitted terms are below 1 / 20! < 5e-19
        let mut c = INV_FACT[18];
        let mut s = INV_FACT[19];
        for k in (0..9).rev() {
            c = c * delta + INV_FACT[2 * k];
            s = s * delta + INV_FACT[2 * k + 1];
        }
        (c, s)
    } else if delta > 0.0 {
        let r = delta.sqrt();
        (r.cosh(), r.sinh() / r)
    } else {
        let r = (-delta).sqrt();
        let (sn, cs) = r.sin_cos();
        (cs, sn / r)
    };
    let em = mu.exp();
    let mut out = SMatrix::<f64, D, D>::zeros();
    out[(0, 0)] = em * (c + s * b00);
    out[(1, 1)] = em * (c - s * b00);
    out[(0, 1)] = em * s * a[(0, 1)];
    out[(1, 0)] = em * s * a[(1, 0)];
    out
}

/// Points integrated together by [`Ltv::monodromy_lanes`].
pub(crate) const LANES: usize = 4;

impl Ltv<2> {
    /// [`Ltv::monodromy`] for `LANES` stiffness amplitude vectors at once, on the same
    /// cells: the same scheme written out for 2 x 2 matrices with the points as
    /// independent lanes (vectorisable, and independent work to overlap). The factor
    /// `e^mu` of each exponential is collected as one `exp(sum mu)` at the end.
    pub fn monodromy_lanes(
        &self,
        table: &NodeTable,
        e: [&[f64]; LANES],
    ) -> [SMatrix<f64, 2, 2>; LANES] {
        const L: usize = LANES;
        let h = 2.0 * std::f64::consts::PI / table.omega / table.n as f64;
        let g = |m: &SMatrix<f64, 2, 2>| [m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]];
        let (p, q0, q1) = self.step.commutators();
        let (a0, a1, p, q0, q1) = (g(self.a0()), g(self.a1()), g(p), g(q0), g(q1));
        let c15 = 15f64.sqrt() * h / 3.0;
        let c10 = 10.0 * h / 3.0;
        let mut m = [[1.0, 0.0, 0.0, 1.0]; L];
        let mut mu_sum = [0.0; L];
        // er[r][l]: amplitude of harmonic r in lane l
        let er: Vec<[f64; L]> = (0..table.cos.len())
            .map(|r| std::array::from_fn(|l| e[l].get(r).copied().unwrap_or(0.0)))
            .collect();
        let mut k = [[0.0; L]; 3];
        for cell in 0..table.n {
            for (i, ki) in k.iter_mut().enumerate() {
                let j = 3 * cell + i;
                *ki = [1.0; L];
                for (er, c) in er.iter().zip(&table.cos) {
                    let c = c[j];
                    for l in 0..L {
                        ki[l] += er[l] * c;
                    }
                }
            }
            let mut om = [[0.0; 4]; L];
            for l in 0..L {
                let (k1, k2, k3) = (k[0][l], k[1][l], k[2][l]);
                let d2 = c15 * (k3 - k1);
                let d3 = c10 * (k3 - 2.0 * k2 + k1);
                let mut x = [0.0; 4];
                let mut y = [0.0; 4];
                let mut base = [0.0; 4];
                for r in 0..4 {
                    let alpha1 = h * (a0[r] + k2 * a1[r]);
                    base[r] = alpha1 + d3 / 12.0 * a1[r];
                    x[r] = -20.0 * alpha1 - d3 * a1[r] + h * d2 * p[r];
                    y[r] = d2 * a1[r]
                        - (2.0 * h * d3 / 60.0) * p[r]
                        - (h * h * d2 / 60.0) * (q0[r] + k2 * q1[r]);
                }
                // [x, y] for 2 x 2 (entries 00, 01, 10, 11)
                let c00 = x[1] * y[2] - y[1] * x[2];
                let c01 = x[0] * y[1] + x[1] * y[3] - y[0] * x[1] - y[1] * x[3];
                let c10 = x[2] * y[0] + x[3] * y[2] - y[2] * x[0] - y[3] * x[2];
                let c11 = -c00;
                om[l] = [
                    base[0] + c00 / 240.0,
                    base[1] + c01 / 240.0,
                    base[2] + c10 / 240.0,
                    base[3] + c11 / 240.0,
                ];
            }
            for l in 0..L {
                let o = om[l];
                let mu = 0.5 * (o[0] + o[3]);
                let b00 = 0.5 * (o[0] - o[3]);
                let delta = b00 * b00 + o[1] * o[2];
                let (c, s) = if delta.abs() <= 1.0 {
                    let mut c = INV_FACT[18];
                    let mut s = INV_FACT[19];
                    for kk in (0..9).rev() {
                        c = c * delta + INV_FACT[2 * kk];
                        s = s * delta + INV_FACT[2 * kk + 1];
                    }
                    (c, s)
                } else {
                    big_delta(delta)
                };
                mu_sum[l] += mu;
                let ex = [c + s * b00, s * o[1], s * o[2], c - s * b00];
                let ml = m[l];
                m[l] = [
                    ex[0] * ml[0] + ex[1] * ml[2],
                    ex[0] * ml[1] + ex[1] * ml[3],
                    ex[2] * ml[0] + ex[3] * ml[2],
                    ex[2] * ml[1] + ex[3] * ml[3],
                ];
            }
        }
        let mut out = [SMatrix::<f64, 2, 2>::zeros(); L];
        for l in 0..L {
            let f = mu_sum[l].exp();
            out[l] = SMatrix::<f64, 2, 2>::new(m[l][0] * f, m[l][1] * f, m[l][2] * f, m[l][3] * f);
        }
        out
    }
}

/// `(cosh r, sinh r / r)` or `(cos r, sin r / r)` for `|delta| > 1`, `r = sqrt|delta|`.
#[cold]
fn big_delta(delta: f64) -> (f64, f64) {
    if delta > 0.0 {
        let r = delta.sqrt();
        (r.cosh(), r.sinh() / r)
    } else {
        let r = (-delta).sqrt();
        let (sn, cs) = r.sin_cos();
        (cs, sn / r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, Matrix2, SMatrix};

    fn to_dyn<const D: usize>(a: &SMatrix<f64, D, D>) -> DMatrix<f64> {
        DMatrix::from_fn(D, D, |i, j| a[(i, j)])
    }

    #[test]
    fn closed_form_and_pade_match_the_flow_exponential() {
        for a in [
            Matrix2::new(0.0, 0.3, -0.45, -0.02),
            Matrix2::new(0.1, 0.7, 0.9, -0.3),
            Matrix2::new(0.0, 0.0, 0.0, 0.0),
            Matrix2::new(0.2, 1.0, 0.0, 0.2),
            Matrix2::new(3.0, 8.0, -9.0, -2.5),
            Matrix2::new(0.0, 0.9, -1.1, -0.01),
            Matrix2::new(0.4, 0.9, 1.1, -0.3),
        ] {
            let reference = geardyn_flow::expm::expm(&to_dyn(&a)).unwrap();
            let scale = reference.amax().max(1.0);
            for got in [expm2(&a), expm_fixed(&a).unwrap()] {
                let err = (to_dyn(&got) - &reference).amax() / scale;
                assert!(err < 1e-14, "{a} err {err:e}");
            }
        }
        let a6 = SMatrix::<f64, 6, 6>::from_fn(|i, j| ((3 * i + 7 * j) % 11) as f64 / 9.0 - 0.5);
        let reference = geardyn_flow::expm::expm(&to_dyn(&a6)).unwrap();
        let err = (to_dyn(&expm(&a6)) - &reference).amax() / reference.amax();
        assert!(err < 1e-14, "6x6 err {err:e}");
    }

    /// Cells whose exponent is large (`|delta| = (2 h)^2 > 1`, four cells of pi / 2 over
    /// the period 2 pi) take the closed form's hyperbolic and trigonometric branches:
    /// `x'' = 4 x` has the monodromy `[[cosh 2T, sinh 2T / 2], [2 sinh 2T, cosh 2T]]`,
    /// `x'' = -4 x` the same with cos and sin (and the sign of the lower left).
    #[test]
    fn lanes_with_large_cell_exponents_are_the_closed_form() {
        let t = 2.0 * std::f64::consts::PI;
        let table = NodeTable::new(1.0, 4, &[0.0]);
        for sign in [1.0, -1.0] {
            let ltv = Ltv::new(Matrix2::new(0.0, 1.0, 4.0 * sign, 0.0), Matrix2::zeros());
            let want = if sign > 0.0 {
                let (c, s) = ((2.0 * t).cosh(), (2.0 * t).sinh());
                Matrix2::new(c, s / 2.0, 2.0 * s, c)
            } else {
                let (c, s) = ((2.0 * t).cos(), (2.0 * t).sin());
                Matrix2::new(c, s / 2.0, -2.0 * s, c)
            };
            let e = [0.0];
            let got = ltv.monodromy_lanes(&table, std::array::from_fn(|_| &e[..]));
            for m in got {
                let err = (m - want).amax() / want.amax();
                assert!(err < 1e-12, "sign {sign}: {m} vs {want}: {err:e}");
            }
        }
    }

    #[test]
    fn lanes_match_the_scalar_monodromy() {
        let ltv = Ltv::new(
            Matrix2::new(0.0, 1.0, 0.0, -0.1),
            Matrix2::new(0.0, 0.0, -1.0, 0.0),
        );
        let table = NodeTable::new(0.7, 300, &[std::f64::consts::PI, 0.4]);
        let e: [[f64; 2]; LANES] = std::array::from_fn(|l| [0.13 * l as f64, 0.01 * l as f64]);
        let got = ltv.monodromy_lanes(&table, std::array::from_fn(|l| &e[l][..]));
        for l in 0..LANES {
            let want = ltv.monodromy(&table, &e[l]);
            let err = (got[l] - want).amax() / want.amax().max(1.0);
            assert!(err < 1e-13, "lane {l}: {err:e}");
        }
    }
}
