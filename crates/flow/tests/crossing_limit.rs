//! `FlowOptions::max_crossings_per_period` is a limit, not a count to stay below (a gap
//! found by cargo-mutants, docs/testing.md): the dead-zone oscillator from `x = 0`,
//! `x' = 0.5` in the gap `|x| <= 1` makes exactly two crossings in its first period (contact
//! at `t = 2`, release at `t = 2 + pi`, closed form in `dead_zone.rs`).

mod common;

use common::oscillator::DeadZone;
use geardyn_flow::{Engine, FlowError, FlowOptions, Record};
use std::f64::consts::PI;

fn first_period(max: usize) -> Result<usize, FlowError> {
    let sys = DeadZone::unit_gap(0.0, 2.0 * PI);
    let opts = FlowOptions {
        max_crossings_per_period: max,
        ..FlowOptions::default()
    };
    let mut engine = Engine::new(&sys, opts)?;
    let mut st = engine.state(&[0.0, 0.5], 0)?;
    let rec = Record {
        segments: false,
        monodromy: false,
    };
    Ok(engine.advance(&mut st, 1, rec)?.crossings.len())
}

#[test]
fn a_period_may_make_exactly_the_allowed_crossings() {
    assert_eq!(first_period(2).unwrap(), 2);
    assert_eq!(first_period(3).unwrap(), 2);
    match first_period(1) {
        Err(FlowError::TooManyCrossings { max, t }) => {
            assert_eq!(max, 1);
            assert_eq!(t, 0.0, "the period starting at t = 0");
        }
        other => panic!("expected TooManyCrossings, got {other:?}"),
    }
}
