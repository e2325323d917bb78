//! The linear time-invariant gear pair (b = 0, eps = 0) against its closed form:
//! `p'' + 2 zeta p' + p = F_m + F_ah W^2 cos W t` has the periodic orbit
//! `p = F_m + Re(A e^{i W t})`, `A = F_ah W^2 / (1 - W^2 + 2 i zeta W)`, and the
//! multipliers `exp(lambda T)`, `lambda = -zeta +- i sqrt(1 - zeta^2)`.

mod common;

use geardyn_analysis::{core_branch, BranchOptions};

#[test]
fn lti_branch_equals_closed_form() {
    let mut params = common::fig04(0.0);
    params.set("b", 0.0).unwrap();
    let (fm, fah, zeta) = (params.mesh.fm, params.mesh.fah[0], params.mesh.zeta);
    let br = core_branch(
        &params.clone().into(),
        "omega",
        0.3,
        2.0,
        &BranchOptions::default(),
    )
    .unwrap();
    assert_eq!(br.stop, geardyn_cont::Stop::Completed);
    assert!(br.points.len() > 10);
    assert!((br.points.last().unwrap().param - 2.0).abs() < 1e-14);
    let wd = (1.0 - zeta * zeta).sqrt();
    for pt in &br.points {
        let w = pt.param;
        let (re, im) = (1.0 - w * w, 2.0 * zeta * w);
        let d = re * re + im * im;
        let (ar, ai) = (fah * w * w * re / d, -fah * w * w * im / d);
        let (p0, v0) = (fm + ar, -w * ai);
        assert!(
            (pt.x[0] - p0).abs() < 1e-10,
            "p at W = {w}: {} vs {p0}",
            pt.x[0]
        );
        assert!(
            (pt.x[1] - v0).abs() < 1e-10,
            "p' at W = {w}: {} vs {v0}",
            pt.x[1]
        );
        let t = 2.0 * std::f64::consts::PI / w;
        let (modulus, arg) = ((-zeta * t).exp(), wd * t);
        let want = [modulus * arg.cos(), modulus * arg.sin().abs()];
        let mut mu = pt.multipliers.clone();
        mu.sort_by(|a, b| b[1].total_cmp(&a[1]));
        assert!(
            (mu[0][0] - want[0]).abs() < 1e-10,
            "W = {w}: {mu:?} vs {want:?}"
        );
        assert!(
            (mu[0][1] - want[1]).abs() < 1e-10,
            "W = {w}: {mu:?} vs {want:?}"
        );
        assert!((mu[1][0] - want[0]).abs() < 1e-10 && (mu[1][1] + want[1]).abs() < 1e-10);
        assert!(pt.stable);
        assert_eq!(pt.info.summary.contact, geardyn_model::Contact::NoImpact);
        assert!(
            (pt.info.summary.p_m - fm).abs() < 1e-10,
            "mean {}",
            pt.info.summary.p_m
        );
        let amp = fah * w * w / d.sqrt();
        assert!(
            (pt.info.summary.p_a - amp).abs() < 1e-10,
            "amplitude at W = {w}"
        );
    }
    assert!(br.specials.is_empty(), "{:?}", br.specials.len());
}

#[test]
fn grazing_of_the_backlash_case_at_eps_zero_is_closed_form() {
    // eps = 0, b = 1: the no-impact orbit is p = b + F_m + |A| cos(.), so it grazes p = b
    // where |A(W)| = F_m; a closed form to compare the located grazings with.
    let params = common::fig04(0.0);
    let (fm, fah, zeta) = (params.mesh.fm, params.mesh.fah[0], params.mesh.zeta);
    let amp = |w: f64| fah * w * w / ((1.0 - w * w).powi(2) + (2.0 * zeta * w).powi(2)).sqrt();
    let root = |mut a: f64, mut b: f64| {
        for _ in 0..200 {
            let c = 0.5 * (a + b);
            if (amp(c) - fm) * (amp(a) - fm) <= 0.0 {
                b = c;
            } else {
                a = c;
            }
        }
        0.5 * (a + b)
    };
    let (g1, g2) = (root(0.5, 0.99), root(1.01, 2.0));
    let br = core_branch(
        &params.clone().into(),
        "omega",
        0.6,
        1.6,
        &BranchOptions::default(),
    )
    .unwrap();
    let graz = common::kinds(&br, geardyn_cont::SpecialKind::Grazing);
    assert_eq!(graz.len(), 2, "{graz:?}");
    assert!((graz[0] - g1).abs() <= 1e-10, "{} vs {g1}", graz[0]);
    assert!((graz[1] - g2).abs() <= 1e-10, "{} vs {g2}", graz[1]);
}

#[test]
fn branch_ends_as_unbounded_beyond_max_norm() {
    // the LTI orbit's section state (closed form above) grows towards W = 1; with a bound
    // below its peak the branch must end at the first point beyond it
    let mut params = common::fig04(0.0);
    params.set("b", 0.0).unwrap();
    let (fm, fah, zeta) = (params.mesh.fm, params.mesh.fah[0], params.mesh.zeta);
    let norm_at = |w: f64| {
        let (re, im) = (1.0 - w * w, 2.0 * zeta * w);
        let d = re * re + im * im;
        let (ar, ai) = (fah * w * w * re / d, -fah * w * w * im / d);
        (fm + ar).abs().max((w * ai).abs())
    };
    let bound = 0.5 * (norm_at(0.3) + norm_at(1.0));
    let mut opts = BranchOptions::default();
    opts.cont.max_norm = Some(bound);
    let br = core_branch(&params.clone().into(), "omega", 0.3, 2.0, &opts).unwrap();
    let geardyn_cont::Stop::Unbounded { norm, last_param } = br.stop else {
        panic!("expected unbounded, got {:?}", br.stop);
    };
    let last = br.points.last().unwrap();
    assert_eq!(last_param, last.param);
    assert!(last.param < 1.0, "stops before the peak: {}", last.param);
    assert!(norm > bound && (norm - norm_at(last.param)).abs() < 1e-10);
    for pt in &br.points[..br.points.len() - 1] {
        assert!(pt.x.amax() <= bound, "W = {}", pt.param);
    }
    // and a bound that is NaN or not positive is an option error, not a silent no-op
    opts.cont.max_norm = Some(f64::NAN);
    assert!(opts.cont.validate().is_err());
}
