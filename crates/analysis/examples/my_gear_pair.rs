//! "My own gear pair": the parameters built in code (no case file), checked, then the
//! branch of periodic orbits over W with its special points and the jumps a slow sweep
//! makes: `cargo run --release -p geardyn-analysis --example my_gear_pair`.
//!
//! The gear pair of eq. (5) of Kahraman & Singh (1991), dimensionless:
//! `p'' + 2 zeta p' + kappa(t) f(p) = F_m + F_ah W^2 cos(W t)`, `kappa(t) = 1 + eps cos(W t + pi)`,
//! `f` the backlash dead zone of half-width `b`.

use geardyn_analysis::{branch, jumps, BranchOptions, JumpKind};
use geardyn_model::{Mesh, MeshDamping, Params};
use std::f64::consts::PI;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let params = Params {
        mesh: Mesh {
            omega: 0.8,            // W, the dimensionless mesh frequency (any start value)
            eps: 0.15,             // mesh stiffness variation
            eps_ratios: vec![1.0], // only the first stiffness harmonic
            eps_phases: vec![PI],
            fm: 0.15,        // mean load
            fah: vec![0.04], // transmission-error amplitude
            fah_phases: vec![],
            zeta: 0.04, // mesh damping ratio
            b: 1.0,     // half backlash (the length unit)
            mesh_damping: MeshDamping::Constant,
        },
        bearings: None, // the 1-DOF gear pair
    };
    // every rule of every field (docs/bad-input.md); `Params::with` checks a change
    params.validate()?;

    let (from, to) = (0.4, 1.4);
    let opts = BranchOptions::default();
    let br = branch(&params.clone().into(), "omega", from, to, &opts)?;
    println!(
        "branch in W over [{from}, {to}]: {} points, status {:?}",
        br.points.len(),
        br.status
    );
    let stable = br.points.iter().filter(|p| p.stable).count();
    println!("  {stable} stable, {} unstable", br.points.len() - stable);
    for sp in &br.special_points {
        println!(
            "  {:?} at W = {:.10}, p_a = {:.6} (stable {} -> {})",
            sp.kind, sp.data.value, sp.data.p_a, sp.stable_before, sp.stable_after
        );
    }

    let js = jumps(&params.clone().into(), from, to, &opts)?;
    if js.jumps.is_empty() {
        println!("no jumps in [{from}, {to}]");
    }
    for j in &js.jumps {
        let dir = match j.kind {
            JumpKind::UpSweep => "up sweep  ",
            JumpKind::DownSweep => "down sweep",
        };
        println!(
            "{dir} jumps at W = {:.10}: p_a {:.6} -> {:.6} (lands at W = {:.4}, period {:?})",
            j.omega, j.p_a_before, j.p_a_after, j.omega_after, j.period_after
        );
    }
    Ok(())
}
