//! The engine's fast paths against the plain ones they replace:
//!
//! - the fixed-size one-commutator kernels of an affine system (`PwlSystem::affine_parts`)
//!   against the general sixth-order Magnus formula on dynamic matrices, on impacting
//!   orbits of the gear pair (dim 5, also with eq. (12) damping) and the 3-DOF rotor
//!   (dim 9);
//! - propagators handed from one engine to the next (`take_propagators` /
//!   `reuse_propagators`, and `GearProblem`'s held propagators) against freshly
//!   computed ones: bit-identical.

mod common;

use geardyn_analysis::{start_orbit, BranchOptions, GearProblem};
use geardyn_cont::PeriodicProblem;
use geardyn_flow::{Clearance, Engine, FlowOptions, PwlSystem, Record, Region};
use geardyn_model::{Case, GearSystem, Params};
use nalgebra::{DMatrix, DVector};

/// A system that hides the affine split of the one it wraps: the engine then takes
/// the general path (three matrix evaluations, three commutators, dynamic `expm`).
struct General<'a>(&'a GearSystem);

impl PwlSystem for General<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn n_phys(&self) -> usize {
        self.0.n_phys()
    }
    fn period(&self) -> f64 {
        self.0.period()
    }
    fn clearances(&self) -> &[Clearance] {
        self.0.clearances()
    }
    fn matrix(&self, region: Region, t: f64, a: &mut DMatrix<f64>) {
        self.0.matrix(region, t, a)
    }
    fn set_aux(&self, t: f64, z: &mut DVector<f64>) {
        self.0.set_aux(t, z)
    }
    fn max_frequency(&self) -> f64 {
        self.0.max_frequency()
    }
    fn is_time_invariant(&self) -> bool {
        self.0.is_time_invariant()
    }
}

fn case(name: &str, sets: &[(&str, f64)]) -> Params {
    let path = format!(
        "{}/../../data/paper/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut case = Case::load(path).expect("shipped case");
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    case.apply_sets(&sets).expect("valid overrides");
    case.params.into_paper().unwrap()
}

/// March `periods` from the static state, then one period with the monodromy.
fn run<S: PwlSystem>(
    sys: &S,
    x0: &[f64],
    cells: usize,
    periods: usize,
) -> (DVector<f64>, DMatrix<f64>, usize) {
    let opts = FlowOptions {
        cells: Some(cells),
        ..FlowOptions::default()
    };
    let mut e = Engine::new(sys, opts).expect("engine");
    let mut st = e.state(x0, 0).expect("state");
    e.advance(&mut st, periods, Record::default())
        .expect("march");
    let adv = e
        .advance(
            &mut st,
            1,
            Record {
                segments: false,
                monodromy: true,
            },
        )
        .expect("period");
    (st.z, adv.monodromy.expect("asked"), adv.crossings.len())
}

#[test]
fn affine_kernels_agree_with_the_general_formula() {
    for (name, sets, periods) in [
        ("fig04", vec![("eps", 0.2), ("omega", 0.9)], 60),
        ("fig04", vec![("eps", 0.2), ("omega", 1.6)], 60),
        ("fig07", vec![("omega", 0.9)], 60),
        ("fig11", vec![("eps", 0.2), ("omega", 1.3)], 40),
    ] {
        let p = case(name, &sets);
        let sys = GearSystem::new(&p.clone().into()).expect("system");
        let cells = Engine::new(&sys, FlowOptions::default())
            .expect("engine")
            .n_cells();
        let x0 = sys.static_state();
        let (z_fast, m_fast, c_fast) = run(&sys, &x0, cells, periods);
        let (z_gen, m_gen, c_gen) = run(&General(&sys), &x0, cells, periods);
        assert!(c_fast > 0, "{name} {sets:?}: the orbit must impact");
        assert_eq!(c_fast, c_gen, "{name} {sets:?}: crossing counts");
        let dz = (&z_fast - &z_gen).amax();
        let dm = (&m_fast - &m_gen).amax() / m_gen.amax();
        assert!(dz < 1e-12, "{name} {sets:?}: state differs by {dz:e}");
        assert!(dm < 1e-12, "{name} {sets:?}: monodromy differs by {dm:e}");
    }
}

#[test]
fn handed_over_propagators_give_bit_identical_periods() {
    let p = case("fig04", &[("eps", 0.2), ("omega", 0.9)]);
    let sys = GearSystem::new(&p.clone().into()).expect("system");
    let opts = FlowOptions::default();
    let x0 = sys.static_state();
    let mut first = Engine::new(&sys, opts.clone()).expect("engine");
    let mut st = first.state(&x0, 0).expect("state");
    first
        .advance(&mut st, 50, Record::default())
        .expect("march");
    let rec = Record {
        segments: true,
        monodromy: true,
    };
    let mut a = st.clone();
    let adv_a = first.advance(&mut a, 2, rec).expect("advance");
    let props = first.take_propagators();
    assert_eq!(props.n_cells(), first.n_cells());

    let mut second = Engine::new(&sys, opts.clone()).expect("engine");
    assert!(second.reuse_propagators(props.clone()));
    let mut b = st.clone();
    let adv_b = second.advance(&mut b, 2, rec).expect("advance");
    assert_eq!(second.stats().propagators, 0, "nothing recomputed");
    assert_eq!(a, b);
    assert_eq!(adv_a.monodromy, adv_b.monodromy);
    assert_eq!(adv_a.crossings, adv_b.crossings);
    assert_eq!(adv_a.segments, adv_b.segments);

    // the emptied first engine computes them again, to the same bits
    let mut c = st.clone();
    let adv_c = first.advance(&mut c, 2, rec).expect("advance");
    assert_eq!(a, c);
    assert_eq!(adv_a.monodromy, adv_c.monodromy);

    // another cell count is refused and changes nothing
    let other = FlowOptions {
        cells: Some(first.n_cells() + 1),
        ..opts
    };
    let mut third = Engine::new(&sys, other).expect("engine");
    assert!(!third.reuse_propagators(props));
    let mut d = st.clone();
    third
        .advance(&mut d, 1, Record::default())
        .expect("advance");
    assert!(third.stats().propagators > 0);
}

/// `GearProblem` holds the propagators of its last Newton iterate: propagating and
/// measuring again at that value, after side evaluations at other values, gives the
/// same bits as a fresh problem.
#[test]
fn held_propagators_change_no_result() {
    let params = common::fig04(0.2);
    let opts = BranchOptions::default();
    let mut prob = GearProblem::new(&params.clone().into(), "omega", opts.flow.clone()).unwrap();
    let sol = start_orbit(&mut prob, 0.9, &opts).unwrap();
    assert!(sol.crossings > 0, "the orbit impacts");
    let x = sol.x.clone();

    let fresh = || {
        let mut f = GearProblem::new(&params.clone().into(), "omega", opts.flow.clone()).unwrap();
        f.set_param(0.9).unwrap();
        f.adapt().unwrap();
        f
    };
    prob.adapt().unwrap();
    let pr = prob.propagate(&x, 1, true).unwrap();
    // side evaluations of G_lambda at other values do not disturb what is held
    let _ = prob
        .period_map_pair(&x, 1, [0.9 + 1e-5, 0.9 - 1e-5])
        .unwrap();
    prob.set_param(0.9).unwrap();
    let info = prob.orbit_info(&x, 1).unwrap();
    let again = prob.propagate(&x, 1, true).unwrap();

    assert_eq!(pr, fresh().propagate(&x, 1, true).unwrap());
    assert_eq!(again, pr);
    assert_eq!(info, fresh().orbit_info(&x, 1).unwrap());
}

/// A guessed `G_lambda` only steers the first corrector steps: with a good guess, a bad
/// one or none, the corrector lands on the same branch point, and the `G_lambda` it
/// returns is the difference at that point (forward, within 1e-5 of the central one),
/// never the guess.
#[test]
fn guessed_g_lambda_changes_no_solution() {
    use geardyn_cont::shooting::{correct, corrector, g_lambda, pack, tangent};
    let params = common::fig04(0.2);
    let opts = BranchOptions::default();
    let newton = &opts.cont.newton;
    let mut prob = GearProblem::new(&params.clone().into(), "omega", opts.flow.clone()).unwrap();
    let sol = start_orbit(&mut prob, 0.9, &opts).unwrap();
    let n = sol.x.len();
    let mut guide = DVector::zeros(n + 1);
    guide[n] = 1.0;
    let t = tangent(&sol, &guide).unwrap();
    let up = pack(&sol) + &t * 0.03;
    let gl0 = sol.g_lambda.clone().unwrap();
    let plain = correct(&mut prob, &up, &t, 1, newton).unwrap();
    let gl_plain = plain.g_lambda.clone().unwrap();
    for guess in [gl0.clone(), &gl0 * 1.5, &gl0 * -1.0] {
        let s = corrector(&mut prob, &up, &t, 1, newton, Some(&guess), true).unwrap();
        let tol = newton.tol * (1.0 + s.x.amax());
        assert!(s.residual <= tol, "residual {:e}", s.residual);
        let du = (pack(&s) - pack(&plain)).amax();
        assert!(du < 1e-9, "another point: {du:e}");
        let gl = s.g_lambda.clone().unwrap();
        prob.set_param(s.param).unwrap();
        let here = g_lambda(&mut prob, &s.x, 1, newton.fd_step).unwrap();
        let rel = (&gl - &here).amax() / here.amax();
        assert!(
            rel < 1e-5,
            "G_lambda is not the one at the solution: {rel:e}"
        );
        let off = (&gl - &gl_plain).amax() / gl_plain.amax();
        assert!(
            off < 1e-5,
            "G_lambda differs from the unguided one: {off:e}"
        );
    }
}

/// Cells computed on first use give the same bits as all cells computed up front, and
/// an impacting orbit skips the drive-contact cells it spends separated.
#[test]
fn lazy_cells_equal_eager_cells() {
    let p = case("fig04", &[("eps", 0.2), ("omega", 0.9)]);
    let sys = GearSystem::new(&p.clone().into()).expect("system");
    let opts = FlowOptions::default();
    let drive = geardyn_flow::uniform_region(1, geardyn_flow::DRIVE);
    let free = geardyn_flow::uniform_region(1, geardyn_flow::FREE);
    let mut march = Engine::new(&sys, opts.clone()).expect("engine");
    let mut st = march.state(&sys.static_state(), 0).expect("state");
    march
        .advance(&mut st, 60, Record::default())
        .expect("march");
    let rec = Record {
        segments: true,
        monodromy: true,
    };

    let mut eager = Engine::new(&sys, opts.clone()).expect("engine");
    let n = eager.n_cells();
    for r in [drive, free] {
        assert_eq!(eager.cell_propagators(r).expect("cells").len(), n);
    }
    let mut a = st.clone();
    let adv_a = eager.advance(&mut a, 1, rec).expect("advance");

    let mut lazy = Engine::new(&sys, opts).expect("engine");
    let mut b = st.clone();
    let adv_b = lazy.advance(&mut b, 1, rec).expect("advance");
    assert_eq!(a, b);
    assert_eq!(adv_a.monodromy, adv_b.monodromy);
    assert_eq!(adv_a.segments, adv_b.segments);
    assert!(adv_b.crossings.len() >= 2, "separates and re-contacts");
    // drive cells used, plus one exponential for the time-invariant separated region
    let used = lazy.stats().propagators;
    assert!(used < n as u64, "{used} of {n} drive cells computed");
    for r in [drive, free] {
        let all = lazy.cell_propagators(r).expect("cells");
        assert_eq!(all, eager.cell_propagators(r).expect("cells"));
    }
}

/// `adapt` keeps the cell count within `RECHOOSE (1 + |W|)` of where it was chosen, and
/// chooses again (from the last count, meeting the tolerance as a cold choice does)
/// beyond it.
#[test]
fn adapt_rechooses_beyond_the_parameter_move() {
    use geardyn_analysis::RECHOOSE;
    let p = case("fig04", &[("eps", 0.2), ("omega", 0.2)]);
    let opts = FlowOptions::default();
    let mut prob = GearProblem::new(&p.clone().into(), "omega", opts.clone()).unwrap();
    prob.adapt().unwrap();
    let n0 = prob.cell_count().unwrap();
    let near = 0.2 + 0.5 * RECHOOSE * 1.2;
    prob.set_param(near).unwrap();
    prob.adapt().unwrap();
    assert_eq!(prob.cell_count(), Some(n0), "re-chosen within the move");
    prob.set_param(0.7).unwrap();
    prob.adapt().unwrap();
    let n1 = prob.cell_count().unwrap();
    let cold = Engine::new(prob.system(), opts).unwrap().n_cells();
    assert!(n1 < n0, "W 0.2 -> 0.7 needs fewer cells: {n0} -> {n1}");
    // the search from a neighbour's count lands within 10% of the cold choice
    let ratio = n1 as f64 / cold as f64;
    assert!((0.85..=1.15).contains(&ratio), "{n1} vs cold {cold}");
}
