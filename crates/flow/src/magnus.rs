//! Magnus integrators of order 4 and 6 for `z' = A(t) z` (Blanes, Casas, Oteo & Ros,
//! Phys. Rep. 470, 2009; order 6: Blanes, Casas & Ros, BIT 40, 2000), on Gauss–Legendre
//! nodes. One step over `[t0, t0 + h]` gives `Omega` with `z(t0 + h) = exp(Omega) z(t0)`.

use crate::system::{PwlSystem, Region};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Order of the Magnus expansion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MagnusOrder {
    /// Two Gauss nodes, one commutator.
    #[serde(rename = "4")]
    Four,
    /// Three Gauss nodes, three commutators.
    #[serde(rename = "6")]
    Six,
}

impl MagnusOrder {
    /// The order as a number.
    pub fn as_u32(self) -> u32 {
        match self {
            MagnusOrder::Four => 4,
            MagnusOrder::Six => 6,
        }
    }
}

/// Buffers for building `Omega`.
#[derive(Debug, Clone)]
pub struct MagnusWork {
    a: [DMatrix<f64>; 3],
    alpha: [DMatrix<f64>; 3],
    t1: DMatrix<f64>,
    t2: DMatrix<f64>,
    t3: DMatrix<f64>,
    t4: DMatrix<f64>,
}

impl MagnusWork {
    /// Buffers for `n x n` matrices.
    pub fn new(n: usize) -> Self {
        let z = || DMatrix::zeros(n, n);
        Self {
            a: [z(), z(), z()],
            alpha: [z(), z(), z()],
            t1: z(),
            t2: z(),
            t3: z(),
            t4: z(),
        }
    }
}

/// `out = [x, y] = x y - y x`.
fn commutator(x: &DMatrix<f64>, y: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    out.gemm(1.0, x, y, 0.0);
    out.gemm(-1.0, y, x, 1.0);
}

/// Write the Magnus `Omega` of one step `[t0, t0 + h]` in `region` into `omega`.
pub fn omega<S: PwlSystem + ?Sized>(
    sys: &S,
    region: Region,
    t0: f64,
    h: f64,
    order: MagnusOrder,
    w: &mut MagnusWork,
    omega: &mut DMatrix<f64>,
) {
    match order {
        MagnusOrder::Four => {
            let s = 3f64.sqrt() / 6.0;
            sys.matrix(region, t0 + (0.5 - s) * h, &mut w.a[0]);
            sys.matrix(region, t0 + (0.5 + s) * h, &mut w.a[1]);
            // Omega = h/2 (A1 + A2) + sqrt(3)/12 h^2 [A2, A1]
            commutator(&w.a[1], &w.a[0], &mut w.t1);
            omega.copy_from(&w.a[0]);
            *omega += &w.a[1];
            *omega *= 0.5 * h;
            *omega += &w.t1 * (3f64.sqrt() / 12.0 * h * h);
        }
        MagnusOrder::Six => {
            let s = 15f64.sqrt() / 10.0;
            sys.matrix(region, t0 + (0.5 - s) * h, &mut w.a[0]);
            sys.matrix(region, t0 + 0.5 * h, &mut w.a[1]);
            sys.matrix(region, t0 + (0.5 + s) * h, &mut w.a[2]);
            let [a1, a2, a3] = &w.a;
            let [alpha1, alpha2, alpha3] = &mut w.alpha;
            // alpha1 = h A2, alpha2 = sqrt(15) h / 3 (A3 - A1), alpha3 = 10 h / 3 (A3 - 2 A2 + A1)
            let (c2, c3) = (15f64.sqrt() * h / 3.0, 10.0 * h / 3.0);
            for i in 0..a1.len() {
                alpha1[i] = h * a2[i];
                alpha2[i] = c2 * (a3[i] - a1[i]);
                alpha3[i] = c3 * (a3[i] - 2.0 * a2[i] + a1[i]);
            }
            // C1 = [alpha1, alpha2]
            commutator(alpha1, alpha2, &mut w.t1);
            // C2 = -1/60 [alpha1, 2 alpha3 + C1]
            for i in 0..a1.len() {
                w.t3[i] = 2.0 * alpha3[i] + w.t1[i];
            }
            commutator(alpha1, &w.t3, &mut w.t2);
            // Omega = alpha1 + alpha3 / 12 + 1/240 [-20 alpha1 - alpha3 + C1, alpha2 + C2]
            for i in 0..a1.len() {
                w.t3[i] = -20.0 * alpha1[i] - alpha3[i] + w.t1[i];
                w.t4[i] = alpha2[i] - w.t2[i] / 60.0;
            }
            commutator(&w.t3, &w.t4, &mut w.t1);
            for i in 0..a1.len() {
                omega[i] = alpha1[i] + alpha3[i] / 12.0 + w.t1[i] / 240.0;
            }
        }
    }
}
