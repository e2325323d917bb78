//! The engine on the shipped gearbox cases against the brute-force reference of
//! `gearbox_ref` (RK4 in the user's coordinates, dead zones evaluated directly, region
//! changes by bisection): two-stage, contact-ratio and asymmetric, several W each, from
//! kicked states whose transients impact (on both flanks where the case allows).
//!
//! Step `h = 2e-3` (the fastest free oscillation of these cases has `omega <= 2.3`, so
//! `(h omega)^4 ~ 5e-10` per unit time at most; measured: halving the step moves the
//! reference's end state by < 1e-10 relative), states compared to 1e-8 of their largest
//! entry after two system periods.

mod gearbox_ref;

use gearbox_ref::Reference;
use geardyn_flow::{Crossing, Engine, FlowOptions, PwlSystem, Record};
use geardyn_model::{Gearbox, GearboxSystem};
use nalgebra::DVector;
use std::path::PathBuf;

fn gearbox(name: &str) -> Gearbox {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/systems")
        .join(name);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    Gearbox::from_value(&v["params"]).unwrap()
}

/// Engine and reference from the same state (`q0`, `v0` in the user's coordinates) over
/// `periods` system periods: the end states, the number of region changes, and the
/// contact states seen by the reference's end and the engine's crossings.
fn compare(
    g: &Gearbox,
    q0: &[f64],
    v0: &[f64],
    periods: usize,
    h: f64,
) -> (f64, Vec<Crossing>, usize) {
    let sys = GearboxSystem::new(g).unwrap();
    let re = Reference::new(g);
    let names = sys.coordinate_names();
    let tm = re.transform(&names);
    let (q0, v0) = (
        DVector::from_column_slice(q0),
        DVector::from_column_slice(v0),
    );
    let x0 = re.to_engine(&tm, &names, 0.0, &q0, &v0);
    let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut st = eng.state(&x0, 0).unwrap();
    let adv = eng.advance(&mut st, periods, Record::default()).unwrap();
    let t1 = periods as f64 * sys.period();
    let (q1, v1, changes) = re.run(0.0, t1, h, &q0, &v0);
    let want = re.to_engine(&tm, &names, t1, &q1, &v1);
    let got = &st.z.as_slice()[..want.len()];
    let scale = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let err = got
        .iter()
        .zip(&want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / scale;
    (err, adv.crossings, changes)
}

/// Compare, and return the engine's crossings (each clearance's contact states reached).
fn check(name: &str, g: &Gearbox, q0: &[f64], v0: &[f64], periods: usize) -> Vec<Crossing> {
    let (err, eng, reference) = compare(g, q0, v0, periods, 2e-3);
    assert!(
        err <= 1e-8,
        "{name}: engine vs reference {err:e} (crossings {} vs {reference})",
        eng.len()
    );
    assert_eq!(eng.len(), reference, "{name}: crossings");
    assert!(!eng.is_empty(), "{name}: the transient must impact");
    eng
}

/// True when clearance `j` reached contact state `s`.
fn reached(c: &[Crossing], j: usize, s: i8) -> bool {
    c.iter().any(|c| c.clearance == j && c.to == s)
}

#[test]
fn two_stage_matches_the_reference() {
    let g = gearbox("two-stage.json");
    for w in [0.6, 1.0, 1.7] {
        let g = g.with("omega", w).unwrap();
        // both meshes kicked apart: each separates and hits both flanks
        let q0 = [0.0, -1.1, 0.0, -1.2];
        let v0 = [1.5, -0.5, 0.8, -0.8];
        let c = check(&format!("two-stage W = {w}"), &g, &q0, &v0, 2);
        let sys = GearboxSystem::new(&g).unwrap();
        for k in 0..2 {
            let j = sys.mesh_clearance(k).unwrap();
            assert!(
                reached(&c, j, -1),
                "two-stage W = {w}: mesh {k} hits its coast flank"
            );
        }
    }
}

#[test]
fn contact_ratio_matches_the_reference() {
    let g = gearbox("contact-ratio.json");
    for w in [0.5, 0.9, 1.4] {
        let g = g.with("omega", w).unwrap();
        check(&format!("contact-ratio W = {w}"), &g, &[1.1], &[2.2], 3);
    }
    // with a table of the same kind of shape (kinks instead of jumps)
    let mut t = gearbox("contact-ratio.json");
    t.meshes[0].variation = Some(serde_json::from_str(
        r#"{"table": {"position": [0, 0.1, 0.5, 0.6], "value": [0.8, 1.2, 1.2, 0.8], "phase": 0.4}}"#,
    ).unwrap());
    for w in [0.7, 1.2] {
        let g = t.with("omega", w).unwrap();
        check(&format!("table W = {w}"), &g, &[1.1], &[2.2], 3);
    }
}

#[test]
fn asymmetric_matches_the_reference_with_impacts_on_both_flanks() {
    let g = gearbox("asymmetric.json");
    for w in [0.6, 1.0, 1.5] {
        let g = g.with("omega", w).unwrap();
        // a kick towards the coast flank: drive contact, separation, back contact
        let c = check(&format!("asymmetric W = {w}"), &g, &[1.1], &[-2.5], 3);
        assert!(
            reached(&c, 0, -1) && reached(&c, 0, 1),
            "asymmetric W = {w}: both flanks"
        );
    }
    // the engine sees the coast flank at -0.4 and the drive flank at 1.0 (through
    // centre and half gap: to rounding)
    let sys = GearboxSystem::new(&g).unwrap();
    let c = sys.clearances()[0];
    assert!(
        (c.lower() + 0.4).abs() <= 1e-15 && (c.upper() - 1.0).abs() <= 1e-15,
        "{c:?}"
    );
}

#[test]
fn the_reference_converges_at_its_step() {
    // halving the step moves the reference's end state by far less than the tolerance
    let g = gearbox("two-stage.json");
    let re = Reference::new(&g);
    let q0 = DVector::from_column_slice(&[0.0, -1.1, 0.0, -1.2]);
    let v0 = DVector::from_column_slice(&[1.5, -0.5, 0.8, -0.8]);
    let t1 = 2.0 * GearboxSystem::new(&g).unwrap().period();
    let (a, _, _) = re.run(0.0, t1, 2e-3, &q0, &v0);
    let (b, _, _) = re.run(0.0, t1, 1e-3, &q0, &v0);
    let e = (&a - &b).amax() / b.amax();
    assert!(e < 1e-9, "{e:e}");
}

#[test]
fn every_element_at_once_matches_the_reference() {
    // a full mass matrix, a clearance element on a DOF that a mesh coordinate shares,
    // two varying meshes (one stepped, at 3/2 W) with asymmetric backlash, TE with
    // phases, three load harmonics (the first two at the TE's frequencies, sharing their
    // oscillators), a constant damping matrix, eq. (12) damping
    let v = serde_json::json!({
        "omega": 0.8,
        "dofs": ["th_p", "th_i", "th_g", "y_p"],
        "mass": [[1.0, 0.0, 0.0, 0.1], [0.0, 1.5, 0.0, 0.0], [0.0, 0.0, 2.0, 0.0], [0.1, 0.0, 0.0, 3.0]],
        "damping": [[0.01, 0.0, 0.0, 0.0], [0.0, 0.02, 0.0, 0.0], [0.0, 0.0, 0.01, 0.0], [0.0, 0.0, 0.0, 0.03]],
        "springs": [
            {"coordinate": {"th_g": 1.0}, "stiffness": 4.0, "damping": 0.1},
            {"coordinate": {"th_i": 1.0}, "stiffness": 0.5}
        ],
        "meshes": [
            {"coordinate": {"th_p": 1.0, "th_i": -1.0, "y_p": 1.0}, "stiffness": 1.0,
             "variation": {"fourier": {"eps": 0.15, "ratios": [1.0, 0.4], "phases": [3.0, 1.0]}},
             "damping": {"constant": 0.06},
             "te": [{"amplitude": 0.03, "phase": 0.4}, {"amplitude": 0.01}], "backlash": 1.0},
            {"coordinate": {"th_i": 1.2, "th_g": -1.0}, "stiffness": 1.4, "ratio": 1.5,
             "variation": {"contact_ratio": {"ratio": 1.7, "low": 0.7, "high": 1.2, "phase": 0.3}},
             "damping": {"zeta": 0.04, "law": "proportional"}, "backlash": {"drive": 0.5, "coast": 0.3}}
        ],
        "clearances": [
            {"coordinate": {"y_p": 1.0}, "stiffness": 2.0, "damping": 0.02, "gap": {"upper": 0.2, "lower": 0.1}}
        ],
        "loads": {"th_p": {"constant": 0.1, "harmonics": [{"amplitude": 0.02, "phase": 0.5},
                                                          {"amplitude": 0.015}, {"amplitude": 0.01, "phase": 1.2}]},
                  "y_p": {"constant": -0.05}}
    });
    let g = Gearbox::from_value(&v).unwrap();
    for w in [0.8, 1.3] {
        let g = g.with("omega", w).unwrap();
        let c = check(
            &format!("every element W = {w}"),
            &g,
            &[0.5, -0.8, 0.2, 0.4],
            &[0.9, -1.0, 0.3, -0.6],
            2,
        );
        let sys = GearboxSystem::new(&g).unwrap();
        assert!(!sys.is_time_invariant());
        // the bearing clearance (engine clearance 0) and both meshes are crossed
        for j in 0..3 {
            assert!(
                c.iter().any(|c| c.clearance == j),
                "W = {w}: clearance {j} never crossed"
            );
        }
    }
}
