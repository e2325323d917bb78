//! A gearbox in SI units: the scales of the conversion against their closed forms, and
//! the dimensionless motion against the SI system integrated as it is (the format is
//! unit-consistent): `q(t) = L q_bar(omega_n t)`.

mod gearbox_ref;

use gearbox_ref::Reference;
use geardyn_flow::{Engine, FlowOptions, PwlSystem, Record};
use geardyn_model::{Gearbox, GearboxSystem, ModelError};
use nalgebra::DVector;
use serde_json::json;

fn si() -> serde_json::Value {
    // a pinion (J = 2e-4 kg m^2, base radius 20 mm) and a gear (8e-4 kg m^2, 40 mm)
    // on a grounded output shaft (50 N m / rad), mesh stiffness 2e5 N/m
    json!({
        "omega": 700.0,
        "dofs": ["th_p", "th_g"],
        "mass": [2e-4, 8e-4],
        "springs": [{"coordinate": {"th_g": 1.0}, "stiffness": 50.0, "damping": 0.002}],
        "meshes": [{
            "coordinate": {"th_p": 0.02, "th_g": -0.04},
            "stiffness": 2e5,
            "variation": {"fourier": {"eps": 0.2}},
            "damping": {"zeta": 0.05},
            "te": [{"amplitude": 2.5e-6}],
            "backlash": 5e-5
        }],
        "loads": {"th_p": {"constant": 0.02, "harmonics": [{"amplitude": 0.002}]}},
        "units": {"system": "si"}
    })
}

#[test]
fn scales_are_the_closed_forms() {
    let g = Gearbox::from_value(&si()).unwrap();
    let (d, s) = g.to_dimensionless().unwrap();
    let s = s.unwrap();
    // m_e = 1 / (r_p^2 / J_p + r_g^2 / J_g) = 1 / (2 + 2)
    assert!((s.mass - 0.25).abs() < 1e-15);
    assert!((s.stiffness - 2e5).abs() < 1e-9);
    let wn = (2e5f64 / 0.25).sqrt();
    assert!((s.omega_n - wn).abs() < 1e-12 * wn && (s.time * wn - 1.0).abs() < 1e-15);
    assert_eq!(s.length, 5e-5); // the half backlash
    assert!((s.force - 2e5 * 5e-5).abs() < 1e-12);
    assert!(d.units.is_none());
    assert!((d.omega - 700.0 / wn).abs() < 1e-15);
    let sys = GearboxSystem::new(&g).unwrap();
    assert_eq!(sys.scales(), Some(s));
    // mesh 1 has the paper's scaling: unit mean stiffness and effective mass, so its
    // LTI frequency with a locked gear would be 1; the static mesh force is the input
    // torque over the pinion radius, 1 N, i.e. F_m = 1 / (k* L) = 0.1
    assert!((sys.mean_mesh_force(0) - 0.1).abs() < 1e-13);
    assert!((g.get("fm").unwrap() - 1.0).abs() < 1e-12);
    assert!((d.get("fm").unwrap() - 0.1).abs() < 1e-13);
}

#[test]
fn the_dimensionless_motion_is_the_si_motion_scaled() {
    // the SI system integrated as it is by the brute-force reference (RK4 in SI, steps
    // of 2e-3 / omega_n), the dimensionless one by the engine
    let g = Gearbox::from_value(&si()).unwrap();
    let mut raw = g.clone();
    raw.units = None;
    let reference = Reference::new(&raw);
    let dim = GearboxSystem::new(&g).unwrap();
    let s = dim.scales().unwrap();
    let names = dim.coordinate_names();
    assert_eq!(names, ["th_p", "mesh1"]);
    // a start in the user's coordinates (rad, rad/s): the teeth separate and hit back
    let (q0, v0) = ([0.0, -0.004], [0.0, 3.0]);
    let (q0, v0) = (
        DVector::from_column_slice(&q0),
        DVector::from_column_slice(&v0),
    );
    let tm = reference.transform(&names);
    let x_si = reference.to_engine(&tm, &names, 0.0, &q0, &v0);
    let x: Vec<f64> = x_si
        .iter()
        .enumerate()
        .map(|(i, v)| v / s.length / if i < 2 { 1.0 } else { s.omega_n })
        .collect();
    let mut eng = Engine::new(&dim, FlowOptions::default()).unwrap();
    let mut st = eng.state(&x, 0).unwrap();
    let adv = eng.advance(&mut st, 3, Record::default()).unwrap();
    assert!(
        adv.crossings.len() >= 2,
        "{} crossings",
        adv.crossings.len()
    );
    let t1 = 3.0 * dim.period() * s.time;
    let (q1, v1, changes) = reference.run(0.0, t1, 2e-3 * s.time, &q0, &v0);
    assert_eq!(changes, adv.crossings.len());
    let want = reference.to_engine(&tm, &names, t1, &q1, &v1);
    for i in 0..4 {
        let scale = s.length * if i < 2 { 1.0 } else { s.omega_n };
        let got = st.z[i] * scale;
        // against the largest entry of its kind (positions, velocities)
        let kind = if i < 2 { &want[..2] } else { &want[2..] };
        let big = kind.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(
            (got - want[i]).abs() <= 1e-8 * big,
            "{i}: {got} vs {}",
            want[i]
        );
    }
}

#[test]
fn a_length_scale_is_needed() {
    let mut v = si();
    v["meshes"][0]["backlash"] = json!(0.0);
    match Gearbox::from_value(&v) {
        Err(ModelError::InvalidField { field, .. }) => assert_eq!(field, "params.units.length"),
        other => panic!("{other:?}"),
    }
    v["units"]["length"] = json!(1e-5);
    Gearbox::from_value(&v).unwrap();
    v["units"]["length"] = json!(-1.0);
    assert!(Gearbox::from_value(&v)
        .unwrap_err()
        .to_string()
        .contains("params.units.length"));
    // a bad physical value is refused by its path
    let mut v = si();
    v["springs"][0]["stiffness"] = json!(-50.0);
    assert!(Gearbox::from_value(&v)
        .unwrap_err()
        .to_string()
        .contains("params.springs[0].stiffness"));
}

#[test]
fn the_first_mesh_needs_a_stiffness_to_give_the_units() {
    // its stiffness and mass set the time scale (1 / sqrt(k / m_e)): without a stiffness
    // the conversion has no scale and says so, before any other rule
    let mut v = si();
    v["meshes"][0]["stiffness"] = json!(0.0);
    match Gearbox::from_value(&v) {
        Err(ModelError::InvalidField { field, rule, .. }) => {
            assert_eq!(field, "params.meshes[0]");
            assert!(rule.contains("stiffness > 0"), "{rule}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_mesh_force_cannot_be_set_without_a_load_to_scale() {
    // fm scales the constant loads to the static mesh force asked for: with no constant
    // load (only a harmonic one) there is nothing to scale, and the gearbox is unchanged
    let mut v = si();
    v["loads"]["th_p"]["constant"] = json!(0.0);
    let mut g = Gearbox::from_value(&v).unwrap();
    assert_eq!(g.get("fm").unwrap(), 0.0);
    let before = g.clone();
    let e = g.set("fm", 0.2).expect_err("no load to scale");
    assert!(e.to_string().contains("set a load"), "{e}");
    assert_eq!(g, before);
}
