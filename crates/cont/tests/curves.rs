//! The generic two-parameter tracer on a closed form: the map
//! `phi(x; a, b) = x + a + b x - x^2` has its fold where `G = a + b x - x^2 = 0` and
//! `G_x = b - 2 x = 0`, i.e. on the parabola `a = -b^2 / 4` with `x = b / 2`.

use geardyn_cont::curves::{
    test_function, trace_curve, Codim2Kind, CurveEnd, CurveKind, TraceOptions,
};
use geardyn_cont::samples::ScalarPlane;
use nalgebra::DVector;

/// The quadratic map `phi(x; a, b) = x + a + b x - x^2` (no margins).
const QUADRATIC: ScalarPlane = ScalarPlane {
    map: |v, [a, b]| (v + a + b * v - v * v, 1.0 + b - 2.0 * v),
    margin: None,
};

#[test]
fn fold_curve_of_the_quadratic_map_is_the_parabola() {
    let (b0, rect) = (0.5, [(-1.0, 0.2), (-1.0, 1.0)]);
    // a seed near the curve: the tracer corrects it at its b
    let u0 = DVector::from_vec(vec![0.26, -0.06, b0]);
    let opts = TraceOptions::default();
    let run = trace_curve::<(), _>(QUADRATIC, CurveKind::Fold, None, &u0, rect, &[0.0], &opts);
    assert!(run.propagations > 0);
    let tr = run.outcome.expect("traced");
    let c = &tr.curve;
    assert!(c.points.len() > 10, "{} points", c.points.len());
    for (p, x) in c.points.iter().zip(&c.states) {
        let [a, b] = *p;
        assert!((a + b * b / 4.0).abs() < 1e-10, "({a}, {b})");
        assert!((x[0] - b / 2.0).abs() < 1e-10, "x = {} at b = {b}", x[0]);
    }
    // both ends on the sides b = -1 and b = 1 (a = -1/4 there)
    assert_eq!(c.ends, [CurveEnd::Boundary, CurveEnd::Boundary]);
    let ys: Vec<f64> = [c.points[0], *c.points.last().unwrap()]
        .iter()
        .map(|p| p[1])
        .collect();
    assert!(ys.iter().any(|y| (y + 1.0).abs() < 1e-12), "{ys:?}");
    assert!(ys.iter().any(|y| (y - 1.0).abs() < 1e-12), "{ys:?}");
    // the seed's level and the level b = 0, where the fold is at a = 0, x = 0
    let zero = c.crossings.iter().find(|l| l.y == 0.0).expect("level 0");
    assert!(
        zero.x.abs() < 1e-12 && zero.state[0].abs() < 1e-12,
        "{zero:?}"
    );
    assert!(c.crossings.iter().any(|l| l.y == b0));
    // phi_xx = -2 everywhere: no cusp
    assert!(tr.codim2.is_empty(), "{:?}", tr.codim2);
}

#[test]
fn fold_test_function_and_gradient_in_closed_form() {
    // 1x1 bordered system: [S, bb; cc, 0] [v; g] = [0; 1] gives g = -S / (bb cc),
    // S = b - 2x, so dg/d(x, a, b) = (2, 0, -1) / (bb cc)
    let u = [0.3, -0.1, 0.2];
    let opts = TraceOptions::default();
    let tf = test_function(QUADRATIC, &u, CurveKind::Fold, None, None, &opts).unwrap();
    let (bb, cc) = tf.borders.clone().unwrap();
    let k = bb[0] * cc[0];
    let s = u[2] - 2.0 * u[0];
    assert!(
        (tf.value + s / k).abs() < 1e-14,
        "{} vs {}",
        tf.value,
        -s / k
    );
    for (g, want) in tf.gradient.iter().zip([2.0 / k, 0.0, -1.0 / k]) {
        assert!((g - want).abs() < 1e-9, "{:?}", tf.gradient);
    }
    let g = u[1] + u[2] * u[0] - u[0] * u[0];
    assert!((tf.residual - g.abs()).abs() < 1e-15);
    assert!(test_function(QUADRATIC, &u[..2], CurveKind::Fold, None, None, &opts).is_err());
}

#[test]
fn the_observer_is_told_of_each_curve_point_and_changes_nothing() {
    let u0 = DVector::from_vec(vec![0.26, -0.06, 0.5]);
    let rect = [(-1.0, 0.2), (-1.0, 1.0)];
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let s = seen.clone();
    let opts = TraceOptions {
        observer: geardyn_cont::Observer::new(move |p| s.lock().unwrap().push(p)),
        ..TraceOptions::default()
    };
    let trace = |o: &TraceOptions| {
        trace_curve::<(), _>(QUADRATIC, CurveKind::Fold, None, &u0, rect, &[0.0], o)
            .outcome
            .expect("traced")
            .curve
    };
    let watched = trace(&opts);
    assert_eq!(watched.points, trace(&TraceOptions::default()).points);
    let seen = seen.lock().unwrap();
    // one event per accepted point of each direction, counting up from the start
    let counts: Vec<usize> = seen
        .iter()
        .map(|e| match *e {
            geardyn_cont::Progress::CurvePoint { points } => points,
            other => panic!("not a curve point: {other:?}"),
        })
        .collect();
    let restarts = counts.windows(2).filter(|w| w[1] != w[0] + 1).count();
    assert_eq!(counts[0], 2);
    assert!(restarts <= 1, "two directions: {counts:?}");
    // both directions end on the boundary: every point but the shared start was told
    assert_eq!(counts.len() + 1, watched.points.len(), "{counts:?}");
}

/// The quadratic map with one margin depending on the state and a parameter,
/// `h(u) = x - 0.3 + 0.1 a`: its grazing curve is `x = 0.3 - 0.1 a` on the fixed points
/// `a + b x - x^2 = 0`.
const GRAZING: ScalarPlane = ScalarPlane {
    margin: Some(|u| u[0] - 0.3 + 0.1 * u[1]),
    ..QUADRATIC
};

#[test]
fn grazing_test_function_gradient_and_curve_in_closed_form() {
    let opts = TraceOptions::default();
    let u = [0.25, -0.1, 0.2];
    let tf = test_function(GRAZING, &u, CurveKind::Grazing, Some(0), None, &opts).unwrap();
    assert!(
        (tf.value - (0.25 - 0.3 - 0.01)).abs() < 1e-15,
        "{}",
        tf.value
    );
    for (g, want) in tf.gradient.iter().zip([1.0, 0.1, 0.0]) {
        assert!((g - want).abs() < 1e-9, "{:?}", tf.gradient);
    }
    // the curve: x = 0.3 - 0.1 a and a + b x - x^2 = 0
    let u0 = DVector::from_vec(vec![0.29, 0.0, 0.3]);
    let rect = [(-1.0, 1.0), (-1.0, 1.0)];
    let run = trace_curve::<(), _>(GRAZING, CurveKind::Grazing, Some(0), &u0, rect, &[], &opts);
    let c = run.outcome.expect("traced").curve;
    assert!(c.points.len() > 10, "{} points", c.points.len());
    for (p, x) in c.points.iter().zip(&c.states) {
        let [a, b] = *p;
        assert!(
            (x[0] - (0.3 - 0.1 * a)).abs() < 1e-10,
            "x = {} at a = {a}",
            x[0]
        );
        assert!((a + b * x[0] - x[0] * x[0]).abs() < 1e-10, "({a}, {b})");
    }
    assert_eq!(c.ends, [CurveEnd::Boundary, CurveEnd::Boundary]);
}

/// `phi(x; a, b) = x + x^2 + a^2 + b^2 - 1`: fixed points `x^2 = 1 - a^2 - b^2`, the
/// fold (`phi_x = 1 + 2 x = 1`) at `x = 0` on the unit circle `a^2 + b^2 = 1`.
const CIRCLE: ScalarPlane = ScalarPlane {
    map: |v, [a, b]| (v + v * v + a * a + b * b - 1.0, 1.0 + 2.0 * v),
    margin: None,
};

#[test]
fn a_fold_curve_that_is_a_circle_closes() {
    let u0 = DVector::from_vec(vec![0.01, 0.99, 0.1]);
    let rect = [(-2.0, 2.0), (-2.0, 2.0)];
    let opts = TraceOptions::default();
    let run = trace_curve::<(), _>(CIRCLE, CurveKind::Fold, None, &u0, rect, &[], &opts);
    let c = run.outcome.expect("traced").curve;
    assert_eq!(
        c.ends,
        [CurveEnd::Closed, CurveEnd::Closed],
        "{} points",
        c.points.len()
    );
    for (p, x) in c.points.iter().zip(&c.states) {
        assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-10, "{p:?}");
        assert!(x[0].abs() < 1e-10, "x = {}", x[0]);
    }
    // once round: the polar angle covers the circle, the first point repeated last
    assert_eq!(c.points.first(), c.points.last());
    let mut angles: Vec<f64> = c.points.iter().map(|p| p[1].atan2(p[0])).collect();
    angles.sort_by(f64::total_cmp);
    let gap = angles.windows(2).map(|w| w[1] - w[0]).fold(
        angles[0] + 2.0 * std::f64::consts::PI - angles[angles.len() - 1],
        f64::max,
    );
    assert!(gap < 0.5, "a gap of {gap} rad in the circle");
}

/// `x -> mu x` with `mu = -1 - (b - 0.8 + |a - 0.5|)` and the margin `a - 0.5`: the
/// multiplier's dependence on `a` has a kink where the margin vanishes (as a grazing
/// changes the crossing sequence), so the period-doubling curve `b = 0.8 - |a - 0.5|`
/// turns by a right angle at the corner `(0.5, 0.8)`. The trace from `(0.8, 0.5)` passes
/// the corner (the continuation on the far side of the margin's zero, found on a circle
/// around it) and reaches the boundary both ways; the corner is its `pd_grazing` point.
const KINKED: ScalarPlane = ScalarPlane {
    map: |v, [a, b]| {
        let mu = -1.0 - (b - 0.8 + (a - 0.5).abs());
        (mu * v, mu)
    },
    margin: Some(|u| u[1] - 0.5),
};

#[test]
fn a_period_doubling_curve_passes_its_corner_at_a_grazing() {
    let u0 = DVector::from_vec(vec![0.0, 0.8, 0.5]);
    let rect = [(0.0, 1.0), (0.0, 1.0)];
    let opts = TraceOptions::default();
    let run = trace_curve::<(), _>(
        KINKED,
        CurveKind::PeriodDoubling,
        None,
        &u0,
        rect,
        &[],
        &opts,
    );
    let traced = run.outcome.expect("traced");
    let c = &traced.curve;
    assert_eq!(
        c.ends,
        [CurveEnd::Boundary, CurveEnd::Boundary],
        "{:?}",
        c.ends
    );
    for (p, x) in c.points.iter().zip(&c.states) {
        let [a, b] = *p;
        assert!((b - (0.8 - (a - 0.5).abs())).abs() < 1e-9, "({a}, {b})");
        assert!(x[0].abs() < 1e-12, "x = {}", x[0]);
    }
    // both sides of the corner are covered: from a = 1 (b = 0.3) to a = 0 (b = 0.3)
    let (first, last) = (c.points[0], c.points[c.points.len() - 1]);
    let ends = [first[0].min(last[0]), first[0].max(last[0])];
    assert!(
        ends[0].abs() < 1e-9 && (ends[1] - 1.0).abs() < 1e-9,
        "{ends:?}"
    );
    let corners: Vec<_> = traced
        .codim2
        .iter()
        .filter(|p| p.kind == Codim2Kind::PdGrazing)
        .collect();
    assert_eq!(corners.len(), 1, "{:?}", traced.codim2);
    let k = corners[0];
    assert!(
        (k.x - 0.5).abs() < 1e-6 && (k.y - 0.8).abs() < 1e-6,
        "corner at ({}, {})",
        k.x,
        k.y
    );
    assert_eq!(k.index, Some(0));
}
