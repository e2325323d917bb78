//! docs/systems.md documents every field of the gearbox format: a gearbox with every
//! field set (each stiffness waveform in turn) is serialized, and each key path it has
//! must be a row of the doc's field table; each row must be a path of the format.

use geardyn_model::Gearbox;
use serde_json::{json, Value};
use std::collections::BTreeSet;

/// Every key path of `v` in the doc's notation (`meshes[].coordinate.<dof>`).
fn paths(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.insert(p.clone());
                match k.as_str() {
                    "coordinate" => {
                        out.insert(format!("{p}.<dof>"));
                    }
                    "loads" => {
                        for load in x.as_object().unwrap().values() {
                            out.insert(format!("{p}.<dof>"));
                            paths(load, &format!("{p}.<dof>"), out);
                        }
                    }
                    _ => paths(x, &p, out),
                }
            }
        }
        Value::Array(a) => {
            for x in a.iter().filter(|x| x.is_object()) {
                paths(x, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

fn full(variation: Value) -> Gearbox {
    let v = json!({
        "omega": 1.0,
        "dofs": ["a", "b"],
        "mass": [[1.0, 0.1], [0.1, 2.0]],
        "damping": [[0.01, 0.0], [0.0, 0.01]],
        "modal_damping": [0.01, 0.02],
        "springs": [{"name": "s", "coordinate": {"a": 1.0}, "stiffness": 1.0, "damping": 0.1}],
        "meshes": [{
            "name": "m", "coordinate": {"a": 1.0, "b": -1.0}, "stiffness": 1.0, "ratio": 0.5,
            "variation": variation,
            "damping": {"zeta": 0.05, "law": "proportional", "reference_mass": 1.0},
            "te": [{"amplitude": 0.01, "phase": 0.2}],
            "backlash": {"drive": 1.0, "coast": 0.5}
        }],
        "clearances": [{"name": "c", "coordinate": {"b": 1.0}, "stiffness": 2.0, "damping": 0.1, "gap": {"upper": 0.1, "lower": 0.2}}],
        "loads": {"a": {"constant": 0.1, "harmonics": [{"amplitude": 0.01, "phase": 0.1}]}},
        "units": {"system": "si", "length": 1.0}
    });
    Gearbox::from_value(&v).unwrap()
}

#[test]
fn docs_list_every_field_and_only_fields() {
    let mut fields = BTreeSet::new();
    for variation in [
        json!({"fourier": {"eps": 0.1, "ratios": [1.0, 0.5], "phases": [3.0, 3.1]}}),
        json!({"contact_ratio": {"ratio": 1.6, "low": 0.7, "high": 1.2, "phase": 0.1}}),
        json!({"table": {"position": [0.0, 0.5], "value": [1.0, 1.2], "phase": 0.1}}),
    ] {
        let g = full(variation);
        let mut again = g.clone();
        // a constant dashpot is the other form of the damping
        again.meshes[0].damping.zeta = None;
        again.meshes[0].damping.constant = Some(0.1);
        for g in [g, again] {
            paths(&serde_json::to_value(&g).unwrap(), "", &mut fields);
        }
    }
    // the variation's variants are documented under their full path
    fields.remove("meshes[].variation.fourier");
    fields.remove("meshes[].variation.contact_ratio");
    fields.remove("meshes[].variation.table");
    fields.remove("loads.<dof>");
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/systems.md"
    ))
    .unwrap();
    let rows: BTreeSet<String> = doc
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once("` |").map(|(f, _)| f.to_string()))
        .filter(|f| !f.contains(".json") && !f.contains(' ') && !f.contains(','))
        .filter(|f| !f.starts_with("mesh") || f.starts_with("meshes"))
        .filter(|f| !f.starts_with("spring") || f.starts_with("springs"))
        .filter(|f| !f.starts_with("clearance") || f.starts_with("clearances"))
        .filter(|f| !f.starts_with("load.") && !f.starts_with("omega`"))
        .collect();
    let missing: Vec<_> = fields.difference(&rows).collect();
    assert!(
        missing.is_empty(),
        "fields not in docs/systems.md: {missing:?}"
    );
    let extra: Vec<_> = rows.difference(&fields).collect();
    assert!(
        extra.is_empty(),
        "rows of docs/systems.md that are no field: {extra:?}"
    );
    assert!(fields.len() > 40, "{fields:?}");
}

#[test]
fn the_example_of_the_docs_is_a_valid_case() {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/systems.md"
    ))
    .unwrap();
    let start = doc.find("```json\n").unwrap() + 8;
    let end = start + doc[start..].find("```").unwrap();
    let v: Value = serde_json::from_str(&doc[start..end]).unwrap();
    assert_eq!(v["model"], "gearbox");
    Gearbox::from_value(&v["params"]).unwrap();
}

#[test]
fn docs_list_every_set_name() {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/systems.md"
    ))
    .unwrap();
    for g in [full(json!({"fourier": {"eps": 0.1}})), {
        // one mesh, as above, and a second: the qualified names of every element
        let mut g = full(json!({"fourier": {"eps": 0.1}}));
        let mut m = g.meshes[0].clone();
        m.name = Some("m2".into());
        m.coordinate = [("b".to_string(), 1.0)].into_iter().collect();
        g.meshes.push(m);
        g
    }] {
        for name in g.set_names() {
            // meshK, springK, clearanceK; DOF names as DOF
            let generic = name
                .replace("mesh1.", "meshK.")
                .replace("mesh2.", "meshK.")
                .replace("spring1.", "springK.")
                .replace("clearance1.", "clearanceK.")
                .replace("load.a", "load.DOF")
                .replace("load.b", "load.DOF");
            assert!(
                doc.contains(&format!("`{generic}`")),
                "--set name {name} ({generic}) not in docs/systems.md"
            );
        }
    }
}

#[test]
fn a_gearbox_round_trips_through_json() {
    // documents carry the params block; reading it back gives the same gearbox
    for variation in [
        json!({"fourier": {"eps": 0.1, "ratios": [1.0, 0.5], "phases": [3.0, 3.1]}}),
        json!({"contact_ratio": {"ratio": 1.6, "low": 0.7, "high": 1.2, "phase": 0.1}}),
        json!({"table": {"position": [0.0, 0.5], "value": [1.0, 1.2], "phase": 0.1}}),
    ] {
        let g = full(variation);
        let text = serde_json::to_string(&g).unwrap();
        let back = Gearbox::from_value(&serde_json::from_str(&text).unwrap()).unwrap();
        assert_eq!(back, g, "{text}");
    }
    for name in ["fig04", "fig11", "two-stage", "contact-ratio", "asymmetric"] {
        let path = format!(
            "{}/../../data/systems/{name}.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let g = Gearbox::from_value(&v["params"]).unwrap();
        let back = Gearbox::from_value(&serde_json::to_value(&g).unwrap()).unwrap();
        assert_eq!(back, g, "{name}");
        assert!(
            v["notes"].as_str().is_some_and(|n| n.len() > 100),
            "{name}: notes say where the numbers come from"
        );
        assert_eq!(v["schema"], "geardyn.case/1");
    }
}
