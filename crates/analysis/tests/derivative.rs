//! `G_lambda` by central differences against Richardson extrapolation, and the
//! corrector's forward difference against both, on an impacting time-varying orbit of
//! Fig. 4 (eps = 0.2).

mod common;

use geardyn_analysis::{start_orbit, BranchOptions, GearProblem};
use geardyn_cont::shooting::{g_lambda, g_lambda_forward};
use geardyn_cont::PeriodicProblem;

#[test]
fn central_difference_matches_richardson() {
    let params = common::fig04(0.2);
    let opts = BranchOptions::default();
    for (name, value) in [("omega", 0.9), ("eps", 0.2), ("fm", 0.1)] {
        let mut p = params.clone();
        p.set("omega", 0.9).unwrap();
        let mut prob = GearProblem::new(&p.clone().into(), name, opts.flow.clone()).unwrap();
        let sol = start_orbit(&mut prob, value, &opts).unwrap();
        assert!(sol.crossings > 0, "the orbit impacts");
        let h = opts.cont.newton.fd_step;
        let d1 = g_lambda(&mut prob, &sol.x, 1, h).unwrap();
        let d2 = g_lambda(&mut prob, &sol.x, 1, h / 2.0).unwrap();
        let rich = (&d2 * 4.0 - &d1) / 3.0;
        let err = (&d1 - &rich).amax() / (1.0 + rich.amax());
        assert!(err < 1e-7, "{name}: relative error {err:e}, {d1} vs {rich}");
        assert_eq!(prob.param(), value, "parameter restored");
        // the corrector's forward difference from the orbit's own period map
        let phi = prob.propagate(&sol.x, 1, false).unwrap().x;
        let step = opts.cont.newton.fd_forward;
        let fwd = g_lambda_forward(&mut prob, &sol.x, &phi, 1, step).unwrap();
        let err = (&fwd - &rich).amax() / (1.0 + rich.amax());
        assert!(err < 1e-6, "{name}: forward difference off by {err:e}");
        assert_eq!(prob.param(), value, "parameter restored");
    }
}
