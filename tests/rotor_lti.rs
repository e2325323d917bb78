//! The 3-DOF geared rotor-bearing system of eq. (3a) with clearances closed and mean
//! stiffness: natural frequencies against an independent characteristic polynomial, the
//! paper's quoted omega_I = 0.4, omega_II = 1.25 (docs/three-dof.md), and the engine's
//! steady state against the closed-form complex amplitude.

use crate::common::case_params;
use geardyn_flow::{march_to_steady, Engine, FlowOptions, Record, SteadyOptions};
use geardyn_model::{GearSystem, Params};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// M, K (mean stiffness), C of eq. (3a), written from the paper, not from the model code.
fn paper_matrices(p: &Params) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let b = p.bearings.as_ref().expect("3-DOF");
    let z = p.mesh.zeta;
    let m = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 1.0, 1.0]);
    let k = DMatrix::from_row_slice(
        3,
        3,
        &[
            b.kappa11, 0.0, b.kappa13, 0.0, b.kappa22, -b.kappa23, 0.0, 0.0, 1.0,
        ],
    );
    let c = DMatrix::from_row_slice(
        3,
        3,
        &[
            2.0 * b.zeta11,
            0.0,
            2.0 * b.zeta13,
            0.0,
            2.0 * b.zeta22,
            -2.0 * b.zeta23,
            0.0,
            0.0,
            2.0 * z,
        ],
    );
    (m, k, c)
}

/// Roots of `l^3 - a l^2 + b l - c` (three real roots), ascending, by the trigonometric
/// form of Cardano's formula.
fn cubic_real_roots(a: f64, b: f64, c: f64) -> [f64; 3] {
    // l = s + a/3: s^3 + p s + q = 0
    let p = b - a * a / 3.0;
    let q = -2.0 * a.powi(3) / 27.0 + a * b / 3.0 - c;
    assert!(p < 0.0, "three real roots need p < 0");
    let r = 2.0 * (-p / 3.0).sqrt();
    let phi = (3.0 * q / (p * r)).clamp(-1.0, 1.0).acos() / 3.0;
    let mut l = [0.0; 3];
    for (k, v) in l.iter_mut().enumerate() {
        *v = r * (phi - 2.0 * PI * k as f64 / 3.0).cos() + a / 3.0;
    }
    l.sort_by(f64::total_cmp);
    l
}

/// Natural frequencies from the characteristic polynomial of `M^-1 K`: its invariants
/// (trace, sum of principal 2x2 minors, determinant).
fn natural_frequencies_charpoly(m: &DMatrix<f64>, k: &DMatrix<f64>) -> [f64; 3] {
    let a = m.clone().try_inverse().expect("M invertible") * k;
    let tr = a.trace();
    let minors = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)] + a[(0, 0)] * a[(2, 2)]
        - a[(0, 2)] * a[(2, 0)]
        + a[(1, 1)] * a[(2, 2)]
        - a[(1, 2)] * a[(2, 1)];
    let det = a.determinant();
    cubic_real_roots(tr, minors, det).map(f64::sqrt)
}

/// The coupled transverse-torsional pair for a symmetric system (kappa11 = kappa22,
/// kappa13 = kappa23): with y1 = -y2 the modes solve
/// `l^2 - (kappa11 + 1 + 2 kappa13) l + kappa11 = 0`; the in-phase bearing mode y1 = y2
/// (p = 0) is uncoupled at sqrt(kappa11).
fn coupled_pair(k11: f64, k13: f64) -> (f64, f64) {
    let s = k11 + 1.0 + 2.0 * k13;
    let d = (s * s - 4.0 * k11).sqrt();
    (((s - d) / 2.0).sqrt(), ((s + d) / 2.0).sqrt())
}

#[test]
fn natural_frequencies_equal_matrix_eigenvalues() {
    let mut cases = vec![("fig10", case_params("paper/fig10.json", &[("eps", 0.0)]))];
    for (k11, k13) in [(0.25, 0.25), (0.95, 0.242), (0.5, 0.1), (0.8, 0.3)] {
        let p = case_params(
            "paper/fig10.json",
            &[
                ("eps", 0.0),
                ("kappa11", k11),
                ("kappa22", k11),
                ("kappa13", k13),
                ("kappa23", k13),
            ],
        );
        cases.push(("variant", p));
    }
    // an unsymmetric one
    cases.push((
        "unsymmetric",
        case_params(
            "paper/fig10.json",
            &[
                ("kappa11", 0.7),
                ("kappa22", 0.4),
                ("kappa13", 0.3),
                ("kappa23", 0.2),
            ],
        ),
    ));
    for (name, p) in &cases {
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let (m, k, c) = paper_matrices(p);
        let (m_inv, k_model, c_model) = sys.lti_matrices();
        assert!((m_inv * &m - DMatrix::<f64>::identity(3, 3)).amax() < 1e-15);
        assert!((k_model - &k).amax() < 1e-15, "{name}: K");
        assert!((c_model - &c).amax() < 1e-15, "{name}: C");
        let w_model = sys.natural_frequencies();
        let w_poly = natural_frequencies_charpoly(&m, &k);
        let err = w_model
            .iter()
            .zip(&w_poly)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("{name}: model {w_model:?}, char. polynomial {w_poly:?}, max diff {err:.1e}");
        assert!(err < 1e-12, "{name}: {w_model:?} vs {w_poly:?}");
    }
}

#[test]
fn paper_natural_frequencies() {
    // Figs 10-14: kappa_ii = 0.5, kappa_i3 = 0.25 (assumed)
    let p = case_params("paper/fig10.json", &[("eps", 0.0)]);
    let w = GearSystem::new(&p.clone().into())
        .unwrap()
        .natural_frequencies();
    let (w1, w2) = coupled_pair(0.5, 0.25);
    println!("kappa11 = 0.5, kappa13 = 0.25: {w:?} (coupled {w1:.6}, {w2:.6})");
    assert!((w[0] - w1).abs() < 1e-12 && (w[2] - w2).abs() < 1e-12);
    assert!((w[1] - 0.5f64.sqrt()).abs() < 1e-12);
    assert!((w1 - 0.541196).abs() < 1e-6 && (w2 - 1.306563).abs() < 1e-6);
    // The paper quotes omega_I = 0.4, omega_II = 1.25. The product of the coupled pair is
    // sqrt(kappa11) whatever kappa13: 0.707 for kappa11 = 0.5, but 0.4 * 1.25 = 0.5, so
    // no kappa13 reproduces both with kappa11 = 0.5. Matching one of them:
    let fit = |target: f64| {
        let l = target * target;
        // l^2 - (k11 + 1 + 2 k13) l + k11 = 0 solved for k13
        ((l * l + 0.5) / l - 1.5) / 2.0
    };
    let k13_for_2 = fit(1.25);
    let k13_for_1 = fit(0.4);
    let (a, b) = coupled_pair(0.5, k13_for_2);
    println!("kappa13 = {k13_for_2:.4} gives omega_II = 1.25, omega_I = {a:.4}");
    assert!((b - 1.25).abs() < 1e-12);
    let (a2, b2) = coupled_pair(0.5, k13_for_1);
    println!("kappa13 = {k13_for_1:.4} gives omega_I = 0.4, omega_II = {b2:.4}");
    assert!((a2 - 0.4).abs() < 1e-12);
    assert!((a * b - 0.5f64.sqrt()).abs() < 1e-12);
    // With kappa_ii = omega_bi^2 / omega_n^2 = 0.25 (omega_bi / omega_n = 0.5) and the
    // assumed kappa13 = 0.25 the pair is 0.396, 1.262; kappa13 = 0.236 gives exactly
    // 0.4 and 1.25 (0.4^2 + 1.25^2 = 1.25 + 2 kappa13, 0.4 * 1.25 = sqrt(0.25)).
    let (c1, c2) = coupled_pair(0.25, 0.25);
    println!("kappa11 = 0.25, kappa13 = 0.25: {c1:.4}, {c2:.4}");
    assert!((c1 - 0.3961).abs() < 1e-4 && (c2 - 1.2622).abs() < 1e-4);
    let k13_exact = (0.4f64.powi(2) + 1.25f64.powi(2) - 1.25) / 2.0;
    let (e1, e2) = coupled_pair(0.25, k13_exact);
    println!("kappa11 = 0.25, kappa13 = {k13_exact:.5}: {e1:.6}, {e2:.6}");
    assert!((e1 - 0.4).abs() < 1e-12 && (e2 - 1.25).abs() < 1e-12);
    // Munro (Table 3, design load): omega_II is nearly twice omega_I, as the paper says
    let (m1, m2) = coupled_pair(0.95, 0.242);
    println!("Munro DL: {m1:.4}, {m2:.4}, ratio {:.4}", m2 / m1);
    assert!((m2 / m1 - 2.0).abs() < 0.01);
}

/// The steady state of the linear time-invariant system (eps = 0, no clearance):
/// `q(t) = K^-1 F0 + Re(X e^(iWt))`, `X = (K - W^2 M + i W C)^-1 F`.
fn closed_form(p: &Params) -> (DVector<f64>, Vec<Complex<f64>>) {
    let (m, k, c) = paper_matrices(p);
    let w = p.mesh.omega;
    let b = p.bearings.as_ref().unwrap();
    let f0 = DVector::from_vec(vec![-b.fb1, b.fb2, p.mesh.fm]);
    let mean = k.clone().lu().solve(&f0).unwrap();
    let (a, ph) = (
        p.mesh.fah[0],
        p.mesh.fah_phases.first().copied().unwrap_or(0.0),
    );
    let f = nalgebra::DVector::from_vec(vec![
        Complex::new(0.0, 0.0),
        Complex::new(0.0, 0.0),
        Complex::from_polar(a * w * w, ph),
    ]);
    let z = DMatrix::from_fn(3, 3, |i, j| {
        Complex::new(k[(i, j)] - w * w * m[(i, j)], w * c[(i, j)])
    });
    let x = z.lu().solve(&f).unwrap();
    (mean, x.iter().copied().collect())
}

/// The complex amplitudes read off a section state at t = 0: `q - mean - i q' / W`.
fn amplitudes(x: &[f64], mean: &DVector<f64>, w: f64) -> Vec<Complex<f64>> {
    (0..3)
        .map(|i| Complex::new(x[i] - mean[i], -x[3 + i] / w))
        .collect()
}

#[test]
fn lti_steady_state_equals_complex_amplitude() {
    let mut worst: f64 = 0.0;
    for w in [0.27, 0.541, 0.9, 1.3066, 1.8] {
        for ph in [0.0, 0.7] {
            let mut p = case_params("paper/fig10.json", &[("eps", 0.0), ("omega", w)]);
            p.mesh.fah_phases = vec![ph];
            let sys = GearSystem::new(&p.clone().into()).unwrap();
            let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
            // the engine's fixed point of the one-period map: z(T) = Phi z(0) with
            // z = [x; aux], x = (I - Phi_xx)^-1 Phi_xa aux(0)
            let st0 = engine.state(&[0.0; 6], 0).unwrap();
            let mut st = st0.clone();
            let adv = engine
                .advance(
                    &mut st,
                    1,
                    Record {
                        segments: false,
                        monodromy: true,
                    },
                )
                .unwrap();
            let phi = adv.monodromy.unwrap();
            let dim = phi.nrows();
            let a = DMatrix::<f64>::identity(6, 6) - phi.view((0, 0), (6, 6));
            let rhs = phi.view((0, 6), (6, dim - 6)) * st0.z.rows(6, dim - 6);
            let xs = a.lu().solve(&rhs).unwrap();
            // it is periodic under the engine
            let mut check = engine.state(xs.as_slice(), 0).unwrap();
            engine.advance(&mut check, 1, Record::default()).unwrap();
            let drift = (check.z.rows(0, 6) - &xs).amax();
            let (mean, x) = closed_form(&p);
            let got = amplitudes(xs.as_slice(), &mean, w);
            let mut err: f64 = 0.0;
            for i in 0..3 {
                err = err.max((got[i] - x[i]).norm());
                // amplitude and phase
                let da = (got[i].norm() - x[i].norm()).abs();
                let dp = (got[i].arg() - x[i].arg()).abs();
                assert!(
                    da < 1e-10,
                    "W = {w}: |X_{i}| {} vs {}",
                    got[i].norm(),
                    x[i].norm()
                );
                assert!(dp * x[i].norm() < 1e-10, "W = {w}: arg X_{i} off by {dp:e}");
            }
            println!(
                "W = {w}, phase {ph}: |X| = {:.6}, {:.6}, {:.6}; max |X_engine - X| = {err:.2e}, one-period drift {drift:.1e}",
                x[0].norm(),
                x[1].norm(),
                x[2].norm()
            );
            assert!(err < 1e-10, "W = {w}: {err:e}");
            assert!(drift < 1e-10, "W = {w}: drift {drift:e}");
            worst = worst.max(err);
        }
    }
    println!("worst {worst:.2e}");
}

#[test]
fn lti_march_to_steady_equals_complex_amplitude() {
    // the same from a march (transient decay) at the second coupled resonance
    let w = 1.3;
    let p = case_params("paper/fig10.json", &[("eps", 0.0), ("omega", w)]);
    let sys = GearSystem::new(&p.clone().into()).unwrap();
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let st = engine.state(&sys.static_state(), 0).unwrap();
    let opts = SteadyOptions {
        tol: 1e-13,
        max_periods: 20_000,
        ..SteadyOptions::default()
    };
    let end = march_to_steady(&mut engine, st, &opts).unwrap();
    let (mean, x) = closed_form(&p);
    let got = amplitudes(&end.state.z.as_slice()[..6], &mean, w);
    let err = (0..3).map(|i| (got[i] - x[i]).norm()).fold(0.0, f64::max);
    println!(
        "march: {} periods, max |X_engine - X| = {err:.2e}",
        end.periods
    );
    assert!(err < 1e-10, "{err:e}");
}
