//! Fig. 4's period-doubling curve meets the grazing curve of the drive flank at a corner
//! near (W, eps) = (1.8285, 0.3860): there the period-1 orbit starts to separate, its
//! crossing sequence changes, and the curve turns back; on the separating side it first
//! runs inside the square-root layer beside the grazing curve, then leaves it. Traced from
//! one seed, the curve passes the corner and reaches the boundary both ways. Checked
//! against computations that share nothing with the two-parameter tracer: its crossings
//! of levels on both sides of the corner are the period doublings of one-parameter
//! branches at those eps, and at the corner the brute-force reference (RK4, crossings by
//! bisection) finds a grazing orbit with a multiplier at -1.

use crate::brute_ref::{eigenvalues, Model};
use crate::common::case_params;
use geardyn_analysis::{core_branch, trace_curves, BranchOptions, CurveOptions};
use geardyn_cont::curves::{Codim2Kind, CurveEnd, CurveKind};
use geardyn_cont::SpecialKind;

/// W of the period doublings of the one-parameter branch at `eps` over `[a, b]`.
fn doublings(eps: f64, a: f64, b: f64) -> Vec<f64> {
    let p = case_params("paper/fig04.json", &[("eps", eps)]);
    let br = core_branch(&p.into(), "omega", a, b, &BranchOptions::default()).expect("branch");
    let mut w: Vec<f64> = br
        .specials
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
        .map(|s| s.point.param)
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

#[test]
fn fig04_period_doubling_curve_passes_its_grazing_corner() {
    let params = case_params("paper/fig04.json", &[]);
    let levels = [0.36, 0.375];
    let opts = CurveOptions {
        kinds: vec![CurveKind::PeriodDoubling],
        seed_values: vec![0.3],
        levels: levels.to_vec(),
        sides: false,
        ..CurveOptions::default()
    };
    let set = trace_curves(
        &params.clone().into(),
        ("omega", 1.7, 1.95),
        ("eps", 0.3, 0.45),
        &opts,
    )
    .expect("curves");
    let pd: Vec<_> = set
        .curves
        .iter()
        .filter(|c| c.kind == CurveKind::PeriodDoubling && c.period == 1)
        .collect();
    assert_eq!(
        pd.len(),
        1,
        "one curve through the corner: {:?}",
        set.status
    );
    assert_eq!(
        pd[0].ends,
        [CurveEnd::Boundary, CurveEnd::Boundary],
        "{:?}",
        pd[0].ends
    );
    // both sides of the corner: two crossings of each level, the one-parameter doublings
    for y in levels {
        let mut xs: Vec<f64> = pd[0]
            .crossings
            .iter()
            .filter(|l| l.y == y)
            .map(|l| l.x)
            .collect();
        xs.sort_by(f64::total_cmp);
        let want = doublings(y, 1.7, 1.95);
        assert_eq!(xs.len(), 2, "eps {y}: crossings {xs:?}, branch {want:?}");
        assert_eq!(want.len(), 2, "eps {y}: branch {want:?}");
        for (x, w) in xs.iter().zip(&want) {
            assert!((x - w).abs() < 1e-8, "eps {y}: curve {x}, branch {w}");
        }
    }
    let corners: Vec<_> = set
        .codim2
        .iter()
        .filter(|p| p.kind == Codim2Kind::PdGrazing)
        .collect();
    assert_eq!(corners.len(), 1, "{:?}", set.codim2);
    let c = corners[0];
    assert!(
        c.bracket < 1e-9,
        "located, not estimated: bracket {}",
        c.bracket
    );
    // the reference's own orbit at the corner grazes the drive flank (its multipliers
    // there are out of reach of its differences, which straddle the grazing) ...
    let b = params.mesh.b;
    let reference = |w: f64, eps: f64, state: &[f64]| {
        let m = Model::of(&case_params(
            "paper/fig04.json",
            &[("omega", w), ("eps", eps)],
        ));
        let (x, mono) = m.fixed_point(state, 1, 4000);
        let margin = m.run(&x, 1, 4000).min[0] - b;
        let mu = eigenvalues(&mono);
        let nearest = mu
            .iter()
            .map(|z| (z.re + 1.0).hypot(z.im))
            .fold(f64::INFINITY, f64::min);
        (margin, nearest)
    };
    let (margin, _) = reference(c.x, c.y, &c.state);
    assert!(margin.abs() < 1e-6, "min p - b = {margin:e}");
    // ... and on the curve just before it, on the side without separation, the
    // reference's multiplier is -1: the points with min p - b in [1e-3, 1e-2]
    let mut near = 0;
    for (xy, state) in pd[0].points.iter().zip(&pd[0].states) {
        if (xy[0] - c.x).hypot(xy[1] - c.y) > 0.02 {
            continue;
        }
        let (margin, nearest) = reference(xy[0], xy[1], state);
        if (1e-3..=1e-2).contains(&margin) {
            assert!(
                nearest < 1e-6,
                "({}, {}): |mu + 1| = {nearest:e}",
                xy[0],
                xy[1]
            );
            near += 1;
        }
    }
    assert!(near >= 1, "no curve point near the corner checked");
}
