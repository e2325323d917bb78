//! Two gaps found by cargo-mutants (docs/testing.md): the golden-section refinement of an
//! extra maximum in `measures::coordinate_stats`, against the closed-form motion of the
//! dead-zone oscillator, and the lowering of an over-resolving cell-count hint in
//! `Engine::new_near`, against the count `Engine::new` finds and a fine-cell run; the
//! measures on another time scale, and the cost of a root on a long segment.

mod common;

use common::linear::Linear;
use common::oscillator::DeadZone;
use geardyn_flow::measures::coordinate_stats;
use geardyn_flow::{Advance, Clearance, Engine, FlowOptions, PwlSystem, Record, Region};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// One period of `sys` from `x = 0`, `x' = 0.5`, its segments recorded.
fn one_recorded_period(sys: &DeadZone) -> (Engine<'_, DeadZone>, Advance) {
    let mut engine = Engine::new(sys, FlowOptions::default()).unwrap();
    let mut st = engine.state(&[0.0, 0.5], 0).unwrap();
    let rec = Record {
        segments: true,
        monodromy: false,
    };
    let adv = engine.advance(&mut st, 1, rec).unwrap();
    (engine, adv)
}

/// From `x = 0`, `x' = 0.5` in the gap `|x| <= 1` of the undamped unit spring: free flight
/// to `t = 2`, contact `x = 1 + 0.5 sin(t - 2)` until `t = 2 + pi`, free flight back
/// `x = 1 - 0.5 (t - 2 - pi)` to `t = 2 pi` (the engine's own crossings are checked in
/// `dead_zone.rs`).
#[test]
fn extremes_means_and_a_refined_extra_maximum_match_the_closed_form() {
    let sys = DeadZone::unit_gap(0.0, 2.0 * PI);
    let (mut engine, adv) = one_recorded_period(&sys);
    assert!(adv.segments.len() > 3, "{} segments", adv.segments.len());
    // f = x + t / 10 peaks inside the contact: d/ds (0.5 sin s + s / 10) = 0 at
    // cos s = -0.2, s = acos(-0.2) after t = 2; no sample of the 5 per segment sits there
    let f = |t: f64, q: &[f64]| q[0] + 0.1 * t;
    let (stats, extra) = coordinate_stats(&mut engine, &adv.segments, &[0], Some(&f)).unwrap();
    let s_star = (-0.2f64).acos();
    let want = 1.0 + 0.5 * s_star.sin() + 0.1 * (2.0 + s_star);
    let extra = extra.expect("extra maximum");
    assert!((extra - want).abs() < 1e-10, "extra max {extra} vs {want}");
    let st = stats[0];
    assert!((st.max - 1.5).abs() < 1e-12, "{st:?}");
    assert!(st.min.abs() < 1e-12, "{st:?}");
    // means: exact integrals of the three pieces over the period; 5-point Gauss per
    // segment is exact on the linear pieces and within 1e-12 on the sine (segments of
    // at most a cell, 2 pi / 24 long)
    let l = PI - 2.0;
    let int_x = 1.0 + (PI + 1.0) + (l - 0.25 * l * l);
    let int_x2 = 2.0 / 3.0 + (PI + 2.0 + 0.25 * PI / 2.0) + (l - 0.5 * l * l + l.powi(3) / 12.0);
    let (mean, rms) = (int_x / (2.0 * PI), (int_x2 / (2.0 * PI)).sqrt());
    assert!((st.mean - mean).abs() < 1e-12, "mean {} vs {mean}", st.mean);
    assert!((st.rms - rms).abs() < 1e-12, "rms {} vs {rms}", st.rms);
}

/// `x'' + 2 zeta x' + (1 + e cos(w t)) x = f`, augmented `[x, v, 1]`: time-varying, so the
/// engine chooses its cells by the Richardson estimate.
struct Parametric {
    zeta: f64,
    e: f64,
    w: f64,
    f: f64,
}

impl PwlSystem for Parametric {
    fn dim(&self) -> usize {
        3
    }
    fn n_phys(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        2.0 * PI / self.w
    }
    fn clearances(&self) -> &[Clearance] {
        &[]
    }
    fn matrix(&self, _region: Region, t: f64, a: &mut DMatrix<f64>) {
        a.fill(0.0);
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -(1.0 + self.e * (self.w * t).cos());
        a[(1, 1)] = -2.0 * self.zeta;
        a[(1, 2)] = self.f;
    }
    fn set_aux(&self, _t: f64, z: &mut DVector<f64>) {
        z[2] = 1.0;
    }
    fn max_frequency(&self) -> f64 {
        (1.0 + self.e).sqrt()
    }
    fn is_time_invariant(&self) -> bool {
        false
    }
}

fn period_map(engine: &mut Engine<'_, Parametric>, x: &[f64]) -> DVector<f64> {
    let mut st = engine.state(x, 0).unwrap();
    let rec = Record {
        segments: false,
        monodromy: false,
    };
    engine.advance(&mut st, 1, rec).unwrap();
    st.z
}

#[test]
fn an_over_resolving_hint_is_lowered_to_a_count_that_meets_the_tolerance() {
    let sys = Parametric {
        zeta: 0.05,
        e: 0.6,
        w: 1.3,
        f: 0.1,
    };
    let opts = FlowOptions {
        tol: 1e-10,
        ..FlowOptions::default()
    };
    let n0 = Engine::new(&sys, opts.clone()).unwrap().n_cells();
    // the oscillation floor, as documented for FlowOptions::cells_per_oscillation
    let floor = sys.period() * sys.max_frequency() / (2.0 * PI) * opts.cells_per_oscillation as f64;
    assert!(
        n0 as f64 > floor + 2.0,
        "n0 = {n0} must be set by the tolerance, floor {floor}"
    );
    // a hint 3x too fine: the estimate at the hint predicts about n0, which verifies
    let hint = 3 * n0;
    let mut near = Engine::new_near(&sys, opts.clone(), hint, None).unwrap();
    let n1 = near.n_cells();
    assert!(
        n1 < hint * 9 / 10,
        "hint {hint} not lowered: {n1} (new: {n0})"
    );
    assert!(n1 as f64 >= floor, "{n1} below the floor {floor}");
    assert!(n1 <= 2 * n0, "{n1} vs {n0}");
    // the lowered count still meets the tolerance: the period map against 16x the cells
    let fine_opts = FlowOptions {
        cells: Some(16 * n0),
        ..opts.clone()
    };
    let mut fine = Engine::new(&sys, fine_opts).unwrap();
    let x0 = [0.3, -0.2];
    let (a, b) = (period_map(&mut near, &x0), period_map(&mut fine, &x0));
    let err = (&a - &b).amax();
    assert!(err < opts.tol, "period map off by {err:e} at {n1} cells");
}

/// [`Parametric`] with its affine split `A0 + c(t) A1`, `c = cos(w t)`, and, when
/// `taylor`, the closed-form Taylor coefficients of `c` (the measures' series path).
struct Affine {
    p: Parametric,
    taylor: bool,
}

impl PwlSystem for Affine {
    fn dim(&self) -> usize {
        3
    }
    fn n_phys(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        self.p.period()
    }
    fn clearances(&self) -> &[Clearance] {
        &[]
    }
    fn matrix(&self, region: Region, t: f64, a: &mut DMatrix<f64>) {
        self.p.matrix(region, t, a)
    }
    fn set_aux(&self, t: f64, z: &mut DVector<f64>) {
        self.p.set_aux(t, z)
    }
    fn max_frequency(&self) -> f64 {
        self.p.max_frequency()
    }
    fn is_time_invariant(&self) -> bool {
        false
    }
    fn affine_parts(&self, region: Region, a0: &mut DMatrix<f64>, a1: &mut DMatrix<f64>) -> bool {
        self.p.matrix(region, PI / (2.0 * self.p.w), a0); // c = 0 there
        a1.fill(0.0);
        a1[(1, 0)] = -self.p.e;
        true
    }
    fn affine_coefficient(&self, t: f64) -> f64 {
        (self.p.w * t).cos()
    }
    fn affine_coefficient_taylor(&self, t: f64, h: f64, out: &mut [f64]) -> bool {
        let (s, c) = (self.p.w * t).sin_cos();
        let mut scale = 1.0;
        for (j, o) in out.iter_mut().enumerate() {
            *o = scale * [c, -s, -c, s][j % 4];
            scale *= self.p.w * h / (j + 1) as f64;
        }
        self.taylor
    }
}

/// The measures' Taylor series of a segment's flow (one series for all of a segment's
/// Gauss nodes and samples) against one Magnus step per point, the path a system
/// without closed-form coefficients takes: the same statistics and extra maximum to
/// 1e-12, with far fewer in-cell exponentials.
#[test]
fn the_series_of_a_segment_matches_a_magnus_step_per_point() {
    let run = |taylor: bool| {
        let sys = Affine {
            p: Parametric {
                zeta: 0.05,
                e: 0.4,
                w: 1.3,
                f: 0.7,
            },
            taylor,
        };
        let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
        let mut st = engine.state(&[0.3, -0.2], 0).unwrap();
        let rec = Record {
            segments: true,
            monodromy: false,
        };
        let adv = engine.advance(&mut st, 2, rec).unwrap();
        let before = engine.stats().in_cell_evals;
        // an extra function with a maximum inside a segment: x (1 + 0.3 cos 2t) + x^2
        let f = |t: f64, q: &[f64]| q[0] * (1.0 + 0.3 * (2.0 * t).cos()) + q[0] * q[0];
        let (stats, extra) = coordinate_stats(&mut engine, &adv.segments, &[0], Some(&f)).unwrap();
        (
            stats[0],
            extra.unwrap(),
            engine.stats().in_cell_evals - before,
        )
    };
    let (a, ea, na) = run(true);
    let (b, eb, nb) = run(false);
    for (x, y, what) in [
        (a.max, b.max, "max"),
        (a.min, b.min, "min"),
        (a.mean, b.mean, "mean"),
        (a.rms, b.rms, "rms"),
        (ea, eb, "extra"),
    ] {
        assert!(
            (x - y).abs() < 1e-12 * (1.0 + y.abs()),
            "{what}: {x} vs {y}"
        );
    }
    assert!(a.max > a.min + 0.1, "{a:?}");
    assert!(
        5 * na < nb,
        "series path {na} in-cell evaluations, Magnus path {nb}"
    );
}

/// Two uncoupled undamped oscillators, `x1'' + x1 = 0`, `x2'' + 4 x2 = 4`, state
/// `[x1, x2, v1, v2, 1]`: the extremes of the second coordinate come from its own
/// velocity's zeros, between the segments' ends (both of them at `x2 > 0`).
fn two_oscillators() -> Linear {
    Linear {
        n_phys: 4,
        forcing: None,
        period: 2.0 * PI,
        clearances: Vec::new(),
        max_frequency: 2.0,
        time_invariant: true,
        rows: Box::new(|_, _, a| {
            a[(0, 2)] = 1.0;
            a[(1, 3)] = 1.0;
            a[(2, 0)] = -1.0;
            a[(3, 1)] = -4.0;
            a[(3, 4)] = 4.0;
        }),
    }
}

#[test]
fn each_coordinate_has_the_extremes_and_means_of_its_own_motion() {
    // x1 = 0.3 cos t, x2 = 1 + 0.7 cos(2 t + 0.4): extremes 0.3 (t = 0), -0.3 (t = pi),
    // 1.7 (t = pi - 0.2), 0.3; means 0 and 1, mean squares 0.3^2 / 2 and 1 + 0.7^2 / 2
    let (a1, a2, phi) = (0.3, 0.7, 0.4f64);
    let sys = two_oscillators();
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let x0 = [a1, 1.0 + a2 * phi.cos(), 0.0, -2.0 * a2 * phi.sin()];
    let mut st = engine.state(&x0, 0).unwrap();
    let rec = Record {
        segments: true,
        monodromy: false,
    };
    let adv = engine.advance(&mut st, 1, rec).unwrap();
    let (stats, _) = coordinate_stats(&mut engine, &adv.segments, &[0, 1], None).unwrap();
    let want = [
        (a1, -a1, 0.0, a1 * a1 / 2.0),
        (1.0 + a2, 1.0 - a2, 1.0, 1.0 + a2 * a2 / 2.0),
    ];
    for (s, (max, min, mean, ms)) in stats.iter().zip(want) {
        assert!((s.max - max).abs() < 1e-12, "{s:?}: max {max}");
        assert!((s.min - min).abs() < 1e-12, "{s:?}: min {min}");
        assert!((s.mean - mean).abs() < 1e-12, "{s:?}: mean {mean}");
        assert!(
            (s.rms - ms.sqrt()).abs() < 1e-12,
            "{s:?}: rms {}",
            ms.sqrt()
        );
    }
}

#[test]
fn samples_between_crossings_follow_the_closed_form() {
    // the motion of the first test: free flight x = 0.5 t to t = 2, contact
    // x = 1 + 0.5 sin(t - 2) to t = 2 + pi, free flight x = 1 - 0.5 (t - 2 - pi)
    let sys = DeadZone::unit_gap(0.0, 2.0 * PI);
    let (mut engine, adv) = one_recorded_period(&sys);
    let x = |t: f64| {
        if t <= 2.0 {
            0.5 * t
        } else if t <= 2.0 + PI {
            1.0 + 0.5 * (t - 2.0).sin()
        } else {
            1.0 - 0.5 * (t - 2.0 - PI)
        }
    };
    let times = [0.0, 0.7, 1.999, 2.0, 2.5, 3.9, 5.1, 5.5, 6.0, 2.0 * PI];
    let z = geardyn_flow::measures::sample(&mut engine, &adv.segments, &times).unwrap();
    for (t, z) in times.iter().zip(&z) {
        assert!(
            (z[0] - x(*t)).abs() < 1e-12,
            "t = {t}: {} vs {}",
            z[0],
            x(*t)
        );
    }
}

/// The undamped, unforced dead-zone oscillator with half gap 1 on the time scale `1 / w`
/// (stiffness `w^2`, period `2 pi / w`).
fn dead_zone_at(w: f64) -> DeadZone {
    DeadZone {
        k: w * w,
        zeta: 0.0,
        f: 0.0,
        period: 2.0 * PI / w,
        clearances: vec![Clearance::symmetric(0, 1.0)],
    }
}

/// The dead-zone motion of `extremes_means_and_a_refined_extra_maximum_match_the_closed_form`
/// on the time scale `1 / w` (stiffness `w^2`, speed `0.5 w`, period `2 pi / w`): the
/// same extremes and extra maximum (of `x + 0.1 w t`). At `w = 1e3` the cells are 2.6e-4
/// long and the golden-section search still refines to `1e-10` of a segment; the state
/// is ill-scaled there (velocities 1e3 times the positions), the engine's maximum of `x`
/// is within 8.4e-13 of 1.5 (measured), hence the wider bound.
#[test]
fn the_measures_do_not_depend_on_the_time_scale() {
    for (w, tol) in [(0.1, 1e-12), (1e3, 1e-11)] {
        let sys = dead_zone_at(w);
        let opts = FlowOptions {
            time_tol: 1e-14 / w.max(1.0),
            ..FlowOptions::default()
        };
        let mut engine = Engine::new(&sys, opts).unwrap();
        let mut st = engine.state(&[0.0, 0.5 * w], 0).unwrap();
        let rec = Record {
            segments: true,
            monodromy: false,
        };
        let adv = engine.advance(&mut st, 1, rec).unwrap();
        let f = |t: f64, q: &[f64]| q[0] + 0.1 * w * t;
        let (stats, extra) = coordinate_stats(&mut engine, &adv.segments, &[0], Some(&f)).unwrap();
        let s_star = (-0.2f64).acos();
        let want = 1.0 + 0.5 * s_star.sin() + 0.1 * (2.0 + s_star);
        let extra = extra.expect("extra maximum");
        assert!(
            (extra - want).abs() < tol,
            "w = {w}: extra max {extra} vs {want}"
        );
        let st = stats[0];
        assert!((st.max - 1.5).abs() < tol, "w = {w}: {st:?}");
        assert!(st.min.abs() < tol, "w = {w}: {st:?}");
    }
}

/// The velocity root inside a contact segment 2.6 long (`w = 0.1`): at the closed-form
/// time `(2 + pi / 2) / w`, found by Illinois steps to the bracket `1e-15 (1 + tau)` in
/// a few evaluations (superlinear convergence: 5 measured, bound 20; the cap is 200).
#[test]
fn a_root_on_a_long_segment_takes_a_few_evaluations() {
    use geardyn_flow::measures::segment_root;
    let w = 0.1;
    let sys = dead_zone_at(w);
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut st = engine.state(&[0.0, 0.5 * w], 0).unwrap();
    let rec = Record {
        segments: true,
        monodromy: false,
    };
    let adv = engine.advance(&mut st, 1, rec).unwrap();
    let t_star = (2.0 + PI / 2.0) / w;
    let (i, seg) = adv
        .segments
        .iter()
        .enumerate()
        .find(|(_, s)| s.t0 < t_star && t_star < s.t0 + s.tau)
        .unwrap();
    assert!(seg.tau > 1.0, "tau {}", seg.tau);
    let v1 = adv.segments[i + 1].z0[1];
    let before = engine.stats().in_cell_evals;
    let s = segment_root(&mut engine, seg, |z| z[1], seg.z0[1], v1).unwrap();
    let evals = engine.stats().in_cell_evals - before;
    assert!(
        (seg.t0 + s - t_star).abs() < 1e-13,
        "{} vs {t_star}",
        seg.t0 + s
    );
    assert!(evals <= 20, "{evals} evaluations");
}
