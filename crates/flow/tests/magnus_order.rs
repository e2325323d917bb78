//! Convergence order of the Magnus cell propagators on a damped Mathieu equation,
//! `x'' + 0.1 x' + (1 + 0.3 cos W t) x = 0` (no clearance): at fixed cell counts the
//! error against a much finer order-6 run falls by 2^4 (order 4) and 2^6 (order 6)
//! per halving of the cells.

mod common;

use common::linear::Linear;
use geardyn_flow::{Engine, FlowOptions, MagnusOrder, PwlSystem};
use nalgebra::DMatrix;
use std::f64::consts::PI;

const W: f64 = 1.7;

/// State `[x, v, 1]`.
fn mathieu() -> Linear {
    Linear {
        n_phys: 2,
        forcing: None,
        period: 2.0 * PI / W,
        clearances: Vec::new(),
        max_frequency: 1.3f64.sqrt().max(W),
        time_invariant: false,
        rows: Box::new(|_, t, a| {
            a[(0, 1)] = 1.0;
            a[(1, 0)] = -(1.0 + 0.3 * (W * t).cos());
            a[(1, 1)] = -0.1;
        }),
    }
}

/// The one-period propagator from `cells` fixed cells.
fn period_map(order: MagnusOrder, cells: usize) -> DMatrix<f64> {
    let opts = FlowOptions {
        order,
        cells: Some(cells),
        ..FlowOptions::default()
    };
    let sys = mathieu();
    let mut e = Engine::new(&sys, opts).unwrap();
    e.cell_propagators(0)
        .unwrap()
        .iter()
        .fold(DMatrix::identity(3, 3), |acc, p| p * acc)
}

#[test]
fn magnus_four_and_six_converge_at_their_orders() {
    let reference = period_map(MagnusOrder::Six, 4096);
    // Liouville: det = exp(-0.1 T) (the constant's row is zero: take the physical block)
    let det = reference.view((0, 0), (2, 2)).determinant();
    assert!(
        (det - (-0.1 * mathieu().period()).exp()).abs() < 1e-13,
        "{det}"
    );
    for (order, cells, expect) in [
        (MagnusOrder::Four, [8, 16, 32, 64], 16.0),
        (MagnusOrder::Six, [4, 8, 16, 32], 64.0),
    ] {
        let errs: Vec<f64> = cells
            .iter()
            .map(|&n| (period_map(order, n) - &reference).amax())
            .collect();
        assert!(
            errs[errs.len() - 1] > 1e-12,
            "{order:?}: {errs:?} too small to measure"
        );
        // the last two ratios in the asymptotic range, within 15 %
        for w in errs[1..].windows(2) {
            let r = w[0] / w[1];
            assert!(
                (r / expect - 1.0).abs() < 0.15,
                "{order:?}: errors {errs:?}, ratio {r} (expected {expect})"
            );
        }
    }
}

#[test]
fn each_cell_propagator_is_computed_once_and_counted() {
    // time-varying: every one of the 48 cells has its own propagator, cached after use
    let opts = FlowOptions {
        cells: Some(48),
        ..FlowOptions::default()
    };
    let sys = mathieu();
    let mut e = Engine::new(&sys, opts).unwrap();
    let before = e.stats().propagators;
    assert_eq!(e.cell_propagators(0).unwrap().len(), 48);
    assert_eq!(e.stats().propagators - before, 48);
    e.cell_propagators(0).unwrap();
    assert_eq!(
        e.stats().propagators - before,
        48,
        "the second call reuses the cache"
    );
}

#[test]
fn propagators_taken_from_one_engine_serve_the_next_without_being_computed_again() {
    let opts = FlowOptions {
        cells: Some(48),
        ..FlowOptions::default()
    };
    let sys = mathieu();
    let mut first = Engine::new(&sys, opts.clone()).unwrap();
    let cells = first.cell_propagators(0).unwrap();
    let props = first.take_propagators();
    // detached: the first engine computes them again on demand
    let before = first.stats().propagators;
    first.cell_propagators(0).unwrap();
    assert_eq!(first.stats().propagators - before, 48);
    // handed over: the next engine of the same system and options computes none
    let mut next = Engine::new(&sys, opts).unwrap();
    assert!(next.reuse_propagators(props));
    let before = next.stats().propagators;
    assert_eq!(next.cell_propagators(0).unwrap(), cells);
    assert_eq!(next.stats().propagators - before, 0);
}
