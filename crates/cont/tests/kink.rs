//! A branch with a corner: the map `y -> y/2 + |r|/2` has the fixed point `x* = |r|`,
//! whose tangent turns by 90 degrees at `r = 0`. No step can pass it, so the step is
//! halved below `ds_min` and the branch ends as a failure of the computation, not as bad
//! input. On a smooth circular arc, by contrast, the step settles where consecutive
//! tangents turn by the target angle.

use geardyn_cont::palc::branch_from;
use geardyn_cont::samples::ScalarAffine;
use geardyn_cont::{ContError, ContOptions, Stop};
use nalgebra::DVector;

#[test]
fn a_corner_ends_the_branch_as_a_step_too_small_failure() {
    let mut p = ScalarAffine {
        r: -1.0,
        mu: 0.5,
        c: Box::new(|r| 0.5 * r.abs()),
        margin: None,
    };
    let x0 = DVector::from_element(1, 1.0);
    let opts = ContOptions::default();
    let br = branch_from(&mut p, &x0, 1.0, 1, &opts).unwrap();
    let Stop::Failed { error, last_param } = &br.stop else {
        panic!("expected a failure at the corner, got {:?}", br.stop);
    };
    match error.as_ref() {
        ContError::StepTooSmall { param, ds_min } => {
            assert_eq!(*ds_min, opts.ds_min);
            assert_eq!(param, last_param);
        }
        e => panic!("expected StepTooSmall, got {e}"),
    }
    assert!(!error.is_bad_input(), "{error}");
    // it stopped just before the corner, every point on the branch x* = -r
    assert!(
        *last_param < 0.0 && *last_param > -opts.ds_max,
        "{last_param}"
    );
    for pt in &br.points {
        assert!(
            pt.param <= 0.0 && (pt.x[0] + pt.param).abs() < 1e-9,
            "{pt:?}"
        );
    }
    assert!(error.to_string().contains("ds_min"), "{error}");
}

#[test]
fn on_a_circular_arc_the_steps_settle_where_the_tangent_turns_by_the_target_angle() {
    // x* = sqrt(R^2 - r^2), R = 1/4: consecutive tangents turn by (arclength) / R, and
    // the step control drives that angle to target_angle (0.12, a step of 0.03, below
    // ds_max) by the factor sqrt(target / angle), from ds = 0.02 upwards
    const R: f64 = 0.25;
    let c = |r: f64| (R * R - r * r).sqrt();
    let mut p = ScalarAffine {
        r: -0.2,
        mu: 0.0,
        c: Box::new(c),
        margin: None,
    };
    let x0 = DVector::from_element(1, c(-0.2));
    let opts = ContOptions::default();
    let br = branch_from(&mut p, &x0, 0.2, 1, &opts).unwrap();
    assert_eq!(br.stop, Stop::Completed);
    assert_eq!(br.stats.rejected, 0, "{:?}", br.stats);
    let angles: Vec<f64> = br
        .points
        .windows(2)
        .map(|w| w[0].tangent.dot(&w[1].tangent).clamp(-1.0, 1.0).acos())
        .collect();
    // the first steps grow towards it, the last ends on r = 0.2
    let settled = &angles[4..angles.len() - 1];
    assert!(!settled.is_empty(), "{angles:?}");
    for a in settled {
        assert!((a / opts.target_angle - 1.0).abs() < 0.1, "{angles:?}");
    }
    for pt in &br.points {
        assert!((pt.x[0] - c(pt.param)).abs() < 1e-9, "{pt:?}");
    }
}
