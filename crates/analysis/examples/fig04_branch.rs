//! The W branch of Fig. 4 with its special points and jumps:
//! `cargo run --release -p geardyn-analysis --example fig04_branch -- [eps] [from] [to] [name=value ...]`
//! (defaults 0.2, 0.2, 2.0; another case file by `CASE=path`; `POINTS=1` lists the points;
//! `DSMAX=`, `ANGLE=`, `MINCOS=`, `NATMIN=`, `GLREUSE=` override `cont.ds_max`,
//! `cont.target_angle`, `cont.min_cos`, `cont.natural_min`, `cont.newton.gl_reuse`).

use geardyn_analysis::{core_branch, jumps_of, to_branch, BranchOptions};
use geardyn_model::Case;

fn main() {
    let eps: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(0.2);
    let arg = |i: usize, d: f64| {
        std::env::args()
            .nth(i)
            .and_then(|a| a.parse().ok())
            .unwrap_or(d)
    };
    let (from, to) = (arg(2, 0.2), arg(3, 2.0));
    let path = std::env::var("CASE").unwrap_or_else(|_| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json").to_string()
    });
    let mut case = Case::load(&path).expect("case");
    let mut sets = vec![("eps".to_string(), eps)];
    for a in std::env::args().skip(4) {
        let (k, v) = a.split_once('=').expect("name=value");
        sets.push((k.to_string(), v.parse().expect("number")));
    }
    case.apply_sets(&sets).expect("sets");
    let mut opts = BranchOptions::default();
    if let Some(d) = std::env::var("DSMAX").ok().and_then(|v| v.parse().ok()) {
        opts.cont.ds_max = d;
    }
    if let Some(d) = std::env::var("ANGLE").ok().and_then(|v| v.parse().ok()) {
        opts.cont.target_angle = d;
    }
    if let Some(d) = std::env::var("MINCOS").ok().and_then(|v| v.parse().ok()) {
        opts.cont.min_cos = d;
    }
    if let Some(d) = std::env::var("NATMIN").ok().and_then(|v| v.parse().ok()) {
        opts.cont.natural_min = d;
    }
    if let Some(d) = std::env::var("GLREUSE").ok().and_then(|v| v.parse().ok()) {
        opts.cont.newton.gl_reuse = d;
    }
    let t0 = std::time::Instant::now();
    let core = core_branch(&case.params, "omega", from, to, &opts).expect("branch");
    let dt = t0.elapsed();
    let br = to_branch("omega", from, to, &core, opts.cont.newton.tol);
    println!(
        "{} points, {:?}, stats {:?}, {:.1} ms",
        br.points.len(),
        br.status,
        br.stats,
        dt.as_secs_f64() * 1e3
    );
    if std::env::var("POINTS").is_ok() {
        for p in &br.points {
            println!(
                "  W {:.6} s {:.4} p_a {:.6} stable {} mu {:?} cpp {} {:?}",
                p.value, p.s, p.p_a, p.stable, p.multipliers, p.crossings_per_period, p.contact
            );
        }
    }
    for sp in &br.special_points {
        println!(
            "{:?} W = {:.12} p_a = {:.6} bracket {:.1e} contact {:?} -> {:?} stable {} -> {}",
            sp.kind,
            sp.data.value,
            sp.data.p_a,
            sp.param_bracket,
            sp.contact_before,
            sp.contact_after,
            sp.stable_before,
            sp.stable_after
        );
    }
    for j in jumps_of(&case.params, &core, &opts).expect("jumps") {
        println!("{j:?}");
    }
}
