//! Stability flags of continuation branches judged by the brute-force reference of
//! `brute_ref`: at each branch point the reference's own fixed point (Newton on its RK4
//! period map from the branch state) and the multipliers of its finite-difference
//! monodromy (error `~1e-8`, see `brute_force_rotor`). A point is stable when the
//! reference's spectral radius is below 1; points with `| |mu| - 1 | < 1e-6` (too close
//! to call) are skipped and counted.

use crate::brute_force_rotor::STEPS;
use crate::brute_ref::{eigenvalues, Model};
use crate::common::case_params;
use geardyn_analysis::{branch, BranchOptions, BranchPoint};
use geardyn_cont::SpecialKind;
use geardyn_model::Params;

/// Reference multipliers at a branch point (parameter `omega`).
fn reference_multipliers(
    params: &Params,
    pt: &BranchPoint,
    per: usize,
) -> Vec<nalgebra::Complex<f64>> {
    let mut p = params.clone();
    p.mesh.omega = pt.value;
    let (_, mono) = Model::of(&p).fixed_point(&pt.state, per, STEPS);
    eigenvalues(&mono)
}

/// Every branch point within `window` of a special point of `kind`: its flag equals the
/// reference's verdict. Returns how many points were checked with a reference radius in
/// `(1, 1.01]` (where a loosened `|mu| <= 1.01` rule would call them stable).
fn check_flags_near(
    params: &Params,
    (from, to): (f64, f64),
    kind: SpecialKind,
    window: f64,
    ds_max: f64,
) -> usize {
    let mut opts = BranchOptions::default();
    opts.cont.ds_max = ds_max;
    opts.cont.ds = opts.cont.ds.min(ds_max);
    let br = branch(&params.clone().into(), "omega", from, to, &opts).unwrap();
    let specials: Vec<f64> = br
        .special_points
        .iter()
        .filter(|s| s.kind == kind)
        .map(|s| s.data.value)
        .collect();
    assert!(!specials.is_empty(), "no {kind:?} in [{from}, {to}]");
    let (mut near_one, mut stable, mut unstable) = (0, 0, 0);
    for pt in &br.points {
        if !specials.iter().any(|w| (pt.value - w).abs() <= window) {
            continue;
        }
        let r = reference_multipliers(params, pt, br.period)[0].norm();
        if (r - 1.0).abs() < 1e-6 {
            continue;
        }
        assert_eq!(
            pt.stable,
            r < 1.0,
            "W {}: flag {} but the reference's spectral radius is {r}",
            pt.value,
            pt.stable
        );
        if r > 1.0 && r <= 1.01 {
            near_one += 1;
        }
        if r < 1.0 {
            stable += 1;
        } else {
            unstable += 1;
        }
    }
    eprintln!("{kind:?} at {specials:?}: {stable} stable, {unstable} unstable points checked, {near_one} with radius in (1, 1.01]");
    assert!(
        stable > 0 && unstable > 0,
        "both sides of the {kind:?} checked"
    );
    near_one
}

/// Fig. 4, eps = 0.2: the points on both sides of the two folds of the resonance.
#[test]
fn fold_stability_against_brute_force() {
    let p = case_params("paper/fig04.json", &[("eps", 0.2)]);
    check_flags_near(&p, (0.55, 0.85), SpecialKind::Fold, 0.02, 0.02);
}

/// Fig. 4, eps = 0.4: the points on both sides of the period doubling near W = 2. The
/// step is held to `0.005` so that an unstable point lies within `1%` of `|mu| = 1` (a
/// stability rule loosened to `|mu| <= 1.01` must be seen).
#[test]
fn period_doubling_stability_against_brute_force() {
    let p = case_params("paper/fig04.json", &[("eps", 0.4)]);
    let near = check_flags_near(&p, (1.95, 2.4), SpecialKind::PeriodDoubling, 0.02, 0.005);
    assert!(near > 0, "no checked point has a radius in (1, 1.01]");
    // the located doubling: a real reference multiplier crosses -1 between its neighbours
    let br = branch(
        &p.clone().into(),
        "omega",
        1.95,
        2.4,
        &BranchOptions::default(),
    )
    .unwrap();
    let pd: Vec<_> = br
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
        .collect();
    assert_eq!(pd.len(), 1);
    let lowest = |pt: &BranchPoint| {
        reference_multipliers(&p, pt, 1)
            .iter()
            .filter(|m| m.im.abs() < 1e-9)
            .map(|m| m.re)
            .fold(f64::INFINITY, f64::min)
    };
    let (a, b) = (
        lowest(&br.points[pd[0].after_point]),
        lowest(&br.points[pd[0].after_point + 1]),
    );
    assert!(
        (a + 1.0) * (b + 1.0) < 0.0,
        "real multipliers {a}, {b} do not bracket -1"
    );
}

/// Fig. 11 (3-DOF, backlash), eps = 0.2: the Neimark–Sacker points continuation finds
/// near the first resonance are confirmed by the reference: on the points next to each,
/// the reference's dominant multipliers are a complex pair, inside the unit circle on the
/// stable side and outside on the other, and the branch's flags agree.
#[test]
fn neimark_sacker_of_rotor_against_brute_force() {
    let p = case_params("paper/fig11.json", &[("eps", 0.2)]);
    let br = branch(
        &p.clone().into(),
        "omega",
        0.50,
        0.58,
        &BranchOptions::default(),
    )
    .unwrap();
    let ns: Vec<_> = br
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::NeimarkSacker)
        .collect();
    eprintln!(
        "NS at {:?}",
        ns.iter().map(|s| s.data.value).collect::<Vec<_>>()
    );
    assert!(!ns.is_empty(), "no Neimark–Sacker point in [0.50, 0.58]");
    for s in ns {
        let (a, b) = (&br.points[s.after_point], &br.points[s.after_point + 1]);
        let (ma, mb) = (
            reference_multipliers(&p, a, br.period),
            reference_multipliers(&p, b, br.period),
        );
        eprintln!(
            "W {} -> {}: |mu| {} -> {}, {:?} {:?}",
            a.value,
            b.value,
            ma[0].norm(),
            mb[0].norm(),
            ma[0],
            mb[0]
        );
        for (pt, mu) in [(a, &ma), (b, &mb)] {
            assert!(
                mu[0].im.abs() > 1e-3,
                "W {}: dominant multiplier {} is real",
                pt.value,
                mu[0]
            );
            assert!(
                (mu[0].norm() - mu[1].norm()).abs() < 1e-9,
                "a conjugate pair"
            );
            assert_eq!(
                pt.stable,
                mu[0].norm() < 1.0,
                "W {}: flag vs reference",
                pt.value
            );
        }
        assert!(
            (ma[0].norm() - 1.0) * (mb[0].norm() - 1.0) < 0.0,
            "the pair crosses |mu| = 1"
        );
    }
}

/// Fig. 11's Neimark–Sacker curve in (W, eps), traced by the chart's tracer from its
/// seed at eps = 0.2: its crossing of eps = 0.2 is a Neimark–Sacker point of the
/// one-parameter branch there, and at points along it (away from the seed, at other
/// eps) the reference's own orbit has its dominant multipliers a complex pair on the
/// unit circle.
#[test]
fn neimark_sacker_curve_of_rotor_against_brute_force() {
    use geardyn_analysis::{trace_curves, CurveOptions};
    use geardyn_cont::curves::CurveKind;
    let p = case_params("paper/fig11.json", &[]);
    let opts = CurveOptions {
        kinds: vec![CurveKind::NeimarkSacker],
        seed_values: vec![0.2],
        max_period: 1,
        sides: false,
        ..CurveOptions::default()
    };
    let set = trace_curves(
        &p.clone().into(),
        ("omega", 0.5, 0.58),
        ("eps", 0.15, 0.25),
        &opts,
    )
    .unwrap();
    let curve = set
        .curves
        .iter()
        .find(|c| c.kind == CurveKind::NeimarkSacker)
        .unwrap_or_else(|| panic!("no Neimark–Sacker curve: {:?}", set.status));
    let at = |eps: f64| case_params("paper/fig11.json", &[("eps", eps)]);
    let br = branch(
        &at(0.2).into(),
        "omega",
        0.50,
        0.58,
        &BranchOptions::default(),
    )
    .unwrap();
    let ns: Vec<f64> = br
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::NeimarkSacker)
        .map(|s| s.data.value)
        .collect();
    let cross: Vec<f64> = curve
        .crossings
        .iter()
        .filter(|l| l.y == 0.2)
        .map(|l| l.x)
        .collect();
    assert!(!cross.is_empty(), "the curve does not cross its seed level");
    for x in &cross {
        assert!(
            ns.iter().any(|w| (w - x).abs() < 1e-8),
            "crossing W = {x}, the branch's Neimark–Sacker points {ns:?}"
        );
    }
    let span = curve.points.iter().map(|q| q[1]).fold(f64::NAN, f64::max)
        - curve.points.iter().map(|q| q[1]).fold(f64::NAN, f64::min);
    assert!(span > 0.05, "the curve spans eps by {span}");
    let mut checked = 0;
    for (xy, state) in curve.points.iter().zip(&curve.states).step_by(8) {
        let mut q = at(xy[1]);
        q.mesh.omega = xy[0];
        let (_, mono) = Model::of(&q).fixed_point(state, 1, STEPS);
        let mu = eigenvalues(&mono);
        assert!(
            mu[0].im.abs() > 1e-3 && (mu[0].norm() - 1.0).abs() < 1e-5,
            "({}, {}): dominant multiplier {} (|mu| = {})",
            xy[0],
            xy[1],
            mu[0],
            mu[0].norm()
        );
        checked += 1;
    }
    assert!(checked >= 4, "{checked} points checked");
}
