//! Carry-sweeps in any parameter: a failed point is named by the swept parameter, and
//! the skipping sweep restarts from the static state after it.

use geardyn_analysis::sweep::{sweep, sweep_skipping, SweepSpec};
use geardyn_analysis::AnalysisError;
use geardyn_flow::{FlowOptions, SteadyOptions};
use geardyn_model::Case;

fn case() -> Case {
    Case::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/paper/fig04.json"
    ))
    .expect("shipped case")
}

#[test]
fn an_eps_sweep_names_eps_at_the_failed_point() {
    let case = case();
    let (flow, steady) = (FlowOptions::default(), SteadyOptions::default());
    let spec = SweepSpec {
        params: &case.params,
        param: "eps",
        flow: &flow,
        steady: &steady,
    };
    let f = sweep(&spec, &[0.1, 1.5, 0.2], None, &mut || {})
        .expect_err("eps >= 1 fails (negative stiffness)");
    assert_eq!(f.points.len(), 1);
    match &f.error {
        AnalysisError::SweepPoint { param, value, .. } => {
            assert_eq!((param.as_str(), *value), ("eps", 1.5));
        }
        other => panic!("not a sweep point error: {other}"),
    }
    assert!(f.error.to_string().contains("eps = 1.5"), "{}", f.error);
}

#[test]
fn the_skipping_sweep_restarts_from_the_static_state() {
    let case = case();
    let (flow, steady) = (FlowOptions::default(), SteadyOptions::default());
    let spec = SweepSpec {
        params: &case.params,
        param: "eps",
        flow: &flow,
        steady: &steady,
    };
    let (points, failures) = sweep_skipping(&spec, &[0.1, 1.5, 0.2]);
    assert_eq!((points.len(), failures.len()), (2, 1));
    let fresh = sweep(&spec, &[0.2], None, &mut || {}).expect("one point");
    assert_eq!(
        points[1], fresh[0],
        "the point after the failure starts afresh"
    );
    let carried = sweep(&spec, &[0.1, 0.2], None, &mut || {}).expect("two points");
    assert_eq!(points[0], carried[0]);
}

/// A sweep point is finished by Newton on the orbit the march settles on: the same
/// orbit (period, contact, p_a to 1e-9) as the march alone run to 1e-13 from the same
/// state, in far fewer periods — up to the period doubling at W ~ 2 (period 1, a
/// multiplier near -1; single-sided impacts, then none), on the period-2 orbit the down sweep follows there while a
/// stable period-1 orbit coexists (the march's attractor must win), and past the
/// doubling to period 4.
#[test]
fn newton_finishes_the_march_on_the_march_s_own_attractor() {
    use geardyn_analysis::response::steady_on;
    use geardyn_flow::{Engine, Periodicity};
    use geardyn_model::GearSystem;
    let mut case = case();
    case.params.set("eps", 0.2).expect("eps");
    let flow = FlowOptions::default();
    let steady = SteadyOptions::default();
    let tight = SteadyOptions {
        tol: 1e-13,
        max_periods: 400_000,
        ..SteadyOptions::default()
    };
    let spec = SweepSpec {
        params: &case.params,
        param: "omega",
        flow: &flow,
        steady: &steady,
    };
    let up: Vec<f64> = (0..12).map(|i| 1.5 + 0.04 * f64::from(i)).collect();
    let down: Vec<f64> = (0..6).map(|i| 2.0 - 0.04 * f64::from(i)).collect();
    let mut periods_seen = Vec::new();
    for values in [up, down] {
        let points = sweep(&spec, &values, None, &mut || {}).expect("sweep");
        let mut start: Option<Vec<f64>> = None;
        for (w, pt) in values.iter().zip(&points) {
            let mut p = case.params.clone();
            p.set("omega", *w).expect("omega");
            let sys = GearSystem::new(&p).expect("system");
            let x0 = start.clone().unwrap_or_else(|| sys.static_state());
            let mut engine = Engine::new(&sys, flow.clone()).expect("engine");
            let st = engine.state(&x0, 0).expect("state");
            let (march, _) = steady_on(&mut engine, st, &tight).expect("tight march");
            assert!(
                matches!(march.periodicity, Periodicity::Periodic { .. }),
                "W = {w}: the tight march finds no period"
            );
            assert_eq!(pt.periodicity, march.periodicity, "W = {w}");
            assert_eq!(pt.contact, march.contact, "W = {w}");
            assert!(
                (pt.p_a - march.p_a).abs() <= 1e-9,
                "W = {w}: p_a {} vs the tight march's {}",
                pt.p_a,
                march.p_a
            );
            assert!(pt.residual <= 1e-11, "W = {w}: residual {:e}", pt.residual);
            assert!(
                pt.periods_run < march.periods_run,
                "W = {w}: {} periods, the march {}",
                pt.periods_run,
                march.periods_run
            );
            periods_seen.push(pt.periodicity);
            start = Some(pt.state.clone());
        }
    }
    for period in [1, 2, 4] {
        assert!(
            periods_seen.contains(&Periodicity::Periodic { period }),
            "no period-{period} point: {periods_seen:?}"
        );
    }
}
