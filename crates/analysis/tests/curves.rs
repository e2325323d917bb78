//! Two-parameter curves (issue 7): each curve checked against an independent
//! one-parameter computation or a closed form.

mod common;

use geardyn_analysis::{
    core_branch, test_function, trace_curves, BranchOptions, CurveOptions, CurveSet,
};
use geardyn_cont::curves::{Codim2Kind, CurveKind};
use geardyn_cont::SpecialKind;
use geardyn_model::Params;

fn opts(kinds: &[CurveKind], seeds: &[f64], levels: &[f64]) -> CurveOptions {
    CurveOptions {
        kinds: kinds.to_vec(),
        seed_values: seeds.to_vec(),
        levels: levels.to_vec(),
        sides: false,
        ..CurveOptions::default()
    }
}

fn with(params: &Params, name: &str, v: f64) -> Params {
    let mut p = params.clone();
    p.set(name, v).unwrap();
    p
}

/// One-parameter special points of `kind` in W over [a, b] at `eps`.
fn one_param(params: &Params, eps: f64, a: f64, b: f64, kind: SpecialKind) -> Vec<f64> {
    let br = core_branch(
        &with(params, "eps", eps).clone().into(),
        "omega",
        a,
        b,
        &BranchOptions::default(),
    )
    .unwrap();
    common::kinds(&br, kind)
}

/// x of every crossing of `level` by curves of `kind` of the period-1 orbits.
fn crossings(set: &CurveSet, kind: CurveKind, level: f64) -> Vec<f64> {
    set.curves
        .iter()
        .filter(|c| c.kind == kind && c.period == 1)
        .flat_map(|c| c.crossings.iter().filter(|l| l.y == level).map(|l| l.x))
        .collect()
}

#[test]
fn fig04_fold_curve_passes_through_the_one_parameter_folds() {
    let params = common::fig04(0.2);
    let levels = [0.0, 0.1, 0.2, 0.3];
    // seeds away from the checked levels: the crossings there come from the curve
    let set = trace_curves(
        &params.clone().into(),
        ("omega", 0.2, 2.0),
        ("eps", 0.0, 0.5),
        &opts(&[CurveKind::Fold], &[0.05, 0.35], &levels),
    )
    .unwrap();
    eprintln!("status {:?} stats {:?}", set.status, set.stats);
    for c in &set.curves {
        eprintln!(
            "{:?} {} points ends {:?} seed {:?}",
            c.kind,
            c.points.len(),
            c.ends,
            c.seed
        );
    }
    for p in &set.codim2 {
        eprintln!(
            "codim2 {:?} ({}, {}) test {:e}",
            p.kind, p.x, p.y, p.test_value
        );
    }
    for &e in &levels {
        let folds = one_param(&params, e, 0.2, 2.0, SpecialKind::Fold);
        let mut xs = crossings(&set, CurveKind::Fold, e);
        xs.sort_by(f64::total_cmp);
        xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        eprintln!("eps {e}: one-parameter {folds:?}, curve {xs:?}");
        assert_eq!(xs.len(), folds.len(), "eps = {e}: {xs:?} vs {folds:?}");
        for w in &folds {
            let d = xs
                .iter()
                .map(|x| (x - w).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 1e-9, "eps = {e}: fold {w} missed by {d:e}");
        }
    }
}

fn fig06() -> Params {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig06.json");
    geardyn_model::Case::load(path)
        .unwrap()
        .params
        .into_paper()
        .unwrap()
}

fn dump(set: &CurveSet) {
    eprintln!("status {:?} stats {:?}", set.status, set.stats);
    for c in &set.curves {
        eprintln!(
            "{:?} margin {:?} {} points ends {:?} seed {:?} first {:?} last {:?}",
            c.kind,
            c.margin,
            c.points.len(),
            c.ends,
            c.seed,
            c.points.first(),
            c.points.last()
        );
    }
    for p in &set.codim2 {
        eprintln!(
            "codim2 {:?} {:?} ({}, {}) test {:e} bracket {:e}",
            p.kind, p.index, p.x, p.y, p.test_value, p.bracket
        );
    }
}

/// The cusp of Fig. 6's jump pair in (W, eps): located on the fold curve, and checked
/// directly: just above it the W branch has two folds near it, just below none.
#[test]
fn fig06_cusp_located_and_checked_by_one_parameter_branches() {
    let params = fig06();
    let set = trace_curves(
        &params.clone().into(),
        ("omega", 0.8, 1.1),
        ("eps", 0.0, 0.1),
        &opts(&[CurveKind::Fold], &[0.05, 0.1], &[]),
    )
    .unwrap();
    dump(&set);
    assert!(set.status.is_empty(), "{:?}", set.status);
    let cusps: Vec<_> = set
        .codim2
        .iter()
        .filter(|p| p.kind == Codim2Kind::Cusp)
        .collect();
    assert_eq!(cusps.len(), 1, "{:?}", set.codim2);
    let (wc, ec) = (cusps[0].x, cusps[0].y);
    assert!(cusps[0].bracket < 1e-9, "bracket {}", cusps[0].bracket);
    for d in [2e-3, 1e-2] {
        let above = one_param(&params, ec + d, 0.8, 1.1, SpecialKind::Fold);
        let below = one_param(&params, ec - d, 0.8, 1.1, SpecialKind::Fold);
        eprintln!("cusp ({wc}, {ec}): eps + {d}: {above:?}, eps - {d}: {below:?}");
        assert_eq!(above.len(), 2, "eps = {}: {above:?}", ec + d);
        assert!(below.is_empty(), "eps = {}: {below:?}", ec - d);
        for w in above {
            assert!((w - wc).abs() < 0.05, "fold {w} far from the cusp {wc}");
        }
    }
}

/// At eps = 0 the grazing curve ends where the closed-form LTI amplitude of the contact
/// branch, `A = fah W^2 / |1 - W^2 + 2 i zeta W|`, equals fm (min p reaches the
/// backlash): `(fah^2 - fm^2) s^2 + fm^2 (2 - 4 zeta^2) s - fm^2 = 0`, `s = W^2`.
#[test]
fn grazing_curve_at_eps0_is_the_closed_form_separation_onset() {
    let params = common::fig04(0.0);
    let m = &params.mesh;
    let (fm, fah, z) = (m.fm, m.fah[0], m.zeta);
    let (qa, qb, qc) = (fah * fah - fm * fm, fm * fm * (2.0 - 4.0 * z * z), -fm * fm);
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let roots = [(-qb + disc) / (2.0 * qa), (-qb - disc) / (2.0 * qa)].map(f64::sqrt);
    for w in roots {
        // check the root against the amplitude formula itself
        let a = fah * w * w / ((1.0 - w * w).hypot(2.0 * z * w));
        assert!((a - fm).abs() < 1e-14);
    }
    // seeded at eps = 0.1 only: the eps = 0 end comes from the curve
    let set = trace_curves(
        &params.clone().into(),
        ("omega", 0.2, 2.0),
        ("eps", 0.0, 0.5),
        &opts(&[CurveKind::Grazing], &[0.1], &[0.0]),
    )
    .unwrap();
    dump(&set);
    let xs: Vec<f64> = set
        .curves
        .iter()
        .filter(|c| c.margin == Some(0))
        .flat_map(|c| c.crossings.iter().filter(|l| l.y == 0.0).map(|l| l.x))
        .collect();
    for w in roots {
        let d = xs
            .iter()
            .map(|x| (x - w).abs())
            .fold(f64::INFINITY, f64::min);
        eprintln!("closed form {w}: curve misses by {d:e}");
        assert!(d <= 1e-9, "closed-form onset {w}: {xs:?}");
    }
}

/// The PD curve of Fig. 4 passes through the one-parameter period doubling at
/// eps = 0.4 (W = 2.16541129).
#[test]
fn pd_curve_passes_through_the_one_parameter_period_doubling() {
    let params = common::fig04(0.4);
    let set = trace_curves(
        &params.clone().into(),
        ("omega", 1.9, 2.4),
        ("eps", 0.3, 0.5),
        &opts(&[CurveKind::PeriodDoubling], &[0.45], &[0.4]),
    )
    .unwrap();
    dump(&set);
    let pd = one_param(&params, 0.4, 1.95, 2.4, SpecialKind::PeriodDoubling);
    assert_eq!(pd.len(), 1, "{pd:?}");
    assert!((pd[0] - 2.16541129).abs() < 1e-8, "{pd:?}");
    let xs = crossings(&set, CurveKind::PeriodDoubling, 0.4);
    assert_eq!(xs.len(), 1, "{xs:?}");
    assert!((xs[0] - pd[0]).abs() <= 1e-9, "{} vs {}", xs[0], pd[0]);
}

/// The gradient of the bordered fold function (second derivatives by central
/// differences of the exact monodromy) against (1) a central difference of g itself with
/// the borders held, (2) the same formula with twice the step, and (3) the closed form
/// on an LTI orbit: without crossings M does not depend on x, so dg/dx = 0.
#[test]
fn second_derivatives_of_the_fold_function_verified() {
    let params = common::fig04(0.2);
    let br = core_branch(
        &params.clone().into(),
        "omega",
        0.2,
        2.0,
        &BranchOptions::default(),
    )
    .unwrap();
    let sp = br
        .specials
        .iter()
        .find(|s| s.kind == SpecialKind::Fold)
        .unwrap();
    let mut u: Vec<f64> = sp.point.x.iter().copied().collect();
    u.extend([sp.point.param, 0.2]);
    let o = CurveOptions::default();
    let names = ("omega", "eps");
    let tf = test_function(
        &params.clone().into(),
        names,
        &u,
        CurveKind::Fold,
        None,
        None,
        &o,
    )
    .unwrap();
    eprintln!(
        "fold g = {:e}, grad {:?}, residual {:e}",
        tf.value, tf.gradient, tf.residual
    );
    assert!(
        tf.value.abs() < 1e-8,
        "g vanishes at the fold: {}",
        tf.value
    );
    let gmax = tf.gradient.iter().fold(0.0f64, |a, g| a.max(g.abs()));
    let xpart = tf.gradient[0].abs().max(tf.gradient[1].abs());
    assert!(xpart > 1e-3 * gmax, "the fold orbit separates: dM/dx != 0");
    let o2 = CurveOptions {
        fd_step: 2e-5,
        ..o.clone()
    };
    let tf2 = test_function(
        &params.clone().into(),
        names,
        &u,
        CurveKind::Fold,
        None,
        tf.borders.as_ref(),
        &o2,
    )
    .unwrap();
    // central difference of g with the borders held, at d and 2 d, Richardson-extrapolated
    let g_at = |up: &[f64]| {
        test_function(
            &params.clone().into(),
            names,
            up,
            CurveKind::Fold,
            None,
            tf.borders.as_ref(),
            &o,
        )
        .unwrap()
        .value
    };
    for j in 0..u.len() {
        let diff = |d: f64| {
            let (mut up, mut um) = (u.clone(), u.clone());
            up[j] += d;
            um[j] -= d;
            (g_at(&up) - g_at(&um)) / (2.0 * d)
        };
        let d = 1e-5 * (1.0 + u[j].abs());
        let fd = (4.0 * diff(d) - diff(2.0 * d)) / 3.0;
        let (e1, e2) = (
            (fd - tf.gradient[j]).abs(),
            (tf2.gradient[j] - tf.gradient[j]).abs(),
        );
        eprintln!(
            "j = {j}: formula {} fd-of-g {fd} (diff {e1:e}), step 2h diff {e2:e}",
            tf.gradient[j]
        );
        // the formula's O(h^2) error is e2 / 3 (about 1e-8 relative here)
        assert!(e1 <= 1e-7 * gmax, "j = {j}: {e1:e}");
        assert!(e2 <= 2e-7 * gmax, "j = {j}: {e2:e}");
    }
    // LTI contact orbit (eps = 0, W = 0.3: no separation): M is independent of x
    let lti = common::fig04(0.0);
    let b0 = core_branch(
        &lti.clone().into(),
        "omega",
        0.3,
        0.35,
        &BranchOptions::default(),
    )
    .unwrap();
    let p0 = &b0.points[0];
    assert_eq!(p0.crossings, 0);
    let mut u0: Vec<f64> = p0.x.iter().copied().collect();
    u0.extend([p0.param, 0.0]);
    let t0 = test_function(
        &lti.clone().into(),
        names,
        &u0,
        CurveKind::Fold,
        None,
        None,
        &o,
    )
    .unwrap();
    eprintln!("LTI grad {:?}", t0.gradient);
    assert!(t0.gradient[0].abs() < 1e-9 && t0.gradient[1].abs() < 1e-9);
    assert!(t0.gradient[2].abs() > 1e-3, "g depends on W");
}

/// The regimes on the two sides of a fold curve differ by two period-1 orbits (a
/// stable one and a saddle).
#[test]
fn fold_curve_sides_differ_by_a_pair_of_orbits() {
    let params = common::fig04(0.2);
    let o = CurveOptions {
        sides: true,
        ..opts(&[CurveKind::Fold], &[0.2], &[])
    };
    let set = trace_curves(
        &params.clone().into(),
        ("omega", 0.2, 2.0),
        ("eps", 0.0, 0.5),
        &o,
    )
    .unwrap();
    dump(&set);
    assert!(!set.curves.is_empty());
    for c in &set.curves {
        eprintln!("sides {:?}", c.sides);
        assert_eq!(c.side_regimes.len(), 2);
        let count = |r: &geardyn_analysis::Regime| (r.stable.len(), r.unstable.len());
        let (a, b) = (count(&c.side_regimes[0]), count(&c.side_regimes[1]));
        let (few, many) = if a.0 + a.1 < b.0 + b.1 {
            (a, b)
        } else {
            (b, a)
        };
        assert_eq!(few.0 + few.1 + 2, many.0 + many.1, "{:?}", c.sides);
        assert_eq!(few.0 + 1, many.0, "{:?}", c.sides);
    }
}
