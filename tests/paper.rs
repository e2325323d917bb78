//! `geardyn paper 4` end to end on a coarse grid: exit 0, the JSON has the figure's
//! curves (sweeps up and down, the branch and its jumps for every eps), the SVG exists.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

#[test]
fn paper_fig04_writes_json_and_svg() {
    let dir = std::env::temp_dir().join(format!("geardyn-paper-{}", std::process::id()));
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(["paper", "4", "--step", "0.05", "--out"])
        .arg(&dir)
        .arg("--data")
        .arg(&data)
        .output()
        .expect("the geardyn binary runs");
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("fig04.json")).expect("fig04.json written");
    let doc: Value = serde_json::from_str(&text).expect("fig04.json parses");
    assert_eq!(doc["schema"]["name"], "geardyn.paper");
    assert_eq!(doc["figure"], 4);
    for key in ["params", "solver", "status", "omega_range", "step", "plots"] {
        assert!(doc.get(key).is_some(), "missing key {key}");
    }
    let curves = doc["curves"].as_array().expect("curves");
    assert_eq!(curves.len(), 4, "one curve family per eps of Fig. 4");
    for c in curves {
        let n = |k: &str| c[k].as_array().map_or(0, Vec::len);
        assert_eq!(n("up"), 37, "{}: up sweep 0.2..2.0 step 0.05", c["label"]);
        assert_eq!(n("down"), 37, "{}: down sweep", c["label"]);
        assert!(c["up"][0]["p_a"].is_number());
        let branch = &c["branch"];
        assert!(
            branch["points"].as_array().is_some_and(|p| p.len() > 10),
            "{}: branch points",
            c["label"]
        );
        assert!(branch["points"][0]["stable"].is_boolean());
        assert!(n("jumps") >= 2, "{}: jump up and jump down", c["label"]);
    }
    let svg = std::fs::read_to_string(dir.join("fig04.svg")).expect("fig04.svg written");
    assert!(svg.contains("<svg"));
    let _ = std::fs::remove_dir_all(&dir);
}
