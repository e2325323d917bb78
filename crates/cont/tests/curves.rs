//! The generic two-parameter tracer on a closed form: the map
//! `phi(x; a, b) = x + a + b x - x^2` has its fold where `G = a + b x - x^2 = 0` and
//! `G_x = b - 2 x = 0`, i.e. on the parabola `a = -b^2 / 4` with `x = b / 2`. Other
//! closed-form maps: fold circles (one small enough to reject the first step), the cubic
//! map's cusp, a period-doubling circle's turning points, a fold of a two-state map
//! whose null vectors turn along it, and a period-doubling curve with a corner at a
//! grazing.

use geardyn_cont::curves::{
    test_function, trace_curve, Codim2Kind, Codim2Point, CurveEnd, CurveKind, TraceOptions, Traced,
};
use geardyn_cont::samples::ScalarPlane;
use geardyn_cont::PlaneProblem;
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

/// `phi(x; a, b) = -(a^2 + b^2) x`: the fixed point `x = 0` has the multiplier
/// `-(a^2 + b^2)`, so its period-doubling curve is the unit circle.
const PD_CIRCLE: ScalarPlane = ScalarPlane {
    map: |v, [a, b]| (-(a * a + b * b) * v, -(a * a + b * b)),
    margin: None,
};

#[test]
fn a_period_doubling_circle_turns_where_its_tangent_is_parallel_to_an_axis() {
    // the tangent's a-component vanishes at (+-1, 0) (the curve turns in a, index 0),
    // its b-component at (0, +-1) (index 1)
    let u0 = DVector::from_vec(vec![0.0, 0.8, 0.61]);
    let rect = [(-2.0, 2.0), (-2.0, 2.0)];
    let opts = TraceOptions::default();
    let run = trace_curve::<(), _>(
        PD_CIRCLE,
        CurveKind::PeriodDoubling,
        None,
        &u0,
        rect,
        &[],
        &opts,
    );
    let tr = run.outcome.expect("traced");
    assert_eq!(tr.curve.ends, [CurveEnd::Closed, CurveEnd::Closed]);
    for p in &tr.curve.points {
        assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-10, "{p:?}");
    }
    let mut turning: Vec<(usize, f64, f64)> = tr
        .codim2
        .iter()
        .filter(|c| c.kind == Codim2Kind::PdTurning)
        .map(|c| (c.index.expect("an index"), c.x, c.y))
        .collect();
    turning.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(turning.len(), 4, "{:?}", tr.codim2);
    let want = [(0, -1.0, 0.0), (0, 1.0, 0.0), (1, 0.0, -1.0), (1, 0.0, 1.0)];
    for (got, want) in turning.iter().zip(&want) {
        assert_eq!(got.0, want.0, "{turning:?}");
        assert!(
            (got.1 - want.1).abs() < 1e-9 && (got.2 - want.2).abs() < 1e-9,
            "{turning:?}"
        );
    }
}

/// `phi(x; a, b) = x + a + b x - x^3`: the fold `a + b x - x^3 = 0 = b - 3 x^2` is the
/// curve `(a, b) = (-2 x^3, 3 x^2)`, whose quadratic coefficient `-3 x` changes sign at
/// the cusp `x = a = b = 0`.
const CUBIC: ScalarPlane = ScalarPlane {
    map: |v, [a, b]| (v + a + b * v - v * v * v, 1.0 + b - 3.0 * v * v),
    margin: None,
};

#[test]
fn the_fold_curve_of_the_cubic_map_has_its_cusp_at_the_origin() {
    // seeded on the branch x > 0, traced through x = 0 to the sides b = 1
    let x = 0.3;
    let u0 = DVector::from_vec(vec![x, -2.0 * x * x * x, 3.0 * x * x]);
    let rect = [(-1.0, 1.0), (-0.5, 1.0)];
    let opts = TraceOptions::default();
    let run = trace_curve::<(), _>(CUBIC, CurveKind::Fold, None, &u0, rect, &[], &opts);
    let tr = run.outcome.expect("traced");
    for (p, s) in tr.curve.points.iter().zip(&tr.curve.states) {
        let x = s[0];
        assert!((p[0] + 2.0 * x.powi(3)).abs() < 1e-10 && (p[1] - 3.0 * x * x).abs() < 1e-10);
    }
    let cusps: Vec<_> = tr
        .codim2
        .iter()
        .filter(|c| c.kind == Codim2Kind::Cusp)
        .collect();
    assert_eq!(cusps.len(), 1, "{:?}", tr.codim2);
    let c = cusps[0];
    assert!(c.x.abs() < 1e-9 && c.y.abs() < 1e-9, "{c:?}");
}

/// The fold curve `a^2 + b^2 = 0.1^2` (`phi = x + x^2 + a^2 + b^2 - 0.01`, fold at `x = 0`).
const SMALL_CIRCLE: ScalarPlane = ScalarPlane {
    map: |v, [a, b]| (v + v * v + a * a + b * b - 0.01, 1.0 + 2.0 * v),
    margin: None,
};

#[test]
fn a_curve_that_turns_faster_than_the_first_step_allows_is_traced_with_shorter_steps() {
    // radius 0.1 in a rectangle of width 4: the first step (0.01 scaled, 0.04 here)
    // turns the tangent by 0.4 rad, more than acos(min_cos) = 0.32; halved, it closes
    let u0 = DVector::from_vec(vec![0.0, 0.1, 0.0]);
    let rect = [(-2.0, 2.0), (-2.0, 2.0)];
    let opts = TraceOptions::default();
    let run = trace_curve::<(), _>(SMALL_CIRCLE, CurveKind::Fold, None, &u0, rect, &[], &opts);
    let tr = run.outcome.expect("traced");
    assert!(tr.rejected > 0, "no step was rejected");
    let c = &tr.curve;
    assert_eq!(c.ends, [CurveEnd::Closed, CurveEnd::Closed]);
    for (p, x) in c.points.iter().zip(&c.states) {
        assert!((p[0].hypot(p[1]) - 0.1).abs() < 1e-10, "{p:?}");
        assert!(x[0].abs() < 1e-10, "x = {}", x[0]);
    }
}

/// The quadratic map in the rotated coordinates `xi = R(b)^T z` of a plane state `z`:
/// `xi_1 -> xi_1 + a + b xi_1 - xi_1^2`, `xi_2 -> xi_2 / 2`, `z' = R(b) xi'`. Its fold is
/// the parabola `a = -b^2 / 4` at `z = R(b) (b / 2, 0)`, with the null vectors of
/// `M - I` along `R(b) e_1`: they turn with `b`.
struct RotatedQuadratic;

impl RotatedQuadratic {
    fn rotation(b: f64) -> nalgebra::Matrix2<f64> {
        let (s, c) = b.sin_cos();
        nalgebra::Matrix2::new(c, -s, s, c)
    }
}

impl geardyn_cont::curves::PlaneProblem for RotatedQuadratic {
    fn dim(&self) -> usize {
        2
    }
    fn adapt(&mut self, _: [f64; 2]) -> Result<(), geardyn_cont::ContError> {
        Ok(())
    }
    #[allow(clippy::type_complexity)]
    fn propagate_states(
        &self,
        [a, b]: [f64; 2],
        xs: &[DVector<f64>],
        monodromy: bool,
    ) -> Result<Vec<(DVector<f64>, Option<nalgebra::DMatrix<f64>>)>, geardyn_cont::ContError> {
        let r = Self::rotation(b);
        Ok(xs
            .iter()
            .map(|z| {
                let xi = r.transpose() * nalgebra::Vector2::new(z[0], z[1]);
                let out =
                    nalgebra::Vector2::new(xi[0] + a + b * xi[0] - xi[0] * xi[0], 0.5 * xi[1]);
                let d = nalgebra::Matrix2::new(1.0 + b - 2.0 * xi[0], 0.0, 0.0, 0.5);
                let m = r * d * r.transpose();
                let phi = r * out;
                (
                    DVector::from_vec(vec![phi[0], phi[1]]),
                    monodromy.then(|| nalgebra::DMatrix::from_iterator(2, 2, m.iter().copied())),
                )
            })
            .collect())
    }
    fn margins(&self, _: &DVector<f64>) -> Result<Vec<f64>, geardyn_cont::ContError> {
        Ok(Vec::new())
    }
}

#[test]
fn a_fold_whose_null_vectors_turn_along_it_is_the_parabola() {
    // b from -1 to 1 turns the null vectors by 2 rad over 45 points; the
    // borders of the bordered test function follow them at unit length
    let (b0, rect) = (0.5, [(-1.0, 0.2), (-1.0, 1.0)]);
    let z = RotatedQuadratic::rotation(b0) * nalgebra::Vector2::new(b0 / 2.0, 0.0);
    let u0 = DVector::from_vec(vec![z[0], z[1], -b0 * b0 / 4.0, b0]);
    let tr = traced_to_boundary(RotatedQuadratic, CurveKind::Fold, &u0, rect);
    let c = &tr.curve;
    assert!(c.points.len() > 30, "{} points", c.points.len());
    for (p, x) in c.points.iter().zip(&c.states) {
        let [a, b] = *p;
        let want = RotatedQuadratic::rotation(b) * nalgebra::Vector2::new(b / 2.0, 0.0);
        assert!((a + b * b / 4.0).abs() < 1e-10, "({a}, {b})");
        assert!(
            (x[0] - want[0]).abs() < 1e-10 && (x[1] - want[1]).abs() < 1e-10,
            "{x:?} at b = {b}"
        );
    }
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

/// The curve of `kind` of `plane` traced from `u0` in `rect` with the default options and
/// no levels, both its ends on the boundary.
fn traced_to_boundary<P: PlaneProblem>(
    plane: P,
    kind: CurveKind,
    u0: &DVector<f64>,
    rect: [(f64, f64); 2],
) -> Traced<()> {
    let opts = TraceOptions::default();
    let run = trace_curve::<(), _>(plane, kind, None, u0, rect, &[], &opts);
    let traced = run.outcome.expect("traced");
    let c = &traced.curve;
    assert_eq!(
        c.ends,
        [CurveEnd::Boundary, CurveEnd::Boundary],
        "{:?} after {} points",
        c.ends,
        c.points.len()
    );
    traced
}

/// The period-doubling curve of a corner map, traced from `(a, b) = (0.8, 0.5)` over the
/// unit square: both sides of the corner covered (one end at `a = 0`, one at `a = 1`), and
/// its one `pd_grazing` point within `tol` of the corner `(0.5, 0.8)`.
fn across_the_corner(plane: ScalarPlane, tol: f64) -> (Traced<()>, Codim2Point) {
    let u0 = DVector::from_vec(vec![0.0, 0.8, 0.5]);
    let traced = traced_to_boundary(plane, CurveKind::PeriodDoubling, &u0, [(0.0, 1.0); 2]);
    let c = &traced.curve;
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
    let k = corners[0].clone();
    assert!(
        (k.x - 0.5).abs() < tol && (k.y - 0.8).abs() < tol,
        "corner at ({}, {})",
        k.x,
        k.y
    );
    (traced, k)
}

#[test]
fn a_period_doubling_curve_passes_its_corner_at_a_grazing() {
    let (traced, corner) = across_the_corner(KINKED, 1e-6);
    let c = &traced.curve;
    for (p, x) in c.points.iter().zip(&c.states) {
        let [a, b] = *p;
        assert!((b - (0.8 - (a - 0.5).abs())).abs() < 1e-9, "({a}, {b})");
        assert!(x[0].abs() < 1e-12, "x = {}", x[0]);
    }
    assert_eq!(corner.index, Some(0));
}

/// `x -> mu x` with `mu + 1 = (0.8 - b) - (a - 0.5)` for `a >= 0.5` and
/// `(0.8 - b) - sqrt(0.5 - a)` below, margin `a - 0.5`: beyond the grazing the multiplier
/// changes like the square root of the penetration, as at an impact onset. The
/// period-doubling curve is `b = 1.3 - a` on the side without contact and
/// `b = 0.8 - sqrt(0.5 - a)` beyond, which leaves the corner `(0.5, 0.8)` tangent to the
/// grazing line `a = 0.5`, inside a layer beside it that the tracer's differences cannot
/// resolve. From `(0.8, 0.5)` the trace reaches the corner, follows the grazing line while
/// the test function changes sign across it (each such point within the layer:
/// `(0.8 - b)^2 <= 2 r`, `r = ds / 10`), resumes on the curve where it leaves the layer,
/// and reaches the boundary at `a = 0`; the corner is located on the grazing line.
const LAYERED: ScalarPlane = ScalarPlane {
    map: |v, [a, b]| {
        let s = if a >= 0.5 {
            (0.8 - b) - (a - 0.5)
        } else {
            (0.8 - b) - (0.5 - a).sqrt()
        };
        ((s - 1.0) * v, s - 1.0)
    },
    margin: Some(|u| u[1] - 0.5),
};

#[test]
fn a_period_doubling_curve_follows_the_layer_beside_a_grazing_and_leaves_it() {
    let r = 0.1 * TraceOptions::default().ds;
    let (traced, _) = across_the_corner(LAYERED, 1e-9);
    let c = &traced.curve;
    let (mut layer, mut beyond) = (0, 0);
    for p in &c.points {
        let [a, b] = *p;
        if a > 0.5 + 1e-9 {
            assert!((b - (1.3 - a)).abs() < 1e-9, "({a}, {b})");
        } else if a < 0.5 - 1e-9 {
            assert!((b - (0.8 - (0.5 - a).sqrt())).abs() < 1e-9, "({a}, {b})");
            beyond += 1;
        } else {
            assert!(
                (0.8 - b).powi(2) <= 2.0 * r && b <= 0.8 + 1e-9,
                "({a}, {b})"
            );
            layer += 1;
        }
    }
    assert!(
        layer >= 5 && beyond >= 5,
        "{layer} points in the layer, {beyond} beyond"
    );
}
