//! `geardyn branch --from-pd`: the period-2 branch born at the period doubling of Fig. 4's
//! period-1 branch at eps = 0.4 (W = 2.1654, the principal parametric resonance),
//! checked point by point against the brute-force reference of `brute_ref` (fixed RK4
//! steps, its own Newton on the 2-period map, its own finite-difference monodromy): the
//! printed states are period-2 orbits and not period-1 ones, and their multipliers and
//! amplitudes are the reference's.
//!
//! The doubling happens while the teeth stay in mesh, where the system is linear: there
//! the period-2 orbits form a segment at the doubling's W (the 2-period map is affine
//! with a multiplier at +1), up to the grazing where the teeth separate and the branch
//! turns away from it.

use crate::brute_force_rotor::STEPS;
use crate::brute_ref::{eigenvalues, Model};
use crate::common::case_params;
use serde_json::Value;
use std::process::Command;

fn branch_json(args: &[&str]) -> Value {
    let case = crate::common::data("paper").join("fig04.json");
    let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .arg("branch")
        .arg(&case)
        .args(args)
        .output()
        .expect("geardyn runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_f64().unwrap())
        .collect()
}

#[test]
fn period_two_branch_from_the_doubling_against_brute_force() {
    let v = branch_json(&[
        "--set",
        "eps=0.4",
        "--from",
        "1.95",
        "--to",
        "2.4",
        "--from-pd",
        "2.17",
    ]);
    assert_eq!(v["period"].as_u64(), Some(2));
    let sw = &v["switched_from"];
    assert_eq!(sw["kind"].as_str(), Some("period_doubling"));
    let w_pd = sw["omega"].as_f64().unwrap();
    assert!((w_pd - 2.1654).abs() < 1e-3, "{w_pd}");
    // the doubling point is the period-1 orbit with a multiplier at -1
    let at_minus_one = sw["data"]["multipliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| (floats(m)[0] + 1.0).hypot(floats(m)[1]))
        .fold(f64::INFINITY, f64::min);
    assert!(at_minus_one < 1e-7, "{sw}");
    let points = v["points"].as_array().unwrap();
    assert!(points.len() >= 5, "{v}");
    let mut far = 0;
    for pt in points.iter().step_by((points.len() / 6).max(1)) {
        let w = pt["omega"].as_f64().unwrap();
        let x = floats(&pt["state"]);
        let m = Model::of(&case_params(
            "paper/fig04.json",
            &[("eps", 0.4), ("omega", w)],
        ));
        let res = |per: usize| {
            m.map(&x, per, STEPS)
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        assert!(res(2) < 1e-9, "W {w}: 2-period residual {:e}", res(2));
        if (w - w_pd).abs() > 1e-2 {
            far += 1;
            assert!(res(1) > 1e-4, "W {w}: a period-1 orbit ({:e})", res(1));
        }
        let mu: Vec<[f64; 2]> = pt["multipliers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| [floats(m)[0], floats(m)[1]])
            .collect();
        if mu.iter().any(|m| (m[0] - 1.0).hypot(m[1]) < 1e-3) {
            // on the segment of the linear region: no isolated orbit for Newton
            continue;
        }
        // the reference's own orbit and multipliers of the 2-period map
        let (xr, mono) = m.fixed_point(&x, 2, STEPS);
        let dx = xr
            .iter()
            .zip(&x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(dx < 1e-8, "W {w}: state off the reference's by {dx:e}");
        let mut want: Vec<f64> = eigenvalues(&mono).iter().map(|c| c.norm()).collect();
        let mut got: Vec<f64> = mu.iter().map(|m| m[0].hypot(m[1])).collect();
        want.sort_by(f64::total_cmp);
        got.sort_by(f64::total_cmp);
        for (g, r) in got.iter().zip(&want) {
            assert!((g - r).abs() < 1e-6, "W {w}: |mu| {got:?} vs {want:?}");
        }
        let amp = m.run(&xr, 2, STEPS).amp(0);
        let p_a = pt["p_a"].as_f64().unwrap();
        assert!((amp - p_a).abs() < 1e-8, "W {w}: p_a {p_a} vs {amp}");
    }
    assert!(far >= 2, "the branch stays next to the doubling");
}
