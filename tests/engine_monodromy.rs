//! Invariants of the monodromy matrix: Liouville's formula for the gear pair and the
//! 3-DOF rotor-bearing system (impacting or not), and the monodromy against central
//! finite differences of the period map, also for the discontinuous field of eq. (12)
//! (time-varying mesh damping, where the saltation matrix is not the identity).

use crate::common::case_params;
use geardyn_flow::{march_to_steady, Engine, FlowOptions, PwlSystem, Record, SteadyOptions};
use geardyn_model::{GearSystem, Params};
use nalgebra::DMatrix;

/// The steady state at `params` (marched from the static state) and, over one period
/// from it, the physical monodromy, the crossings and the end state.
struct Period {
    x0: Vec<f64>,
    mono: DMatrix<f64>,
    crossings: Vec<geardyn_flow::Crossing>,
    period: f64,
}

fn one_period(params: &Params, x0: Option<&[f64]>) -> Period {
    let sys = GearSystem::new(&params.clone().into()).unwrap();
    let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
    let x0 = match x0 {
        Some(x) => x.to_vec(),
        None => {
            let st = eng.state(&sys.static_state(), 0).unwrap();
            let end = march_to_steady(&mut eng, st, &SteadyOptions::default()).unwrap();
            end.state.z.as_slice()[..sys.n_phys()].to_vec()
        }
    };
    let mut st = eng.state(&x0, 0).unwrap();
    let adv = eng
        .advance(
            &mut st,
            1,
            Record {
                segments: false,
                monodromy: true,
            },
        )
        .unwrap();
    Period {
        mono: eng.physical_block(adv.monodromy.as_ref().unwrap()),
        crossings: adv.crossings,
        period: sys.period(),
        x0,
    }
}

/// The period map `x(0) -> x(T)` of the physical state.
fn period_map(params: &Params, x0: &[f64]) -> Vec<f64> {
    let sys = GearSystem::new(&params.clone().into()).unwrap();
    let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut st = eng.state(x0, 0).unwrap();
    eng.advance(&mut st, 1, Record::default()).unwrap();
    st.z.as_slice()[..sys.n_phys()].to_vec()
}

/// Central differences of the period map; the largest entry-wise difference to the
/// monodromy, relative to its largest entry.
fn fd_mismatch(params: &Params, per: &Period) -> f64 {
    let n = per.x0.len();
    let mut worst = 0.0f64;
    for j in 0..n {
        let dx = 1e-6 * per.x0[j].abs().max(1.0);
        let (mut xp, mut xm) = (per.x0.clone(), per.x0.clone());
        xp[j] += dx;
        xm[j] -= dx;
        let (fp, fm) = (period_map(params, &xp), period_map(params, &xm));
        for i in 0..n {
            let fd = (fp[i] - fm[i]) / (2.0 * dx);
            worst = worst.max((fd - per.mono[(i, j)]).abs());
        }
    }
    worst / per.mono.amax()
}

/// Gear pair, constant mesh damping: `det Phi(T) = exp(-2 zeta T)` on impacting and
/// non-impacting orbits of Fig. 4 (eps = 0.2, b = 1), and the monodromy equals central
/// differences of the period map.
#[test]
fn liouville_gear_pair() {
    let mut worst = 0.0f64;
    let mut worst_fd = 0.0f64;
    for (w, x0) in [
        (0.5, None),
        (0.9, None),
        (1.2, Some(vec![1.1, 1.5])),
        (1.4, None),
        (1.6, Some(vec![-1.5, 2.0])),
        (2.0, None),
    ] {
        let p = case_params("paper/fig04.json", &[("eps", 0.2), ("omega", w)]);
        let per = one_period(&p, x0.as_deref());
        let want = (-2.0 * p.mesh.zeta * per.period).exp();
        let det = per.mono.determinant();
        let rel = (det - want).abs() / want;
        worst = worst.max(rel);
        assert!(rel < 1e-12, "W {w}: det {det} vs exp(-2 zeta T) = {want}");
        let fd = fd_mismatch(&p, &per);
        worst_fd = worst_fd.max(fd);
        assert!(fd < 1e-6, "W {w}: monodromy vs finite differences {fd:e}");
        eprintln!(
            "gear pair W {w}: {} crossings, det rel. error {rel:.1e}, FD mismatch {fd:.1e}",
            per.crossings.len()
        );
    }
    eprintln!("gear pair Liouville: worst {worst:.2e}; FD worst {worst_fd:.2e}");
}

/// `trace(M^-1 C)` of eq. (3a), built from the case parameters: mass rows (1,0,0),
/// (0,1,0), (-1,1,1); damping 2 zeta_11 y1', 2 zeta_22 y2' and the mesh damping
/// 2 zeta_13 p', -2 zeta_23 p', 2 zeta p' in the three rows.
fn damping_trace(p: &Params) -> f64 {
    let br = p.bearings.as_ref().unwrap();
    let m = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 1.0, 1.0]);
    let c = DMatrix::from_row_slice(
        3,
        3,
        &[
            2.0 * br.zeta11,
            0.0,
            2.0 * br.zeta13,
            0.0,
            2.0 * br.zeta22,
            -2.0 * br.zeta23,
            0.0,
            0.0,
            2.0 * p.mesh.zeta,
        ],
    );
    (m.try_inverse().unwrap() * c).trace()
}

/// 3-DOF rotor-bearing system (Fig. 11: backlash; Fig. 13: backlash and bearing
/// clearances): it runs, and `det Phi(T) = exp(-trace(M^-1 C) T)` impacting or not.
#[test]
fn liouville_rotor_bearing() {
    let mut worst = 0.0f64;
    for (case, w, impacts) in [
        ("paper/fig11.json", 0.5, false),
        ("paper/fig11.json", 1.3, true),
        ("paper/fig13.json", 1.2, true),
    ] {
        let p = case_params(case, &[("eps", 0.2), ("omega", w)]);
        let per = one_period(&p, None);
        assert_eq!(per.mono.nrows(), 6);
        assert_eq!(
            !per.crossings.is_empty(),
            impacts,
            "{case} W {w}: crossings {:?}",
            per.crossings
        );
        let want = (-damping_trace(&p) * per.period).exp();
        let det = per.mono.determinant();
        let rel = (det - want).abs() / want;
        worst = worst.max(rel);
        eprintln!(
            "{case} W {w}: {} crossings/period, det {det:.6e} vs {want:.6e}, rel. error {rel:.1e}",
            per.crossings.len()
        );
        assert!(rel < 1e-10, "{case} W {w}: det {det} vs {want}");
        let fd = fd_mismatch(&p, &per);
        eprintln!("{case} W {w}: FD mismatch {fd:.1e}");
        assert!(
            fd < 1e-6,
            "{case} W {w}: monodromy vs finite differences {fd:e}"
        );
    }
    eprintln!("rotor-bearing Liouville: worst {worst:.2e}");
}

/// Eq. (12), time-varying mesh damping `2 zeta kappa(t)` in contact and none while
/// separated: the field jumps at the boundaries, the monodromy carries saltation matrices.
/// It must equal central differences of the period map, and its determinant is
/// `exp(-2 zeta ∫_contact kappa dt)` (each saltation matrix has determinant 1, the
/// velocity being continuous).
#[test]
fn time_varying_damping_monodromy() {
    let mut worst_fd = 0.0f64;
    let mut worst_det = 0.0f64;
    for (w, x0) in [
        (0.9, None),
        (1.4, None),
        (0.9, Some(vec![0.0, 1.2])),
        (1.6, Some(vec![-1.5, 2.0])),
    ] {
        let p = case_params("paper/fig07.json", &[("omega", w)]);
        assert_eq!(p.mesh.mesh_damping, geardyn_model::MeshDamping::TimeVarying);
        let per = one_period(&p, x0.as_deref());
        assert!(
            !per.crossings.is_empty(),
            "W {w}: expected an impacting orbit"
        );
        // contact intervals from the crossings
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let mut in_contact = sys.region_of(&per.x0) != 1;
        let (eps, zeta) = (p.mesh.eps, p.mesh.zeta);
        let kappa_int = |a: f64, b: f64| (b - a) - eps / w * ((w * b).sin() - (w * a).sin());
        let mut t_prev = 0.0;
        let mut integral = 0.0;
        for c in &per.crossings {
            if in_contact {
                integral += kappa_int(t_prev, c.t);
            }
            in_contact = c.to != 0;
            t_prev = c.t;
        }
        if in_contact {
            integral += kappa_int(t_prev, per.period);
        }
        let want = (-2.0 * zeta * integral).exp();
        let det = per.mono.determinant();
        let rel = (det - want).abs() / want;
        let fd = fd_mismatch(&p, &per);
        eprintln!(
            "eq. (12) W {w}: {} crossings, det rel. error {rel:.1e}, FD mismatch {fd:.1e}",
            per.crossings.len()
        );
        worst_fd = worst_fd.max(fd);
        worst_det = worst_det.max(rel);
        assert!(rel < 1e-10, "W {w}: det {det} vs {want}");
        assert!(fd < 1e-6, "W {w}: monodromy vs finite differences {fd:e}");
    }
    eprintln!("eq. (12): det worst {worst_det:.1e}, FD worst {worst_fd:.1e}");
}
