//! Release a dead-zone oscillator with a kick, print its contacts while they last, then
//! march it to rest and print the multipliers there:
//! `cargo run --release -p geardyn-flow --example dead_zone`.

#[path = "../tests/common/oscillator.rs"]
#[allow(dead_code)] // the tests' helpers
mod oscillator;

use geardyn_flow::floquet::Multipliers;
use geardyn_flow::{march_to_steady, Clearance, Engine, FlowOptions, Record, SteadyOptions};
use oscillator::DeadZone;

fn main() -> Result<(), geardyn_flow::FlowError> {
    let sys = DeadZone {
        k: 1.0,
        zeta: 0.05,
        f: 0.1,
        period: 2.0 * std::f64::consts::PI / 0.9,
        clearances: vec![Clearance::symmetric(0, 0.05)],
    };
    let mut engine = Engine::new(&sys, FlowOptions::default())?;
    let mut st = engine.state(&[0.0, 1.0], 0)?;
    let rec = Record {
        segments: false,
        monodromy: true,
    };
    let adv = engine.advance(&mut st, 4, rec)?;
    for c in &adv.crossings {
        println!(
            "t = {:8.4}: {:+} -> {:+} at velocity {:+.6}",
            c.t, c.from, c.to, c.velocity
        );
    }
    let steady = march_to_steady(&mut engine, st, &SteadyOptions::default())?;
    println!(
        "{:?} after {} more periods",
        steady.periodicity, steady.periods
    );
    let mut st = steady.state;
    let adv = engine.advance(&mut st, 1, rec)?;
    let m = adv
        .monodromy
        .expect("recorded")
        .view((0, 0), (2, 2))
        .into_owned();
    let mu = Multipliers::from_monodromy(&m)?;
    println!(
        "multipliers {:?}, spectral radius {:.6}",
        mu.pairs(),
        mu.spectral_radius()
    );
    Ok(())
}
