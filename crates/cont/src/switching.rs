//! Branch switching at a period doubling: from the period-`m` orbit `x*` at `lambda*`
//! with a multiplier at -1 (eigenvector `v`), the period-`2m` branch is found by the
//! bordered corrector of the `2m`-period map on the hyperplane `v . (x - x*) = delta`,
//! started from `(x* + delta v, lambda*)`: near the point the new branch lies at
//! `lambda - lambda* = O(delta^2)`, the old one at `O(delta)`, so Newton lands on the new one.

use crate::linalg::amax;
use crate::problem::PeriodicProblem;
use crate::shooting::{correct, NewtonOptions, Solution};
use crate::ContError;
use nalgebra::{DMatrix, DVector};

/// The first point of the period-`2m` branch born at a period doubling, and the guide
/// vector `(v, 0)` pointing away from the doubling point.
#[derive(Debug, Clone)]
pub struct Switched {
    /// A converged solution of the `2m`-period map (with `G_lambda`).
    pub solution: Solution,
    /// Orient the first tangent of the new branch along this.
    pub guide: DVector<f64>,
    /// Distance `|phi_{mT}(x) - x|_inf` of the new orbit from being period-`m`.
    pub period_m_defect: f64,
}

/// The critical eigenvector: the unit null vector of `Phi + I` (smallest singular vector).
pub fn critical_vector(mono: &DMatrix<f64>) -> DVector<f64> {
    let n = mono.nrows();
    let a = mono + DMatrix::identity(n, n);
    let svd = a.svd(false, true);
    let v_t = svd.v_t.expect("asked for V^T");
    let (imin, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |b, (i, s)| if *s < b.1 { (i, *s) } else { b },
        );
    v_t.row(imin).transpose().normalize()
}

/// Switch at the period doubling `(x_pd, lambda_pd)` of the period-`m` branch onto the
/// period-`2m` branch, trying `delta`, then `delta / 4`, ... (four tries).
///
/// # Errors
/// [`ContError::NoStart`] when no try lands on a genuinely period-`2m` orbit.
pub fn switch_period_doubling<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    x_pd: &DVector<f64>,
    lambda_pd: f64,
    m: usize,
    delta: f64,
    opts: &NewtonOptions,
) -> Result<Switched, ContError> {
    let n = x_pd.len();
    p.set_param(lambda_pd)?;
    p.adapt()?;
    let mono = p
        .propagate(x_pd, m, true)?
        .monodromy
        .ok_or(ContError::Singular { param: lambda_pd })?;
    let v = critical_vector(&mono);
    let mut normal = DVector::zeros(n + 1);
    normal.rows_mut(0, n).copy_from(&v);
    let mut why = String::from("no try converged");
    let mut d = delta;
    for _ in 0..4 {
        let mut up = DVector::zeros(n + 1);
        up.rows_mut(0, n).copy_from(&(x_pd + &v * d));
        up[n] = lambda_pd;
        match correct(p, &up, &normal, 2 * m, opts) {
            Ok(sol) => {
                let defect = amax(&(p.propagate(&sol.x, m, false)?.x - &sol.x));
                if defect > 1e3 * opts.tol * (1.0 + amax(&sol.x)) {
                    return Ok(Switched {
                        solution: sol,
                        guide: normal,
                        period_m_defect: defect,
                    });
                }
                why = format!("landed on the period-{m} orbit (defect {defect:e})");
            }
            Err(e) => why = e.to_string(),
        }
        d *= 0.25;
    }
    Err(ContError::NoStart {
        param: lambda_pd,
        period: 2 * m,
        why,
    })
}
