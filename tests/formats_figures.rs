//! The documents of `basins`, `paper N` (figNN.json, the gear-pair figures and the
//! physical-unit ones) and `paper N --bifurcation` (figNN-bifurcation.json) validate
//! against their JSON Schemas in docs/schema/, and the same documents with a field
//! removed, renamed or of the wrong type do not; a merged basin map is the basins
//! document of one run.

use crate::schema_check::*;
use serde_json::{json, Value};

fn read(path: &std::path::Path) -> Value {
    let text = std::fs::read_to_string(path).expect("the document is written");
    serde_json::from_str(&text).expect("JSON")
}

#[test]
fn basins_documents_match_their_schema_and_a_merge_is_one_run() {
    let fig04 = case("fig04.json");
    // the window from the branch (with `branch_orbits`)
    let picked = json_of(&[
        "basins", &fig04, "--set", "eps=0.2", "--omega", "0.7", "--grid", "5:4",
    ]);
    assert_eq!(picked["options"]["window"], "branch");
    assert!(picked["branch_orbits"].is_array());
    assert_schema(
        "basins",
        &picked,
        &[
            ("no `attractors`", &|v| remove(v, "attractors")),
            ("`fraction` renamed", &|v| {
                rename(&mut v["attractors"][0], "fraction", "share")
            }),
            ("a grid of strings", &|v| v["grid"][0][0] = json!("0")),
            ("an unknown window", &|v| {
                v["options"]["window"] = json!("auto")
            }),
            ("a branch orbit without `stable`", &|v| {
                remove(&mut v["branch_orbits"][0], "stable")
            }),
            ("a point without its orbit", &|v| {
                remove(&mut v["rows"][0]["points"][0], "orbit")
            }),
        ],
    );
    // a given window, in shards, merged: the same document as one run, and valid
    let args = [
        "basins",
        &fig04,
        "--set",
        "eps=0.2",
        "--omega",
        "0.7",
        "--x",
        "p:-1:2:4",
        "--y",
        "dp:-1:1:3",
    ];
    let one = json_of(&args);
    assert_eq!(one["options"]["window"], "given");
    assert!(errors(&schema("basins"), &one).is_empty());
    let mut shards = Vec::new();
    for k in ["1/2", "2/2"] {
        let path = scratch(&format!("basins-{}.json", &k[..1]));
        let p = path.display().to_string();
        stdout_ok(&[&args[..], &["--shard", k, "--out", &p]].concat());
        let shard = read(&path);
        assert!(shard["attractors"].is_null() && shard["shard"]["n"] == 2);
        let errs = errors(&schema("basins"), &shard);
        assert!(errs.is_empty(), "a shard is a basins document: {errs:?}");
        shards.push(p);
    }
    let merged: Value =
        serde_json::from_str(&stdout_ok(&["merge", &shards[0], &shards[1]])).expect("JSON");
    assert_eq!(merged, one, "the merge is the document of one run");

    // the CSV: one row per start, with the JSON's numbers; the table: the attractors
    let csv = stdout_ok(&[&args[..], &["--format", "csv"]].concat());
    let lines: Vec<&str> = csv.lines().collect();
    let head: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(head[..5], ["i", "j", "p", "dp", "attractor"]);
    let col = |name: &str| head.iter().position(|h| *h == name).expect(name);
    assert_eq!(lines.len(), 1 + 4 * 3);
    for line in &lines[1..] {
        let c: Vec<&str> = line.split(',').collect();
        let (i, j): (usize, usize) = (c[0].parse().expect("i"), c[1].parse().expect("j"));
        let point = &one["rows"][j]["points"][i];
        assert_eq!(
            c[col("attractor")].parse::<u64>().ok(),
            one["grid"][j][i].as_u64()
        );
        assert_eq!(c[col("p_a")].parse::<f64>().ok(), point["p_a"].as_f64());
        assert_eq!(
            c[col("contact")],
            point["contact"].as_str().expect("contact")
        );
        assert_eq!(
            c[col("dp")].parse::<f64>().ok(),
            one["rows"][j]["y"].as_f64()
        );
        let x = -1.0 + 3.0 * i as f64 / 3.0;
        assert!(
            (c[col("p")].parse::<f64>().expect("p") - x).abs() < 1e-15,
            "{line}"
        );
    }
    let table = stdout_ok(&[&args[..], &["--format", "table"]].concat());
    assert!(table.starts_with("geardyn.basins:"), "{table}");
    for a in one["attractors"].as_array().expect("attractors") {
        let share = format!("{:.1}%", 100.0 * a["fraction"].as_f64().expect("fraction"));
        assert!(table.contains(&share), "{share} not in\n{table}");
    }
}

/// Run `geardyn paper ARGS --out DIR` and read DIR/FILE.
fn paper(args: &[&str], dir: &str, file: &str) -> Value {
    let out = scratch(dir);
    let o = out.display().to_string();
    let run = geardyn(&[&["paper"], args, &["--out", &o]].concat());
    assert!(
        run.status.success(),
        "paper {args:?}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    read(&out.join(file))
}

#[test]
fn paper_figure_documents_match_their_schema() {
    // a backlash figure with branches and jumps (sweeps at a coarse step)
    let fig04 = paper(&["4", "--step", "0.1"], "paper-4", "fig04.json");
    assert!(fig04["curves"][1]["branch"]["points"].is_array());
    assert!(fig04["curves"][1]["jumps"].is_array());
    assert_schema(
        "paper",
        &fig04,
        &[
            ("no `figure`", &|v| remove(v, "figure")),
            ("a curve's `label` renamed", &|v| {
                rename(&mut v["curves"][0], "label", "name")
            }),
            ("a branch point's `stable` a string", &|v| {
                v["curves"][1]["branch"]["points"][0]["stable"] = json!("yes")
            }),
            ("a jump without `omega`", &|v| {
                remove(&mut v["curves"][1]["jumps"][0], "omega")
            }),
            ("an unknown status", &|v| v["status"] = json!("done")),
            ("a physical figure's field", &|v| {
                v["x_axis"] = json!("speed_rpm")
            }),
        ],
    );
    // the time histories of Fig. 5, and the linear system of Fig. 3 (down is up)
    let fig05 = paper(&["5"], "paper-5", "fig05.json");
    assert!(fig05["histories"].as_array().is_some_and(|h| !h.is_empty()));
    assert_schema(
        "paper",
        &fig05,
        &[("a history without `p`", &|v| {
            remove(&mut v["histories"][0], "p")
        })],
    );
    let fig03 = paper(&["3", "--step", "0.1"], "paper-3", "fig03.json");
    assert_eq!(fig03["curves"][0]["down_is_up"], true);
    assert!(errors(&schema("paper"), &fig03).is_empty());
}

#[test]
fn physical_figure_documents_match_the_paper_schema() {
    let fig15 = paper(&["15", "--step", "0.2"], "paper-15", "fig15.json");
    assert_eq!(fig15["x_axis"], "speed_rpm");
    assert_schema(
        "paper",
        &fig15,
        &[
            ("no `conversion`", &|v| remove(v, "conversion")),
            ("an unknown agreement", &|v| {
                v["comparison"]["rows"][0]["agreement"] = json!("close")
            }),
            ("a point without `speed_rpm`", &|v| {
                remove(&mut v["curves"][0]["up"][0], "speed_rpm")
            }),
            ("`teeth` of three", &|v| {
                v["conversion"]["teeth"] = json!([1, 2, 3])
            }),
            ("a figure's `plots`", &|v| v["plots"] = json!(["p_a"])),
        ],
    );
}

#[test]
fn bifurcation_documents_match_their_schema() {
    let doc = paper(
        &["11", "--bifurcation", "1.3:1.9:0.3"],
        "paper-11-bifurcation",
        "fig11-bifurcation.json",
    );
    assert_eq!(doc["schema"]["name"], "geardyn.bifurcation");
    assert!(doc["diagrams"][0]["points"][0]["samples"].is_array());
    assert_schema(
        "bifurcation",
        &doc,
        &[
            ("no `diagrams`", &|v| remove(v, "diagrams")),
            ("an unknown classification", &|v| {
                v["diagrams"][0]["points"][0]["classification"]["kind"] = json!("strange")
            }),
            ("`samples` renamed", &|v| {
                rename(&mut v["diagrams"][0]["points"][0], "samples", "poincare")
            }),
            ("`omega` a number", &|v| v["omega"] = json!(1.3)),
        ],
    );
}
