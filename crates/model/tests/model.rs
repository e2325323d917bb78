//! The gear models against what the paper's equations say, written out here: the dead
//! zone of eq. (3n)/(3o), the mesh stiffness of eq. (5), the static equilibrium of the
//! gear pair, and the checked entry point for parameters.

use geardyn_flow::PwlSystem;
use geardyn_model::{dead_zone, Case, GearSystem, ModelError, Params};
use nalgebra::DVector;
use std::path::PathBuf;

fn case(name: &str) -> Case {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/paper")
        .join(name);
    Case::load(path).expect("shipped case")
}

#[test]
fn dead_zone_is_eq_3n() {
    let b = 0.7;
    for i in -40..=40 {
        let q = f64::from(i) * 0.05;
        let want = if q > b {
            q - b
        } else if q < -b {
            q + b
        } else {
            0.0
        };
        assert_eq!(dead_zone(q, b), want, "q = {q}");
    }
    // no backlash: the identity
    assert_eq!(dead_zone(-0.3, 0.0), -0.3);
}

#[test]
fn mesh_stiffness_and_force_are_eq_5() {
    let p = case("fig04.json").params.with("eps", 0.2).unwrap();
    let sys = GearSystem::new(&p).unwrap();
    let p = p.into_paper().unwrap();
    let (w, eps, b) = (p.mesh.omega, p.mesh.eps, p.mesh.b);
    for k in 0..16 {
        let t = f64::from(k) * 0.37;
        // the paper's convention: kappa(t) = 1 - eps cos(W t)
        let kappa = 1.0 - eps * (w * t).cos();
        assert!((sys.kappa(t) - kappa).abs() <= 1e-15, "t = {t}");
        for p_mesh in [b + 0.3, 0.5 * b, -b - 0.4] {
            let mut z = DVector::zeros(sys.dim());
            z[sys.mesh_coord()] = p_mesh;
            let f = kappa * dead_zone(p_mesh, b);
            assert!(
                (sys.mesh_force(t, z.as_slice()) - f).abs() <= 1e-15,
                "p = {p_mesh}"
            );
        }
    }
}

#[test]
fn gear_pair_static_state_closes_the_drive_side() {
    // at mean stiffness the static deflection carries F_m: f(p) = p - b = F_m
    for name in ["fig04.json", "fig06.json", "fig09.json"] {
        let p = case(name).params.into_paper().unwrap();
        let x = GearSystem::paper(&p).unwrap().static_state();
        assert!(
            (x[0] - (p.mesh.b + p.mesh.fm)).abs() <= 1e-14,
            "{name}: {x:?}"
        );
        assert_eq!(x[1], 0.0, "{name}: at rest");
    }
}

#[test]
fn gear_pair_natural_frequency_is_one() {
    // p'' + p = 0 at mean stiffness in contact: W_n = 1 by the choice of time scale
    let p = case("fig04.json").params;
    let w = GearSystem::new(&p).unwrap().natural_frequencies();
    assert_eq!(w.len(), 1);
    assert!((w[0] - 1.0).abs() <= 1e-14, "{w:?}");
}

/// The documented state order: `[p, dp]` for the gear pair and `[y1, y2, p, dy1, dy2,
/// dp]` for the rotor-bearing system, with `p'` and `p_dot` naming `dp`, and no index
/// for a coordinate the model does not have.
#[test]
fn state_index_follows_the_documented_state_order() {
    let pair = GearSystem::new(&case("fig04.json").params).unwrap();
    assert_eq!(pair.state_index("p"), Some(0));
    for name in ["dp", "p'", "p_dot", " dp "] {
        assert_eq!(pair.state_index(name), Some(1), "{name}");
    }
    assert_eq!(pair.state_index("y1"), None);
    assert_eq!(pair.state_index("q"), None);
    let rotor = GearSystem::new(&case("fig11.json").params).unwrap();
    for (i, name) in ["y1", "y2", "p", "dy1", "dy2", "dp"].iter().enumerate() {
        assert_eq!(rotor.state_index(name), Some(i), "{name}");
    }
    assert_eq!(rotor.state_index("y2'"), Some(4));
    assert_eq!(rotor.state_index("p_dot"), Some(5));
    assert_eq!(rotor.state_index("y3"), None);
}

#[test]
fn with_applies_the_rules_and_leaves_the_original() {
    let p: Params = case("fig04.json").params.into_paper().unwrap();
    let zeta = p.mesh.zeta;
    let e = p.with("zeta", -1.0).unwrap_err();
    assert!(
        matches!(&e, ModelError::InvalidField { field, .. } if field == "zeta"),
        "{e}"
    );
    assert_eq!(p.mesh.zeta, zeta);
    let q = p.with("eps", 0.3).unwrap();
    assert_eq!(q.get("eps").unwrap(), 0.3);
    assert_eq!(p.get("eps").unwrap(), p.mesh.eps);
    assert!(p.with("b", f64::NAN).is_err());
    assert!(matches!(
        p.with("no_such_name", 1.0),
        Err(ModelError::UnknownParameter { .. })
    ));
}

#[test]
fn case_files_are_read_with_care() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    assert!(matches!(Case::load(&dir), Err(ModelError::Io { .. })));
    let text = std::fs::read_to_string(dir.join("../../data/paper/fig04.json")).unwrap();
    let extra = text.replacen('{', "{\"no_such_field\": 1,", 1);
    let e = Case::from_json(&extra).unwrap_err();
    assert!(e.to_string().contains("no_such_field"), "{e}");
    // a value of the wrong type is named by its path in the file
    let bad = text.replacen("\"zeta\": 0.05", "\"zeta\": \"x\"", 1);
    assert_ne!(bad, text);
    let e = Case::from_json(&bad).unwrap_err().to_string();
    assert!(e.contains("field `params.mesh.zeta`"), "{e}");
}

/// `affine_coefficient_taylor` is the Taylor series of `kappa` (two stiffness
/// harmonics): its sum at `u` is `kappa(t + u h)`, and its terms are the derivatives
/// (first two against central differences of `kappa`).
#[test]
fn the_taylor_coefficients_of_kappa_sum_to_kappa() {
    let p = case("fig04.json")
        .params
        .with("eps", 0.3)
        .unwrap()
        .with("eps2", 0.5)
        .unwrap()
        .with("omega", 1.7)
        .unwrap();
    let sys = GearSystem::new(&p).unwrap();
    let h = 0.21;
    let mut g = [0.0; 30];
    for k in 0..7 {
        let t = 0.9 * f64::from(k);
        assert!(sys.affine_coefficient_taylor(t, h, &mut g));
        for u in [0.0, 0.3, 0.77, 1.0] {
            let sum: f64 = g.iter().rev().fold(0.0, |acc, x| acc * u + x);
            let want = sys.kappa(t + u * h);
            assert!(
                (sum - want).abs() <= 1e-14,
                "t = {t}, u = {u}: {sum} vs {want}"
            );
        }
        let d = 1e-4;
        let d1 = (sys.kappa(t + d) - sys.kappa(t - d)) / (2.0 * d);
        let d2 = (sys.kappa(t + d) - 2.0 * sys.kappa(t) + sys.kappa(t - d)) / (d * d);
        assert!(
            (g[1] / h - d1).abs() < 1e-7,
            "t = {t}: {} vs {d1}",
            g[1] / h
        );
        assert!((2.0 * g[2] / (h * h) - d2).abs() < 1e-5, "t = {t}");
    }
}

#[test]
fn max_frequency_bounds_the_stiffest_free_motion_and_the_forcing() {
    // the bound keeps cells short against the fastest oscillation: it must reach the
    // frequency at the stiffest point of the mesh cycle, sqrt(1 + eps) for the gear
    // pair, the forcing W, and the natural frequencies of the 3-DOF system
    for (eps, w) in [(0.2, 0.8), (0.4, 1.5), (0.0, 2.5)] {
        let p = case("fig04.json")
            .params
            .with("eps", eps)
            .and_then(|p| p.with("omega", w))
            .unwrap();
        let f = GearSystem::new(&p).unwrap().max_frequency();
        assert!(f >= (1.0 + eps).sqrt() - 1e-15, "eps {eps}: {f}");
        assert!(f >= w, "W {w}: {f}");
    }
    for eps in [0.0, 0.2] {
        let p = case("fig11.json").params.with("eps", eps).unwrap();
        let sys = GearSystem::new(&p).unwrap();
        let top = sys.natural_frequencies().into_iter().fold(0.0, f64::max);
        let f = sys.max_frequency();
        assert!(top > 1.0 && f >= top, "eps {eps}: {f} < {top}");
    }
}

#[test]
fn the_system_runs_at_the_w_it_was_given_and_every_3dof_name_sets() {
    for (name, w) in [("fig04.json", 0.83), ("fig11.json", 1.37)] {
        let p = case(name).params.with("omega", w).unwrap();
        let sys = GearSystem::new(&p).unwrap();
        assert_eq!(sys.omega(), w, "{name}");
        assert!((sys.period() - 2.0 * std::f64::consts::PI / w).abs() < 1e-15);
    }
    // every parameter name of the 3-DOF model sets the value it names
    // (fat needs a nonzero omega_t)
    let p = case("fig11.json").params.with("omega_t", 0.7).unwrap();
    for name in [
        "kappa11", "kappa22", "kappa13", "kappa23", "fb1", "fb2", "bb1", "bb2", "omega_t", "fat",
    ] {
        let q = p
            .with(name, 0.123)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(q.get(name).unwrap(), 0.123, "{name}");
    }
}

#[test]
fn kappa_with_phased_harmonics_is_eq_3m() {
    // kappa(t) = 1 + eps sum_r ratio_r cos(r W t + phase_r)
    let mut p = case("fig04.json").params.into_paper().unwrap();
    p.mesh.eps = 0.2;
    p.mesh.omega = 1.3;
    p.mesh.eps_ratios = vec![1.0, 0.4];
    p.mesh.eps_phases = vec![0.3, 1.1];
    let sys = GearSystem::paper(&p).unwrap();
    for k in 0..12 {
        let t = 0.41 * f64::from(k);
        let want = 1.0 + 0.2 * ((1.3 * t + 0.3).cos() + 0.4 * (2.6 * t + 1.1).cos());
        assert!(
            (sys.kappa(t) - want).abs() < 1e-15,
            "t = {t}: {} vs {want}",
            sys.kappa(t)
        );
    }
}

#[test]
fn bearings_belong_to_the_rotor_bearing_model_only() {
    // fig04 is a gear_pair case, fig11 a rotor_bearing one: bearings moved from one to
    // the other, or taken away, are refused naming params.bearings
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/paper");
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap()).unwrap()
    };
    let (mut pair, mut rotor) = (read("fig04.json"), read("fig11.json"));
    assert_eq!(pair["model"], "gear_pair");
    assert_eq!(rotor["model"], "rotor_bearing");
    let bearings = rotor["params"]["bearings"].take();
    assert!(bearings.is_object(), "{bearings}");
    pair["params"]["bearings"] = bearings;
    for (v, rule) in [
        (pair, "only the rotor_bearing model"),
        (rotor, "needs its bearing"),
    ] {
        match Case::from_json(&v.to_string()) {
            Err(ModelError::InvalidField { field, rule: r, .. }) => {
                assert_eq!(field, "params.bearings");
                assert!(r.contains(rule), "{r}");
            }
            other => panic!("expected params.bearings refused, got {other:?}"),
        }
    }
}

#[test]
fn a_gearbox_clearance_scale_is_its_largest_half_clearance() {
    // half the dead zone's width: (drive + coast) / 2 of a mesh, (upper + lower) / 2 of a
    // clearance element; here 0.4 (mesh), 0.25 (element) and 0.7 in turn
    let g = |mesh: serde_json::Value, gap: f64| {
        let v = serde_json::json!({
            "omega": 1.0,
            "dofs": ["th_p", "th_g", "y_p"],
            "mass": [1.0, 2.0, 3.0],
            "springs": [
                {"coordinate": {"y_p": 1.0}, "stiffness": 4.0, "damping": 0.1},
                {"coordinate": {"th_g": 1.0}, "stiffness": 4.0, "damping": 0.1}
            ],
            "meshes": [{"coordinate": {"th_p": 1.0, "th_g": -1.0}, "stiffness": 1.0,
                        "damping": {"zeta": 0.05}, "backlash": mesh}],
            "clearances": [{"coordinate": {"y_p": 1.0}, "stiffness": 2.0, "gap": gap}],
            "loads": {"th_p": {"constant": 0.1}}
        });
        geardyn_model::Model::from(geardyn_model::Gearbox::from_value(&v).unwrap())
    };
    let sides = serde_json::json!({"drive": 0.5, "coast": 0.3});
    assert_eq!(g(sides.clone(), 0.2).clearance_scale(), 0.4);
    assert_eq!(g(sides, 0.25).clearance_scale(), 0.4);
    assert_eq!(g(serde_json::json!(0.1), 0.25).clearance_scale(), 0.25);
    assert_eq!(g(serde_json::json!(0.7), 0.25).clearance_scale(), 0.7);
}
