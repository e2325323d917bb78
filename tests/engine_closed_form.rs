//! The engine against closed forms: the LTI steady state.

use crate::common::case_params;
use geardyn_analysis::response::steady_response;
use geardyn_flow::{FlowOptions, SteadyOptions};
use geardyn_model::GearSystem;

/// b = 0, eps = 0: p = Fm + Re[Fah W^2 e^{iWt} / (1 - W^2 + 2 i zeta W)].
#[test]
fn lti_steady_state_equals_closed_form() {
    for &w in &[0.3, 0.7, 1.0, 1.3, 2.0] {
        let p = case_params("paper/fig03.json", &[("eps", 0.0), ("omega", w)]);
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let (fm, fah, zeta) = (p.mesh.fm, p.mesh.fah[0], p.mesh.zeta);
        let den_re = 1.0 - w * w;
        let den_im = 2.0 * zeta * w;
        let amp = fah * w * w / (den_re * den_re + den_im * den_im).sqrt();
        let phase = -den_im.atan2(den_re);
        let steady = SteadyOptions {
            tol: 1e-13,
            ..SteadyOptions::default()
        };
        let r =
            steady_response(&sys, &sys.static_state(), &FlowOptions::default(), &steady).unwrap();
        assert!(
            (r.p_a - amp).abs() < 1e-10,
            "W = {w}: p_a {} vs {}",
            r.p_a,
            amp
        );
        assert!((r.p_m - fm).abs() < 1e-10, "W = {w}: p_m {} vs {fm}", r.p_m);
        let p0 = fm + amp * phase.cos();
        let v0 = -amp * w * phase.sin();
        assert!(
            (r.state[0] - p0).abs() < 1e-10,
            "W = {w}: p(0) {} vs {p0}",
            r.state[0]
        );
        assert!(
            (r.state[1] - v0).abs() < 1e-10,
            "W = {w}: p'(0) {} vs {v0}",
            r.state[1]
        );
        assert!((r.p_rms - (fm * fm + amp * amp / 2.0).sqrt()).abs() < 1e-10);
    }
}

/// Backlash, eps = 0, no separation: the elastic mesh force is `p - b`, so the dynamic
/// factor is `1 + |X| / Fm` with the closed-form amplitude `|X|`. Many W, so that the
/// force maximum falls next to a cell boundary for some of them (a maximum there was once
/// missed by the refinement, which stayed inside one cell).
#[test]
fn dynamic_factor_without_separation_equals_closed_form() {
    let (fm, fah, zeta) = (0.0604, 0.019, 0.1);
    for i in 0..=40 {
        let w = 0.3 + 0.01 * i as f64;
        let p = case_params(
            "paper/fig04.json",
            &[
                ("eps", 0.0),
                ("fm", fm),
                ("fah", fah),
                ("zeta", zeta),
                ("omega", w),
            ],
        );
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let amp = fah * w * w / ((1.0 - w * w).powi(2) + (2.0 * zeta * w).powi(2)).sqrt();
        let r = steady_response(
            &sys,
            &sys.static_state(),
            &FlowOptions::default(),
            &SteadyOptions::default(),
        )
        .unwrap();
        assert!(r.p_min > p.mesh.b, "W = {w}: the orbit separates");
        let df = r.dynamic_factor.expect("Fm > 0");
        let want = 1.0 + amp / fm;
        assert!((df - want).abs() < 1e-9, "W = {w}: DF {df} vs {want}");
    }
}
