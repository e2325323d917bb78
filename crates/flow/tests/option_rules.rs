//! The documented ranges of `FlowOptions`, each at its edge (a gap found by cargo-mutants,
//! docs/testing.md): the engine refuses a bad option before any work, naming it.

mod common;

use common::linear::Linear;
use common::oscillator::DeadZone;
use geardyn_flow::{Engine, FlowError, FlowOptions, TOL_MIN};

fn check(f: impl Fn(&mut FlowOptions)) -> Result<(), FlowError> {
    let mut o = FlowOptions::default();
    f(&mut o);
    let sys = DeadZone {
        k: 1.0,
        zeta: 0.1,
        f: 0.0,
        period: 1.0,
        clearances: Vec::new(),
    };
    o.validate()?;
    Engine::new(&sys, o).map(|_| ())
}

fn refused(r: Result<(), FlowError>, option: &str) {
    match r {
        Err(FlowError::InvalidOption { name, .. }) => assert_eq!(name, option),
        other => panic!("expected `{option}` refused, got {other:?}"),
    }
}

#[test]
fn flow_options_at_the_edges_of_their_ranges() {
    assert!(check(|_| ()).is_ok());
    assert!(check(|o| o.tol = TOL_MIN).is_ok());
    refused(check(|o| o.tol = TOL_MIN / 2.0), "tol");
    refused(check(|o| o.tol = 0.0), "tol");
    refused(check(|o| o.tol = f64::NAN), "tol");
    assert!(check(|o| o.cells = Some(1)).is_ok());
    refused(check(|o| o.cells = Some(0)), "cells");
    refused(check(|o| o.cells = Some(o.max_cells + 1)), "cells");
    assert!(check(|o| o.cells_per_oscillation = 4).is_ok());
    refused(
        check(|o| o.cells_per_oscillation = 3),
        "cells_per_oscillation",
    );
    assert!(check(|o| o.max_crossings_per_period = 1).is_ok());
    refused(
        check(|o| o.max_crossings_per_period = 0),
        "max_crossings_per_period",
    );
    refused(check(|o| o.time_tol = 0.0), "time_tol");
    refused(check(|o| o.time_tol = f64::INFINITY), "time_tol");
    // Engine::new checks them itself
    let sys = DeadZone {
        k: 1.0,
        zeta: 0.1,
        f: 0.0,
        period: 1.0,
        clearances: Vec::new(),
    };
    let bad = FlowOptions {
        tol: -1.0,
        ..FlowOptions::default()
    };
    match Engine::new(&sys, bad) {
        Err(FlowError::InvalidOption { name, .. }) => assert_eq!(name, "tol"),
        Err(e) => panic!("expected tol refused, got {e:?}"),
        Ok(_) => panic!("expected tol refused, got an engine"),
    }
}

#[test]
fn steady_options_at_the_edges_of_their_ranges() {
    use geardyn_flow::SteadyOptions;
    let t = |f: &dyn Fn(&mut SteadyOptions)| {
        let mut o = SteadyOptions::default();
        f(&mut o);
        o.validate()
    };
    assert!(t(&|o| o.max_periods = 10_000_000).is_ok());
    refused(t(&|o| o.max_periods = 10_000_001), "steady.max_periods");
    refused(t(&|o| o.max_periods = 0), "steady.max_periods");
    assert!(t(&|o| o.max_subharmonic = 64).is_ok());
    refused(t(&|o| o.max_subharmonic = 65), "steady.max_subharmonic");
    refused(t(&|o| o.max_subharmonic = 0), "steady.max_subharmonic");
    refused(t(&|o| o.tol = 0.0), "steady.tol");
}

#[test]
fn a_system_whose_period_is_not_positive_and_finite_is_refused() {
    // the engine divides the period into cells: zero, negative and infinite are refused
    for (period, ok) in [
        (1e-3, true),
        (0.0, false),
        (-1.0, false),
        (f64::INFINITY, false),
    ] {
        let sys = DeadZone {
            k: 1.0,
            zeta: 0.1,
            f: 0.0,
            period,
            clearances: Vec::new(),
        };
        let r = Engine::new(&sys, FlowOptions::default()).map(|_| ());
        if ok {
            assert!(r.is_ok(), "period {period}: {r:?}");
        } else {
            refused(r, "period");
        }
    }
}

/// The front ends tell bad input (exit code 2) from a failed computation by
/// `is_bad_input`: a refused option is bad input; a cell count the oscillation needs
/// beyond the cell limit (a stiff Mathieu oscillator over a long period, at most 4 cells)
/// is a limit of the computation, not bad input.
#[test]
fn a_refused_option_is_bad_input_and_a_cell_limit_too_low_is_not() {
    let refused = check(|o| o.tol = 0.0).expect_err("tol = 0 refused");
    assert!(refused.is_bad_input(), "{refused:?}");
    let w = 0.1;
    let sys = Linear {
        n_phys: 2,
        forcing: None,
        period: 2.0 * std::f64::consts::PI / w,
        clearances: Vec::new(),
        max_frequency: 10.0,
        time_invariant: false,
        rows: Box::new(move |_, t, a| {
            a[(0, 1)] = 1.0;
            a[(1, 0)] = -100.0 * (1.0 + 0.3 * (w * t).cos());
            a[(1, 1)] = -0.1;
        }),
    };
    let opts = FlowOptions {
        max_cells: 4,
        ..FlowOptions::default()
    };
    match Engine::new(&sys, opts) {
        Err(e @ FlowError::BadCount { .. }) => assert!(!e.is_bad_input(), "{e:?}"),
        Err(e) => panic!("expected BadCount, got {e:?}"),
        Ok(_) => panic!("expected BadCount, got an engine"),
    }
}
