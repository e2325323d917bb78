//! The level crossings of a traced curve against the closed form (a gap found by
//! cargo-mutants, docs/testing.md): the fold curve of `phi(x; a, b) = x + a + b x - x^2`
//! is the parabola `a = -b^2 / 4`, `x = b / 2`, traced from `b = 0.5` both ways to the
//! sides `b = -1` and `b = 1`; it crosses every level `b = y` in `(-1, 1)` exactly once,
//! whether the tracer steps over the level or lands on it.

use geardyn_cont::curves::{trace_curve, CurveEnd, CurveKind, TraceOptions};
use geardyn_cont::samples::ScalarPlane;
use nalgebra::DVector;

/// The quadratic map `phi(x; a, b) = x + a + b x - x^2` (no margins).
const QUADRATIC: ScalarPlane = ScalarPlane {
    map: |v, [a, b]| (v + a + b * v - v * v, 1.0 + b - 2.0 * v),
    margin: None,
};

#[test]
fn every_level_is_crossed_once_where_the_parabola_says() {
    let (b0, rect) = (0.5, [(-1.0, 0.2), (-1.0, 1.0)]);
    let u0 = DVector::from_vec(vec![0.25, -0.0625, b0]);
    // levels on both sides of the seed, stepped over in both tracing directions, the
    // seed's own level (a curve point lands on it), and one outside the rectangle
    let levels = [-0.731, -0.2, 0.377, b0, 0.9123, 1.5];
    let opts = TraceOptions::default();
    let run = trace_curve::<(), _>(QUADRATIC, CurveKind::Fold, None, &u0, rect, &levels, &opts);
    let c = run.outcome.expect("traced").curve;
    assert_eq!(c.ends, [CurveEnd::Boundary, CurveEnd::Boundary]);
    for y in levels {
        let hits: Vec<_> = c.crossings.iter().filter(|l| l.y == y).collect();
        if y > 1.0 {
            assert!(hits.is_empty(), "level {y} is outside: {hits:?}");
            continue;
        }
        assert_eq!(hits.len(), 1, "level {y}: {:?}", c.crossings);
        let l = hits[0];
        assert!((l.x + y * y / 4.0).abs() < 1e-12, "level {y}: a = {}", l.x);
        assert!(
            (l.state[0] - y / 2.0).abs() < 1e-12,
            "level {y}: x = {:?}",
            l.state
        );
    }
    assert_eq!(c.crossings.len(), levels.len() - 1, "{:?}", c.crossings);
}

#[test]
fn a_seed_on_a_side_traces_inward_only() {
    // the seed on the side b = -1 (x = -1/2, a = -1/4): one direction leaves at once, the
    // other runs to the side b = 1
    let rect = [(-1.0, 0.2), (-1.0, 1.0)];
    let u0 = DVector::from_vec(vec![-0.5, -0.25, -1.0]);
    let opts = TraceOptions::default();
    let run = trace_curve::<(), _>(QUADRATIC, CurveKind::Fold, None, &u0, rect, &[], &opts);
    let c = run.outcome.expect("traced").curve;
    assert_eq!(c.ends, [CurveEnd::Boundary, CurveEnd::Boundary]);
    let on_lower = c.points.iter().filter(|p| p[1] == -1.0).count();
    assert_eq!(on_lower, 1, "{:?}", &c.points[..3.min(c.points.len())]);
    let ys: Vec<f64> = [c.points[0][1], c.points.last().unwrap()[1]].to_vec();
    assert!(ys.contains(&-1.0), "{ys:?}");
    assert!(ys.iter().any(|y| (y - 1.0).abs() < 1e-12), "{ys:?}");
    for w in c.points.windows(2) {
        assert_ne!(w[0], w[1], "repeated point");
    }
    for p in &c.points {
        assert!((p[0] + p[1] * p[1] / 4.0).abs() < 1e-10, "{p:?}");
    }
}
