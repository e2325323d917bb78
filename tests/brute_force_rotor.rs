//! The engine's steady states and monodromies against the brute-force reference of
//! `brute_ref` (fixed RK4 steps, crossings by bisection, monodromy by central
//! differences): the 3-DOF rotor-bearing system with backlash (Fig. 11), with bearing
//! clearances (Figs. 12, 13) and with both, and the gear pair with the time-varying mesh
//! damping of eq. (12), on orbits that impact on one side, on both sides, and that cross
//! the bearing clearances.
//!
//! Step: `T / 20000` (`h <= 6.3e-4` for `W >= 0.5`). RK4's global error over one period
//! is then about `1e-12` relative (measured: halving the step moves the reference's
//! fixed point by < 1e-11 on these orbits), so fixed points and amplitudes are compared
//! to `1e-8`, and monodromies, whose finite-difference error is `dx^2 ~ 1e-12` plus
//! rounding `1e-16 / dx ~ 1e-10` times the map's growth, to `1e-6` of their largest entry.

use crate::brute_ref::{Model, Run};
use crate::common::case_params;
use geardyn_analysis::response::measure_orbit;
use geardyn_flow::{march_to_steady, Engine, FlowOptions, PwlSystem, Record, SteadyOptions};
use geardyn_model::{GearSystem, Params};
use nalgebra::{DMatrix, DVector};

/// RK4 steps per period of the reference.
pub const STEPS: usize = 20_000;

/// The engine's period-`per` fixed point (march from `x0`, then Newton with the engine's
/// own monodromy, at most 8 steps) and its physical monodromy there.
pub fn engine_fixed_point(params: &Params, x0: &[f64], per: usize) -> (Vec<f64>, DMatrix<f64>) {
    let sys = GearSystem::new(&params.clone().into()).unwrap();
    let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
    let st = eng.state(x0, 0).unwrap();
    let end = march_to_steady(&mut eng, st, &SteadyOptions::default()).unwrap();
    let m = sys.n_phys();
    let mut x = end.state.z.as_slice()[..m].to_vec();
    for _ in 0..8 {
        let (fx, mono) = engine_map(&mut eng, &x, per);
        let r = DVector::from_iterator(m, fx.iter().zip(&x).map(|(a, b)| a - b));
        if r.amax() <= 1e-13 * (1.0 + x.iter().fold(0.0f64, |a, v| a.max(v.abs()))) {
            return (x, mono);
        }
        let dx = (mono - DMatrix::identity(m, m)).lu().solve(&r).unwrap();
        for i in 0..m {
            x[i] -= dx[i];
        }
    }
    // not converged: the comparison with the reference judges the last iterate
    let (_, mono) = engine_map(&mut eng, &x, per);
    (x, mono)
}

/// `per` periods of the engine from `x`: end state and physical monodromy.
pub fn engine_map(
    eng: &mut Engine<'_, GearSystem>,
    x: &[f64],
    per: usize,
) -> (Vec<f64>, DMatrix<f64>) {
    let mut st = eng.state(x, 0).unwrap();
    let adv = eng
        .advance(
            &mut st,
            per,
            Record {
                segments: false,
                monodromy: true,
            },
        )
        .unwrap();
    let mono = eng.physical_block(adv.monodromy.as_ref().unwrap());
    let m = mono.nrows();
    (st.z.as_slice()[..m].to_vec(), mono)
}

fn inf(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |a: f64, x| a.max(x.abs()))
}

/// Engine against reference at one orbit: the fixed points to `1e-9 (1 + |x|)`, the
/// monodromies to `1e-6` of their largest entry, every coordinate's amplitude and mean to
/// `1e-8 (1 + |.|)`. Returns the reference's run over the orbit (crossings, sides) and
/// its monodromy.
pub fn compare(case: &str, sets: &[(&str, f64)], kick: f64, per: usize) -> (Run, DMatrix<f64>) {
    let params = case_params(case, sets);
    let sys = GearSystem::new(&params.clone().into()).unwrap();
    let mut x0 = sys.static_state();
    let k = sys.mesh_coord();
    x0[k] += kick;
    x0[k + sys.dof()] += kick;
    let (xe, me) = engine_fixed_point(&params, &x0, per);
    let model = Model::of(&params);
    let at = format!("{case} {sets:?}");
    // first: the engine's orbit is an orbit of the reference
    let res = inf(model
        .map(&xe, per, STEPS)
        .iter()
        .zip(&xe)
        .map(|(a, b)| a - b));
    assert!(
        res <= 1e-9 * (1.0 + inf(xe.iter().copied())),
        "{at}: the reference moves the engine's fixed point by {res:e}"
    );
    let (xr, mr) = model.fixed_point(&xe, per, STEPS);
    let dx = inf(xe.iter().zip(&xr).map(|(a, b)| a - b));
    assert!(
        dx <= 1e-9 * (1.0 + inf(xr.iter().copied())),
        "{at}: fixed points differ by {dx:e}"
    );
    let dm = (&me - &mr).amax() / mr.amax();
    assert!(
        dm <= 1e-6,
        "{at}: monodromies differ by {dm:e} (relative)\n{me}{mr}"
    );
    let run = model.run(&xr, per, STEPS);
    let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
    let st = eng.state(&xe, 0).unwrap();
    let orbit = measure_orbit(&mut eng, &st, per).unwrap();
    for (i, s) in orbit.stats.iter().enumerate() {
        let (da, dmean) = (
            (s.amplitude() - run.amp(i)).abs(),
            (s.mean - run.mean[i]).abs(),
        );
        assert!(
            da <= 1e-8 * (1.0 + run.amp(i)),
            "{at}: amplitude of q{i}: {} vs {}",
            s.amplitude(),
            run.amp(i)
        );
        assert!(
            dmean <= 1e-8 * (1.0 + run.mean[i].abs()),
            "{at}: mean of q{i}: {} vs {}",
            s.mean,
            run.mean[i]
        );
    }
    eprintln!(
        "{at}: fixed points {dx:.1e}, monodromy {dm:.1e}, crossings {:?}, sides visited {:?}",
        run.crossings, run.visited
    );
    (run, mr)
}

/// Fig. 11 (backlash, eps = 0.2): no impact at W = 0.5, single-sided impacts at 1.3.
#[test]
fn rotor_backlash_against_brute_force() {
    let (run, _) = compare("paper/fig11.json", &[("omega", 0.5)], 0.0, 1);
    assert_eq!(run.crossings, [0]);
    let (run, _) = compare("paper/fig11.json", &[("omega", 1.3)], 0.0, 1);
    assert_eq!(run.crossings, [2]);
    assert_eq!(run.visited, [[false, true, true]]);
}

/// Figs. 12, 13 (bearing clearances, no backlash): orbits whose bearings separate and
/// re-engage (the shaft crosses its clearance), stable and unstable.
#[test]
fn rotor_bearing_clearances_against_brute_force() {
    for (case, w, cross) in [
        ("paper/fig12.json", 0.54, [2, 2]),
        ("paper/fig13.json", 0.54, [2, 0]),
        ("paper/fig13.json", 1.2, [2, 2]),
    ] {
        let (run, _) = compare(case, &[("omega", w)], 0.0, 1);
        assert_eq!(run.crossings, cross, "{case} W {w}");
    }
}

/// Fig. 11 with bearing clearances added (9 regions): bearing 1 crosses its clearance.
#[test]
fn rotor_backlash_and_bearing_clearances_against_brute_force() {
    let sets = [("bb1", 0.05), ("bb2", 0.05), ("fah", 0.1), ("omega", 0.6)];
    let (run, _) = compare("paper/fig11.json", &sets, 3.0, 1);
    assert!(run.crossings[0] > 0, "{:?}", run.crossings);
}

/// Fig. 11 driven harder (eps = 0.4, fah = 0.3): period-3 orbits whose mesh reaches
/// back-side contact, with backlash only (W = 1.4) and with bearing clearances added
/// (W = 1.3, b_b = 0.05: both bearings cross their clearance too). Found by a sweep of
/// the CLI (`contact: double_sided`); the reference confirms the sides visited.
#[test]
fn rotor_double_sided_impacts_against_brute_force() {
    let sets = [("eps", 0.4), ("fah", 0.3), ("omega", 1.4)];
    let (run, _) = compare("paper/fig11.json", &sets, 0.0, 3);
    assert_eq!(run.visited, [[true, true, true]], "mesh: back, free, drive");
    let sets = [
        ("eps", 0.4),
        ("fah", 0.3),
        ("bb1", 0.05),
        ("bb2", 0.05),
        ("omega", 1.3),
    ];
    let (run, _) = compare("paper/fig11.json", &sets, 0.0, 3);
    assert_eq!(
        run.visited[2],
        [true, true, true],
        "mesh: back, free, drive"
    );
    assert!(
        run.crossings[0] > 0 && run.crossings[1] > 0,
        "both bearings cross their clearance: {:?}",
        run.crossings
    );
}

/// Eq. (12), time-varying mesh damping (the field jumps at every crossing, so the
/// saltation matrix is not the identity): single-sided at W = 0.9, and the period-2
/// orbit impacting on both sides at W = 1.6.
#[test]
fn eq12_against_brute_force() {
    let (run, _) = compare("paper/fig07.json", &[("omega", 0.9)], 0.0, 1);
    assert_eq!(run.crossings, [2]);
    let (run, _) = compare("paper/fig07.json", &[("omega", 1.6)], 3.0, 2);
    assert_eq!(run.visited, [[true, true, true]]);
}

/// The engine's sixth order, seen on impacting orbits against the reference: the error of
/// its period map at a fixed, coarse cell count `N` falls by at least `2^5.3 = 40` when `N`
/// doubles (sixth order gives 64; a fourth-order Magnus step would give 16). The
/// reference's own error (`< 1e-12`) is far below the engine errors compared (`> 1e-10`).
#[test]
fn sixth_order_on_impacting_orbits() {
    for (case, w, cells) in [("paper/fig11.json", 1.3, 12), ("paper/fig07.json", 0.9, 16)] {
        let params = case_params(case, &[("omega", w)]);
        let sys = GearSystem::new(&params.clone().into()).unwrap();
        let (x, _) = engine_fixed_point(&params, &sys.static_state(), 1);
        let exact = Model::of(&params).map(&x, 1, STEPS);
        let err = |n: usize| {
            let opts = FlowOptions {
                cells: Some(n),
                ..FlowOptions::default()
            };
            let mut eng = Engine::new(&sys, opts).unwrap();
            let (fx, _) = engine_map(&mut eng, &x, 1);
            inf(fx.iter().zip(&exact).map(|(a, b)| a - b))
        };
        let (e1, e2) = (err(cells), err(2 * cells));
        eprintln!(
            "{case} W {w}: error {e1:.2e} at {cells} cells, {e2:.2e} at {}, ratio {:.1}",
            2 * cells,
            e1 / e2
        );
        assert!(e2 > 1e-10, "{case}: too fine to see the order ({e2:e})");
        assert!(
            e1 / e2 >= 40.0,
            "{case}: error ratio {} on doubling the cells",
            e1 / e2
        );
    }
}
