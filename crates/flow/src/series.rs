//! The flow of an affine region over part of a cell as one Taylor series: the measures'
//! quadrature nodes and samples, and the sampled time histories, evaluate it instead of
//! one Magnus exponential each.
//! (The crossing search keeps its Magnus evaluations: a crossing time moved by rounding
//! moves every Newton-converged orbit downstream by up to its tolerance.)

use crate::system::{PwlSystem, Region};
use nalgebra::DVector;

/// Longest Taylor series of a segment's flow; a segment whose terms have not fallen
/// below [`SERIES_TOL`] by then is evaluated by Magnus steps.
pub(crate) const SERIES_MAX: usize = 40;
/// Relative size of the last two terms that ends a series (far below rounding).
const SERIES_TOL: f64 = 1e-18;

/// The flow of one segment of an affine region as a Taylor series in `u = s / tau`,
/// `z(u) = sum_k b_k u^k`: with `c(u) = sum_j g_j u^j` from
/// [`PwlSystem::affine_coefficient_taylor`] the equation `dz/du = tau (A0 + c A1) z`
/// gives `(k + 1) b_(k+1) = tau (A0 b_k + A1 sum_j g_j b_(k-j))`. One series serves all
/// the quadrature nodes and samples of the segment (one exponential each before); its
/// terms are summed until far below rounding, so it is the exact flow to rounding, and
/// differs from the engine's Magnus step by that step's own error (within `tol`).
pub(crate) struct FlowSeries {
    /// `A0`, `A1` of each region (column-major), `None` when the region has no kernel.
    parts: Vec<Option<Parts>>,
    dim: usize,
    g: Vec<f64>,
    b: Vec<f64>,
    conv: Vec<f64>,
    len: usize,
}

/// One region's `A0`, `A1` (column-major) and the columns where `A1` has an entry: the
/// convolution `sum_j g_j b_(k-j)` is needed in those components only (the gear pair's
/// `A1` is the stiffness variation: one column), the rest multiplies zeros.
struct Parts {
    a0: Vec<f64>,
    a1: Vec<f64>,
    a1_cols: Vec<bool>,
}

impl FlowSeries {
    /// The series of the regions where `affine(region)` (the engine runs them on an
    /// affine kernel) when the system has closed-form coefficients.
    pub(crate) fn new<S: PwlSystem + ?Sized>(sys: &S, affine: impl Fn(Region) -> bool) -> Self {
        let dim = sys.dim();
        let mut a0 = nalgebra::DMatrix::zeros(dim, dim);
        let mut a1 = nalgebra::DMatrix::zeros(dim, dim);
        let mut probe = [0.0; 2];
        let taylor = sys.affine_coefficient_taylor(0.0, 1.0, &mut probe);
        let parts = (0..sys.n_regions())
            .map(|r| {
                (taylor && affine(r) && sys.affine_parts(r, &mut a0, &mut a1)).then(|| Parts {
                    a0: a0.as_slice().to_vec(),
                    a1: a1.as_slice().to_vec(),
                    a1_cols: (0..dim)
                        .map(|c| a1.column(c).iter().any(|&x| x != 0.0))
                        .collect(),
                })
            })
            .collect();
        Self {
            parts,
            dim,
            g: vec![0.0; SERIES_MAX + 1],
            b: vec![0.0; (SERIES_MAX + 1) * dim],
            conv: vec![0.0; dim],
            len: 0,
        }
    }

    /// Builds the series of the flow from `z0` at phase `phase0` over `[0, tau]` in
    /// `region`; false when the region has no closed-form coefficient or the series
    /// does not converge within [`SERIES_MAX`] terms.
    pub(crate) fn build<S: PwlSystem + ?Sized>(
        &mut self,
        sys: &S,
        region: Region,
        phase0: f64,
        tau: f64,
        z0: &DVector<f64>,
    ) -> bool {
        self.len = 0;
        let Some(Some(Parts { a0, a1, a1_cols })) = self.parts.get(region) else {
            return false;
        };
        let d = self.dim;
        if !sys.affine_coefficient_taylor(phase0, tau, &mut self.g) {
            return false;
        }
        // the coefficient's terms past those below rounding of its size add nothing
        let gmax = self.g.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let glen = self
            .g
            .iter()
            .rposition(|x| x.abs() > 1e-20 * gmax)
            .map_or(0, |j| j + 1);
        self.b[..d].copy_from_slice(z0.as_slice());
        let scale = z0.amax().max(f64::MIN_POSITIVE);
        let rec = Recurrence {
            a0,
            a1,
            a1_cols,
            g: &self.g[..],
            glen,
            tau,
            scale,
        };
        // the common state sizes get their own copy of the loops (sizes known to the
        // compiler: no bounds checks, unrolled rows); the same arithmetic in the same order
        let len = match d {
            5 => rec.terms(5, &mut self.b, &mut self.conv),
            7 => rec.terms(7, &mut self.b, &mut self.conv),
            9 => rec.terms(9, &mut self.b, &mut self.conv),
            _ => rec.terms(d, &mut self.b, &mut self.conv),
        };
        match len {
            Some(len) => {
                self.len = len;
                true
            }
            None => false,
        }
    }

    /// The first `out.len()` components of `z(u) = sum_k b_k u^k` (the coordinates, for
    /// the measures), given the powers `pw[k] = u^k` (independent products instead of
    /// Horner's chain of dependent ones).
    pub(crate) fn head_at(&self, pw: &[f64], out: &mut [f64]) {
        let d = self.dim;
        out.fill(0.0);
        for (bk, p) in self.b[..self.len * d].chunks_exact(d).zip(pw) {
            for (o, x) in out.iter_mut().zip(bk) {
                *o += p * x;
            }
        }
    }

    /// Component `i` of `z(u)` at any `u` in `[0, 1]`, by Horner's rule.
    pub(crate) fn component_at_u(&self, u: f64, i: usize) -> f64 {
        let d = self.dim;
        self.b[..self.len * d]
            .chunks_exact(d)
            .rev()
            .fold(0.0, |acc, bk| acc * u + bk[i])
    }

    /// `out = z(u)` at any `u` in `[0, 1]`, by Horner's rule.
    pub(crate) fn at_u(&self, u: f64, out: &mut DVector<f64>) {
        let d = self.dim;
        out.copy_from_slice(&self.b[(self.len - 1) * d..self.len * d]);
        for bk in self.b[..(self.len - 1) * d].chunks_exact(d).rev() {
            for (o, x) in out.iter_mut().zip(bk) {
                *o = *o * u + x;
            }
        }
    }
}

/// The Taylor recurrence of one segment ([`FlowSeries::build`]).
struct Recurrence<'a> {
    a0: &'a [f64],
    a1: &'a [f64],
    a1_cols: &'a [bool],
    g: &'a [f64],
    glen: usize,
    tau: f64,
    scale: f64,
}

impl Recurrence<'_> {
    /// The terms `b_1, b_2, ...` into `b` (`b_0` given) until two in a row are below
    /// [`SERIES_TOL`] of the state: their count, or `None` past [`SERIES_MAX`]. Inlined
    /// into each call so that a constant `d` specializes the loops.
    #[inline(always)]
    fn terms(&self, d: usize, b: &mut [f64], conv: &mut [f64]) -> Option<usize> {
        let mut small = 0;
        for k in 0..SERIES_MAX {
            // conv = sum_j g_j b_(k-j), in the columns of A1 (the others stay zero)
            let jmax = k.min(self.glen.saturating_sub(1));
            for (col, c) in conv.iter_mut().enumerate() {
                if !self.a1_cols[col] {
                    continue;
                }
                let mut acc = 0.0;
                for j in 0..=jmax {
                    let gj = self.g[j];
                    if gj != 0.0 {
                        acc += gj * b[(k - j) * d + col];
                    }
                }
                *c = acc;
            }
            let f = self.tau / (k + 1) as f64;
            let (head, tail) = b.split_at_mut((k + 1) * d);
            let bk = &head[k * d..];
            let next = &mut tail[..d];
            next.fill(0.0);
            for col in 0..d {
                let (x, c) = (bk[col], conv[col]);
                if x == 0.0 && c == 0.0 {
                    continue;
                }
                let p0 = &self.a0[col * d..(col + 1) * d];
                if self.a1_cols[col] {
                    let p1 = &self.a1[col * d..(col + 1) * d];
                    for i in 0..d {
                        next[i] += p0[i] * x + p1[i] * c;
                    }
                } else {
                    for i in 0..d {
                        next[i] += p0[i] * x;
                    }
                }
            }
            let mut size = 0.0f64;
            for v in next.iter_mut() {
                *v *= f;
                size = size.max(v.abs());
            }
            small = if size <= SERIES_TOL * self.scale {
                small + 1
            } else {
                0
            };
            if small == 2 {
                return Some(k + 2);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::Clearance;
    use nalgebra::DMatrix;

    /// `x'' + (1 + e cos t) x = 0`: the series against a fine RK4 march of the same
    /// equation, and both point evaluations against each other.
    struct Mathieu(f64);

    impl PwlSystem for Mathieu {
        fn dim(&self) -> usize {
            3
        }
        fn n_phys(&self) -> usize {
            2
        }
        fn period(&self) -> f64 {
            2.0 * std::f64::consts::PI
        }
        fn clearances(&self) -> &[Clearance] {
            &[]
        }
        fn matrix(&self, _: Region, t: f64, a: &mut DMatrix<f64>) {
            a.fill(0.0);
            a[(0, 1)] = 1.0;
            a[(1, 0)] = -(1.0 + self.0 * t.cos());
        }
        fn set_aux(&self, _: f64, z: &mut DVector<f64>) {
            z[2] = 1.0;
        }
        fn max_frequency(&self) -> f64 {
            1.0
        }
        fn is_time_invariant(&self) -> bool {
            false
        }
        fn affine_parts(&self, _: Region, a0: &mut DMatrix<f64>, a1: &mut DMatrix<f64>) -> bool {
            a0.fill(0.0);
            a1.fill(0.0);
            a0[(0, 1)] = 1.0;
            a0[(1, 0)] = -1.0;
            a1[(1, 0)] = -self.0;
            true
        }
        fn affine_coefficient(&self, t: f64) -> f64 {
            t.cos()
        }
        fn affine_coefficient_taylor(&self, t: f64, h: f64, out: &mut [f64]) -> bool {
            let (s, c) = t.sin_cos();
            let mut scale = 1.0;
            for (j, o) in out.iter_mut().enumerate() {
                *o = scale * [c, -s, -c, s][j % 4];
                scale *= h / (j + 1) as f64;
            }
            true
        }
    }

    #[test]
    fn the_series_is_the_flow() {
        let sys = Mathieu(0.6);
        let mut series = FlowSeries::new(&sys, |_| true);
        let (t0, tau) = (0.4, 0.3);
        let z0 = DVector::from_vec(vec![0.7, -0.2, 1.0]);
        assert!(series.build(&sys, 0, t0, tau, &z0));
        // RK4 of the same equation, 3000 steps (error ~1e-15)
        let f = |t: f64, x: [f64; 2]| [x[1], -(1.0 + 0.6 * t.cos()) * x[0]];
        let steps = 3000;
        let h = tau / steps as f64;
        let mut x = [0.7, -0.2];
        let mut out = DVector::zeros(3);
        for i in 0..steps {
            let t = t0 + i as f64 * h;
            let k1 = f(t, x);
            let k2 = f(
                t + h / 2.0,
                [x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]],
            );
            let k3 = f(
                t + h / 2.0,
                [x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]],
            );
            let k4 = f(t + h, [x[0] + h * k3[0], x[1] + h * k3[1]]);
            for j in 0..2 {
                x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            if (i + 1) % 1000 == 0 {
                let u = (i + 1) as f64 / steps as f64;
                series.at_u(u, &mut out);
                let mut pw = [1.0; SERIES_MAX + 1];
                for k in 1..=SERIES_MAX {
                    pw[k] = pw[k - 1] * u;
                }
                let mut out2 = [0.0; 3];
                series.head_at(&pw, &mut out2);
                for j in 0..2 {
                    assert!(
                        (out[j] - x[j]).abs() < 1e-13,
                        "u = {u}: {} vs {}",
                        out[j],
                        x[j]
                    );
                    assert!((out2[j] - out[j]).abs() < 1e-15, "u = {u}");
                    assert_eq!(series.component_at_u(u, j), out[j], "u = {u}");
                }
                assert_eq!(out[2], 1.0);
            }
        }
    }
}
