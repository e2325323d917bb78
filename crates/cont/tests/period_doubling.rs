//! Period doubling: detected and located, and the switched branch has period 2.
//! (1) The logistic map (closed form: doubling at r = 3, period-2 orbit known).
//! (2) Fig. 4's gear pair at eps = 0.4 near the principal parametric resonance W ~ 2:
//! the period-1 orbit loses stability through -1; the switched branch is verified by
//! direct simulation with a fresh engine.

mod common;

use geardyn_cont::gear::{core_branch, period_doubling_branch, to_branch};
use geardyn_cont::palc::branch_from;
use geardyn_cont::samples::LogisticMap;
use geardyn_cont::switching::switch_period_doubling;
use geardyn_cont::{continuation, BranchOptions, ContOptions, PeriodicProblem, SpecialKind};
use geardyn_flow::{Engine, FlowOptions, Record};
use geardyn_model::GearSystem;
use nalgebra::DVector;

#[test]
fn logistic_map_doubling_and_switch() {
    let mut p = LogisticMap { r: 2.5 };
    let x0 = DVector::from_element(1, 0.6);
    let opts = ContOptions::default();
    let br = branch_from(&mut p, &x0, 3.4, 1, &opts).unwrap();
    for pt in &br.points {
        assert!((pt.x[0] - (1.0 - 1.0 / pt.param)).abs() < 1e-12);
        assert!((pt.multipliers[0][0] - (2.0 - pt.param)).abs() < 1e-9);
    }
    let pd: Vec<_> = br
        .specials
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
        .collect();
    assert_eq!(pd.len(), 1);
    assert!(
        (pd[0].point.param - 3.0).abs() <= 1e-10,
        "{}",
        pd[0].point.param
    );
    let sw = switch_period_doubling(&mut p, &pd[0].point.x, 3.0, 1, 1e-2, &opts.newton).unwrap();
    let br2 = continuation(&mut p, sw.solution, &sw.guide, (2.5, 3.4), 2, &opts);
    assert_eq!(br2.period, 2);
    assert!(br2.points.len() > 3);
    for pt in &br2.points {
        let (lo, hi) = LogisticMap::period_two(pt.param);
        let d = (pt.x[0] - lo).abs().min((pt.x[0] - hi).abs());
        // the state error is the residual over the distance of (Phi^2 - I) from
        // singular, which vanishes at the doubling: tight away from it
        let bound = if pt.param > 3.05 { 1e-10 } else { 1e-7 };
        assert!(d < bound, "r = {}: {} vs {lo}, {hi}", pt.param, pt.x[0]);
        assert!(pt.residual <= 1e-11 * (1.0 + pt.x[0].abs()));
        assert!(pt.param >= 3.0 - 1e-12);
    }
}

#[test]
fn gear_pair_period_doubling_switch_verified_by_simulation() {
    let params = common::fig04(0.4);
    let opts = BranchOptions::default();
    let core = core_branch(&params, "omega", 1.95, 2.4, &opts).unwrap();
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

    let br2 = period_doubling_branch(&params, "omega", pd, 1, 1.95, 2.4, &opts).unwrap();
    assert_eq!(br2.period, 2);
    assert!(br2.points.len() >= 3, "{:?}", br2.status);
    for pt in &br2.points {
        // direct simulation with a fresh engine: back after 2 periods, not after 1
        let mut p = params.clone();
        p.mesh.omega = pt.value;
        let sys = GearSystem::new(&p).unwrap();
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
    let sys = GearSystem::new(&p).unwrap();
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
    let _ = PeriodicProblem::dim(&LogisticMap { r: 1.0 });
}
