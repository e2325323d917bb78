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
