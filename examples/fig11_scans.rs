//! The Lyapunov scans of Fig. 11 behind the tables of docs/three-dof.md (print only; the
//! asserted checks are in tests/lyapunov.rs):
//!
//! ```text
//! cargo run --release --example fig11_scans -- NAME
//! ```
//!
//! with NAME one of `chaos_convergence`, `scan_fig11`, `scan_fig11_starts`,
//! `scan_fig11_kappa_quarter`, `fig11_high_period`.

use geardyn_flow::lyapunov::{
    classify, largest_lyapunov, section_record, Classification, LyapunovOptions,
};
use geardyn_flow::{Engine, FlowOptions, SteadyOptions};
use geardyn_model::{Case, GearSystem, Params};
use std::path::PathBuf;

/// The parameters of a shipped case with overrides.
fn case_params(path: &str, sets: &[(&str, f64)]) -> Params {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(path);
    let mut case = Case::load(file).expect("shipped case loads");
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    case.apply_sets(&sets).expect("valid overrides");
    case.params.into_paper().unwrap()
}

fn steady(params: &Params) -> (GearSystem, SteadyOptions) {
    let sys = GearSystem::new(&params.clone().into()).unwrap();
    let opts = SteadyOptions {
        tol: 1e-12,
        max_periods: 4000,
        ..SteadyOptions::default()
    };
    (sys, opts)
}

fn main() {
    let name = std::env::args().nth(1).unwrap_or_default();
    match name.as_str() {
        "chaos_convergence" => chaos_convergence(),
        "scan_fig11" => scan_fig11(),
        "scan_fig11_starts" => scan_fig11_starts(),
        "scan_fig11_kappa_quarter" => scan_fig11_kappa_quarter(),
        "fig11_high_period" => fig11_high_period(),
        _ => {
            eprintln!("usage: fig11_scans chaos_convergence|scan_fig11|scan_fig11_starts|scan_fig11_kappa_quarter|fig11_high_period");
            std::process::exit(2);
        }
    }
}

/// The exponent of the chaotic fig11 point over longer windows (docs/three-dof.md).
fn chaos_convergence() {
    let p = case_params("paper/fig11.json", &[("omega", 1.5), ("eps", 0.4)]);
    let (sys, _) = steady(&p);
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut x0 = sys.static_state();
    x0[2] += 3.0;
    x0[5] += 3.0;
    for periods in [1000, 2000, 4000, 8000, 16000] {
        let mut st = engine.state(&x0, 0).unwrap();
        let opts = LyapunovOptions {
            transient: 4000,
            periods,
            ..LyapunovOptions::default()
        };
        let l = largest_lyapunov(&mut engine, &mut st, &opts).unwrap();
        println!(
            "periods {periods}: lambda = {:.5} +- {:.1e}, plain mean {:.5}",
            l.exponent, l.error, l.mean_rate
        );
    }
}

/// A W scan of fig11 (3-DOF, b = 1) over the paper's non-periodic windows, sweeping W
/// up and down (each point starts from the last state of its neighbour, as a digital
/// simulation sweep does) and from a large-amplitude start: prints the class and
/// exponent of each point (the numbers in docs/three-dof.md).
fn scan_fig11() {
    let ws: Vec<f64> = (0..=20).map(|i| 1.2 + 0.03 * i as f64).collect();
    for eps in [0.2, 0.4] {
        for mode in ["up", "down", "kick"] {
            let order: Vec<f64> = match mode {
                "down" => ws.iter().rev().copied().collect(),
                _ => ws.clone(),
            };
            let mut carried: Option<Vec<f64>> = None;
            for w in order {
                let p = case_params("paper/fig11.json", &[("omega", w), ("eps", eps)]);
                let (sys, mut sopts) = steady(&p);
                sopts.max_periods = 2000;
                let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
                let x0 = match (&carried, mode) {
                    (_, "kick") => {
                        let mut x = sys.static_state();
                        x[2] += 3.0;
                        x[5] += 3.0;
                        x
                    }
                    (Some(x), _) => x.clone(),
                    (None, _) => sys.static_state(),
                };
                let st = engine.state(&x0, 0).unwrap();
                let opts = LyapunovOptions {
                    transient: 0,
                    ..LyapunovOptions::default()
                };
                match classify(&mut engine, st, &sopts, &opts) {
                    Ok(c) => {
                        let mut s = c.state.clone();
                        let rec = section_record(&mut engine, &mut s, 100).unwrap();
                        carried = Some(rec.samples[0].clone());
                        let ps = rec.coordinate(2);
                        let (lo, hi) = ps
                            .iter()
                            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                                (a.min(*v), b.max(*v))
                            });
                        let orbit =
                            geardyn_analysis::response::measure_orbit(&mut engine, &s, 20).unwrap();
                        let pst = orbit.stats[2];
                        println!(
                            "eps {eps} {mode:>4} W {w:.3}: {:?} lambda {:?}, section p in [{lo:.4}, {hi:.4}], p in [{:.3}, {:.3}] over 20 periods",
                            c.classification,
                            c.lyapunov.map(|l| (l.exponent, l.error)),
                            pst.min,
                            pst.max
                        );
                    }
                    Err(e) => {
                        carried = None;
                        println!("eps {eps} {mode} W {w:.3}: error {e}")
                    }
                }
            }
        }
    }
}

/// Several starts per point (the static state and large-amplitude kicks) with extra
/// parameter overrides: the attractors found.
fn scan_starts(extra: &[(&str, f64)], eps_values: &[f64], ws: &[f64]) {
    let kicks = [
        (0.0, 0.0),
        (1.0, 0.0),
        (2.0, 2.0),
        (3.0, 3.0),
        (5.0, -2.0),
        (-3.0, 4.0),
    ];
    for &eps in eps_values {
        for &w in ws {
            let mut sets = vec![("omega", w), ("eps", eps)];
            sets.extend_from_slice(extra);
            let p = case_params("paper/fig11.json", &sets);
            let (sys, sopts) = steady(&p);
            let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
            let mut found = Vec::new();
            for (dp, dv) in kicks {
                let mut x0 = sys.static_state();
                x0[2] += dp;
                x0[5] += dv;
                let st = engine.state(&x0, 0).unwrap();
                let c = classify(&mut engine, st, &sopts, &LyapunovOptions::default()).unwrap();
                let tag = match (c.classification, &c.lyapunov) {
                    (Classification::Periodic { period }, _) => format!("P{period}"),
                    (k, Some(l)) => format!("{k:?}({:.4}+-{:.0e})", l.exponent, l.error),
                    (k, None) => format!("{k:?}"),
                };
                found.push(format!("({dp}, {dv}): {tag}"));
            }
            println!("eps {eps} W {w:.2}: {}", found.join("; "));
        }
    }
}

/// Fig. 11 as shipped (kappa_ii = 0.5, kappa_i3 = 0.25) in the paper's windows.
fn scan_fig11_starts() {
    let ws: Vec<f64> = (0..=6).map(|i| 1.35 + 0.05 * i as f64).collect();
    scan_starts(&[], &[0.2, 0.4], &ws);
}

/// Fig. 11 with kappa_ii = 0.25 (natural frequencies 0.396, 1.262, near the paper's
/// quoted 0.4, 1.25: docs/three-dof.md).
fn scan_fig11_kappa_quarter() {
    let ws: Vec<f64> = (0..=12).map(|i| 1.2 + 0.05 * i as f64).collect();
    scan_starts(&[("kappa11", 0.25), ("kappa22", 0.25)], &[0.2, 0.4], &ws);
}

/// The "unresolved" points of the fig11 eps = 0.4 scans (exponent = -zeta_11): looked
/// at with a longer march and periods up to 64 (docs/three-dof.md).
fn fig11_high_period() {
    for w in [1.6, 1.65, 1.71] {
        let p = case_params("paper/fig11.json", &[("omega", w), ("eps", 0.4)]);
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let sopts = SteadyOptions {
            tol: 1e-10,
            max_periods: 20_000,
            max_subharmonic: 64,
            ..SteadyOptions::default()
        };
        let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
        let mut x0 = sys.static_state();
        x0[2] += 3.0;
        x0[5] += 3.0;
        let st = engine.state(&x0, 0).unwrap();
        let c = classify(&mut engine, st, &sopts, &LyapunovOptions::default()).unwrap();
        println!(
            "eps 0.4 W {w}: {:?} after {} periods, lambda {:?}",
            c.classification,
            c.steady_periods,
            c.lyapunov.map(|l| (l.exponent, l.error))
        );
    }
}
