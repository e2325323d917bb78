//! The output formats end to end: a real document of every command validates against
//! its JSON Schema in docs/schema/ (and the same document with a field removed,
//! renamed or of the wrong type does not); `--compact` is the same document on one
//! line; the CSV rows say exactly the JSON's numbers (one row per point, cell, sample);
//! the tables name the JSON's jumps and special points; shards and merges keep JSON.
//!
//! The validator (`tests/schema_check/`) implements the JSON Schema keywords the schema files use
//! (draft 2020-12) and refuses any other keyword, so a schema can never say more than
//! is checked. (The schema files were also checked once with Python's `jsonschema`
//! 4.26, `Draft202012Validator`: valid schemas, the same documents valid.)

use crate::schema_check::*;
use serde_json::{json, Value};

#[test]
fn the_validator_catches_what_its_keywords_say() {
    let s = json!({
        "$defs": {"pair": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}},
        "type": "object",
        "properties": {"a": {"type": "integer"}, "b": {"$ref": "#/$defs/pair"}, "c": {"enum": ["x"]}},
        "required": ["a"],
        "additionalProperties": false
    });
    assert!(errors(&s, &json!({"a": 1, "b": [1.5, 2], "c": "x"})).is_empty());
    for bad in [
        json!({}),
        json!({"a": 1.5}),
        json!({"a": 1, "b": [1]}),
        json!({"a": 1, "b": [1, 2, 3]}),
        json!({"a": 1, "b": ["1", 2]}),
        json!({"a": 1, "c": "y"}),
        json!({"a": 1, "d": 0}),
        json!([1]),
    ] {
        assert!(!errors(&s, &bad).is_empty(), "{bad} passes");
    }
    // oneOf: exactly one branch
    let one = json!({"oneOf": [{"type": "integer"}, {"type": "number"}, {"type": "string"}]});
    assert!(errors(&one, &json!("x")).is_empty());
    assert!(errors(&one, &json!(1.5)).is_empty());
    assert!(!errors(&one, &json!(1)).is_empty(), "two branches match");
    assert!(!errors(&one, &json!(null)).is_empty(), "no branch matches");
    let unknown = json!({"type": "object", "patternProperties": {}});
    assert!(
        !errors(&unknown, &json!({})).is_empty(),
        "an unknown keyword is refused"
    );
}

#[test]
fn simulate_document_matches_its_schema() {
    for (file, sets) in [
        ("fig04.json", ["eps=0.2", "omega=0.9"]),
        ("fig11.json", ["omega=1.3", "eps=0.2"]),
    ] {
        let doc = json_of(&[
            "simulate",
            &case(file),
            "--set",
            sets[0],
            "--set",
            sets[1],
            "--periods",
            "1",
            "--samples",
            "8",
            "--format",
            "json",
        ]);
        assert_schema(
            "simulate",
            &doc,
            &[
                ("no `steady`", &|v| remove(v, "steady")),
                ("`p_a` renamed", &|v| rename(&mut v["steady"], "p_a", "pa")),
                ("a string period", &|v| v["steady"]["period"] = json!("1")),
                ("version 9", &|v| v["schema"]["version"] = json!(9)),
                ("an unknown contact", &|v| {
                    v["steady"]["contact"] = json!("rattle")
                }),
            ],
        );
    }
}

#[test]
fn sweep_document_matches_its_schema_and_its_csv_has_its_numbers() {
    let args = [
        "sweep",
        &case("fig04.json"),
        "--set",
        "eps=0.2",
        "--from",
        "0.7",
        "--to",
        "0.8",
        "--step",
        "0.05",
    ];
    let doc = json_of(&args);
    assert_schema(
        "sweep",
        &doc,
        &[
            ("no `grid`", &|v| remove(v, "grid")),
            ("a point without `omega`", &|v| {
                remove(&mut v["up"][0], "omega")
            }),
            ("`solver.flow.tol` renamed", &|v| {
                rename(&mut v["solver"]["flow"], "tol", "tolerance")
            }),
            ("`options` added (solver twice)", &|v| {
                v["options"] = v["solver"].clone()
            }),
        ],
    );
    let csv = stdout_ok(&[&args[..], &["--format", "csv"]].concat());
    let lines: Vec<&str> = csv.lines().collect();
    let head: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| col_of(&head, name);
    let points: Vec<(&str, &Value)> = ["up", "down"]
        .iter()
        .flat_map(|d| {
            doc[d]
                .as_array()
                .expect("points")
                .iter()
                .map(move |p| (*d, p))
        })
        .collect();
    assert_eq!(lines.len(), 1 + points.len(), "one row per point: {csv}");
    for (row, (dir, p)) in lines[1..].iter().zip(&points) {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), head.len(), "{row}");
        assert_eq!(cells[col("direction")], *dir);
        for k in ["omega", "p_a", "p_rms", "dynamic_factor"] {
            let x: f64 = cells[col(k)].parse().expect("a number");
            assert_eq!(x, p[k].as_f64().expect("number"), "{k} in {row}");
        }
        assert_eq!(
            cells[col("contact")],
            p["contact"].as_str().expect("contact")
        );
    }
}

#[test]
fn branch_document_matches_its_schema_with_one_solver_block() {
    let doc = json_of(&["branch", &case("fig04.json"), "--set", "eps=0.2"]);
    assert_eq!(doc["schema"]["version"], 2);
    assert!(
        doc["options"].get("flow").is_none() && doc["options"].get("steady").is_none(),
        "options repeat the solver: {}",
        doc["options"]
    );
    assert!(doc["solver"]["flow"].is_object() && doc["solver"]["steady"].is_object());
    assert_schema(
        "branch",
        &doc,
        &[
            ("the old `options.flow`", &|v| {
                v["options"]["flow"] = v["solver"]["flow"].clone()
            }),
            ("no `special_points`", &|v| remove(v, "special_points")),
            ("a point without its parameter", &|v| {
                remove(&mut v["points"][3], "omega")
            }),
            ("a multiplier of 3 parts", &|v| {
                v["points"][0]["multipliers"][0] = json!([1, 0, 0])
            }),
            ("`stable` a string", &|v| {
                v["points"][1]["stable"] = json!("yes")
            }),
        ],
    );
    // a branch in another parameter validates too: the parameter's key is its name
    let eps = json_of(&[
        "branch",
        &case("fig04.json"),
        "--param",
        "eps",
        "--from",
        "0",
        "--to",
        "0.3",
        "--set",
        "omega=0.7",
    ]);
    assert!(errors(&schema("branch"), &eps).is_empty());

    let csv = stdout_ok(&[
        "branch",
        &case("fig04.json"),
        "--set",
        "eps=0.2",
        "--format",
        "csv",
    ]);
    let lines: Vec<&str> = csv.lines().collect();
    let head: Vec<&str> = lines[0].split(',').collect();
    let points = doc["points"].as_array().expect("points");
    assert_eq!(lines.len(), 1 + points.len());
    assert_eq!(head[0], "omega");
    let col = |name: &str| col_of(&head, name);
    for (row, p) in lines[1..].iter().zip(points) {
        let cells: Vec<&str> = row.split(',').collect();
        let num = |k: &str| cells[col(k)].parse::<f64>().expect(k);
        let m = &p["multipliers"];
        for (k, mu) in m.as_array().expect("multipliers").iter().enumerate() {
            let (re, im) = (mu[0].as_f64().expect("re"), mu[1].as_f64().expect("im"));
            assert_eq!(num(&format!("mu{}_re", k + 1)), re);
            assert_eq!(num(&format!("mu{}_im", k + 1)), im);
            assert_eq!(num(&format!("mu{}_abs", k + 1)), re.hypot(im));
        }
        assert_eq!(num("omega"), p["omega"].as_f64().expect("omega"));
        assert_eq!(cells[col("stable")], p["stable"].to_string());
    }
    let table = stdout_ok(&[
        "branch",
        &case("fig04.json"),
        "--set",
        "eps=0.2",
        "--format",
        "table",
    ]);
    for sp in doc["special_points"].as_array().expect("special points") {
        let w = format!("{:.10}", sp["omega"].as_f64().expect("omega"));
        assert!(
            table
                .lines()
                .any(|l| l.contains(sp["kind"].as_str().expect("kind")) && l.contains(&w)),
            "special point {} at {w} not in\n{table}",
            sp["kind"]
        );
    }
}

#[test]
fn jumps_documents_match_their_schema_and_table() {
    let one = json_of(&["jumps", &case("fig04.json"), "--set", "eps=0.2"]);
    let all = json_of(&["jumps", &case("fig04.json"), "--all-eps"]);
    for doc in [&one, &all] {
        assert_schema(
            "jumps",
            doc,
            &[
                ("no `jumps`", &|v| remove(v, "jumps")),
                ("`from` a string", &|v| v["from"] = json!("0.2")),
                ("no `solver`", &|v| remove(v, "solver")),
            ],
        );
    }
    let j = &one["jumps"][0];
    let mut bad = one.clone();
    rename(&mut bad["jumps"][0], "p_a_after", "p_a_post");
    assert!(
        !errors(&schema("jumps"), &bad).is_empty(),
        "a renamed jump field passes"
    );
    assert_eq!(one["jumps"].as_array().map(Vec::len), Some(2), "{one}");

    let table = stdout_ok(&[
        "jumps",
        &case("fig04.json"),
        "--set",
        "eps=0.2",
        "--format",
        "table",
    ]);
    for j in one["jumps"].as_array().expect("jumps") {
        let w = format!("{:.10}", j["omega"].as_f64().expect("omega"));
        assert!(table.contains(&w), "{w} not in\n{table}");
    }
    assert!(table.contains(j["kind"].as_str().expect("kind")));

    let csv = stdout_ok(&["jumps", &case("fig04.json"), "--all-eps", "--format", "csv"]);
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("eps,kind,omega,"), "{}", lines[0]);
    let rows: Vec<(f64, f64)> = all["by_eps"]
        .as_array()
        .expect("by_eps")
        .iter()
        .flat_map(|e| {
            let eps = e["eps"].as_f64().expect("eps");
            e["jumps"]
                .as_array()
                .expect("jumps")
                .iter()
                .map(move |j| (eps, j["omega"].as_f64().expect("W")))
        })
        .collect();
    assert_eq!(lines.len(), 1 + rows.len());
    for (line, (eps, w)) in lines[1..].iter().zip(rows) {
        let cells: Vec<f64> = line
            .split(',')
            .take(3)
            .filter_map(|c| c.parse().ok())
            .collect();
        assert_eq!(cells, [eps, w], "{line}");
    }
}

#[test]
fn floquet_map_document_matches_its_schema_and_csv() {
    let args = [
        "floquet-map",
        &case("fig03.json"),
        "--omega",
        "0.5:2.5:5",
        "--eps",
        "0:1:4",
    ];
    let doc = json_of(&args);
    assert_eq!(doc["schema"]["version"], 2);
    assert!(doc.get("settings").is_none(), "settings repeat options");
    assert_schema(
        "floquet_map",
        &doc,
        &[
            ("the old `settings`", &|v| {
                v["settings"] = v["options"].clone()
            }),
            ("no `spectral_radius`", &|v| remove(v, "spectral_radius")),
            ("an axis of strings", &|v| v["omega"] = json!(["0.5"])),
        ],
    );
    let csv = stdout_ok(&[&args[..], &["--format", "csv"]].concat());
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "i,j,omega,eps,spectral_radius");
    assert_eq!(lines.len(), 1 + 5 * 4);
    for line in &lines[1..] {
        let c: Vec<&str> = line.split(',').collect();
        let (i, j): (usize, usize) = (c[0].parse().expect("i"), c[1].parse().expect("j"));
        assert_eq!(c[2].parse::<f64>().ok(), doc["omega"][i].as_f64());
        assert_eq!(c[3].parse::<f64>().ok(), doc["eps"][j].as_f64());
        assert_eq!(
            c[4].parse::<f64>().ok(),
            doc["spectral_radius"][j][i].as_f64()
        );
    }
}

/// The index of column `name` in a CSV header.
fn col_of(head: &[&str], name: &str) -> usize {
    head.iter().position(|h| *h == name).expect(name)
}

#[test]
fn chart_document_matches_its_schema_and_csv() {
    let args = [
        "chart",
        &case("fig04.json"),
        "--x",
        "omega:0.6:0.9",
        "--y",
        "eps:0.1:0.2",
        "--grid",
        "3:2",
    ];
    let doc = json_of(&args);
    assert_eq!(doc["schema"]["version"], 4);
    let branch = &doc["options"]["curve_options"]["branch"];
    assert!(
        branch.get("flow").is_none() && branch.get("steady").is_none(),
        "{branch}"
    );
    assert_schema(
        "chart",
        &doc,
        &[
            ("no `rows`", &|v| remove(v, "rows")),
            ("a cell without `contact`", &|v| {
                remove(&mut v["rows"][0]["cells"][0], "contact")
            }),
            ("a cell without `attractors`", &|v| {
                remove(&mut v["rows"][0]["cells"][0], "attractors")
            }),
            ("an attractor without `reached_from`", &|v| {
                remove(
                    &mut v["rows"][0]["cells"][0]["attractors"][0],
                    "reached_from",
                )
            }),
            ("a curve kind renamed", &|v| {
                rename(&mut v["curves"]["curves"][0], "kind", "type")
            }),
            ("the old curve flow options", &|v| {
                v["options"]["curve_options"]["branch"]["flow"] = v["solver"]["flow"].clone()
            }),
        ],
    );
    let csv = stdout_ok(&[&args[..], &["--format", "csv"]].concat());
    let lines: Vec<&str> = csv.lines().collect();
    let head: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(
        head[..8],
        ["record", "i", "j", "curve", "kind", "point", "omega", "eps"]
    );
    let count = |r: &str| {
        lines
            .iter()
            .filter(|l| l.starts_with(&format!("{r},")))
            .count()
    };
    assert_eq!(count("cell"), 3 * 2);
    // one `attractor` row per attractor of a cell, right after its cell's row
    let cells: Vec<&Value> = doc["rows"]
        .as_array()
        .expect("rows")
        .iter()
        .flat_map(|r| r["cells"].as_array().expect("cells"))
        .collect();
    let found: Vec<&Value> = cells
        .iter()
        .flat_map(|c| c["attractors"].as_array().expect("attractors"))
        .collect();
    assert!(found.len() >= cells.len(), "every cell has an attractor");
    assert_eq!(count("attractor"), found.len());
    let row = lines
        .iter()
        .position(|l| l.starts_with("attractor,"))
        .expect("an attractor row");
    assert!(lines[row - 1].starts_with("cell,"), "{}", lines[row - 1]);
    let c: Vec<&str> = lines[row].split(',').collect();
    assert_eq!(
        c[col_of(&head, "p_a")].parse::<f64>().ok(),
        found[0]["p_a"].as_f64()
    );
    assert_eq!(
        c[col_of(&head, "reached_from")],
        found[0]["reached_from"]
            .as_array()
            .expect("reached_from")
            .iter()
            .map(|s| s.as_str().expect("a start's name"))
            .collect::<Vec<_>>()
            .join(";")
    );
    let curves = doc["curves"]["curves"].as_array().expect("curves");
    let points: usize = curves
        .iter()
        .map(|c| c["points"].as_array().map_or(0, Vec::len))
        .sum();
    assert!(points > 0, "the chart has curves");
    assert_eq!(count("curve"), points);
    let col = |name: &str| col_of(&head, name);
    let first = lines
        .iter()
        .find(|l| l.starts_with("curve,"))
        .expect("a curve row");
    let c: Vec<&str> = first.split(',').collect();
    assert_eq!(c[col("kind")], curves[0]["kind"].as_str().expect("kind"));
    assert_eq!(
        c[col("omega")].parse::<f64>().ok(),
        curves[0]["points"][0][0].as_f64()
    );
    assert_eq!(
        c[col("eps")].parse::<f64>().ok(),
        curves[0]["points"][0][1].as_f64()
    );
}

#[test]
fn compact_is_the_same_document_on_one_line() {
    let args = ["jumps", &case("fig04.json"), "--set", "eps=0.2"];
    let pretty = stdout_ok(&args);
    let compact = stdout_ok(&[&args[..], &["--compact"]].concat());
    assert_eq!(compact.lines().count(), 1);
    assert!(compact.len() < pretty.len());
    let (a, b): (Value, Value) = (
        serde_json::from_str(&pretty).expect("JSON"),
        serde_json::from_str(&compact).expect("JSON"),
    );
    assert_eq!(a, b);
    // piped without --format: JSON, as every script expects
    assert!(pretty.starts_with('{'));
}

#[test]
fn out_gets_the_chosen_format() {
    let out = scratch("sweep.csv");
    let o = out.display().to_string();
    let args = [
        "sweep",
        &case("fig04.json"),
        "--from",
        "0.7",
        "--to",
        "0.8",
        "--step",
        "0.05",
        "--direction",
        "up",
    ];
    stdout_ok(&[&args[..], &["--format", "csv", "--out", &o]].concat());
    let file = std::fs::read_to_string(&out).expect("the CSV is written");
    assert_eq!(file, stdout_ok(&[&args[..], &["--format", "csv"]].concat()));
    assert_eq!(file.lines().count(), 1 + 3);
}

#[test]
fn a_merged_sweep_writes_the_csv_of_one_run() {
    let args = [
        "sweep",
        &case("fig04.json"),
        "--set",
        "eps=0.2",
        "--from",
        "0.7",
        "--to",
        "0.8",
        "--step",
        "0.05",
    ];
    let mut shards = Vec::new();
    for k in ["1/2", "2/2"] {
        let path = scratch(&format!("shard-{}.json", &k[..1]));
        let p = path.display().to_string();
        stdout_ok(&[&args[..], &["--shard", k, "--out", &p]].concat());
        shards.push(p);
    }
    let merged = stdout_ok(&["merge", &shards[0], &shards[1], "--format", "csv"]);
    assert_eq!(
        merged,
        stdout_ok(&[&args[..], &["--format", "csv"]].concat())
    );
    let table = stdout_ok(&["merge", &shards[0], &shards[1], "--format", "table"]);
    assert!(table.starts_with("geardyn.sweep:"), "{table}");
}

#[test]
fn format_conflicts_are_bad_input() {
    let fig04 = case("fig04.json");
    for (args, needle) in [
        (
            vec!["jumps", &fig04, "--format", "csv", "--compact"],
            "--compact",
        ),
        (
            vec!["jumps", &fig04, "--markdown", "--format", "table"],
            "--markdown",
        ),
        (
            vec!["sweep", &fig04, "--shard", "1/2", "--format", "csv"],
            "--shard",
        ),
    ] {
        let out = geardyn(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let out = geardyn(&["jumps", &fig04, "--format", "xml"]);
    assert_eq!(out.status.code(), Some(2), "clap refuses an unknown format");
}
