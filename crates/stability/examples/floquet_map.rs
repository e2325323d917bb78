//! Write the Floquet map of the damped Mathieu equation as JSON (the geardyn binary
//! draws maps of gear cases):
//! `cargo run --release -p geardyn-stability --example floquet_map -- ZETA OMEGA EPS OUT`
//! e.g. `... -- 0.02 0.1:3:400 0:1:400 /tmp/mathieu_map.json`.

use geardyn_stability::{floquet_map, Axis, MapOptions, Mathieu, MAX_AXIS_POINTS};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [zeta, omega, eps, out] = args.as_slice() else {
        return Err("usage: floquet_map ZETA OMEGA(A:B:N) EPS(A:B:N) OUT".into());
    };
    let map = floquet_map(
        &Mathieu {
            zeta: zeta.parse()?,
        },
        &Axis::parse_range("OMEGA", "omega", omega, MAX_AXIS_POINTS)?,
        &Axis::parse_range("EPS", "eps", eps, MAX_AXIS_POINTS)?,
        &MapOptions::default(),
    )?;
    std::fs::write(out, serde_json::to_string(&map)?)?;
    for b in &map.boundaries {
        println!("{:>12} {:?}: {} points", b.tongue, b.test, b.points.len());
    }
    println!("stats {:?}", map.stats);
    Ok(())
}
