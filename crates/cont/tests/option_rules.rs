//! The documented ranges of the continuation and tracing options, checked at their edges
//! (gaps found by cargo-mutants, docs/testing.md): each value just inside is accepted, each
//! value on or just past an open edge is refused with an error naming the option.

use geardyn_cont::curves::TraceOptions;
use geardyn_cont::{ContError, ContOptions};

fn refused(r: Result<(), ContError>, option: &str, case: &str) {
    match r {
        Err(ContError::InvalidOption { name, .. }) => assert_eq!(name, option, "{case}"),
        other => panic!("{case}: expected `{option}` refused, got {other:?}"),
    }
}

fn accepted(r: Result<(), ContError>, case: &str) {
    assert!(r.is_ok(), "{case}: {r:?}");
}

#[test]
fn trace_options_at_the_edges_of_their_ranges() {
    let d = TraceOptions::default;
    accepted(d().validate(), "defaults");
    // 0 < ds_min <= ds <= ds_max <= 0.5, each inequality on its own
    let t = |f: &dyn Fn(&mut TraceOptions)| {
        let mut o = d();
        f(&mut o);
        o.validate()
    };
    accepted(
        t(&|o| (o.ds_min, o.ds, o.ds_max) = (0.01, 0.01, 0.01)),
        "all equal",
    );
    accepted(t(&|o| o.ds_max = 0.5), "ds_max = 0.5");
    refused(t(&|o| o.ds_min = 0.0), "ds", "ds_min = 0");
    refused(t(&|o| o.ds_min = 0.02), "ds", "ds_min > ds");
    refused(t(&|o| o.ds = 0.05), "ds", "ds > ds_max");
    refused(
        t(&|o| (o.ds, o.ds_max) = (0.6, 0.6)),
        "ds_max",
        "ds_max > 0.5",
    );
    refused(
        t(&|o| (o.ds_max) = f64::INFINITY),
        "ds_max",
        "ds_max infinite",
    );
    accepted(t(&|o| o.max_points = 2), "max_points = 2");
    refused(t(&|o| o.max_points = 1), "max_points", "max_points = 1");
    refused(t(&|o| o.test_tol = 0.0), "test_tol", "test_tol = 0");
    accepted(t(&|o| o.fd_step = 0.009), "fd_step = 0.009");
    refused(t(&|o| o.fd_step = 1e-2), "fd_step", "fd_step = 1e-2");
    refused(t(&|o| o.fd_step = 0.0), "fd_step", "fd_step = 0");
    refused(t(&|o| o.min_cos = 1.0), "min_cos", "min_cos = 1");
    refused(t(&|o| o.min_cos = 0.0), "min_cos", "min_cos = 0");
    // target_angle in (0, acos(min_cos))
    let edge = d().min_cos.acos();
    accepted(t(&|o| o.target_angle = 0.99 * edge), "target_angle inside");
    refused(
        t(&|o| o.target_angle = edge),
        "target_angle",
        "target_angle on the edge",
    );
    refused(
        t(&|o| o.target_angle = 0.0),
        "target_angle",
        "target_angle = 0",
    );
    accepted(t(&|o| o.creep_ds = 0.0), "creep_ds = 0");
    refused(
        t(&|o| o.creep_ds = -1e-9),
        "creep_ds/creep_steps",
        "creep_ds < 0",
    );
    refused(
        t(&|o| o.creep_steps = 0),
        "creep_ds/creep_steps",
        "creep_steps = 0",
    );
}

#[test]
fn continuation_options_at_the_edges_of_their_ranges() {
    let d = ContOptions::default;
    accepted(d().validate(), "defaults");
    let t = |f: &dyn Fn(&mut ContOptions)| {
        let mut o = d();
        f(&mut o);
        o.validate()
    };
    accepted(
        t(&|o| (o.ds_min, o.ds, o.ds_max) = (0.01, 0.01, 0.01)),
        "all equal",
    );
    refused(t(&|o| o.ds_min = 0.0), "ds", "ds_min = 0");
    refused(t(&|o| o.ds_min = 0.03), "ds", "ds_min > ds");
    refused(t(&|o| o.ds = 0.09), "ds", "ds > ds_max");
    refused(t(&|o| o.min_cos = 1.0), "min_cos", "min_cos = 1");
    let edge = d().min_cos.acos();
    accepted(t(&|o| o.target_angle = 0.99 * edge), "target_angle inside");
    refused(
        t(&|o| o.target_angle = edge),
        "target_angle",
        "target_angle on the edge",
    );
    refused(
        t(&|o| o.max_deviation = 0.0),
        "max_deviation",
        "max_deviation = 0",
    );
    refused(t(&|o| o.locate_tol = 0.0), "locate_tol", "locate_tol = 0");
    accepted(t(&|o| o.approach = 0.149), "approach = 0.149");
    refused(t(&|o| o.approach = 0.148), "approach", "approach = 0.148");
    refused(t(&|o| o.approach = 0.25), "approach", "approach = 0.25");
    refused(t(&|o| o.max_steps = 0), "max_steps", "max_steps = 0");
    refused(t(&|o| o.max_norm = Some(0.0)), "max_norm", "max_norm = 0");
    accepted(t(&|o| o.max_norm = Some(1e-3)), "max_norm > 0");
    // natural_min must lie strictly above sin(acos(min_cos)): the fold guarantee
    let turn = d().min_cos.acos().sin();
    refused(
        t(&|o| o.natural_min = turn),
        "natural_min",
        "natural_min on the edge",
    );
    accepted(
        t(&|o| o.natural_min = turn * (1.0 + 1e-12)),
        "natural_min just above",
    );
    refused(
        t(&|o| o.natural_min = f64::NAN),
        "natural_min",
        "natural_min NaN",
    );
}

#[test]
fn newton_fd_step_lies_in_its_open_interval() {
    let t = |step: f64| {
        let mut o = ContOptions::default();
        o.newton.fd_step = step;
        o.validate()
    };
    accepted(t(0.05), "newton.fd_step = 0.05");
    for bad in [-1e-6, 0.0, 0.1, 0.2, f64::NAN] {
        refused(t(bad), "newton.fd_step", &format!("newton.fd_step = {bad}"));
    }
}
