//! Shooting on the section `t = 0`: Newton with the exact monodromy (`G_x = Phi - I`),
//! the parameter derivative by differences of the period map (central for starting
//! points, [`g_lambda`]; forward from the iterate's own period map in the corrector,
//! [`g_lambda_forward`], checked against Richardson extrapolation in the tests), and the
//! bordered (pseudo-arclength or fixed-parameter) corrector.
//!
//! Convergence: `|G|_inf <= newton.tol (1 + |x|_inf)`.

use crate::linalg::{amax, solve};
use crate::problem::PeriodicProblem;
use crate::ContError;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Options of the Newton iterations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NewtonOptions {
    /// Residual tolerance: `|G|_inf <= tol (1 + |x|_inf)` (default 1e-11).
    pub tol: f64,
    /// Iteration cap (default 12).
    pub max_iter: usize,
    /// Relative central-difference step for `G_lambda`: `h = fd_step (1 + |lambda|)`
    /// (default 1e-5).
    pub fd_step: f64,
    /// Relative forward-difference step for the corrector's `G_lambda`, taken from the
    /// period map the Newton iterate has already computed: `h = fd_forward (1 + |lambda|)`,
    /// one propagation instead of two (default 1e-7: truncation `h |phi_ll| / 2` and
    /// rounding `~1e-16 / h` balance near it).
    pub fd_forward: f64,
    /// In the corrector, `G_lambda` is reused while the iterate stays within
    /// `gl_reuse (1 + |u|_inf)` of where it was computed (default 1e-6; 0: recompute at
    /// every iterate).
    pub gl_reuse: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            tol: 1e-11,
            max_iter: 12,
            fd_step: 1e-5,
            fd_forward: 1e-7,
            gl_reuse: 1e-6,
        }
    }
}

impl NewtonOptions {
    /// # Errors
    /// [`ContError::InvalidOption`].
    pub fn validate(&self) -> Result<(), ContError> {
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(ContError::InvalidOption {
                name: "newton.tol",
                why: "must be a finite number > 0".into(),
            });
        }
        if self.max_iter == 0 {
            return Err(ContError::InvalidOption {
                name: "newton.max_iter",
                why: "must be >= 1".into(),
            });
        }
        if !(self.fd_step.is_finite() && self.fd_step > 0.0 && self.fd_step < 0.1) {
            return Err(ContError::InvalidOption {
                name: "newton.fd_step",
                why: "must be in (0, 0.1)".into(),
            });
        }
        if !(self.fd_forward.is_finite() && self.fd_forward > 0.0 && self.fd_forward < 1e-3) {
            return Err(ContError::InvalidOption {
                name: "newton.fd_forward",
                why: "must be in (0, 1e-3)".into(),
            });
        }
        if !(self.gl_reuse.is_finite() && (0.0..=1e-3).contains(&self.gl_reuse)) {
            return Err(ContError::InvalidOption {
                name: "newton.gl_reuse",
                why: "must be in [0, 1e-3]".into(),
            });
        }
        Ok(())
    }
}

/// A periodic orbit of the `m`-period map at one parameter value.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// State on the section.
    pub x: DVector<f64>,
    /// Parameter.
    pub param: f64,
    /// Monodromy `Phi` of the `m`-period map at `x`.
    pub monodromy: DMatrix<f64>,
    /// `G_lambda` at the solution (when computed).
    pub g_lambda: Option<DVector<f64>>,
    /// Final max-norm residual `|G|_inf`.
    pub residual: f64,
    /// Boundary crossings over the `m` periods.
    pub crossings: usize,
    /// Newton iterations used.
    pub iterations: usize,
}

/// `G(x) = phi(x) - x`, `phi(x)` and `Phi` at the current parameter.
#[allow(clippy::type_complexity)]
fn residual<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    x: &DVector<f64>,
    m: usize,
) -> Result<(DVector<f64>, DVector<f64>, DMatrix<f64>, usize), ContError> {
    let pr = p.propagate(x, m, true)?;
    let mono = pr
        .monodromy
        .ok_or(ContError::Singular { param: p.param() })?;
    Ok((&pr.x - x, pr.x, mono, pr.crossings))
}

/// `G_lambda(x, lambda)` by central differences of the period map, step
/// `h = fd_step (1 + |lambda|)`; the parameter is restored.
///
/// # Errors
/// Propagation failures.
pub fn g_lambda<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    x: &DVector<f64>,
    m: usize,
    fd_step: f64,
) -> Result<DVector<f64>, ContError> {
    let lambda = p.param();
    let h = fd_step * (1.0 + lambda.abs());
    let pair = p.period_map_pair(x, m, [lambda + h, lambda - h]);
    p.set_param(lambda)?;
    let [plus, minus] = pair?;
    Ok((plus - minus) / (2.0 * h))
}

/// `G_lambda(x, lambda)` by a forward difference from `phi = phi_{mT}(x; lambda)` (the
/// period map at the current parameter, already computed), step
/// `h = step (1 + |lambda|)`: one propagation; the parameter is restored.
///
/// # Errors
/// Propagation failures.
pub fn g_lambda_forward<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    x: &DVector<f64>,
    phi: &DVector<f64>,
    m: usize,
    step: f64,
) -> Result<DVector<f64>, ContError> {
    let lambda = p.param();
    let h = step * (1.0 + lambda.abs());
    let plus = p
        .set_param(lambda + h)
        .and_then(|()| p.propagate(x, m, false));
    p.set_param(lambda)?;
    Ok((plus?.x - phi) / h)
}

fn tol_of(opts: &NewtonOptions, x: &DVector<f64>) -> f64 {
    opts.tol * (1.0 + amax(x))
}

/// The normal `e_lambda = (0, ..., 0, 1)` of the hyperplane `lambda = const` in
/// `u = (x, lambda)` (dimension `n + 1`): a corrector with it keeps the parameter fixed.
pub fn fixed_normal(n: usize) -> DVector<f64> {
    let mut e = DVector::zeros(n + 1);
    e[n] = 1.0;
    e
}

/// Newton at the current (fixed) parameter, `(Phi - I) dx = -G`: the [`corrector`] on
/// the hyperplane of the current parameter value ([`fixed_normal`]), without
/// `G_lambda`.
///
/// # Errors
/// [`ContError::NewtonNoConvergence`] with the residual history, [`ContError::Singular`].
pub fn newton<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    x0: &DVector<f64>,
    m: usize,
    opts: &NewtonOptions,
) -> Result<Solution, ContError> {
    let n = x0.len();
    let mut u_p = DVector::zeros(n + 1);
    u_p.rows_mut(0, n).copy_from(x0);
    u_p[n] = p.param();
    corrector(p, &u_p, &fixed_normal(n), m, opts, None, false)
}

/// The pseudo-arclength corrector: solve `G(x, lambda) = 0` and
/// `n . ((x, lambda) - u_p) = 0` from the predictor `u_p` (unknowns `u = (x, lambda)`),
/// with the bordered Jacobian `[Phi - I, G_lambda; n^T]`. `Phi` is exact at every
/// iterate. `G_lambda` (a forward difference from the iterate's own period map, step
/// `fd_forward`: one extra propagation) is recomputed whenever the iterate has moved by
/// more than `gl_reuse (1 + |u|_inf)` from where it was last computed, and reused
/// otherwise (the last Newton steps move `u` by far less): the converged `u` satisfies
/// the same residual tolerance either way (the column's error only slows Newton by a
/// factor of that size), and a fold, where the tangent's parameter component vanishes,
/// is where `Phi - I` is singular whatever the `G_lambda` column. The problem's parameter
/// is left at the solution.
///
/// # Errors
/// [`ContError::NewtonNoConvergence`], [`ContError::Singular`], propagation failures.
pub fn correct<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    u_p: &DVector<f64>,
    normal: &DVector<f64>,
    m: usize,
    opts: &NewtonOptions,
) -> Result<Solution, ContError> {
    corrector(p, u_p, normal, m, opts, None, true)
}

/// [`correct`] with a guess of `G_lambda` at the predictor `u_p` (e.g. extrapolated along
/// the branch), used in place of a difference while the iterate stays within
/// `gl_reuse (1 + |u|_inf)` of `u_p` — in practice for the first Newton step, which an
/// `O(ds^2)` error in the `G_lambda` column leaves as good as exact; later iterates get
/// forward differences. The solution gets `G_lambda` only when `want_gl` (a point that
/// is only probed, e.g. while locating a special point by a test function without the
/// tangent, needs none). With a [`fixed_normal`] the column multiplies a zero step, so
/// no difference is taken until the solution: this is [`newton`].
///
/// # Errors
/// As [`correct`].
pub fn corrector<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    u_p: &DVector<f64>,
    normal: &DVector<f64>,
    m: usize,
    opts: &NewtonOptions,
    gl_guess: Option<&DVector<f64>>,
    want_gl: bool,
) -> Result<Solution, ContError> {
    let n = p.dim();
    let mut u = u_p.clone();
    let mut history = Vec::new();
    // (where, G_lambda, computed by central differences rather than guessed)
    let mut held: Option<(DVector<f64>, DVector<f64>, bool)> = gl_guess
        .filter(|g| g.len() == n && g.iter().all(|v| v.is_finite()))
        .map(|g| (u_p.clone(), g.clone(), false));
    let mut gl_at = |p: &mut P,
                     u: &DVector<f64>,
                     x: &DVector<f64>,
                     phi: &DVector<f64>,
                     exact: bool|
     -> Result<DVector<f64>, ContError> {
        let radius = opts.gl_reuse * (1.0 + amax(u));
        match &held {
            Some((u0, gl, computed)) if (*computed || !exact) && amax(&(u - u0)) <= radius => {
                Ok(gl.clone())
            }
            _ => {
                let gl = g_lambda_forward(p, x, phi, m, opts.fd_forward)?;
                held = Some((u.clone(), gl.clone(), true));
                Ok(gl)
            }
        }
    };
    for it in 0..=opts.max_iter {
        p.set_param(u[n])?;
        let x = u.rows(0, n).into_owned();
        let (g, phi, mono, crossings) = residual(p, &x, m)?;
        let r = amax(&g);
        history.push(r);
        if r <= tol_of(opts, &x) {
            let gl = if want_gl {
                Some(gl_at(p, &u, &x, &phi, true)?)
            } else {
                None
            };
            return Ok(Solution {
                x,
                param: u[n],
                monodromy: mono,
                g_lambda: gl,
                residual: r,
                crossings,
                iterations: it,
            });
        }
        if it == opts.max_iter || !r.is_finite() {
            break;
        }
        // with the parameter fixed (a normal along it alone), the column multiplies a
        // zero step: no difference is needed until the solution
        let fixed = normal.rows(0, n).iter().all(|v| *v == 0.0);
        let gl = if fixed {
            DVector::zeros(n)
        } else {
            gl_at(p, &u, &x, &phi, false)?
        };
        let mut j = DMatrix::zeros(n + 1, n + 1);
        j.view_mut((0, 0), (n, n)).copy_from(&mono);
        for i in 0..n {
            j[(i, i)] -= 1.0;
            j[(i, n)] = gl[i];
        }
        for c in 0..=n {
            j[(n, c)] = normal[c];
        }
        let mut rhs = DVector::zeros(n + 1);
        rhs.rows_mut(0, n).copy_from(&(-&g));
        rhs[n] = -normal.dot(&(&u - u_p));
        let du = solve(&j, &rhs).ok_or(ContError::Singular { param: u[n] })?;
        u += du;
    }
    Err(ContError::NewtonNoConvergence {
        param: u[n],
        residuals: history,
    })
}

/// The unit tangent of the branch at a solution, oriented along `prev`:
/// `[Phi - I, G_lambda; prev^T] t = [0; 1]`, normalised.
///
/// # Errors
/// [`ContError::Singular`].
pub fn tangent(sol: &Solution, prev: &DVector<f64>) -> Result<DVector<f64>, ContError> {
    let n = sol.x.len();
    let gl = sol
        .g_lambda
        .as_ref()
        .ok_or(ContError::Singular { param: sol.param })?;
    let mut j = DMatrix::zeros(n + 1, n + 1);
    j.view_mut((0, 0), (n, n)).copy_from(&sol.monodromy);
    for i in 0..n {
        j[(i, i)] -= 1.0;
        j[(i, n)] = gl[i];
    }
    for c in 0..=n {
        j[(n, c)] = prev[c];
    }
    let mut rhs = DVector::zeros(n + 1);
    rhs[n] = 1.0;
    let t = solve(&j, &rhs).ok_or(ContError::Singular { param: sol.param })?;
    let norm = t.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return Err(ContError::Singular { param: sol.param });
    }
    Ok(t / norm)
}

/// `u = (x, lambda)` of a solution.
pub fn pack(sol: &Solution) -> DVector<f64> {
    let n = sol.x.len();
    let mut u = DVector::zeros(n + 1);
    u.rows_mut(0, n).copy_from(&sol.x);
    u[n] = sol.param;
    u
}
