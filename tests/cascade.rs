//! `geardyn branch --cascade N`: the period-doubling cascade of Fig. 4 at eps = 0.4 over
//! W 0.2..2.0 (the period-1 branch, its doublings at W 0.597, 0.626 and 1.414, the
//! period-2 bubble between the first two and the period-2 branch from 1.414, on which a
//! doubling at W 1.161 starts the period-4 branch), checked against the brute-force
//! reference of `brute_ref` (fixed RK4 steps, its own maps): the switched branches'
//! states are fixed points of the reference's 2-period (4-period) map and not of its
//! 1-period (2-period) map; every child starts at its parent's doubling; the first
//! branch is the plain `geardyn branch`; the document matches its schema; bad input.

use crate::brute_force_rotor::STEPS;
use crate::brute_ref::Model;
use crate::common::case_params;
use crate::schema_check::{assert_schema, case, json_of};
use serde_json::{json, Value};
use std::process::Command;

const ARGS: [&str; 7] = [
    "--set",
    "eps=0.4",
    "--from",
    "0.2",
    "--to",
    "2.0",
    "--cascade",
];

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_f64().unwrap())
        .collect()
}

fn cascade_doc() -> Value {
    let c = case("fig04.json");
    let mut args = vec!["branch", c.as_str()];
    args.extend(ARGS);
    args.push("3");
    json_of(&args)
}

fn amax_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn cascade_of_fig04_against_brute_force() {
    let doc = cascade_doc();
    assert_eq!(doc["schema"]["name"], "geardyn.cascade");
    let branches = doc["branches"].as_array().unwrap();
    // the first branch is the plain branch, number for number
    let c = case("fig04.json");
    let plain = json_of(&[
        "branch", &c, "--set", "eps=0.4", "--from", "0.2", "--to", "2.0",
    ]);
    assert_eq!(branches[0]["points"], plain["points"]);
    assert_eq!(branches[0]["special_points"], plain["special_points"]);
    assert_eq!(branches[0]["period"], 1);
    let switch_delta = doc["options"]["switch_delta"].as_f64().unwrap();
    let periods: Vec<u64> = branches
        .iter()
        .map(|b| b["period"].as_u64().unwrap())
        .collect();
    assert!(periods.contains(&2) && periods.contains(&4), "{periods:?}");

    // every doubling with a child: the child has twice the period, was switched at it
    // and starts at it (within the switch's offset along the critical vector)
    let mut children = 0;
    for d in doc["doublings"].as_array().unwrap() {
        let parent = &branches[d["branch"].as_u64().unwrap() as usize];
        let sp = &parent["special_points"][d["special"].as_u64().unwrap() as usize];
        assert_eq!(sp["kind"], "period_doubling", "{d}");
        if let Some(k) = d["child"].as_u64() {
            children += 1;
            let ch = &branches[k as usize];
            assert_eq!(
                ch["period"].as_u64().unwrap(),
                2 * parent["period"].as_u64().unwrap()
            );
            assert_eq!(ch["parent"], d["branch"]);
            assert_eq!(ch["switched_from"]["omega"], sp["omega"]);
            let first = &ch["points"][0];
            let dw = (first["omega"].as_f64().unwrap() - sp["omega"].as_f64().unwrap()).abs();
            let dx = amax_diff(&floats(&first["state"]), &floats(&sp["data"]["state"]));
            assert!(
                dw <= switch_delta && dx <= switch_delta,
                "branch {k} starts {dw:e} in W, {dx:e} in state from its doubling"
            );
        } else if let Some(k) = d["reached_by"].as_u64() {
            // a sibling merged back into the parent here
            let sib = &branches[k as usize];
            let last = sib["points"].as_array().unwrap().last().unwrap();
            let dw = (last["omega"].as_f64().unwrap() - sp["omega"].as_f64().unwrap()).abs();
            assert!(dw <= switch_delta, "{dw:e}");
            assert_eq!(sib["status"], "period_reduced");
        } else {
            assert!(
                d["skipped"].as_str().unwrap().contains("depth"),
                "a doubling left without a branch: {d}"
            );
            assert_eq!(parent["level"], 2);
        }
    }
    assert!(children >= 3, "{}", doc["doublings"]);

    // the period-4 branch starts at a doubling of a period-2 branch
    let p4 = branches.iter().find(|b| b["period"] == 4).unwrap();
    let parent = &branches[p4["parent"].as_u64().unwrap() as usize];
    assert_eq!(parent["period"], 2);
    let sp = &parent["special_points"][p4["parent_special"].as_u64().unwrap() as usize];
    assert_eq!(sp["kind"], "period_doubling");
    assert!(
        (sp["omega"].as_f64().unwrap() - 1.1609).abs() < 1e-3,
        "{sp}"
    );

    // the switched branches' orbits: fixed points of the reference's k-period map, not
    // of its k/2-period map (away from where they merge with their parent)
    let mut checked = 0;
    for b in branches.iter().filter(|b| b["period"] != 1) {
        let k = b["period"].as_u64().unwrap() as usize;
        let pts = b["points"].as_array().unwrap();
        let w_pd = b["switched_from"]["omega"].as_f64().unwrap();
        let w_end = pts.last().unwrap()["omega"].as_f64().unwrap();
        for pt in pts.iter().step_by((pts.len() / 5).max(1)) {
            let w = pt["omega"].as_f64().unwrap();
            let x = floats(&pt["state"]);
            let m = Model::of(&case_params(
                "paper/fig04.json",
                &[("eps", 0.4), ("omega", w)],
            ));
            let res = |per: usize| amax_diff(&m.map(&x, per, STEPS), &x);
            let scale = 1.0 + x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert!(
                res(k) < 1e-6 * scale,
                "period {k}, W {w}: {k}-period residual {:e}",
                res(k)
            );
            let merging = b["status"] == "period_reduced" && (w - w_end).abs() < 2e-3;
            if (w - w_pd).abs() > 2e-3 && !merging {
                assert!(
                    res(k / 2) > 1e-3,
                    "period {k}, W {w}: a period-{} orbit ({:e})",
                    k / 2,
                    res(k / 2)
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 8, "{checked}");
}

#[test]
fn cascade_document_matches_its_schema() {
    let doc = cascade_doc();
    assert_schema(
        "cascade",
        &doc,
        &[
            ("no `doublings`", &|v| {
                v.as_object_mut().unwrap().remove("doublings");
            }),
            ("a branch without its level", &|v| {
                v["branches"][1].as_object_mut().unwrap().remove("level");
            }),
            ("a branch of an unknown status", &|v| {
                v["branches"][1]["status"] = json!("merged")
            }),
            ("a depth of 9", &|v| v["depth"] = json!(9)),
            ("a jump without its branch", &|v| {
                v["jumps"][0].as_object_mut().unwrap().remove("branch");
            }),
        ],
    );
}

#[test]
fn cascade_bad_input_exits_2_naming_the_flag() {
    let c = case("fig04.json");
    for (extra, want) in [
        (vec!["--cascade", "0"], "--cascade 0"),
        (vec!["--cascade", "9"], "--cascade 9"),
        (vec!["--cascade", "3", "--from-pd", "1.4"], "--from-pd"),
        (vec!["--cascade", "4", "--period", "4"], "--cascade 4"),
        (vec!["--svg", "/tmp/never-written.svg"], "--cascade"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
            .args(["branch", &c, "--from", "0.2", "--to", "2.0"])
            .args(&extra)
            .output()
            .expect("geardyn runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: {err}");
    }
}

/// The cascade's jumps: those of the period-1 branch are `geardyn jumps`' (number for
/// number); the down-sweep jump off the period-2 branch at its fold W = 0.8481 lands on
/// the period-1 orbit that the reference finds by marching from the fold orbit at the
/// landing W (coarse RK4 steps) and polishing by its own Newton: same `p_a`, stable.
#[test]
fn cascade_jumps_onto_and_off_period_two() {
    let doc = cascade_doc();
    let c = case("fig04.json");
    let plain = json_of(&[
        "jumps", &c, "--set", "eps=0.4", "--from", "0.2", "--to", "2.0",
    ]);
    let jumps = doc["jumps"].as_array().unwrap();
    let of = |b: u64| -> Vec<Value> {
        jumps
            .iter()
            .filter(|j| j["branch"] == b)
            .map(|j| {
                let mut j = j.clone();
                let o = j.as_object_mut().unwrap();
                o.remove("branch");
                o.remove("period");
                j
            })
            .collect()
    };
    assert_eq!(of(0), *plain["jumps"].as_array().unwrap());
    let branches = doc["branches"].as_array().unwrap();
    let mut landed = 0;
    for j in jumps.iter().filter(|j| j["period"] == 2) {
        let b = &branches[j["branch"].as_u64().unwrap() as usize];
        let fold = b["special_points"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["kind"] == "fold" && s["omega"] == j["omega"])
            .expect("the jump's fold");
        assert_ne!(fold["data"]["stable_before"], fold["data"]["stable_after"]);
        let Some(k) = j["period_after"].as_u64() else {
            continue;
        };
        let w = j["omega_after"].as_f64().unwrap();
        let m = Model::of(&case_params(
            "paper/fig04.json",
            &[("eps", 0.4), ("omega", w)],
        ));
        let x0 = floats(&fold["data"]["state"]);
        let marched = m.run(&x0, 3000, 400).end;
        let (xr, mono) = m.fixed_point(&marched, k as usize, STEPS);
        let amp = m.run(&xr, k as usize, STEPS).amp(0);
        let p_a = j["p_a_after"].as_f64().unwrap();
        assert!(
            (amp - p_a).abs() < 1e-6,
            "jump at W {}: lands at p_a {p_a}, the reference at {amp}",
            j["omega"]
        );
        let mu = crate::brute_ref::eigenvalues(&mono)
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max);
        assert!(mu < 1.0, "the reference's landing orbit is unstable: {mu}");
        landed += 1;
    }
    assert!(landed >= 1, "{}", doc["jumps"]);
}
