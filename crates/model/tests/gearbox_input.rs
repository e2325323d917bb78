//! Bad gearbox input: every rule gives an error that names the field by its path in the
//! case file, is bad input (exit 2 upstream), and leaves a checked copy unchanged.

use geardyn_model::{Gearbox, GearboxSystem, ModelError};
use serde_json::{json, Value};

/// A valid two-mesh gearbox with a clearance element, as JSON.
fn base() -> Value {
    json!({
        "omega": 1.0,
        "dofs": ["th_p", "th_i", "th_g", "y_p"],
        "mass": [1.0, 1.5, 2.0, 3.0],
        "springs": [
            {"coordinate": {"th_g": 1.0}, "stiffness": 4.0, "damping": 0.1},
            {"coordinate": {"th_i": 1.0}, "stiffness": 0.5}
        ],
        "meshes": [
            {"coordinate": {"th_p": 1.0, "th_i": -1.0, "y_p": 1.0}, "stiffness": 1.0,
             "variation": {"fourier": {"eps": 0.1}}, "damping": {"zeta": 0.05}, "backlash": 1.0},
            {"coordinate": {"th_i": 1.0, "th_g": -1.0}, "stiffness": 1.0, "ratio": 1.0,
             "variation": {"contact_ratio": {"ratio": 1.6, "low": 0.7, "high": 1.2}},
             "backlash": {"drive": 0.5, "coast": 0.3}}
        ],
        "clearances": [
            {"coordinate": {"y_p": 1.0}, "stiffness": 2.0, "gap": 0.2}
        ],
        "loads": {"th_p": {"constant": 0.1}}
    })
}

fn parse(v: &Value) -> Result<Gearbox, ModelError> {
    Gearbox::from_value(v)
}

/// `edit` applied to the base JSON must fail naming `field` (and mentioning `word`).
fn refused(what: &str, edit: impl FnOnce(&mut Value), field: &str, word: &str) {
    let mut v = base();
    edit(&mut v);
    let e = parse(&v).expect_err(what);
    assert!(e.is_bad_input(), "{what}: {e}");
    let text = e.to_string();
    match &e {
        ModelError::InvalidField { field: f, .. } => assert_eq!(f, field, "{what}: {text}"),
        other => panic!("{what}: not an invalid field: {other}"),
    }
    assert!(text.contains(word), "{what}: `{word}` not in: {text}");
}

#[test]
fn the_base_case_is_valid() {
    let g = parse(&base()).unwrap();
    let sys = GearboxSystem::new(&g).unwrap();
    // mesh1 replaces y_p (its last DOF), mesh2 th_g; the clearance on y_p = mesh1 - th_p +
    // th_i replaces th_i, the last DOF not taken in that expansion
    assert_eq!(
        sys.coordinate_names(),
        ["th_p", "clearance1", "mesh2", "mesh1"]
    );
    assert_eq!(geardyn_flow::PwlSystem::clearances(&sys).len(), 3);
    // a mesh without backlash has no clearance; one with a gap on one flank only has one
    let mut v = base();
    v["meshes"][0]["backlash"] = json!(0.0);
    v["meshes"][1]["backlash"] = json!({"drive": 0.0, "coast": 0.0});
    let sys = GearboxSystem::new(&parse(&v).unwrap()).unwrap();
    assert_eq!(geardyn_flow::PwlSystem::clearances(&sys).len(), 1);
    v["meshes"][1]["backlash"] = json!({"drive": 0.4, "coast": 0.0});
    let sys = GearboxSystem::new(&parse(&v).unwrap()).unwrap();
    assert_eq!(geardyn_flow::PwlSystem::clearances(&sys).len(), 2);
    v["meshes"][1]["backlash"] = json!({"drive": 0.0, "coast": 0.4});
    let sys = GearboxSystem::new(&parse(&v).unwrap()).unwrap();
    assert_eq!(geardyn_flow::PwlSystem::clearances(&sys).len(), 2);
}

#[test]
fn every_rule_names_its_field() {
    refused(
        "singular mass",
        |v| v["mass"] = json!([[1, 1, 0, 0], [1, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
        "params.mass",
        "positive definite",
    );
    refused(
        "non-symmetric mass",
        |v| v["mass"] = json!([[1, 0.1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
        "params.mass[1][0]",
        "symmetric",
    );
    refused(
        "zero mass",
        |v| v["mass"][2] = json!(0.0),
        "params.mass[2]",
        "> 0",
    );
    refused(
        "mass count",
        |v| v["mass"] = json!([1, 2]),
        "params.mass",
        "one mass per DOF",
    );
    refused(
        "unknown DOF",
        |v| v["meshes"][0]["coordinate"]["th_x"] = json!(1.0),
        "params.meshes[0].coordinate.th_x",
        "no such DOF",
    );
    refused(
        "zero coordinate",
        |v| v["meshes"][1]["coordinate"] = json!({"th_i": 0.0, "th_g": 0.0}),
        "params.meshes[1].coordinate",
        "nonzero",
    );
    refused(
        "empty coordinate",
        |v| v["springs"][0]["coordinate"] = json!({}),
        "params.springs[0].coordinate",
        "nonzero",
    );
    refused(
        "negative backlash",
        |v| v["meshes"][1]["backlash"]["coast"] = json!(-0.1),
        "params.meshes[1].backlash.coast",
        ">= 0",
    );
    refused(
        "negative clearance",
        |v| v["clearances"][0]["gap"] = json!({"upper": 0.2, "lower": -0.2}),
        "params.clearances[0].gap.lower",
        ">= 0",
    );
    refused(
        "contact ratio 1",
        |v| v["meshes"][1]["variation"]["contact_ratio"]["ratio"] = json!(1.0),
        "params.meshes[1].variation.contact_ratio.ratio",
        "> 1 and < 3",
    );
    refused(
        "contact ratio 3",
        |v| v["meshes"][1]["variation"]["contact_ratio"]["ratio"] = json!(3.0),
        "params.meshes[1].variation.contact_ratio.ratio",
        "> 1 and < 3",
    );
    refused(
        "contact ratio 0.5",
        |v| v["meshes"][1]["variation"]["contact_ratio"]["ratio"] = json!(0.5),
        "params.meshes[1].variation.contact_ratio.ratio",
        "> 1 and < 3",
    );
    refused(
        "table late start",
        |v| {
            v["meshes"][1]["variation"] =
                json!({"table": {"position": [0.1, 0.5], "value": [1, 1.2]}})
        },
        "params.meshes[1].variation.table.position[0]",
        "cover one mesh cycle",
    );
    refused(
        "table beyond the cycle",
        |v| {
            v["meshes"][1]["variation"] =
                json!({"table": {"position": [0, 0.5, 1.2], "value": [1, 1.2, 1]}})
        },
        "params.meshes[1].variation.table.position[2]",
        "[0, 1]",
    );
    refused(
        "table not increasing",
        |v| {
            v["meshes"][1]["variation"] =
                json!({"table": {"position": [0, 0.5, 0.5], "value": [1, 1.2, 1]}})
        },
        "params.meshes[1].variation.table.position[2]",
        "increasing",
    );
    refused(
        "table not periodic",
        |v| {
            v["meshes"][1]["variation"] =
                json!({"table": {"position": [0, 0.5, 1], "value": [1, 1.2, 1.1]}})
        },
        "params.meshes[1].variation.table.value[2]",
        "periodic",
    );
    refused(
        "table lengths",
        |v| v["meshes"][1]["variation"] = json!({"table": {"position": [0, 0.5], "value": [1]}}),
        "params.meshes[1].variation.table.value",
        "one value per position",
    );
    refused(
        "table value",
        |v| {
            v["meshes"][1]["variation"] = json!({"table": {"position": [0, 0.5], "value": [1, -1]}})
        },
        "params.meshes[1].variation.table.value[1]",
        "> 0",
    );
    refused(
        "fourier swing",
        |v| v["meshes"][0]["variation"]["fourier"]["eps"] = json!(1.0),
        "params.meshes[0].variation.fourier.eps",
        "positive",
    );
    refused(
        "irrational ratio",
        |v| v["meshes"][1]["ratio"] = json!(std::f64::consts::PI),
        "params.meshes[1].ratio",
        "small integers",
    );
    refused(
        "zero ratio",
        |v| v["meshes"][1]["ratio"] = json!(0.0),
        "params.meshes[1].ratio",
        "> 0",
    );
    refused(
        "negative zeta",
        |v| v["meshes"][0]["damping"]["zeta"] = json!(-0.1),
        "params.meshes[0].damping.zeta",
        ">= 0",
    );
    refused(
        "zeta and constant",
        |v| v["meshes"][0]["damping"]["constant"] = json!(0.1),
        "params.meshes[0].damping",
        "not both",
    );
    refused(
        "negative spring",
        |v| v["springs"][1]["stiffness"] = json!(-1.0),
        "params.springs[1].stiffness",
        ">= 0",
    );
    refused(
        "negative spring damping",
        |v| v["springs"][0]["damping"] = json!(-1.0),
        "params.springs[0].damping",
        ">= 0",
    );
    refused(
        "zero mesh stiffness",
        |v| v["meshes"][0]["stiffness"] = json!(0.0),
        "params.meshes[0].stiffness",
        "> 0",
    );
    refused(
        "unknown load DOF",
        |v| v["loads"]["th_z"] = json!({"constant": 1.0}),
        "params.loads.th_z",
        "no such DOF",
    );
    refused(
        "duplicate DOF",
        |v| v["dofs"][2] = json!("th_p"),
        "params.dofs[2]",
        "distinct",
    );
    refused(
        "dotted DOF",
        |v| v["dofs"][2] = json!("th.g"),
        "params.dofs[2]",
        "letters",
    );
    refused(
        "no meshes",
        |v| v["meshes"] = json!([]),
        "params.meshes",
        "at least one",
    );
    refused(
        "huge value",
        |v| v["loads"]["th_p"]["constant"] = json!(1e300),
        "params.loads.th_p.constant",
        "1e6",
    );
    refused(
        "omega",
        |v| v["omega"] = json!(0.0),
        "params.omega",
        "between",
    );
    refused(
        "non-symmetric damping",
        |v| v["damping"] = json!([[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
        "params.damping[1][0]",
        "symmetric",
    );
    refused(
        "negative damping matrix",
        |v| v["damping"] = json!([[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
        "params.damping",
        "semi-definite",
    );
    refused(
        "modal count",
        |v| v["modal_damping"] = json!([0.01]),
        "params.modal_damping",
        "one ratio per mode",
    );
    refused(
        "dependent coordinates",
        |v| v["meshes"][1]["coordinate"] = json!({"th_p": 2.0, "th_i": -2.0, "y_p": 2.0}),
        "params.meshes[1].coordinate",
        "params.meshes[0].coordinate",
    );
    refused(
        "clearance on a mesh coordinate",
        |v| v["clearances"][0]["coordinate"] = json!({"th_i": -1.0, "th_g": 1.0}),
        "params.clearances[0].coordinate",
        "linearly dependent",
    );
    refused(
        "rigid-body mode",
        |v| v["springs"] = json!([]),
        "params",
        "rigid-body mode",
    );
}

#[test]
fn nan_anywhere_is_refused_by_name() {
    let g = parse(&base()).unwrap();
    type Edit = Box<dyn Fn(&mut Gearbox)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("params.omega", Box::new(|g| g.omega = f64::NAN)),
        (
            "params.mass[1]",
            Box::new(|g| {
                g.mass = geardyn_model::gearbox::Mass::Diagonal(vec![1.0, f64::NAN, 2.0, 3.0])
            }),
        ),
        (
            "params.springs[0].stiffness",
            Box::new(|g| g.springs[0].stiffness = f64::NAN),
        ),
        (
            "params.meshes[0].coordinate.th_p",
            Box::new(|g| {
                g.meshes[0].coordinate.insert("th_p".into(), f64::NAN);
            }),
        ),
        (
            "params.meshes[1].ratio",
            Box::new(|g| g.meshes[1].ratio = f64::NAN),
        ),
        (
            "params.meshes[1].backlash.drive",
            Box::new(|g| g.meshes[1].backlash.drive = f64::NAN),
        ),
        (
            "params.clearances[0].gap.upper",
            Box::new(|g| g.clearances[0].gap.upper = f64::INFINITY),
        ),
        (
            "params.loads.th_p.constant",
            Box::new(|g| g.loads.get_mut("th_p").unwrap().constant = f64::NAN),
        ),
    ];
    for (field, edit) in cases {
        let mut bad = g.clone();
        edit(&mut bad);
        match bad.validate() {
            Err(ModelError::InvalidField { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
        assert!(GearboxSystem::new(&bad).is_err(), "{field}");
    }
}

#[test]
fn set_names_are_checked_and_a_refused_set_changes_nothing() {
    let g = parse(&base()).unwrap();
    // qualified names reach every element
    for (name, v) in [
        ("mesh1.eps", 0.2),
        ("mesh1.eps2", 0.3),
        ("mesh2.contact_ratio", 1.4),
        ("mesh2.low", 0.6),
        ("mesh2.high", 1.4),
        ("mesh2.b", 0.4),
        ("mesh2.drive", 0.6),
        ("mesh2.coast", 0.2),
        ("mesh1.k", 1.3),
        ("mesh1.zeta", 0.07),
        ("mesh2.c", 0.03),
        ("mesh1.te", 0.01),
        ("mesh1.fah2", 0.02),
        ("spring1.k", 3.0),
        ("spring2.c", 0.02),
        ("clearance1.gap", 0.3),
        ("clearance1.upper", 0.4),
        ("clearance1.k", 5.0),
        ("load.th_g", -0.05),
        ("load.th_p.2", 0.01),
        ("omega", 0.7),
        ("w", 0.8),
    ] {
        let h = g.with(name, v).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(h.get(name).unwrap(), v, "{name}");
        // listed, with a harmonic index shown as N (aliases `w` and `fahN` aside)
        let (head, last) = name.rsplit_once('.').unwrap_or(("", name));
        let generic = last.trim_end_matches(|c: char| c.is_ascii_digit());
        let shown = match (head, generic) {
            ("", g) => format!("{g}N"),
            (h, "") => format!("{h}.N"),
            (h, g) if g != last => format!("{h}.{g}N"),
            _ => name.to_string(),
        };
        let names = g.set_names();
        assert!(
            names.iter().any(|n| n == name || *n == shown) || name == "w" || name == "mesh1.fah2",
            "{name} ({shown}) not in {names:?}"
        );
    }
    // a value that breaks a rule: the copy is refused, the original unchanged
    let e = g.with("mesh2.contact_ratio", 3.5).unwrap_err();
    assert!(e.to_string().contains("contact_ratio.ratio"), "{e}");
    let e = g.with("clearance1.lower", -1.0).unwrap_err();
    assert!(
        e.to_string().contains("params.clearances[0].gap.lower"),
        "{e}"
    );
    let e = g.with("mesh1.zeta", f64::NAN).unwrap_err();
    assert!(
        e.to_string().contains("params.meshes[0].damping.zeta"),
        "{e}"
    );
    assert_eq!(g, parse(&base()).unwrap());
    // unknown names list the known ones; eps on a stepped mesh says why
    match g.with("mesh3.eps", 0.1) {
        Err(ModelError::UnknownParameter { name, known, .. }) => {
            assert_eq!(name, "mesh3.eps");
            assert!(known.contains("mesh2.contact_ratio"), "{known}");
        }
        other => panic!("{other:?}"),
    }
    let e = g.with("mesh2.eps", 0.1).unwrap_err();
    assert!(
        matches!(e, ModelError::InvalidField { .. }) && e.to_string().contains("mesh2.eps"),
        "{e}"
    );
    // two meshes: the paper's unqualified names are ambiguous and refused
    assert!(matches!(
        g.with("eps", 0.1),
        Err(ModelError::UnknownParameter { .. })
    ));
    assert!(matches!(
        g.with("mesh1.eps99", 0.1),
        Err(ModelError::InvalidName { .. })
    ));
}

#[test]
fn parse_errors_name_the_unknown_field() {
    let mut v = base();
    v["meshes"][0]["stifness"] = json!(1.0);
    let e = parse(&v).unwrap_err().to_string();
    assert!(e.contains("stifness") && e.contains("stiffness"), "{e}");
    assert!(e.contains("params.meshes[0]"), "{e}");
    let mut v = base();
    v["clearances"][0]
        .as_object_mut()
        .unwrap()
        .remove("stiffness");
    let e = parse(&v).unwrap_err().to_string();
    assert!(
        e.contains("params.clearances[0]") && e.contains("missing field `stiffness`"),
        "{e}"
    );
    let mut v = base();
    v["meshes"][0]["variation"] = json!({"square": {}});
    let e = parse(&v).unwrap_err().to_string();
    assert!(e.contains("square") && e.contains("contact_ratio"), "{e}");
    let mut v = base();
    v["meshes"][0]["backlash"] = json!({"drive": 1.0});
    let e = parse(&v).unwrap_err().to_string();
    assert!(e.contains("drive") && e.contains("coast"), "{e}");
}

#[test]
fn a_te_table_is_refused_with_the_reason() {
    let mut v = base();
    v["meshes"][0]["te"] = json!({"table": {"position": [0, 0.5], "value": [0, 0.01]}});
    let e = parse(&v).unwrap_err().to_string();
    assert!(
        e.contains("tabulated transmission error is not supported"),
        "{e}"
    );
    let mut v = base();
    v["meshes"][0]["te"] = json!([{"amplitude": 0.01, "phase": 0.3}, {"amplitude": 0.002}]);
    let g = parse(&v).unwrap();
    assert_eq!(g.meshes[0].te[1].phase, 0.0);
}

#[test]
fn meshes_with_backlash_and_gapped_clearances_count_together_towards_the_limit() {
    // 12 DOFs on springs; two meshes (d0 - d1, d1 - d2) and `k` clearances on d3, d4, ...:
    // every coordinate independent. The engine takes 8 gaps (meshes with backlash and
    // clearances with a gap, counted together)
    let case = |k: usize, backlash: f64| {
        let dofs: Vec<String> = (0..12).map(|i| format!("d{i}")).collect();
        let springs: Vec<Value> = dofs
            .iter()
            .map(|d| json!({"coordinate": {d.as_str(): 1.0}, "stiffness": 1.0}))
            .collect();
        let clearances: Vec<Value> = (0..k)
            .map(|i| json!({"coordinate": {format!("d{}", 3 + i): 1.0}, "stiffness": 2.0, "gap": 0.2}))
            .collect();
        json!({
            "omega": 1.0,
            "dofs": dofs,
            "mass": vec![1.0; 12],
            "springs": springs,
            "meshes": [
                {"coordinate": {"d0": 1.0, "d1": -1.0}, "stiffness": 1.0, "backlash": backlash},
                {"coordinate": {"d1": 1.0, "d2": -1.0}, "stiffness": 1.0, "backlash": backlash}
            ],
            "clearances": clearances
        })
    };
    parse(&case(6, 1.0)).expect("2 meshes + 6 clearances = 8 gaps");
    let e = parse(&case(7, 1.0)).expect_err("2 meshes + 7 clearances = 9 gaps");
    assert!(e.is_bad_input(), "{e}");
    assert!(e.to_string().contains("9 clearances"), "{e}");
    // a mesh without backlash has no gap: 8 clearances alone are allowed, 9 are not
    parse(&case(8, 0.0)).expect("8 clearances, no backlash");
    let e = parse(&case(9, 0.0)).expect_err("9 clearances, no backlash");
    assert!(e.to_string().contains("9 clearances"), "{e}");
}

#[test]
fn a_gearbox_written_out_reads_back_the_same() {
    // backlash on one flank only survives the round trip; none is left out
    let mut v = base();
    v["meshes"][0]["backlash"] = json!(0.0);
    v["meshes"][1]["backlash"] = json!({"drive": 0.4, "coast": 0.0});
    let g = parse(&v).unwrap();
    let text = serde_json::to_value(&g).unwrap();
    assert!(
        text["meshes"][0].get("backlash").is_none(),
        "{}",
        text["meshes"][0]
    );
    assert_eq!(
        text["meshes"][1]["backlash"]["drive"],
        json!(0.4),
        "{}",
        text["meshes"][1]
    );
    assert_eq!(parse(&text).unwrap(), g);
}

/// `Gearbox::set`'s documented errors: a harmonic index out of range (1..=32) is
/// `InvalidName`, also when it has six digits, not an unknown parameter; the set
/// changes nothing.
#[test]
fn a_six_digit_harmonic_index_is_out_of_range_not_unknown() {
    let g = parse(&base()).unwrap();
    for name in [
        "mesh1.eps33",
        "mesh1.eps100000",
        "mesh1.te999999",
        "mesh2.fah123456",
    ] {
        let mut h = g.clone();
        match h.set(name, 0.1) {
            Err(ModelError::InvalidName { name: n, rule }) => {
                assert_eq!(n, name);
                assert!(rule.contains("between 1 and 32"), "{name}: {rule}");
            }
            other => panic!("{name}: {other:?}"),
        }
        assert_eq!(h, g, "{name}");
    }
}

#[test]
fn a_load_takes_32_harmonics_and_not_33() {
    let with = |n: usize| {
        let mut v = base();
        let list: Vec<Value> = (0..n).map(|_| json!({"amplitude": 0.001})).collect();
        v["loads"]["th_p"]["harmonics"] = json!(list);
        parse(&v)
    };
    with(32).expect("32 harmonics");
    let e = with(33).expect_err("33 harmonics");
    assert!(e.is_bad_input(), "{e}");
    assert!(e.to_string().contains("params.loads.th_p.harmonics"), "{e}");
    assert!(e.to_string().contains("at most 32"), "{e}");
}

#[test]
fn a_value_of_magnitude_1e6_is_allowed_and_more_is_not() {
    for v in [1e6, -1e6] {
        let mut b = base();
        b["loads"]["th_p"]["constant"] = json!(v);
        parse(&b).unwrap_or_else(|e| panic!("{v}: {e}"));
    }
    refused(
        "a load beyond 1e6",
        |v| v["loads"]["th_p"]["constant"] = json!(1.000001e6),
        "params.loads.th_p.constant",
        "at most 1e6",
    );
}

/// A chain of `n` unit masses, each on a damped spring to the ground, the first two in
/// mesh.
fn chain(n: usize) -> Value {
    let dofs: Vec<String> = (0..n).map(|i| format!("q{i}")).collect();
    let springs: Vec<Value> = dofs
        .iter()
        .map(|d| json!({"coordinate": {d.as_str(): 1.0}, "stiffness": 1.0, "damping": 0.1}))
        .collect();
    json!({
        "omega": 1.0,
        "dofs": dofs,
        "mass": vec![1.0; n],
        "springs": springs,
        "meshes": [{"coordinate": {"q0": 1.0, "q1": -1.0}, "stiffness": 1.0}],
        "loads": {"q0": {"constant": 0.1}}
    })
}

#[test]
fn a_gearbox_takes_24_dofs_and_not_25() {
    let g = parse(&chain(24)).expect("24 DOFs");
    assert_eq!(g.dofs.len(), 24);
    match parse(&chain(25)) {
        Err(ModelError::InvalidField { field, rule, .. }) => {
            assert_eq!(field, "params.dofs");
            assert!(rule.contains("1 to 24"), "{rule}");
        }
        other => panic!("expected params.dofs refused, got {other:?}"),
    }
}

#[test]
fn the_default_ratio_is_left_out_when_written() {
    // ratio 1 (the default) is not written; another ratio is
    let text = serde_json::to_value(parse(&base()).unwrap()).unwrap();
    assert!(
        text["meshes"][1].get("ratio").is_none(),
        "{}",
        text["meshes"][1]
    );
    let mut v = base();
    v["meshes"][1]["ratio"] = json!(2.0);
    let text = serde_json::to_value(parse(&v).unwrap()).unwrap();
    assert_eq!(
        text["meshes"][1]["ratio"],
        json!(2.0),
        "{}",
        text["meshes"][1]
    );
}
