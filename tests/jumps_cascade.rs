//! `geardyn jumps --cascade N`: the jumps of every branch of the period-doubling cascade
//! of Fig. 4 at eps = 0.4 over W 0.2..2.0. Its period-1 jumps are plain `geardyn jumps`'
//! (bit for bit), the rest are the `jumps` of `geardyn branch --cascade N`'s document in
//! its order (their physics is checked in `cascade::cascade_jumps_onto_and_off_period_two`);
//! `--cascade 1` is the plain command byte for byte; the document matches its schema; the
//! table and CSV name branch and period; bad depths exit 2, an unfinished branch exits 1.

use crate::schema_check::{assert_schema, case, geardyn, json_of, stdout_ok};
use serde_json::{json, Value};

const RANGE: [&str; 6] = ["--set", "eps=0.4", "--from", "0.2", "--to", "2.0"];

fn jumps_args<'a>(c: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["jumps", c];
    args.extend(RANGE);
    args.extend(extra);
    args
}

/// `jumps` without `branch` and `period`.
fn stripped(jumps: &[&Value]) -> Vec<Value> {
    jumps
        .iter()
        .map(|j| {
            let mut j = (*j).clone();
            let o = j.as_object_mut().unwrap();
            assert!(o.remove("branch").is_some() && o.remove("period").is_some());
            j
        })
        .collect()
}

#[test]
fn cascade_jumps_of_fig04_are_those_of_jumps_and_of_the_cascade() {
    let c = case("fig04.json");
    let doc = json_of(&jumps_args(&c, &["--cascade", "3"]));
    let plain = json_of(&jumps_args(&c, &[]));
    let mut cascade_args = vec!["branch", c.as_str()];
    cascade_args.extend(RANGE);
    cascade_args.extend(["--cascade", "3"]);
    let cascade = json_of(&cascade_args);
    assert_eq!(doc["schema"]["name"], "geardyn.jumps");
    let jumps = doc["jumps"].as_array().unwrap();

    // period 1: the plain command's jumps, the same text (shortest round trip: the same
    // bits), all off branch 0
    let p1: Vec<&Value> = jumps.iter().filter(|j| j["period"] == 1).collect();
    assert!(p1.iter().all(|j| j["branch"] == 0), "{p1:?}");
    let plain_jumps = plain["jumps"].as_array().unwrap();
    assert!(!plain_jumps.is_empty());
    assert_eq!(
        serde_json::to_string(&stripped(&p1)).unwrap(),
        serde_json::to_string(plain_jumps).unwrap()
    );

    // period 2: the cascade document's, with their branch; and the whole list in its order
    let of_period = |list: &[Value], k: u64| -> Vec<Value> {
        list.iter().filter(|j| j["period"] == k).cloned().collect()
    };
    let c_jumps = cascade["jumps"].as_array().unwrap();
    let p2 = of_period(jumps, 2);
    assert!(!p2.is_empty(), "no jump off a period-2 branch: {jumps:?}");
    assert_eq!(p2, of_period(c_jumps, 2));
    assert_eq!(jumps, c_jumps);
    // the same options, but `branch` bounds the orbits by default (max_norm), `jumps` not
    let without_max_norm = |d: &Value| {
        let mut o = d["options"].clone();
        o["cont"].as_object_mut().unwrap().remove("max_norm");
        o
    };
    assert_eq!(without_max_norm(&doc), without_max_norm(&cascade));
    assert_eq!(doc["options"], plain["options"]);

    assert_schema(
        "jumps",
        &doc,
        &[
            ("a jump's period a string", &|v| {
                v["jumps"][4]["period"] = json!("2")
            }),
            ("a jump's branch 1.5", &|v| {
                v["jumps"][4]["branch"] = json!(1.5)
            }),
            ("a jump without its kind", &|v| {
                v["jumps"][4].as_object_mut().unwrap().remove("kind");
            }),
        ],
    );

    // the table and the CSV: a branch and a period column
    let table = stdout_ok(&jumps_args(&c, &["--cascade", "3", "--format", "table"]));
    let head = table.lines().nth(1).unwrap();
    assert!(
        head.contains("branch") && head.contains("period  jump"),
        "{table}"
    );
    let csv = stdout_ok(&jumps_args(&c, &["--cascade", "3", "--format", "csv"]));
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("eps,branch,period,kind,omega,"),
        "{}",
        lines[0]
    );
    assert_eq!(lines.len(), 1 + jumps.len());
    for (line, j) in lines[1..].iter().zip(jumps) {
        let want = format!("0.4,{},{},", j["branch"], j["period"]);
        assert!(line.starts_with(&want), "{line} for {j}");
    }
}

#[test]
fn cascade_one_is_the_plain_jumps_byte_for_byte() {
    let c = case("fig04.json");
    for format in ["json", "table", "csv"] {
        let plain = stdout_ok(&jumps_args(&c, &["--format", format]));
        let one = stdout_ok(&jumps_args(&c, &["--cascade", "1", "--format", format]));
        assert_eq!(one, plain, "--format {format}");
        assert!(!plain.contains("branch"), "{plain}");
    }
}

#[test]
fn jumps_cascade_bad_input_exits_2_naming_the_flag() {
    let c = case("fig04.json");
    for (extra, want) in [
        (vec!["--cascade", "0"], "--cascade 0"),
        (vec!["--cascade", "9"], "--cascade 9"),
        (vec!["--cascade", "4", "--period", "4"], "--cascade 4"),
        (vec!["--cascade", "3", "--markdown"], "--markdown"),
    ] {
        let out = geardyn(&jumps_args(&c, &extra));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(out.stdout.is_empty(), "{extra:?}");
    }
}

/// At eps = 0.2 the leg of the period-2 bubble near W = 2 ends `failed` (see
/// docs/output.md, `geardyn.cascade`): the document is written, then exit 1 naming the
/// branch.
#[test]
fn jumps_cascade_with_an_unfinished_branch_exits_1_after_the_document() {
    let out = geardyn(&[
        "jumps",
        &case("fig04.json"),
        "--set",
        "eps=0.2",
        "--cascade",
        "2",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("jumps --cascade") && err.contains("branch 1"),
        "{err}"
    );
    let doc: Value = serde_json::from_slice(&out.stdout).expect("the document is written");
    let jumps = doc["jumps"].as_array().unwrap();
    assert!(jumps.iter().any(|j| j["period"] == 2), "{jumps:?}");
}
