//! The chaos label of Fig. 11 (eps = 0.4, W = 1.5, kicked start; docs/three-dof.md)
//! checked without the engine: two trajectories of the brute-force reference of
//! `brute_ref` started `1e-8` apart separate at a positive mean exponential rate
//! (renormalized every period once the separation exceeds `1e-5`, Benettin's scheme on
//! the reference's own flow), while from the static state (the period-1 orbit) they
//! approach each other.

use crate::brute_ref::Model;
use crate::common::case_params;
use geardyn_model::GearSystem;

/// RK4 steps per period (`T / 1000`): the attractor and its exponent, not one
/// trajectory, are what is compared, so a coarser step than the orbit checks' suffices.
const STEPS: usize = 1000;

/// Mean separation rate per unit time over `periods` periods after `transient`.
fn separation_rate(kick: f64, transient: usize, periods: usize) -> f64 {
    let p = case_params("paper/fig11.json", &[("omega", 1.5), ("eps", 0.4)]);
    let m = Model::of(&p);
    let mut x = GearSystem::new(&p.clone().into()).unwrap().static_state();
    x[2] += kick;
    x[5] += kick;
    let a0 = m.run(&x, transient, STEPS).end;
    let d0 = 1e-8;
    let (mut a, mut b) = (a0.clone(), a0);
    b[2] += d0;
    let mut log_growth = 0.0;
    let dist = |u: &[f64], v: &[f64]| {
        u.iter()
            .zip(v)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let mut d_start = d0;
    for _ in 0..periods {
        a = m.run(&a, 1, STEPS).end;
        b = m.run(&b, 1, STEPS).end;
        let d = dist(&a, &b);
        if !(1e-12..=1e-5).contains(&d) {
            log_growth += (d / d_start).ln();
            for i in 0..b.len() {
                b[i] = a[i] + (b[i] - a[i]) * d0 / d;
            }
            d_start = d0;
        }
    }
    log_growth += (dist(&a, &b) / d_start).ln();
    log_growth / (periods as f64 * m.period())
}

#[test]
fn fig11_chaos_label_against_brute_force() {
    let chaotic = separation_rate(3.0, 3000, 1500);
    let periodic = separation_rate(0.0, 3000, 300);
    eprintln!("separation rate: kicked {chaotic:.4}, static start {periodic:.4}");
    assert!(chaotic > 0.01, "kicked start: rate {chaotic}");
    assert!(periodic < 0.0, "static start: rate {periodic}");
}
