//! The curve system of one kind in a plane of two parameters: the [`PlaneProblem`] it
//! sees, the minimally augmented scalar condition with its gradient, the corrector and
//! the tangent.

use super::{CurveKind, TraceOptions};
use crate::linalg::{amax, second_compound, solve};
use crate::ContError;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// A periodically forced system in a plane of two parameters `(a, b)`, seen through its
/// period map `x -> phi_T(x; a, b)` (one forcing period) and the continuous margins of
/// its orbits (e.g. `min q - b` for every boundary level `b`: a margin through zero is a
/// grazing). Shared between threads for the finite differences.
pub trait PlaneProblem: Sync {
    /// Dimension of the physical state `x`.
    fn dim(&self) -> usize;
    /// Choose the discretisation (e.g. cells per period) at `ab` and hold it until the
    /// next call, so that every difference sees one smooth period map.
    ///
    /// # Errors
    /// Parameter values the problem rejects; a discretisation that misses its tolerance.
    fn adapt(&mut self, ab: [f64; 2]) -> Result<(), ContError>;
    /// `phi_T(x)` and, when `monodromy`, `d phi_T / dx` for every state of `xs` at `ab`
    /// (the states may share one discretisation).
    ///
    /// # Errors
    /// Parameter values the problem rejects; propagation failures.
    #[allow(clippy::type_complexity)]
    fn propagate_states(
        &self,
        ab: [f64; 2],
        xs: &[DVector<f64>],
        monodromy: bool,
    ) -> Result<Vec<(DVector<f64>, Option<DMatrix<f64>>)>, ContError>;
    /// The margins of the orbit through `u = (x, a, b)`.
    ///
    /// # Errors
    /// Parameter values the problem rejects; propagation failures.
    fn margins(&self, u: &DVector<f64>) -> Result<Vec<f64>, ContError>;
    /// Forcing periods in one application of the map (`k` when the curves are those of
    /// period-`k` orbits, traced on the `k`-fold iterate of the period map).
    fn period(&self) -> usize {
        1
    }
}

/// Margin `k` of a list of margins.
///
/// # Errors
/// [`ContError::InvalidOption`] when there is no margin `k`.
pub(crate) fn margin_of(margins: &[f64], k: usize) -> Result<f64, ContError> {
    margins.get(k).copied().ok_or(ContError::InvalidOption {
        name: "margin",
        why: format!("the orbit has no margin {k}"),
    })
}

/// `S(M)` of a bordered kind.
pub(crate) fn shifted(kind: CurveKind, m: &DMatrix<f64>) -> DMatrix<f64> {
    let k = m.nrows();
    match kind {
        CurveKind::Fold | CurveKind::Grazing => m - DMatrix::identity(k, k),
        CurveKind::PeriodDoubling => m + DMatrix::identity(k, k),
        CurveKind::NeimarkSacker => {
            let c = second_compound(m);
            let r = c.nrows();
            c - DMatrix::identity(r, r)
        }
    }
}

/// `(v, g, w)` of the bordered system `[[S, bb], [cc^T, 0]] [v; g] = [0; 1]` and its
/// transpose `[[S^T, cc], [bb^T, 0]] [w; g] = [0; 1]`.
pub(crate) fn bordered(
    s: &DMatrix<f64>,
    bb: &DVector<f64>,
    cc: &DVector<f64>,
) -> Option<(DVector<f64>, f64, DVector<f64>)> {
    let k = s.nrows();
    let mut a = DMatrix::zeros(k + 1, k + 1);
    a.view_mut((0, 0), (k, k)).copy_from(s);
    for i in 0..k {
        a[(i, k)] = bb[i];
        a[(k, i)] = cc[i];
    }
    let mut e = DVector::zeros(k + 1);
    e[k] = 1.0;
    let vg = solve(&a, &e)?;
    let wg = solve(&a.transpose(), &e)?;
    Some((
        vg.rows(0, k).into_owned(),
        vg[k],
        wg.rows(0, k).into_owned(),
    ))
}

/// Initial borders: the singular vectors of the smallest singular value of `S`.
pub(crate) fn initial_borders(s: &DMatrix<f64>) -> Option<(DVector<f64>, DVector<f64>)> {
    let svd = s.clone().svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let (imin, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    Some((
        u.column(imin).into_owned(),
        vt.row(imin).transpose().into_owned(),
    ))
}

/// The scalar condition and the Jacobian of the curve system at one point.
#[derive(Debug, Clone)]
pub(crate) struct Eval {
    /// `[G; h]`.
    pub(crate) f: DVector<f64>,
    /// `d[G; h] / du`, `(n + 1) x (n + 2)`.
    pub(crate) jac: DMatrix<f64>,
    /// Right and left null vectors of `S` (bordered kinds).
    pub(crate) vw: Option<(DVector<f64>, DVector<f64>)>,
}

impl Eval {
    /// The fold's quadratic coefficient up to a positive factor: `-(grad_x g) . v / |v|`.
    pub(crate) fn quadratic(&self, n: usize) -> f64 {
        match &self.vw {
            Some((v, _)) if v.len() == n => {
                -(0..n).map(|j| self.jac[(n, j)] * v[j]).sum::<f64>() / v.norm()
            }
            _ => f64::NAN,
        }
    }
}

/// The curve system of one kind in a plane: evaluation, corrector, tangent.
pub(crate) struct System<'a, P> {
    pub(crate) plane: P,
    pub(crate) kind: CurveKind,
    pub(crate) margin: Option<usize>,
    pub(crate) borders: Option<(DVector<f64>, DVector<f64>)>,
    pub(crate) scale: DVector<f64>,
    pub(crate) opts: &'a TraceOptions,
    pub(crate) propagations: usize,
}

impl<P: PlaneProblem> System<'_, P> {
    pub(crate) fn n(&self) -> usize {
        self.plane.dim()
    }

    pub(crate) fn eval(&mut self, u: &DVector<f64>) -> Result<Eval, ContError> {
        let n = self.n();
        let (kind, fd) = (self.kind, self.opts.fd_step);
        let h: Vec<f64> = (0..n + 2).map(|j| fd * (1.0 + u[j].abs())).collect();
        let x = u.rows(0, n).into_owned();
        let (a, b) = (u[n], u[n + 1]);
        let grazing = kind == CurveKind::Grazing;
        // the base point and its state perturbations share one engine (its cell
        // propagators are computed once); the parameter perturbations run beside them
        let mut states = vec![x.clone()];
        if !grazing {
            for j in 0..n {
                for sign in [1.0, -1.0] {
                    let mut xp = x.clone();
                    xp[j] += sign * h[j];
                    states.push(xp);
                }
            }
        }
        let shifts = [
            (a + h[n], b),
            (a - h[n], b),
            (a, b + h[n + 1]),
            (a, b - h[n + 1]),
        ];
        let plane = &self.plane;
        let at_shifts = || -> Result<Vec<_>, ContError> {
            shifts
                .iter()
                .map(|&(pa, pb)| {
                    plane.propagate_states([pa, pb], std::slice::from_ref(&x), !grazing)
                })
                .map(|r| r.map(|mut v| v.remove(0)))
                .collect()
        };
        // on rayon's pool (`--threads`, RAYON_NUM_THREADS): each side computes the same
        // numbers on any number of threads
        let (xres, pres) = rayon::join(|| plane.propagate_states([a, b], &states, true), at_shifts);
        self.propagations += states.len() + shifts.len();
        let (mut xres, mut pres) = (xres?, pres?);
        let (phi, mono) = std::mem::take(&mut xres[0]);
        let mono = mono.ok_or(ContError::Singular { param: a })?;
        let mut f = DVector::zeros(n + 1);
        f.rows_mut(0, n).copy_from(&(&phi - &x));
        let mut jac = DMatrix::zeros(n + 1, n + 2);
        jac.view_mut((0, 0), (n, n)).copy_from(&mono);
        for i in 0..n {
            jac[(i, i)] -= 1.0;
        }
        for k in 0..2 {
            let col = (&pres[2 * k].0 - &pres[2 * k + 1].0) / (2.0 * h[n + k]);
            jac.view_mut((0, n + k), (n, 1)).copy_from(&col);
        }
        // monodromies at u +- h_j e_j: entries 2j (plus) and 2j + 1 (minus)
        let mut pm: Vec<Option<DMatrix<f64>>> = Vec::with_capacity(2 * (n + 2));
        if !grazing {
            pm.extend(xres.iter_mut().skip(1).map(|r| r.1.take()));
        }
        pm.extend(pres.iter_mut().map(|r| r.1.take()));
        if grazing {
            let k = self.margin.unwrap_or(0);
            let margins: Vec<Result<f64, ContError>> = (0..2 * (n + 2) + 1)
                .into_par_iter()
                .map(|i| {
                    let mut up = u.clone();
                    if i > 0 {
                        let j = (i - 1) / 2;
                        up[j] += if i % 2 == 1 { h[j] } else { -h[j] };
                    }
                    margin_of(&plane.margins(&up)?, k)
                })
                .collect();
            let m = margins.into_iter().collect::<Result<Vec<_>, _>>()?;
            f[n] = m[0];
            for j in 0..n + 2 {
                jac[(n, j)] = (m[1 + 2 * j] - m[2 + 2 * j]) / (2.0 * h[j]);
            }
            return Ok(Eval { f, jac, vw: None });
        }
        let s0 = shifted(kind, &mono);
        if self.borders.is_none() {
            self.borders = initial_borders(&s0);
        }
        let (bb, cc) = self
            .borders
            .as_ref()
            .ok_or(ContError::Singular { param: u[n] })?;
        let (v, g, w) = bordered(&s0, bb, cc).ok_or(ContError::Singular { param: u[n] })?;
        f[n] = g;
        for j in 0..n + 2 {
            let (mp, mm) = (pm[2 * j].take(), pm[2 * j + 1].take());
            let (mp, mm) = mp.zip(mm).ok_or(ContError::Singular { param: u[n] })?;
            let ds = (shifted(kind, &mp) - shifted(kind, &mm)) / (2.0 * h[j]);
            jac[(n, j)] = -w.dot(&(&ds * &v));
        }
        Ok(Eval {
            f,
            jac,
            vw: Some((v, w)),
        })
    }

    pub(crate) fn scaled_jac(&self, ev: &Eval) -> DMatrix<f64> {
        let mut j = ev.jac.clone();
        for c in 0..j.ncols() {
            let s = self.scale[c];
            j.column_mut(c).scale_mut(s);
        }
        j
    }

    pub(crate) fn converged(&self, ev: &Eval, u: &DVector<f64>) -> bool {
        let n = self.n();
        let g = amax(&ev.f.rows(0, n).into_owned());
        let x = amax(&u.rows(0, n).into_owned());
        g <= self.opts.newton.tol * (1.0 + x) && ev.f[n].abs() <= self.opts.test_tol * (1.0 + x)
    }

    /// Newton on `[F(u); normal . (z - z_p)] = 0` in scaled unknowns.
    pub(crate) fn correct(
        &mut self,
        z_p: &DVector<f64>,
        normal: &DVector<f64>,
    ) -> Result<(DVector<f64>, Eval, usize), ContError> {
        let n = self.n();
        // twice the branch's budget: near a grazing the monodromy is only continuous, the
        // difference Jacobian is less accurate and Newton converges linearly
        let max_iter = 2 * self.opts.newton.max_iter;
        let mut z = z_p.clone();
        let mut history = Vec::new();
        for it in 0..=max_iter {
            let u = z.component_mul(&self.scale);
            let ev = self.eval(&u)?;
            history.push(amax(&ev.f));
            if self.converged(&ev, &u) {
                return Ok((u, ev, it));
            }
            if it == max_iter || !ev.f.iter().all(|v| v.is_finite()) {
                break;
            }
            let jz = self.scaled_jac(&ev);
            let mut a = DMatrix::zeros(n + 2, n + 2);
            a.view_mut((0, 0), (n + 1, n + 2)).copy_from(&jz);
            a.row_mut(n + 1).copy_from(&normal.transpose());
            let mut rhs = DVector::zeros(n + 2);
            rhs.rows_mut(0, n + 1).copy_from(&(-&ev.f));
            rhs[n + 1] = -normal.dot(&(&z - z_p));
            let dz = solve(&a, &rhs).ok_or(ContError::Singular { param: u[n] })?;
            z += dz;
        }
        Err(ContError::NewtonNoConvergence {
            param: z[n] * self.scale[n],
            residuals: history,
        })
    }

    /// Unit tangent (scaled) oriented along `prev`.
    pub(crate) fn tangent(
        &self,
        ev: &Eval,
        prev: &DVector<f64>,
    ) -> Result<DVector<f64>, ContError> {
        let n = self.n();
        let jz = self.scaled_jac(ev);
        let mut a = DMatrix::zeros(n + 2, n + 2);
        a.view_mut((0, 0), (n + 1, n + 2)).copy_from(&jz);
        a.row_mut(n + 1).copy_from(&prev.transpose());
        let mut rhs = DVector::zeros(n + 2);
        rhs[n + 1] = 1.0;
        let t = solve(&a, &rhs).ok_or(ContError::Singular { param: f64::NAN })?;
        let norm = t.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(ContError::Singular { param: f64::NAN });
        }
        Ok(t / norm)
    }

    /// A null vector of the scaled Jacobian (the tangent up to sign).
    pub(crate) fn null_vector(&self, ev: &Eval) -> Result<DVector<f64>, ContError> {
        let n = self.n();
        let jz = self.scaled_jac(ev);
        let mut a = DMatrix::zeros(n + 2, n + 2);
        a.view_mut((0, 0), (n + 1, n + 2)).copy_from(&jz);
        let svd = a.svd(false, true);
        let vt = svd.v_t.ok_or(ContError::Singular { param: f64::NAN })?;
        let (imin, _) = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .ok_or(ContError::Singular { param: f64::NAN })?;
        Ok(vt.row(imin).transpose().into_owned())
    }

    /// Correct `z_guess` onto the curve with scaled component `j` fixed at `value`.
    pub(crate) fn correct_at(
        &mut self,
        z_guess: &DVector<f64>,
        j: usize,
        value: f64,
    ) -> Result<(DVector<f64>, Eval, usize), ContError> {
        let mut z_p = z_guess.clone();
        z_p[j] = value / self.scale[j];
        let mut normal = DVector::zeros(z_p.len());
        normal[j] = 1.0;
        let (mut u, ev, it) = self.correct(&z_p, &normal)?;
        // the constraint is linear: only rounding separates u[j] from value
        u[j] = value;
        Ok((u, ev, it))
    }

    /// Update the borders to the null vectors of the accepted point.
    pub(crate) fn accept(&mut self, ev: &Eval, u: &DVector<f64>) -> Result<(), ContError> {
        if let Some((v, w)) = &ev.vw {
            let (nv, nw) = (v.norm(), w.norm());
            if nv > 0.0 && nw > 0.0 && nv.is_finite() && nw.is_finite() {
                self.borders = Some((w / nw, v / nv));
            }
        }
        let n = self.n();
        self.plane.adapt([u[n], u[n + 1]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `P R(r, theta) P^-1` with `R` = rotation-dilation `r e^{+-i theta}` and 1/2.
    fn ns_matrix(r: f64, theta: f64) -> DMatrix<f64> {
        let (c, s) = (r * theta.cos(), r * theta.sin());
        let m = DMatrix::from_row_slice(3, 3, &[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 0.5]);
        let p = DMatrix::from_row_slice(3, 3, &[1.0, 0.3, -0.2, 0.1, 1.0, 0.4, 0.5, -0.1, 1.0]);
        let pinv = p.clone().try_inverse().unwrap();
        p * m * pinv
    }

    /// The bordered Neimark–Sacker function (second compound) vanishes where the pair
    /// crosses the unit circle, changes sign there, and its gradient formula
    /// `dg/dr = -w^T (dS/dr) v` equals the central difference of `g` itself.
    #[test]
    fn neimark_sacker_bordered_function_and_gradient() {
        let theta = 0.7;
        let kind = CurveKind::NeimarkSacker;
        let (bb, cc) = initial_borders(&shifted(kind, &ns_matrix(1.0, theta))).unwrap();
        let g = |r: f64| bordered(&shifted(kind, &ns_matrix(r, theta)), &bb, &cc).unwrap();
        assert!(g(1.0).1.abs() < 1e-13, "{}", g(1.0).1);
        assert!(g(0.9).1 * g(1.1).1 < 0.0);
        for r in [0.9, 1.0, 1.07] {
            let (v, _, w) = g(r);
            let h = 1e-5;
            let ds = (shifted(kind, &ns_matrix(r + h, theta))
                - shifted(kind, &ns_matrix(r - h, theta)))
                / (2.0 * h);
            let formula = -w.dot(&(&ds * &v));
            let fd = (g(r + h).1 - g(r - h).1) / (2.0 * h);
            assert!(
                (formula - fd).abs() < 1e-8 * fd.abs().max(1.0),
                "r = {r}: {formula} vs {fd}"
            );
            assert!(formula.abs() > 1e-3, "a transversal crossing");
        }
    }
}
