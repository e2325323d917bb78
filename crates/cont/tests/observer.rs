//! The observer of a continuation (a progress bar's hook) is told of every accepted
//! step, with the branch's point count and the parameter of its last point, and it
//! changes nothing of the branch.

use geardyn_cont::palc::branch_from;
use geardyn_cont::samples::RotationMap;
use geardyn_cont::{ContOptions, Observer, Progress};
use nalgebra::DVector;
use std::sync::{Arc, Mutex};

#[test]
fn every_accepted_step_is_told_and_the_branch_is_unchanged() {
    let seen = Arc::new(Mutex::new(Vec::new()));
    let s = seen.clone();
    let opts = ContOptions {
        observer: Observer::new(move |p| s.lock().unwrap().push(p)),
        ..ContOptions::default()
    };
    let mut p = RotationMap { r: 0.8, theta: 0.7 };
    let watched = branch_from(&mut p, &DVector::zeros(3), 1.3, 1, &opts).unwrap();
    let mut p = RotationMap { r: 0.8, theta: 0.7 };
    let plain = branch_from(&mut p, &DVector::zeros(3), 1.3, 1, &ContOptions::default()).unwrap();
    assert_eq!(watched.points, plain.points);
    assert_eq!(watched.specials, plain.specials);
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), watched.stats.accepted);
    assert_eq!(
        seen.len() + 1,
        watched.points.len(),
        "the start is not a step"
    );
    for (k, e) in seen.iter().enumerate() {
        let Progress::Step { points, param } = *e else {
            panic!("not a step: {e:?}");
        };
        assert_eq!(points, k + 2);
        assert_eq!(param, watched.points[k + 1].param);
    }
}
