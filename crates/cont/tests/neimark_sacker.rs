//! A Neimark–Sacker point of a constructed 3-D affine map (multipliers `r e^{+-i theta}`,
//! 1/2) is detected at `r = 1` to 1e-10, the stability changes there, and the branch equals
//! the closed-form fixed point.

use geardyn_cont::palc::branch_from;
use geardyn_cont::samples::RotationMap;
use geardyn_cont::{ContOptions, SpecialKind};
use nalgebra::{DMatrix, DVector};

#[test]
fn neimark_sacker_of_rotation_map() {
    let mut p = RotationMap { r: 0.8, theta: 0.7 };
    let br = branch_from(&mut p, &DVector::zeros(3), 1.3, 1, &ContOptions::default()).unwrap();
    assert_eq!(br.stop, geardyn_cont::Stop::Completed);
    let ns: Vec<_> = br
        .specials
        .iter()
        .filter(|s| s.kind == SpecialKind::NeimarkSacker)
        .collect();
    assert_eq!(
        ns.len(),
        1,
        "{:?}",
        br.specials.iter().map(|s| s.kind).collect::<Vec<_>>()
    );
    assert!(
        (ns[0].point.param - 1.0).abs() <= 1e-10,
        "{}",
        ns[0].point.param
    );
    assert!(br.points[ns[0].after].stable && !br.points[ns[0].after + 1].stable);
    for pt in &br.points {
        let q = RotationMap {
            r: pt.param,
            theta: 0.7,
        };
        let c = DVector::from_column_slice(&[1.0, 0.5, 0.25]);
        let x = (DMatrix::identity(3, 3) - q.matrix())
            .lu()
            .solve(&c)
            .unwrap();
        assert!((&pt.x - &x).amax() < 1e-9, "r = {}", pt.param);
        let m = pt.multipliers[0][0].hypot(pt.multipliers[0][1]);
        assert!((m - pt.param).abs() < 1e-12);
    }
    assert!(br
        .specials
        .iter()
        .all(|s| s.kind == SpecialKind::NeimarkSacker));
}
