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

use geardyn_flow::measures::coordinate_stats;
use geardyn_flow::{Engine, FlowOptions, PwlSystem, Record};
use geardyn_model::{Case, GearSystem};
use serde::Serialize;
use std::time::Instant;

#[derive(Serialize)]
struct Point {
    omega: f64,
    p_a: f64,
    p_m: f64,
    crossings_last_period: usize,
    /// Crossings over all the periods of the point.
    crossings: usize,
    start: Vec<f64>,
    end: Vec<f64>,
}

#[derive(Serialize)]
struct Out {
    case: String,
    periods_per_point: usize,
    cells_per_period_first: usize,
    wall_time_s: f64,
    /// Of which engine construction (cell count choice, propagator fill).
    setup_time_s: f64,
    up: Vec<Point>,
    down: Vec<Point>,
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

    let start = Instant::now();
    let mut x: Option<Vec<f64>> = None;
    let mut first_cells = 0;
    let mut setup = 0.0;
    let mut branches: Vec<Vec<Point>> = Vec::new();
    for up in [true, false] {
        let order: Vec<f64> = if up {
            ws.clone()
        } else {
            ws.iter().rev().copied().collect()
        };
        let mut points = Vec::with_capacity(order.len());
        for &w in &order {
            let mut p = case.params.clone();
            p.set("omega", w)?;
            let sys = GearSystem::new(&p)?;
            let t_setup = Instant::now();
            let mut eng = Engine::new(&sys, flow.clone())?;
            setup += t_setup.elapsed().as_secs_f64();
            if first_cells == 0 {
                first_cells = eng.n_cells();
            }
            let x0 = x.clone().unwrap_or_else(|| sys.static_state());
            let mut st = eng.state(&x0, 0)?;
            let mut crossings = 0;
            if periods > 1 {
                crossings += eng
                    .advance(&mut st, periods - 1, Record::default())?
                    .crossings
                    .len();
            }
            let last = eng.advance(
                &mut st,
                1,
                Record {
                    segments: true,
                    monodromy: false,
                },
            )?;
            let mesh = sys.mesh_coord();
            let (stats, _) = coordinate_stats(&mut eng, &last.segments, &[mesh], None)?;
            let end = st.z.as_slice()[..sys.n_phys()].to_vec();
            points.push(Point {
                omega: w,
                p_a: stats[0].amplitude(),
                p_m: stats[0].mean,
                crossings_last_period: last.crossings.len(),
                crossings: crossings + last.crossings.len(),
                start: x0,
                end: end.clone(),
            });
            x = Some(end);
        }
        branches.push(points);
    }
    let wall = start.elapsed().as_secs_f64();
    let down = branches.pop().unwrap_or_default();
    let up = branches.pop().unwrap_or_default();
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
