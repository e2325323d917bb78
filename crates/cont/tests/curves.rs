//! Two-parameter curves (issue 7): each curve checked against an independent
//! one-parameter computation or a closed form.

mod common;

use geardyn_cont::curves::{trace_curves, CurveKind, CurveOptions, CurveSet};
use geardyn_cont::gear::core_branch;
use geardyn_cont::{BranchOptions, SpecialKind};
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
        &with(params, "eps", eps),
        "omega",
        a,
        b,
        &BranchOptions::default(),
    )
    .unwrap();
    common::kinds(&br, kind)
}

/// x of every crossing of `level` by curves of `kind`.
fn crossings(set: &CurveSet, kind: CurveKind, level: f64) -> Vec<f64> {
    set.curves
        .iter()
        .filter(|c| c.kind == kind)
        .flat_map(|c| c.crossings.iter().filter(|l| l.y == level).map(|l| l.x))
        .collect()
}

#[test]
fn fig04_fold_curve_passes_through_the_one_parameter_folds() {
    let params = common::fig04(0.2);
    let levels = [0.0, 0.1, 0.2, 0.3];
    // seeds away from the checked levels: the crossings there come from the curve
    let set = trace_curves(
        &params,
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
