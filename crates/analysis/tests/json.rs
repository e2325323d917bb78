//! The serialised output of `branch` and `jumps`, and a partial branch that reports its
//! failure instead of panicking.

mod common;

use geardyn_analysis::{branch, jumps, BranchOptions};

#[test]
fn branch_json_has_the_documented_keys() {
    let params = common::fig04(0.2);
    let opts = BranchOptions::default();
    let br = branch(&params.clone().into(), "omega", 0.7, 0.8, &opts).unwrap();
    let v = serde_json::to_value(&br).unwrap();
    assert_eq!(v["status"], "completed");
    assert_eq!(v["param"], "omega");
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), br.points.len());
    for key in [
        "omega",
        "state",
        "p_a",
        "p_m",
        "p_max",
        "p_min",
        "multipliers",
        "stable",
        "contact",
    ] {
        assert!(pts[0].get(key).is_some(), "point key {key}: {}", pts[0]);
    }
    assert_eq!(pts[0]["multipliers"][0].as_array().unwrap().len(), 2);
    let sp = v["special_points"].as_array().unwrap();
    assert!(!sp.is_empty());
    let kinds: Vec<&str> = sp.iter().map(|s| s["kind"].as_str().unwrap()).collect();
    assert!(
        kinds.contains(&"fold") && kinds.contains(&"grazing"),
        "{kinds:?}"
    );
    for s in sp {
        assert!(s["omega"].is_f64());
        assert!(s["data"]["contact"].is_string());
        assert!(s["data"]["p_a"].is_f64());
    }

    // another parameter is keyed by its name
    let mut p = params.clone();
    p.set("omega", 1.2).unwrap();
    let br = branch(&p.clone().into(), "eps", 0.2, 0.25, &opts).unwrap();
    let v = serde_json::to_value(&br).unwrap();
    assert!(v["points"][0]["eps"].is_f64(), "{}", v["points"][0]);
    assert!(v["points"][0].get("omega").is_none());
}

#[test]
fn jumps_json() {
    let params = common::fig04(0.2);
    let j = jumps(&params.clone().into(), 0.5, 0.9, &BranchOptions::default()).unwrap();
    let v = serde_json::to_value(&j).unwrap();
    let list = v["jumps"].as_array().unwrap();
    assert_eq!(list.len(), 2);
    assert_eq!(list[0]["kind"], "up_sweep");
    assert_eq!(list[1]["kind"], "down_sweep");
    for e in list {
        for key in ["omega", "p_a_before", "p_a_after"] {
            assert!(e[key].is_f64(), "{key}");
        }
    }
}

#[test]
fn a_branch_that_cannot_proceed_reports_failure() {
    let params = common::fig04(0.2);
    let mut opts = BranchOptions::default();
    // an engine that refuses more than one crossing per period cannot pass the grazing
    // at W = 0.7303 (two crossings per period beyond it)
    opts.flow.max_crossings_per_period = 1;
    let br = branch(&params.clone().into(), "omega", 0.3, 2.0, &opts).unwrap();
    let v = serde_json::to_value(&br).unwrap();
    assert_eq!(v["status"], "failed", "{}", v["status"]);
    assert!(
        v["reason"].as_str().unwrap().contains("crossings"),
        "{}",
        v["reason"]
    );
    let last = v["last_param"].as_f64().unwrap();
    assert!(last > 0.6 && last < 0.7304, "{last}");
    assert!((br.points.last().unwrap().value - last).abs() < 1e-12);
}
