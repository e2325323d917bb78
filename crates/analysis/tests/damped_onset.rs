//! With damping the principal tongue of the gear pair p'' + 2 zeta p' + (1 - eps cos W t) p = 0
//! lifts off the eps axis. First-order multiple scales: the principal (W ~ 2) instability
//! has growth rate eps / 4 against the decay zeta, so the onset is eps_min ~ 4 zeta.
//!
//! Order of that estimate. With p = e^(-zeta t) u the damping leaves exactly:
//! u'' + (w0^2 - eps cos W t) u = 0, w0^2 = 1 - zeta^2, and instability means the growth
//! rate of u exceeds zeta. For this Mathieu equation the largest growth rate over W is
//! w0 s(eps / w0^2) with s(e) = e / 4 + O(e^3): no O(e^2) term, because e -> -e is a
//! half-period time shift and leaves the rate unchanged. Hence
//! eps_min = 4 zeta w0 (1 + O(zeta^2)) = 4 zeta + O(zeta^3): the first-order estimate has
//! an absolute error O(zeta^3) (relative O(zeta^2)). The test checks (i) the error is
//! below zeta^3 (an O(1) constant on the stated order), (ii) it shrinks by 2^3 = 8 per
//! halving of zeta (cubic convergence, ratio in [7, 9]), (iii) err / zeta^3 converges
//! (its successive changes shrink), and (iv) the traced map's principal-tongue boundary
//! never dips below eps_min and reaches down to it within the grid resolution.

use geardyn_analysis::floquet_map::{floquet_map, monodromy};
use geardyn_model::{Case, Params};
use geardyn_stability::{test_function, Axis, BoundaryTest, MapOptions};

fn pair(zeta: f64) -> Params {
    let mut case = Case::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/paper/fig03.json"
    ))
    .unwrap();
    case.params.set("zeta", zeta).unwrap();
    case.params.into_paper().unwrap()
}

/// Onset eps at frequency w: the zero of det(M + I) in eps (multiplier through -1),
/// by plain bisection (independent of the library's root finder).
fn onset(p: &Params, w: f64) -> f64 {
    let mut p = p.clone();
    p.mesh.omega = w;
    let mut g = |e: f64| {
        p.mesh.eps = e;
        test_function(
            &monodromy(&p.clone().into(), None, 1e-13).unwrap().matrix,
            BoundaryTest::MinusOne,
        )
    };
    let (mut a, mut b) = (0.0, 0.6);
    assert!(g(a) > 0.0 && g(b) < 0.0, "no onset bracket at W = {w}");
    while b - a > 1e-14 {
        let c = 0.5 * (a + b);
        if g(c) > 0.0 {
            a = c
        } else {
            b = c
        }
    }
    0.5 * (a + b)
}

/// min over W of the onset, golden section on [1.9, 2.05] to 1e-6 in W (eps_min is
/// quadratic in W there, so the eps error is ~1e-12).
fn eps_min(zeta: f64) -> (f64, f64) {
    let p = pair(zeta);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (1.9, 2.05);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (onset(&p, c), onset(&p, d));
    while b - a > 1e-6 {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = onset(&p, c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = onset(&p, d);
        }
    }
    if fc < fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

#[test]
fn principal_tongue_onset_is_4_zeta_to_third_order() {
    let zetas = [0.04, 0.02, 0.01, 0.005];
    let mut errs = Vec::new();
    for &zeta in &zetas {
        let (w, e) = eps_min(zeta);
        let err = e - 4.0 * zeta;
        println!(
            "zeta {zeta}: W* = {w:.8}, eps_min = {e:.12}, eps_min - 4 zeta = {err:.4e}, /zeta^3 = {:.6}",
            err / zeta.powi(3)
        );
        assert!((w - 2.0).abs() < 0.05, "minimum at W = {w}, not near 2");
        assert!(
            err.abs() <= zeta.powi(3),
            "zeta {zeta}: error {err:e} exceeds zeta^3"
        );
        errs.push(err);
    }
    for k in 1..errs.len() {
        let ratio = errs[k - 1] / errs[k];
        println!("error ratio under zeta halving: {ratio:.4}");
        assert!(
            (7.0..=9.0).contains(&ratio),
            "ratio {ratio}: not cubic convergence"
        );
    }
    let coef: Vec<f64> = errs
        .iter()
        .zip(&zetas)
        .map(|(e, z)| e / z.powi(3))
        .collect();
    for k in 2..coef.len() {
        let (d1, d2) = (coef[k - 1] - coef[k - 2], coef[k] - coef[k - 1]);
        assert!(
            d2.abs() < 0.5 * d1.abs(),
            "err / zeta^3 does not converge: {coef:?}"
        );
    }
}

#[test]
fn traced_principal_tongue_lifts_off_the_axis() {
    let zeta = 0.05;
    let (_, e_min) = eps_min(zeta);
    let y = Axis::new("eps", 0.0, 0.5, 101);
    let map = floquet_map(
        &pair(zeta).clone().into(),
        &Axis::new("omega", 1.5, 2.5, 101),
        &y,
        &MapOptions::default(),
    )
    .unwrap();
    let low = map
        .boundaries
        .iter()
        .filter(|b| b.tongue == "2w1/1")
        .flat_map(|b| b.points.iter())
        .map(|p| p[1])
        .fold(f64::INFINITY, f64::min);
    let dy = 0.5 / 100.0;
    println!("zeta {zeta}: eps_min {e_min:.10}, lowest traced vertex {low:.10}");
    assert!(
        low >= e_min - 1e-9,
        "traced boundary below the onset: {low} < {e_min}"
    );
    assert!(
        low <= e_min + dy,
        "traced boundary stays {} above the onset",
        low - e_min
    );
    // the eps = 0 row is stable everywhere: radius exp(-zeta W t)... < 1
    assert!(map.spectral_radius[0].iter().all(|&r| r < 1.0));
}
