//! A frequency sweep with a fixed number of periods per point (no steady-state test),
//! for the peer comparison of `scripts/peer_bench.py`: the same work a fixed-step
//! reference integrator does, so that wall times compare like with like.
//!
//! ```text
//! cargo run --release -p geardyn-analysis --example fixed_sweep -- CASE \
//!     [--set NAME=VALUE]... [--from A] [--to B] [--step H] [--periods N]
//! ```
//!
//! Each point starts from the previous point's final state (the first from the static
//! state), runs `N` periods, and measures `p_a = (max p - min p) / 2` over the last one
//! (exact extrema on the recorded segments). Up then down. Prints JSON: every point's
//! `omega`, `p_a`, `p_m`, start and end states, and the wall time of the sweeps alone.

use geardyn_analysis::sweep::{fixed_periods, FixedPoint};
use geardyn_flow::FlowOptions;
use geardyn_model::{Case, GearSystem};
use serde::Serialize;
use std::time::Instant;

#[derive(Serialize)]
struct Out {
    case: String,
    periods_per_point: usize,
    cells_per_period_first: usize,
    wall_time_s: f64,
    /// Of which engine construction (cell count choice, propagator fill).
    setup_time_s: f64,
    up: Vec<FixedPoint>,
    down: Vec<FixedPoint>,
}

fn value<'a>(args: &'a [String], i: &mut usize, flag: &str) -> &'a str {
    *i += 1;
    args.get(*i)
        .unwrap_or_else(|| panic!("{flag} needs a value"))
        .as_str()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut case_path = None;
    let mut sets = Vec::new();
    let (mut from, mut to, mut step, mut periods) = (0.2, 2.0, 0.01, 60usize);
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--set" => {
                let kv = value(&args, &mut i, "--set");
                let (k, v) = kv.split_once('=').ok_or("--set NAME=VALUE")?;
                sets.push((k.to_string(), v.parse::<f64>()?));
            }
            "--from" => from = value(&args, &mut i, "--from").parse()?,
            "--to" => to = value(&args, &mut i, "--to").parse()?,
            "--step" => step = value(&args, &mut i, "--step").parse()?,
            "--periods" => periods = value(&args, &mut i, "--periods").parse()?,
            s if case_path.is_none() && !s.starts_with("--") => case_path = Some(s.to_string()),
            s => return Err(format!("unknown argument {s}").into()),
        }
        i += 1;
    }
    if periods == 0 {
        return Err("--periods must be >= 1".into());
    }
    let mut case = Case::load(case_path.ok_or("usage: fixed_sweep CASE [options]")?)?;
    case.apply_sets(&sets)?;
    let ws = geardyn_analysis::sweep::grid(from, to, step)?;
    let flow = FlowOptions::default();

    let first = case.params.with("omega", ws[0])?;
    let first_cells = geardyn_flow::Engine::new(&GearSystem::new(&first)?, flow.clone())?.n_cells();
    let start = Instant::now();
    let up = fixed_periods(&case.params, &ws, None, periods, &flow)?;
    let down_ws: Vec<f64> = ws.iter().rev().copied().collect();
    let x_down = up.points.last().map(|p| p.end.as_slice());
    let down = fixed_periods(&case.params, &down_ws, x_down, periods, &flow)?;
    let setup = up.setup_time_s + down.setup_time_s;
    let (up, down) = (up.points, down.points);
    let wall = start.elapsed().as_secs_f64();
    let out = Out {
        case: case.name,
        periods_per_point: periods,
        cells_per_period_first: first_cells,
        wall_time_s: wall,
        setup_time_s: setup,
        up,
        down,
    };
    println!("{}", serde_json::to_string(&out)?);
    Ok(())
}
