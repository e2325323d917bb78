//! Period doubling of Fig. 4's gear pair at eps = 0.4 near the principal parametric
//! resonance W ~ 2: the period-1 orbit loses stability through -1; the switched branch
//! is verified by direct simulation with a fresh engine.

mod common;

use geardyn_analysis::{core_branch, period_doubling_branch, to_branch, BranchOptions};
use geardyn_cont::SpecialKind;
use geardyn_flow::{Engine, FlowOptions, Record};
use geardyn_model::GearSystem;

#[test]
fn gear_pair_period_doubling_switch_verified_by_simulation() {
    let params = common::fig04(0.4);
    let opts = BranchOptions::default();
    let core = core_branch(&params.clone().into(), "omega", 1.95, 2.4, &opts).unwrap();
    let br = to_branch("omega", 1.95, 2.4, &core, opts.cont.newton.tol);
    let pd: Vec<_> = br
        .special_points
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
        .collect();
    assert_eq!(pd.len(), 1, "{:?}", br.special_points);
    let pd = pd[0];
    assert!(pd.param_bracket <= 1e-10);
    let mu_min = pd
        .data
        .multipliers
        .iter()
        .map(|m| (m[0] + 1.0).hypot(m[1]))
        .fold(f64::INFINITY, f64::min);
    assert!(
        mu_min < 1e-7,
        "a multiplier at -1: {:?}",
        pd.data.multipliers
    );
    assert_ne!(pd.stable_before, pd.stable_after);

    let br2 =
        period_doubling_branch(&params.clone().into(), "omega", pd, 1, 1.95, 2.4, &opts).unwrap();
    assert_eq!(br2.period, 2);
    assert!(br2.points.len() >= 3, "{:?}", br2.status);
    for pt in &br2.points {
        // direct simulation with a fresh engine: back after 2 periods, not after 1
        let mut p = params.clone();
        p.mesh.omega = pt.value;
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let mut e = Engine::new(&sys, FlowOptions::default()).unwrap();
        let mut st = e.state(&pt.state, 0).unwrap();
        e.advance(&mut st, 1, Record::default()).unwrap();
        let one = (0..2)
            .map(|i| (st.z[i] - pt.state[i]).abs())
            .fold(0.0, f64::max);
        e.advance(&mut st, 1, Record::default()).unwrap();
        let two = (0..2)
            .map(|i| (st.z[i] - pt.state[i]).abs())
            .fold(0.0, f64::max);
        assert!(two < 1e-10, "W = {}: 2-period residual {two:e}", pt.value);
        if (pt.value - pd.data.value).abs() > 1e-3 {
            assert!(one > 1e-4, "W = {}: not period 1 ({one:e})", pt.value);
        }
    }
    // a stable period-2 point is the attractor of a direct simulation from nearby
    let stable = br2
        .points
        .iter()
        .find(|p| p.stable && (p.value - pd.data.value).abs() > 0.01)
        .expect("a stable period-2 orbit");
    let mut p = params.clone();
    p.mesh.omega = stable.value;
    let sys = GearSystem::new(&p.clone().into()).unwrap();
    let x0 = [stable.state[0] + 1e-3, stable.state[1]];
    let r = geardyn_analysis::response::steady_response(
        &sys,
        &x0,
        &FlowOptions::default(),
        &geardyn_flow::SteadyOptions::default(),
    )
    .unwrap();
    assert_eq!(
        r.periodicity,
        geardyn_flow::Periodicity::Periodic { period: 2 },
        "W = {}",
        stable.value
    );
    assert!(
        (r.p_a - stable.p_a).abs() < 1e-8,
        "{} vs {}",
        r.p_a,
        stable.p_a
    );
}
