//! The 3-DOF geared rotor-bearing system (Fig. 10's parameters, b_h = b_b = 0): tongues
//! at 2 w_I, 2 w_II and the combination w_I + w_II, with w from the matrices.

use geardyn_analysis::floquet_map::floquet_map;
use geardyn_model::{Case, GearSystem, Params};
use geardyn_stability::{Axis, BoundaryTest, FloquetMap, MapOptions};

fn fig10() -> Params {
    Case::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/paper/fig10.json"
    ))
    .unwrap()
    .params
    .into_paper()
    .unwrap()
}

fn map(p: &Params) -> FloquetMap {
    floquet_map(
        &p.clone().into(),
        &Axis::new("omega", 0.8, 3.0, 89),
        &Axis::new("eps", 0.0, 0.9, 46),
        &MapOptions::default(),
    )
    .unwrap()
}

/// Lowest eps and the W there, over the boundaries labelled `tongue` with test `test`.
fn tip(m: &FloquetMap, tongue: &str, test: BoundaryTest) -> Option<[f64; 2]> {
    m.boundaries
        .iter()
        .filter(|b| b.tongue == tongue && b.test == test)
        .flat_map(|b| b.points.iter().copied())
        .min_by(|a, b| a[1].total_cmp(&b[1]))
}

#[test]
fn principal_and_combination_tongues_of_the_rotor_bearing_system() {
    let p = fig10();
    // natural frequencies from the matrices: sqrt(eig(M^-1 K)), ascending
    let sys = GearSystem::new(&p.clone().into()).unwrap();
    let (m_inv, k, _) = sys.lti_matrices();
    let mut w: Vec<f64> = (&m_inv * &k)
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re.sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    let m = map(&p);
    for (a, b) in w.iter().zip(&m.natural_frequencies) {
        assert!(
            (a - b).abs() < 1e-12,
            "{w:?} vs {:?}",
            m.natural_frequencies
        );
    }
    println!("natural frequencies {w:?} (the middle one, sqrt(kappa11), is the bearing mode y1 = y2 that the mesh does not excite)");
    assert!((w[1] - 0.5f64.sqrt()).abs() < 1e-12);
    assert_eq!(
        m.tests,
        vec![
            BoundaryTest::PlusOne,
            BoundaryTest::MinusOne,
            BoundaryTest::ComplexPair
        ]
    );
    let (w_i, w_ii) = (w[0], w[2]);
    for (label, test, center) in [
        ("2w1/1", BoundaryTest::MinusOne, 2.0 * w_i),
        ("2w3/1", BoundaryTest::MinusOne, 2.0 * w_ii),
        ("(w1+w3)/1", BoundaryTest::ComplexPair, w_i + w_ii),
    ] {
        let t = tip(&m, label, test).unwrap_or_else(|| panic!("no {label} tongue in the map"));
        println!(
            "{label}: resonance W = {center:.4}, tongue tip near W = {:.4}, eps = {:.3}",
            t[0], t[1]
        );
        // damped: the tongue starts above eps = 0, near its resonance
        assert!(t[1] > 0.0 && t[1] < 0.9);
        assert!(
            (t[0] - center).abs() < 0.1 * center,
            "{label} tip at W = {}",
            t[0]
        );
        // inside, just above the tip, the map is unstable
        let (xs, ys) = (&m.axes["omega"], &m.axes["eps"]);
        let i = xs.iter().position(|&x| x >= t[0]).unwrap();
        let j = ys.iter().position(|&y| y > t[1] + 0.05).unwrap();
        let r = m.spectral_radius[j][i].max(m.spectral_radius[j][i - 1]);
        assert!(r > 1.0, "{label}: radius {r} above the tip");
    }
    // no tongue involves the unexcited mode 2
    assert!(m.boundaries.iter().all(|b| !b.modes.contains(&2)));
}

#[test]
fn undamped_combination_tongue_starts_on_the_axis() {
    let mut p = fig10();
    p.mesh.zeta = 0.0;
    let b = p.bearings.as_mut().unwrap();
    (b.zeta11, b.zeta22, b.zeta13, b.zeta23) = (0.0, 0.0, 0.0, 0.0);
    let m = map(&p);
    assert!(m.undamped);
    assert!(m.tests.contains(&BoundaryTest::KreinCollision));
    let w = &m.natural_frequencies;
    let t = tip(&m, "(w1+w3)/1", BoundaryTest::KreinCollision).expect("combination tongue");
    println!(
        "undamped (w1+w3)/1: tip W = {:.4} eps = {:.4} (resonance {:.4})",
        t[0],
        t[1],
        w[0] + w[2]
    );
    // without damping the tongue reaches the first grid row above eps = 0
    assert!(t[1] <= 0.02 + 1e-12 && (t[0] - (w[0] + w[2])).abs() < 0.05);
    // stable region: the spectral radius is exactly 1 up to rounding (why radius - 1 cannot be a test function)
    let r0 = &m.spectral_radius[0];
    assert!(
        r0.iter().all(|r| (r - 1.0).abs() < 1e-9),
        "eps = 0 row {r0:?}"
    );
}
