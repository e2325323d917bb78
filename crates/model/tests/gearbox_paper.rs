//! The paper's two models written in the general gearbox form (`data/systems/fig04.json`,
//! `fig11.json`) against the built-in `GearSystem` of `data/paper/`: the engine matrices
//! of every region at several times agree to 1e-14 relative, and a few periods of the
//! engine from the same state agree to 1e-12.

use geardyn_flow::{Engine, FlowOptions, PwlSystem, Record};
use geardyn_model::{Case, GearSystem, Gearbox, GearboxSystem, Params};
use nalgebra::DMatrix;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn gearbox(name: &str) -> Gearbox {
    let text = std::fs::read_to_string(root().join("data/systems").join(name)).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["model"], "gearbox");
    Gearbox::from_value(&v["params"]).unwrap()
}

fn paper(name: &str) -> Params {
    Case::load(root().join("data/paper").join(name))
        .unwrap()
        .params
        .into_paper()
        .unwrap()
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

/// Every region, several t: the same matrices; a few periods: the same states.
fn same_system(g: &GearboxSystem, p: &GearSystem, what: &str) {
    assert_eq!(g.dim(), p.dim(), "{what}: dim");
    assert_eq!(g.n_phys(), p.n_phys(), "{what}: n_phys");
    assert_eq!(g.clearances(), p.clearances(), "{what}: clearances");
    assert_eq!(g.mesh_coord(0), p.mesh_coord(), "{what}: mesh coordinate");
    assert_eq!(
        g.mesh_clearance(0),
        p.mesh_clearance(),
        "{what}: mesh clearance"
    );
    assert!(
        (g.period() - p.period()).abs() <= 1e-15 * p.period(),
        "{what}: period"
    );
    assert_eq!(g.is_time_invariant(), p.is_time_invariant(), "{what}");
    let m = g.dim();
    let (mut a, mut b) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
    for region in 0..p.n_regions() {
        for i in 0..7 {
            let t = f64::from(i) * 0.91 * p.period() / 7.0;
            g.matrix(region, t, &mut a);
            p.matrix(region, t, &mut b);
            let e = rel(&a, &b);
            assert!(
                e <= 1e-14,
                "{what}: region {region}, t = {t}: {e:e}\n{a}\n{b}"
            );
        }
        let (mut a0, mut a1, mut b0, mut b1) = (a.clone(), a.clone(), b.clone(), b.clone());
        assert!(g.affine_parts(region, &mut a0, &mut a1), "{what}: affine");
        assert!(p.affine_parts(region, &mut b0, &mut b1));
        assert!(
            rel(&a0, &b0) <= 1e-14 && rel(&a1, &b1) <= 1e-14,
            "{what}: split"
        );
    }
    for i in 0..5 {
        let t = 0.3 + f64::from(i);
        assert!((g.affine_coefficient(t) - p.affine_coefficient(t)).abs() <= 1e-15);
    }
    // the static state, the mean mesh force F_m, the LTI modes
    let (xs, xp) = (g.static_state(), p.static_state());
    for (u, v) in xs.iter().zip(&xp) {
        assert!(
            (u - v).abs() <= 1e-13 * (1.0 + v.abs()),
            "{what}: static {xs:?} vs {xp:?}"
        );
    }
    let (wg, wp) = (g.natural_frequencies(), p.natural_frequencies());
    for (u, v) in wg.iter().zip(&wp) {
        assert!(
            (u - v).abs() <= 1e-12 * v,
            "{what}: natural frequencies {wg:?} vs {wp:?}"
        );
    }
    let (mg, kg, cg) = g.lti_matrices();
    let (mp, kp, cp) = p.lti_matrices();
    assert!(rel(&(&mg * &kg), &(&mp * &kp)) <= 1e-14, "{what}: M^-1 K");
    assert!(rel(&(&mg * &cg), &(&mp * &cp)) <= 1e-14, "{what}: M^-1 C");
    // the engine from the same state, over a few periods, with impacts
    let mut x0 = xp.clone();
    x0[p.mesh_coord()] += 1.7; // a kick that makes the teeth separate and hit back
    let opts = FlowOptions::default();
    let mut eg = Engine::new(g, opts.clone()).unwrap();
    let mut ep = Engine::new(p, opts).unwrap();
    let mut sg = eg.state(&x0, 0).unwrap();
    let mut sp = ep.state(&x0, 0).unwrap();
    let rec = Record {
        segments: false,
        monodromy: true,
    };
    let ag = eg.advance(&mut sg, 4, rec).unwrap();
    let ap = ep.advance(&mut sp, 4, rec).unwrap();
    assert_eq!(ag.crossings.len(), ap.crossings.len(), "{what}: crossings");
    assert!(
        !ap.crossings.is_empty(),
        "{what}: the kick must cause impacts"
    );
    let scale = sp.z.amax();
    let e = (&sg.z - &sp.z).amax() / scale;
    assert!(e <= 1e-12, "{what}: state after 4 periods differs by {e:e}");
    let (mg, mp) = (ag.monodromy.unwrap(), ap.monodromy.unwrap());
    assert!(
        rel(&mg, &mp) <= 1e-12,
        "{what}: monodromy {:e}",
        rel(&mg, &mp)
    );
}

#[test]
fn fig04_general_form_is_the_gear_pair() {
    let g = gearbox("fig04.json");
    let p = paper("fig04.json");
    same_system(
        &GearboxSystem::new(&g).unwrap(),
        &GearSystem::new(&p.clone().into()).unwrap(),
        "fig04",
    );
    // the paper's --set names mean the same on both
    for (name, v) in [
        ("eps", 0.1),
        ("zeta", 0.07),
        ("fah", 0.08),
        ("b", 0.5),
        ("fm", 0.3),
        ("omega", 0.73),
        ("eps", 0.0),
    ] {
        let gs = g.with(name, v).unwrap();
        let ps = p.with(name, v).unwrap();
        assert!(
            (gs.get(name).unwrap() - v).abs() <= 1e-15 * v.abs().max(1.0),
            "{name}"
        );
        same_system(
            &GearboxSystem::new(&gs).unwrap(),
            &GearSystem::new(&ps.clone().into()).unwrap(),
            name,
        );
    }
    let gs = g.with("load_ratio", 4.0).unwrap();
    let ps = p.with("load_ratio", 4.0).unwrap();
    same_system(
        &GearboxSystem::new(&gs).unwrap(),
        &GearSystem::new(&ps.clone().into()).unwrap(),
        "load_ratio",
    );
    // two harmonics: eps2 is the ratio eps_2 / eps_1 on both
    let gs = g.with("eps2", 0.5).unwrap().with("fah2", 0.01).unwrap();
    let ps = p.with("eps2", 0.5).unwrap().with("fah2", 0.01).unwrap();
    same_system(
        &GearboxSystem::new(&gs).unwrap(),
        &GearSystem::new(&ps.clone().into()).unwrap(),
        "eps2",
    );
}

#[test]
fn fig11_general_form_is_the_rotor_bearing_system() {
    let g = gearbox("fig11.json");
    let p = paper("fig11.json");
    let sys = GearboxSystem::new(&g).unwrap();
    assert_eq!(sys.coordinate_names(), ["y_p", "y_g", "mesh1"]);
    assert!((sys.mean_mesh_force(0) - 0.1).abs() <= 1e-15);
    same_system(&sys, &GearSystem::new(&p.clone().into()).unwrap(), "fig11");
    for (name, v) in [("eps", 0.4), ("fah", 0.03), ("fm", 0.2), ("omega", 1.4)] {
        let gs = g.with(name, v).unwrap();
        let ps = p.with(name, v).unwrap();
        let what = format!("fig11 {name}");
        same_system(
            &GearboxSystem::new(&gs).unwrap(),
            &GearSystem::new(&ps.clone().into()).unwrap(),
            &what,
        );
    }
    // the paper's zeta is zeta_33 alone; one mesh dashpot also damps the bearing rows
    // (zeta_13 = zeta kappa_13): the general form's zeta is the paper's with both
    let gs = g.with("zeta", 0.02).unwrap();
    let ps = p
        .with("zeta", 0.02)
        .unwrap()
        .with("zeta13", 0.005)
        .unwrap()
        .with("zeta23", 0.005)
        .unwrap();
    same_system(
        &GearboxSystem::new(&gs).unwrap(),
        &GearSystem::new(&ps.clone().into()).unwrap(),
        "fig11 zeta",
    );
    // bearing clearances: the springs become clearance elements (stiffness dead-zoned,
    // damping always on), the paper's bb1, bb2
    let mut gc = g.clone();
    let springs = std::mem::take(&mut gc.springs);
    for s in springs {
        gc.clearances
            .push(geardyn_model::gearbox::ClearanceElement {
                name: s.name,
                coordinate: s.coordinate,
                stiffness: s.stiffness,
                damping: s.damping,
                gap: geardyn_model::gearbox::Gap {
                    upper: 0.3,
                    lower: 0.3,
                },
            });
    }
    let pc = p
        .with("bb1", 0.3)
        .unwrap()
        .with("bb2", 0.3)
        .unwrap()
        .with("fb1", 0.05)
        .unwrap();
    // the paper's radial preload F_b1 is a load -F_b1 / kappa_13 on y_p
    gc.set("load.y_p", -0.05 / 0.25).unwrap();
    gc.validate().unwrap();
    same_system(
        &GearboxSystem::new(&gc).unwrap(),
        &GearSystem::new(&pc.clone().into()).unwrap(),
        "fig11 bearings",
    );
}
