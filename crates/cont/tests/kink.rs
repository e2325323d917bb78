//! A branch with a corner: the map `y -> y/2 + |r|/2` has the fixed point `x* = |r|`,
//! whose tangent turns by 90 degrees at `r = 0`. No step can pass it, so the step is
//! halved below `ds_min` and the branch ends as a failure of the computation, not as bad
//! input.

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
