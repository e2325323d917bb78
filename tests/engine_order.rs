//! Convergence order of the Magnus cell propagators, and exactness for constant
//! stiffness.

use crate::common::case_params;
use crate::reference::{Eq5, Oscillator};
use geardyn_flow::{Engine, FlowOptions, MagnusOrder, PwlSystem, Record, DRIVE};
use geardyn_model::GearSystem;
use nalgebra::DMatrix;

/// The one-period augmented propagator of `region` from `cells` fixed cells.
fn period_map(sys: &GearSystem, region: usize, order: MagnusOrder, cells: usize) -> DMatrix<f64> {
    let mut e = Engine::new(
        sys,
        FlowOptions {
            order,
            cells: Some(cells),
            ..FlowOptions::default()
        },
    )
    .unwrap();
    let m = sys.dim();
    e.cell_propagators(region)
        .unwrap()
        .iter()
        .fold(DMatrix::identity(m, m), |acc, p| p * acc)
}

/// Errors against a much finer order-6 run at `cells, 2 cells, 4 cells, ...`, and the
/// ratios of successive errors.
fn errors(
    sys: &GearSystem,
    region: usize,
    order: MagnusOrder,
    cells: &[usize],
) -> (Vec<f64>, Vec<f64>) {
    let reference = period_map(sys, region, MagnusOrder::Six, 8192);
    let errs: Vec<f64> = cells
        .iter()
        .map(|&n| (period_map(sys, region, order, n) - &reference).amax())
        .collect();
    let ratios = errs.windows(2).map(|w| w[0] / w[1]).collect();
    (errs, ratios)
}

fn check_order(sys: &GearSystem, region: usize, label: &str) {
    for (order, cells, expect, lo, hi) in [
        (MagnusOrder::Four, [16, 32, 64, 128], 16.0, 14.0, 18.0),
        (MagnusOrder::Six, [8, 16, 32, 64], 64.0, 52.0, 76.0),
    ] {
        let (errs, ratios) = errors(sys, region, order, &cells);
        eprintln!(
            "{label} order {}: cells {cells:?} errors {errs:?} ratios {ratios:.2?}",
            order.as_u32()
        );
        // the finest error must stay well above the rounding level of the reference
        assert!(
            errs[errs.len() - 1] > 1e-11,
            "{label}: errors too small to measure an order: {errs:?}"
        );
        // the last two ratios are in the asymptotic range
        for r in &ratios[1..] {
            assert!(
                (lo..=hi).contains(r),
                "{label} order {}: error ratio {r} per halving, expected ~{expect} ({ratios:?})",
                order.as_u32()
            );
        }
    }
}

/// eps = 0.2 without backlash (one region, time-varying, no crossings): order 4 and 6.
#[test]
fn magnus_order_linear_time_varying() {
    let p = case_params(
        "paper/fig04.json",
        &[("eps", 0.2), ("b", 0.0), ("omega", 0.9)],
    );
    let sys = GearSystem::new(&p.clone().into()).unwrap();
    assert_eq!(sys.n_regions(), 1);
    check_order(&sys, 0, "b = 0, W = 0.9");
}

/// eps = 0.4 with backlash: the one-period propagator of the drive-contact region.
#[test]
fn magnus_order_contact_region() {
    let p = case_params("paper/fig04.json", &[("eps", 0.4), ("omega", 1.6)]);
    let sys = GearSystem::new(&p.clone().into()).unwrap();
    let drive = geardyn_flow::with_state(0, 0, DRIVE);
    check_order(&sys, drive, "drive region, eps = 0.4, W = 1.6");
}

/// eps = 0: the period map from very few cells equals the closed-form solution of the
/// damped forced oscillator to rounding (no backlash, and each constant region of the
/// backlash model).
#[test]
fn constant_stiffness_is_exact() {
    let mut worst = 0.0f64;
    for &w in &[0.4, 0.9, 1.7] {
        for &b in &[0.0, 1.0] {
            let p = case_params("paper/fig04.json", &[("eps", 0.0), ("b", b), ("omega", w)]);
            let sys = GearSystem::new(&p.clone().into()).unwrap();
            let e5 = Eq5::of(&p);
            for &cells in &[1, 2, 3] {
                let regions: &[(usize, i8)] = if b == 0.0 {
                    &[(0, 1)]
                } else {
                    &[(0, -1), (1, 0), (2, 1)]
                };
                for &(region, side) in regions {
                    let map = period_map(&sys, region, MagnusOrder::Six, cells);
                    let osc = Oscillator::region(&e5, side);
                    for x0 in [(0.3, -0.2), (1.5, 0.7), (-2.0, 0.0)] {
                        let (pt, vt) = osc.state(0.0, x0, e5.period());
                        let mut z = nalgebra::DVector::zeros(sys.dim());
                        z[0] = x0.0;
                        z[1] = x0.1;
                        sys.set_aux(0.0, &mut z);
                        let zt = &map * z;
                        let err = ((zt[0] - pt).abs() / (1.0 + pt.abs()))
                            .max((zt[1] - vt).abs() / (1.0 + vt.abs()));
                        worst = worst.max(err);
                        assert!(
                            err < 1e-13,
                            "W {w}, b {b}, cells {cells}, region {region}: ({}, {}) vs ({pt}, {vt})",
                            zt[0],
                            zt[1]
                        );
                    }
                }
            }
        }
    }
    eprintln!("constant stiffness: largest relative error of the period map {worst:.2e}");
}

/// eps = 0, no backlash: the engine's own cell choice and `advance` over several periods
/// reproduce the closed form to rounding.
#[test]
fn constant_stiffness_advance_is_exact() {
    let p = case_params(
        "paper/fig04.json",
        &[("eps", 0.0), ("b", 0.0), ("omega", 1.3)],
    );
    let sys = GearSystem::new(&p.clone().into()).unwrap();
    let e5 = Eq5::of(&p);
    let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
    let x0 = (0.4, 0.9);
    let mut st = eng.state(&[x0.0, x0.1], 0).unwrap();
    let osc = Oscillator::region(&e5, 1);
    let mut worst = 0.0f64;
    for n in 1..=10 {
        eng.advance(&mut st, 1, Record::default()).unwrap();
        let (pt, vt) = osc.state(0.0, x0, n as f64 * e5.period());
        let err = (st.z[0] - pt).abs().max((st.z[1] - vt).abs());
        worst = worst.max(err);
    }
    eprintln!(
        "constant stiffness advance ({} cells): max error over 10 periods {worst:.2e}",
        eng.n_cells()
    );
    assert!(worst < 1e-13, "max error {worst}");
}

/// The cell count chosen from `tol` meets it: the one-period propagator of the
/// time-varying contact region is within `tol` (relative to max(1, |Phi|)) of a much
/// finer run, for both orders.
#[test]
fn cell_count_from_tolerance_meets_it() {
    let mut report = Vec::new();
    for (eps, w) in [(0.2, 0.5), (0.2, 1.2), (0.4, 2.0)] {
        let p = case_params("paper/fig04.json", &[("eps", eps), ("omega", w)]);
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let drive = geardyn_flow::with_state(0, 0, DRIVE);
        let reference = period_map(&sys, drive, MagnusOrder::Six, 8192);
        let scale = reference.amax().max(1.0);
        for order in [MagnusOrder::Four, MagnusOrder::Six] {
            for tol in [1e-6, 1e-8, 1e-10, 1e-12] {
                let opts = FlowOptions {
                    order,
                    tol,
                    ..FlowOptions::default()
                };
                let n = Engine::new(&sys, opts).unwrap().n_cells();
                let err = (period_map(&sys, drive, order, n) - &reference).amax() / scale;
                report.push(format!(
                    "eps {eps} W {w} order {} tol {tol:e}: {n} cells, error {err:.1e}",
                    order.as_u32()
                ));
                assert!(
                    err <= tol,
                    "eps {eps}, W {w}, order {}, tol {tol:e}: {n} cells give {err:e}",
                    order.as_u32()
                );
            }
        }
    }
    eprintln!("{}", report.join("\n"));
}

/// Eq. 4 (eps = 0.2) at low, middle and high W: the chosen cell count meets `tol`
/// against an 8192-cell reference, and half of it does not (no more than twice the
/// cells needed) unless the count is the oscillation floor.
#[test]
fn chosen_cell_count_meets_tol_across_w() {
    let mut report = Vec::new();
    for w in [0.2, 0.7, 2.0] {
        let p = case_params("paper/fig04.json", &[("eps", 0.2), ("omega", w)]);
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let drive = geardyn_flow::with_state(0, 0, DRIVE);
        let reference = period_map(&sys, drive, MagnusOrder::Six, 8192);
        let scale = reference.amax().max(1.0);
        // the oscillation floor: the count for a tolerance that any count meets
        let loose = FlowOptions {
            tol: 1.0,
            ..FlowOptions::default()
        };
        let floor = Engine::new(&sys, loose).unwrap().n_cells();
        for tol in [1e-8, 1e-10, 1e-12] {
            let opts = FlowOptions {
                tol,
                ..FlowOptions::default()
            };
            let n = Engine::new(&sys, opts).unwrap().n_cells();
            let err = (period_map(&sys, drive, MagnusOrder::Six, n) - &reference).amax() / scale;
            // half the cells must miss `tol`: the count is within a factor 2 of the need
            let half =
                (period_map(&sys, drive, MagnusOrder::Six, n / 2) - &reference).amax() / scale;
            report.push(format!(
                "W {w} tol {tol:e}: {n} cells, error {err:.1e} ({} cells: {half:.1e})",
                n / 2
            ));
            assert!(err <= tol, "W {w}, tol {tol:e}: {n} cells give {err:e}");
            if n > floor {
                assert!(
                    half > tol,
                    "W {w}, tol {tol:e}: {} cells already give {half:e}",
                    n / 2
                );
            }
        }
    }
    eprintln!("{}", report.join("\n"));
}

/// `Engine::new_near` (the cell count searched from a neighbour's count, as continuation
/// does): from a hint below, at, and twice the cold count, the count it returns meets
/// `tol` against an 8192-cell reference; an over-resolving hint is lowered; and with the
/// held cells of the same count nothing is computed again and the cells are the same bits.
#[test]
fn hinted_cell_count_meets_tol_and_reuses_held_cells() {
    let tol = 1e-12;
    let opts = FlowOptions {
        tol,
        ..FlowOptions::default()
    };
    let mut kept = 0;
    for w in [0.2, 0.7, 2.0] {
        let p = case_params("paper/fig04.json", &[("eps", 0.2), ("omega", w)]);
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let drive = geardyn_flow::with_state(0, 0, DRIVE);
        let reference = period_map(&sys, drive, MagnusOrder::Six, 8192);
        let scale = reference.amax().max(1.0);
        let cold = Engine::new(&sys, opts.clone()).unwrap().n_cells();
        for hint in [cold / 2, cold, 2 * cold] {
            let n = Engine::new_near(&sys, opts.clone(), hint, None)
                .unwrap()
                .n_cells();
            let err = (period_map(&sys, drive, MagnusOrder::Six, n) - &reference).amax() / scale;
            assert!(err <= tol, "W {w}, hint {hint}: {n} cells give {err:e}");
            if hint == 2 * cold {
                assert!(n < hint, "W {w}: an over-resolving hint {hint} kept");
            }
        }
        // held cells of the cold count: none recomputed when the count is kept
        let mut first = Engine::new(&sys, opts.clone()).unwrap();
        let cells: Vec<DMatrix<f64>> = first.cell_propagators(drive).unwrap().to_vec();
        let held = first.take_propagators();
        let mut near = Engine::new_near(&sys, opts.clone(), cold, Some(held)).unwrap();
        if near.n_cells() == cold {
            // (a lower count tried and rejected on the way fills fewer than `cold` cells)
            let computed = near.stats().propagators;
            assert!(computed < cold as u64, "W {w}: {computed} cells recomputed");
            assert_eq!(near.cell_propagators(drive).unwrap().to_vec(), cells);
            kept += 1;
        }
    }
    assert!(kept > 0, "the cold count was lowered at every W");
}
