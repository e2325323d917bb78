//! The stability kernel against the flow engine: same monodromy, order 6, Liouville,
//! and the affine reconstruction A(t) = A0 + kappa(t) A1 of the engine's matrix.

use geardyn_analysis::floquet_map::{excitation, ltv_parts, monodromy};
use geardyn_flow::{Engine, FlowOptions, PwlSystem};
use geardyn_model::{Case, GearSystem, MeshDamping, Params};
use geardyn_stability::Homogeneous;
use nalgebra::DMatrix;

fn load(name: &str) -> Params {
    Case::load(format!(
        "{}/../../data/paper/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .params
    .into_paper()
    .unwrap()
}

/// Physical block of the product of the engine's cell propagators over one period.
fn engine_monodromy(p: &Params) -> DMatrix<f64> {
    let sys = GearSystem::new(&p.clone().into()).unwrap();
    let n = sys.n_phys();
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let cells = engine.cell_propagators(0).unwrap();
    let m = cells
        .iter()
        .fold(DMatrix::identity(sys.dim(), sys.dim()), |acc, c| c * acc);
    m.view((0, 0), (n, n)).into_owned()
}

fn cases() -> Vec<Params> {
    let mut out = Vec::new();
    for (name, omega, eps) in [
        ("fig03", 1.3, 0.2),
        ("fig03", 0.4, 0.6),
        ("fig10", 1.1, 0.3),
        ("fig10", 1.85, 0.5),
    ] {
        let mut p = load(name);
        p.mesh.omega = omega;
        p.mesh.eps = eps;
        out.push(p);
    }
    // two harmonics with phases, and eq. (12) damping
    let mut p = load("fig03");
    p.set("eps2", 0.4).unwrap();
    p.mesh.eps_phases = vec![0.3, 1.1];
    p.mesh.mesh_damping = MeshDamping::TimeVarying;
    out.push(p);
    out
}

#[test]
fn same_monodromy_as_the_engine() {
    for p in cases() {
        let ours = monodromy(&p.clone().into(), None, 1e-13).unwrap();
        let theirs = engine_monodromy(&p);
        let err = (&ours.matrix - &theirs).amax() / theirs.amax().max(1.0);
        println!(
            "W = {}, eps = {}: |M - M_engine| = {err:.2e} ({} cells)",
            p.mesh.omega, p.mesh.eps, ours.cells
        );
        assert!(err < 1e-10, "{err:e}");
    }
}

#[test]
fn affine_reconstruction_is_exact() {
    for p in cases() {
        let h = Homogeneous::new(&ltv_parts(&p.clone().into(), None).unwrap()).unwrap();
        let (a0, a1) = h.matrices();
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let n = sys.n_phys();
        let mut a = DMatrix::zeros(sys.dim(), sys.dim());
        for k in 0..17 {
            let t = 0.37 * k as f64;
            sys.matrix(0, t, &mut a);
            let got = &a0 + &a1 * sys.kappa(t);
            let err = (got - a.view((0, 0), (n, n))).amax();
            assert!(err < 1e-15, "t = {t}: {err:e}");
        }
    }
}

#[test]
fn magnus_kernel_has_order_six() {
    for p in cases().into_iter().take(3) {
        let h = Homogeneous::new(&ltv_parts(&p.clone().into(), None).unwrap()).unwrap();
        let reference = h.monodromy_cells(&excitation(&p.clone().into()).unwrap(), 4096);
        let err =
            |n| (h.monodromy_cells(&excitation(&p.clone().into()).unwrap(), n) - &reference).amax();
        let n0 = if h.dof == 1 { 16 } else { 32 };
        let (e1, e2, e3) = (err(n0), err(2 * n0), err(4 * n0));
        let (o1, o2) = ((e1 / e2).log2(), (e2 / e3).log2());
        println!(
            "W = {}: errors {e1:.2e} {e2:.2e} {e3:.2e}, observed orders {o1:.2} {o2:.2}",
            p.mesh.omega
        );
        assert!(e3 > 1e-13, "errors at rounding level: pick fewer cells");
        assert!((5.6..6.6).contains(&o2), "observed order {o2}");
    }
}

#[test]
fn liouville_determinant() {
    for p in cases() {
        let h = Homogeneous::new(&ltv_parts(&p.clone().into(), None).unwrap()).unwrap();
        let m = monodromy(&p.clone().into(), None, 1e-13).unwrap().matrix;
        let (a0, a1) = h.matrices();
        let period = 2.0 * std::f64::consts::PI / p.mesh.omega;
        // mean of kappa over a period is 1: det M = exp(T tr(A0 + A1))
        let want = (period * (a0 + a1).trace()).exp();
        let got = m.determinant();
        assert!((got / want - 1.0).abs() < 1e-11, "det {got} vs {want}");
    }
}
