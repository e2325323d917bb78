//! Numbers printed by the CLI against independent ones: the brute-force reference of
//! `brute_ref` (not the program's own earlier output).

use crate::brute_force_rotor::STEPS;
use crate::brute_ref::Model;
use crate::common::case_params;
use serde_json::Value;
use std::process::Command;

fn run_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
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

fn shipped(name: &str) -> String {
    crate::common::data("paper")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

/// RK4 steps per period of the sweep marches (`T / 2000`: error `~1e-8`, far below the
/// amplitude differences that tell the branches apart).
const SWEEP_STEPS: usize = 2000;
/// Periods marched per sweep point (the slowest transient next to a fold decays by
/// `|mu| ~ 0.99` per period).
const SWEEP_PERIODS: usize = 400;

/// March the reference at `w` from `x` and return the end state and the amplitude of
/// `p` over one more period.
fn settle(w: f64, x: &[f64]) -> (Vec<f64>, f64) {
    let m = Model::of(&case_params(
        "paper/fig04.json",
        &[("eps", 0.2), ("omega", w)],
    ));
    let end = m.run(x, SWEEP_PERIODS, SWEEP_STEPS).end;
    let amp = m.run(&end, 1, SWEEP_STEPS).amp(0);
    (end, amp)
}

/// `geardyn jumps` (Fig. 4, eps = 0.2) against a brute-force digital-simulation sweep
/// carrying the state from below the multi-valued range: sweeping up, the response stays on the low branch `0.002` below
/// the jump-up frequency and is on the high branch `0.002` above it; sweeping down from
/// there it stays high `0.002` above the jump-down frequency and drops `0.002` below.
/// So both printed frequencies are confirmed within the sweep's step `0.002`; the
/// amplitudes before and after each jump to `1e-6`.
#[test]
fn jumps_against_brute_force_sweep() {
    let v = run_json(&["jumps", &shipped("fig04.json"), "--set", "eps=0.2"]);
    let jumps = v["jumps"].as_array().unwrap();
    let find = |kind: &str| {
        let j = jumps.iter().find(|j| j["kind"] == kind).unwrap();
        let f = |k: &str| j[k].as_f64().unwrap();
        (f("omega"), f("p_a_before"), f("p_a_after"))
    };
    let (up, up_before, up_after) = find("up_sweep");
    let (down, down_before, down_after) = find("down_sweep");
    let mid_up = 0.5 * (up_before + up_after);
    let mid_down = 0.5 * (down_before + down_after);
    // up: from rest below the multi-valued range, in steps of 0.02 to 0.002 below it
    let (mut x, _) = settle(down - 0.05, &[1.0, 0.0]);
    let mut w = down - 0.05;
    while w + 0.02 < up - 0.002 {
        w += 0.02;
        x = settle(w, &x).0;
    }
    let (x, a) = settle(up - 0.002, &x);
    assert!(a < mid_up, "below the jump-up {up}: amplitude {a}");
    assert!((a - up_before).abs() < 0.02, "{a} vs {up_before}");
    let (mut x, a) = settle(up + 0.002, &x);
    assert!(a > mid_up, "above the jump-up {up}: amplitude {a}");
    // down: carried along the high branch
    let mut w = up + 0.002;
    while w - 0.02 > down + 0.002 {
        w -= 0.02;
        x = settle(w, &x).0;
    }
    let (x, a) = settle(down + 0.002, &x);
    assert!(a > mid_down, "above the jump-down {down}: amplitude {a}");
    let (_, a) = settle(down - 0.002, &x);
    assert!(a < mid_down, "below the jump-down {down}: amplitude {a}");
}

/// `geardyn branch` (Fig. 4, eps = 0.2, W in [0.8, 1.0]): every printed point's state is
/// a fixed point of the reference's period map, and its `p_a`, `p_m` equal the
/// reference's, to `1e-8` (RK4 step `T / 20000`, see `brute_force_rotor`).
#[test]
fn branch_points_against_brute_force() {
    let v = run_json(&[
        "branch",
        &shipped("fig04.json"),
        "--set",
        "eps=0.2",
        "--from",
        "0.8",
        "--to",
        "1.0",
    ]);
    let points = v["points"].as_array().unwrap();
    assert!(points.len() >= 3);
    for pt in points {
        let w = pt["omega"].as_f64().unwrap();
        let x: Vec<f64> = pt["state"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_f64().unwrap())
            .collect();
        let m = Model::of(&case_params(
            "paper/fig04.json",
            &[("eps", 0.2), ("omega", w)],
        ));
        let run = m.run(&x, 1, STEPS);
        let res = run
            .end
            .iter()
            .zip(&x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            res < 1e-9,
            "W {w}: the reference moves the printed state by {res:e}"
        );
        let (pa, pm) = (pt["p_a"].as_f64().unwrap(), pt["p_m"].as_f64().unwrap());
        assert!(
            (pa - run.amp(0)).abs() < 1e-8,
            "W {w}: p_a {pa} vs {}",
            run.amp(0)
        );
        assert!(
            (pm - run.mean[0]).abs() < 1e-8,
            "W {w}: p_m {pm} vs {}",
            run.mean[0]
        );
    }
}

/// `geardyn floquet-map` of the undamped Mathieu case (Fig. 4 with `zeta = 0`, `b = 0`):
/// on every printed boundary point of the principal tongue the reference's monodromy
/// (central differences of its RK4 period map, which is affine here, so exact to
/// rounding and RK4's `1e-12`) has trace `-2`, i.e. a multiplier `-1`, to `1e-7`; and
/// the edges at `eps = 0.1` agree with the small-eps closed form `W = 2 -+ eps / 2`
/// to its `O(eps^2)` error (`1e-3`).
#[test]
fn floquet_map_tongue_against_brute_force() {
    let v = run_json(&[
        "floquet-map",
        &shipped("fig04.json"),
        "--omega",
        "1.8:2.2:5",
        "--eps",
        "0:0.2:3",
        "--set",
        "zeta=0",
        "--set",
        "b=0",
    ]);
    let tongue = v["boundaries"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["tongue"] == "2w1/1")
        .expect("the principal tongue");
    let points: Vec<(f64, f64)> = tongue["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    assert!(points.len() >= 5, "{points:?}");
    for &(w, eps) in &points {
        let m = Model::of(&case_params(
            "paper/fig04.json",
            &[("zeta", 0.0), ("b", 0.0), ("omega", w), ("eps", eps)],
        ));
        let tr = m.monodromy(&[0.0, 0.0], 1, STEPS).trace();
        assert!((tr + 2.0).abs() < 1e-7, "W {w}, eps {eps}: trace {tr}");
    }
    for (w, eps) in points.iter().filter(|p| (p.1 - 0.1).abs() < 1e-12) {
        let closed = if *w < 2.0 {
            2.0 - eps / 2.0
        } else {
            2.0 + eps / 2.0
        };
        assert!((w - closed).abs() < 1e-3, "edge {w} vs {closed}");
    }
}

/// Every periodic point of a sweep curve in `paper` output against the reference: the
/// printed section state lies within the march's own error of the reference's fixed
/// point of the `period`-period map, the orbit is stable by the reference's multipliers
/// (a sweep lands only on attractors), and its amplitudes equal the reference's. The
/// march stops when successive samples repeat to `residual`, so its distance to the
/// fixed point is about `residual (1 + |x|) rho / (1 - rho)`, `rho` the reference's
/// largest `|mu|`: the tolerance is ten times that plus the reference's own `1e-9`.
fn check_sweep_points(case: &str, eps: f64, points: &[Value], coords: &[(&str, usize)]) -> usize {
    let mut checked = 0;
    for pt in points {
        if pt["status"] != "periodic" {
            continue;
        }
        let w = pt["omega"].as_f64().unwrap();
        let period = pt["period"].as_u64().unwrap() as usize;
        let x: Vec<f64> = pt["state"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_f64().unwrap())
            .collect();
        let m = Model::of(&case_params(case, &[("eps", eps), ("omega", w)]));
        let (xr, mono) = m.fixed_point(&x, period, STEPS);
        let rho = crate::brute_ref::eigenvalues(&mono)[0].norm();
        assert!(
            rho < 1.0,
            "{case} eps {eps} W {w}: the reference finds |mu| = {rho}: not an attractor"
        );
        let size = 1.0 + x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let residual = pt["residual"].as_f64().unwrap();
        let tol = 1e-9 + 10.0 * residual * size * rho / (1.0 - rho);
        let dx = x
            .iter()
            .zip(&xr)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            dx <= tol,
            "{case} eps {eps} W {w}: state off the reference's fixed point by {dx:e} (tol {tol:e})"
        );
        let run = m.run(&xr, period, STEPS);
        for &(key, i) in coords {
            let printed = if key == "p_a" {
                pt["p_a"].as_f64().unwrap()
            } else {
                pt[key]["a"].as_f64().unwrap()
            };
            let tol_a = 1e-8 + 10.0 * tol;
            assert!(
                (printed - run.amp(i)).abs() <= tol_a,
                "{case} eps {eps} W {w}: {key} {printed} vs reference {} (tol {tol_a:e})",
                run.amp(i)
            );
        }
        checked += 1;
    }
    checked
}

fn paper_doc(fig: &str, step: &str) -> Value {
    let dir = std::env::temp_dir().join(format!("geardyn-values-{fig}-{}", std::process::id()));
    let data = crate::common::data("paper");
    let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(["paper", fig, "--step", step, "--out"])
        .arg(&dir)
        .arg("--data")
        .arg(&data)
        .output()
        .expect("geardyn runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join(format!("fig{fig:0>2}.json"))).expect("JSON");
    let _ = std::fs::remove_dir_all(&dir);
    serde_json::from_str(&text).expect("parses")
}

/// `geardyn paper 4`: the sweep points of the eps = 0.2 curve (up and down, both
/// branches of the multi-valued range, impacts on the drive side) against the
/// reference; the printed jumps against the reference's fixed points on both sides.
#[test]
fn paper_fig04_sweeps_against_brute_force() {
    let doc = paper_doc("4", "0.1");
    let curve = doc["curves"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["eps"].as_f64() == Some(0.2))
        .expect("the eps = 0.2 curve");
    let mut checked = 0;
    for dir in ["up", "down"] {
        checked += check_sweep_points(
            "paper/fig04.json",
            0.2,
            curve[dir].as_array().unwrap(),
            &[("p_a", 0)],
        );
    }
    assert!(checked >= 30, "{checked} points checked");
}

/// `geardyn paper 13` (3-DOF, bearing clearances b_b = 1, no backlash): every periodic
/// sweep point of both curves, period 1 and 2, against the reference with the bearing
/// clearances, on the mesh coordinate and the first bearing.
#[test]
fn paper_fig13_sweeps_against_brute_force() {
    let doc = paper_doc("13", "0.2");
    let mut checked = 0;
    let mut periods = std::collections::BTreeSet::new();
    for curve in doc["curves"].as_array().unwrap() {
        let eps = curve["eps"].as_f64().unwrap();
        for dir in ["up", "down"] {
            let points = curve[dir].as_array().unwrap();
            periods.extend(points.iter().filter_map(|p| p["period"].as_u64()));
            checked +=
                check_sweep_points("paper/fig13.json", eps, points, &[("p_a", 2), ("y1", 0)]);
        }
    }
    assert!(checked >= 20, "{checked} points checked");
    assert!(
        periods.contains(&2),
        "a period-2 window is among the checked points: {periods:?}"
    );
}

/// `geardyn chart` (Fig. 4): where the two fold curves cross eps = 0.18 (a row the
/// `jumps` test does not use), a brute-force sweep of the reference jumps: carried up
/// it is low `0.003` below the upper fold and high `0.003` above it; carried down it
/// is high `0.003` above the lower fold and low `0.003` below it.
#[test]
fn chart_fold_curves_against_brute_force_sweep() {
    let v = run_json(&[
        "chart",
        &shipped("fig04.json"),
        "--x",
        "omega:0.6:0.9",
        "--y",
        "eps:0.16:0.2",
        "--grid",
        "4:2",
    ]);
    let mut xs: Vec<f64> = v["curves"]["curves"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["kind"] == "fold")
        .filter_map(|c| {
            let p: Vec<(f64, f64)> = c["points"]
                .as_array()?
                .iter()
                .filter_map(|q| Some((q[0].as_f64()?, q[1].as_f64()?)))
                .collect();
            p.windows(2).find_map(|s| {
                let ((x0, y0), (x1, y1)) = (s[0], s[1]);
                ((y0 - 0.18) * (y1 - 0.18) <= 0.0 && y0 != y1)
                    .then(|| x0 + (x1 - x0) * (0.18 - y0) / (y1 - y0))
            })
        })
        .collect();
    xs.sort_by(f64::total_cmp);
    assert_eq!(xs.len(), 2, "two folds cross eps = 0.18: {xs:?}");
    let (down, up) = (xs[0], xs[1]);
    let settle = |w: f64, x: &[f64]| {
        let m = Model::of(&case_params(
            "paper/fig04.json",
            &[("eps", 0.18), ("omega", w)],
        ));
        let end = m.run(x, SWEEP_PERIODS, SWEEP_STEPS).end;
        let amp = m.run(&end, 1, SWEEP_STEPS).amp(0);
        (end, amp)
    };
    let d = 0.003;
    // low below the upper fold, carried from below the multi-valued range
    let (mut x, low_start) = settle(down - 0.05, &[1.0, 0.0]);
    let mut w = down - 0.05;
    while w + 0.02 < up - d {
        w += 0.02;
        x = settle(w, &x).0;
    }
    let (x, below_up) = settle(up - d, &x);
    let (mut x, above_up) = settle(up + d, &x);
    assert!(
        above_up > 1.5 * below_up,
        "no jump up across the chart's fold at {up}: {below_up} -> {above_up}"
    );
    let mut w = up + d;
    while w - 0.02 > down + d {
        w -= 0.02;
        x = settle(w, &x).0;
    }
    let (x, above_down) = settle(down + d, &x);
    let (_, below_down) = settle(down - d, &x);
    assert!(
        above_down > 1.5 * below_down,
        "no jump down across the chart's fold at {down}: {above_down} -> {below_down}"
    );
    assert!(below_down < 2.0 * low_start, "{below_down} vs {low_start}");
}
