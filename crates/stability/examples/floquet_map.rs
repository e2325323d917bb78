//! Write the Floquet map of a case as JSON (the geardyn binary draws it):
//! `cargo run --release -p geardyn-stability --example floquet_map -- CASE OMEGA EPS OUT_STEM`
//! e.g. `... -- data/paper/fig03.json 0.1:3:400 0:1:400 /tmp/fig03_map`.

use geardyn_model::Case;
use geardyn_stability::{floquet_map, Axis, MapOptions, MAX_AXIS_POINTS};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [case, omega, eps, out] = args.as_slice() else {
        return Err("usage: floquet_map CASE OMEGA(A:B:N) EPS(A:B:N) OUT_STEM".into());
    };
    let case = Case::load(case)?;
    let map = floquet_map(
        &case.params,
        &Axis::parse_range("OMEGA", "omega", omega, MAX_AXIS_POINTS)?,
        &Axis::parse_range("EPS", "eps", eps, MAX_AXIS_POINTS)?,
        &MapOptions::default(),
    )?;
    std::fs::write(format!("{out}.json"), serde_json::to_string(&map)?)?;
    for b in &map.boundaries {
        println!("{:>12} {:?}: {} points", b.tongue, b.test, b.points.len());
    }
    println!("stats {:?}", map.stats);
    Ok(())
}
