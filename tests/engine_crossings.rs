//! Boundary crossings against the closed form: crossing times to 1e-12, and grazing
//! excursions (a dip of 1e-9 past the boundary inside one cell) found, a near miss not.

use crate::common::case_params;
use crate::reference::{bisect, closed_form_flow, Eq5, Oscillator};
use geardyn_flow::{Engine, FlowOptions, Record};
use geardyn_model::GearSystem;

/// eps = 0, b = 1: every crossing time over two periods (drive -> free -> back -> ...)
/// equals the one found by bisection on the closed-form solution, to 1e-12.
#[test]
fn crossing_times_equal_closed_form() {
    let mut worst = 0.0f64;
    let mut total = 0;
    for (w, x0) in [
        (0.9, (1.1, -1.2)),
        (0.5, (1.3, 0.0)),
        (1.4, (0.0, 1.5)),
        (2.0, (-1.5, 2.5)),
    ] {
        let p = case_params("paper/fig04.json", &[("eps", 0.0), ("omega", w)]);
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let e5 = Eq5::of(&p);
        let periods = 2;
        let (x_end, want) = closed_form_flow(&e5, x0, periods as f64 * e5.period(), 1e-3);
        let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
        let mut st = eng.state(&[x0.0, x0.1], 0).unwrap();
        let got = eng.advance(&mut st, periods, Record::default()).unwrap();
        assert!(want.len() >= 2, "W {w}: the case must cross ({want:?})");
        assert_eq!(
            got.crossings.len(),
            want.len(),
            "W {w}: engine crossings {:?} vs closed form {want:?}",
            got.crossings
        );
        for (g, &(t, from, to)) in got.crossings.iter().zip(&want) {
            assert_eq!((g.from, g.to), (from, to), "W {w}: at t = {t}");
            let err = (g.t - t).abs();
            worst = worst.max(err);
            assert!(
                err <= 1e-12,
                "W {w}: crossing at {} vs {t} (error {err:e})",
                g.t
            );
        }
        total += want.len();
        let err = (st.z[0] - x_end.0).abs().max((st.z[1] - x_end.1).abs());
        assert!(err < 1e-11, "W {w}: end state error {err:e}");
    }
    eprintln!("{total} crossing times: largest error vs closed-form bisection {worst:.2e}");
}

/// A drive-contact orbit whose closed-form minimum `b - depth` is at `t_min`: the
/// initial state at t = 0, found by running the closed form backwards.
fn dipping_orbit(e5: &Eq5, t_min: f64, depth: f64) -> (f64, f64) {
    let drive = Oscillator::region(e5, 1);
    let x0 = drive.state(t_min, (e5.b - depth, 0.0), 0.0);
    // the orbit stays in contact from 0 until it nears the minimum
    for i in 0..1000 {
        let t = t_min * i as f64 / 1000.0 * 0.999;
        assert!(
            drive.state(0.0, x0, t).0 > e5.b,
            "constructed orbit separates early at {t}"
        );
    }
    x0
}

/// The crossings of one period inside `[t_lo, t_hi]`.
fn crossings_in(
    sys: &GearSystem,
    opts: &FlowOptions,
    x0: (f64, f64),
    t_lo: f64,
    t_hi: f64,
) -> Vec<geardyn_flow::Crossing> {
    let mut eng = Engine::new(sys, opts.clone()).unwrap();
    let mut st = eng.state(&[x0.0, x0.1], 0).unwrap();
    let adv = eng.advance(&mut st, 1, Record::default()).unwrap();
    adv.crossings
        .into_iter()
        .filter(|c| c.t >= t_lo && c.t <= t_hi)
        .collect()
}

/// Grazing: an excursion 1e-9, 1e-11 and 1e-13 past the boundary, lasting 1e-4 to 1e-6,
/// in the middle of one cell (both cell ends in contact, the end velocities of opposite
/// sign), or straddling a cell boundary, is detected as two crossings at the closed-form
/// times; an orbit that stays 1e-9 inside is not.
#[test]
fn grazing_excursion_inside_one_cell_is_detected() {
    for w in [0.5, 1.1] {
        let p = case_params("paper/fig04.json", &[("eps", 0.0), ("omega", w)]);
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let e5 = Eq5::of(&p);
        for opts in [
            FlowOptions::default(),
            FlowOptions {
                cells: Some(8),
                ..FlowOptions::default()
            },
        ] {
            let n = Engine::new(&sys, opts.clone()).unwrap().n_cells();
            let h = e5.period() / n as f64;
            let cell = 3.min(n - 1);
            let (c0, c1) = (cell as f64 * h, (cell + 1) as f64 * h);
            // minimum a little off the cell centre, on the cell boundary, just before it
            for (where_, t_min) in [
                ("mid-cell", c0 + 0.47 * h),
                ("on a cell boundary", c1),
                ("just before a cell boundary", c1 - 1e-6 * h),
            ] {
                for depth in [1e-9, 1e-11, 1e-13] {
                    let x0 = dipping_orbit(&e5, t_min, depth);
                    let got = crossings_in(&sys, &opts, x0, c0, c1 + h);
                    assert_eq!(
                        got.len(),
                        2,
                        "W {w}, {n} cells, {where_}, depth {depth:e}: dip not detected ({got:?})"
                    );
                    assert_eq!(
                        (got[0].from, got[0].to, got[1].from, got[1].to),
                        (1, 0, 0, 1)
                    );
                    // the closed-form crossing times (drive field, then free field)
                    let drive = Oscillator::region(&e5, 1);
                    let free = Oscillator::region(&e5, 0);
                    let t_out = bisect(c0, t_min, |t| drive.state(0.0, x0, t).0 - e5.b);
                    let x_out = drive.state(0.0, x0, t_out);
                    let t_back = bisect(t_out + 0.5 * (t_min - t_out), t_min + h, |t| {
                        free.state(t_out, x_out, t).0 - e5.b
                    });
                    // a grazing crossing time is only defined to rounding / |velocity|
                    let v = x_out.1.abs();
                    let tol = 1e-15 * 64.0 / v;
                    let err = got
                        .iter()
                        .zip([t_out, t_back])
                        .map(|(g, t)| (g.t - t).abs())
                        .fold(0.0, f64::max);
                    assert!(
                        err <= tol,
                        "W {w}, {where_}, depth {depth:e}: crossings {got:?} vs {t_out}, {t_back} (tol {tol:e})"
                    );
                    eprintln!(
                        "W {w}, {n} cells, {where_}, depth {depth:e}: excursion of {:.3e} found, \
                         times within {err:.1e} (tol {tol:.1e})",
                        got[1].t - got[0].t,
                    );
                }
                // stays just inside
                let x0 = dipping_orbit(&e5, t_min, -1e-9);
                let got = crossings_in(&sys, &opts, x0, c0 - h, c1 + h);
                assert!(
                    got.is_empty(),
                    "W {w}, {where_}: near miss reported as crossings {got:?}"
                );
            }
        }
    }
}
