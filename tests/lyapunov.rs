//! The largest Lyapunov exponent from the exact variational flow: against the Floquet
//! multipliers on a stable periodic orbit, and positive on a chaotic response
//! (docs/three-dof.md).

use crate::common::case_params;
use geardyn_flow::lyapunov::{
    bifurcation_diagram, classify, largest_lyapunov, section_record, Classification,
    DiagramOptions, LyapunovOptions,
};
use geardyn_flow::{march_to_steady, Engine, FlowOptions, Periodicity, Record, SteadyOptions};
use geardyn_model::{GearSystem, Params};

/// `ln |mu_max| / (k T)` of the period-k orbit through `st`, from the eigenvalues of its
/// monodromy matrix.
fn floquet_exponent(
    engine: &mut Engine<'_, GearSystem>,
    st: &geardyn_flow::FlowState,
    k: usize,
) -> f64 {
    let mut s = st.clone();
    let adv = engine
        .advance(
            &mut s,
            k,
            Record {
                segments: false,
                monodromy: true,
            },
        )
        .unwrap();
    let phi = engine.physical_block(adv.monodromy.as_ref().unwrap());
    let mu = phi
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    let t = k as f64 * 2.0 * std::f64::consts::PI / engine.system().omega();
    mu.ln() / t
}

fn sys_period(sys: &GearSystem) -> f64 {
    2.0 * std::f64::consts::PI / sys.omega()
}

fn steady(params: &Params) -> (GearSystem, SteadyOptions) {
    let sys = GearSystem::new(&params.clone().into()).unwrap();
    let opts = SteadyOptions {
        tol: 1e-12,
        max_periods: 4000,
        ..SteadyOptions::default()
    };
    (sys, opts)
}

#[test]
fn exponent_matches_floquet_on_stable_orbits() {
    // fig11 (3-DOF, backlash b = 1): a period-1 orbit with tooth separation, and the
    // no-backlash fig10 orbit; and the gear pair of fig. 4
    let cases = [
        ("fig11 eps 0.2 W 0.8", "paper/fig11.json", 0.8, 0.2),
        ("fig11 eps 0.4 W 1.0", "paper/fig11.json", 1.0, 0.4),
        ("fig10 eps 0.2 W 1.2", "paper/fig10.json", 1.2, 0.2),
        ("fig04 eps 0.2 W 1.6", "paper/fig04.json", 1.6, 0.2),
    ];
    for (name, file, w, eps) in cases {
        let p = case_params(file, &[("omega", w), ("eps", eps)]);
        let (sys, sopts) = steady(&p);
        let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
        let st = engine.state(&sys.static_state(), 0).unwrap();
        let end = march_to_steady(&mut engine, st, &sopts).unwrap();
        let Periodicity::Periodic { period } = end.periodicity else {
            panic!(
                "{name}: expected a periodic orbit, got {:?}",
                end.periodicity
            )
        };
        let floquet = floquet_exponent(&mut engine, &end.state, period);
        let mut st = end.state.clone();
        let opts = LyapunovOptions {
            transient: 0,
            // the dominant pair is within 5e-4 of the bearing mode's -zeta11 = -0.01 at
            // fig11 W = 0.8: the subdominant part of the tangent vector decays slowly
            align: 1000,
            periods: 3000,
            ..LyapunovOptions::default()
        };
        let t0 = std::time::Instant::now();
        let l = largest_lyapunov(&mut engine, &mut st, &opts).unwrap();
        let diff = (l.exponent - floquet).abs();
        println!(
            "{name}: period {period}, lambda = {:.9} (error est. {:.1e}, plain mean {:.9}), ln|mu|/T = {floquet:.9}, diff {diff:.1e}, {:?}",
            l.exponent,
            l.error,
            l.mean_rate,
            t0.elapsed()
        );
        let adv = engine
            .advance(
                &mut end.state.clone(),
                period,
                Record {
                    segments: false,
                    monodromy: true,
                },
            )
            .unwrap();
        let mut mods: Vec<f64> = engine
            .physical_block(adv.monodromy.as_ref().unwrap())
            .complex_eigenvalues()
            .iter()
            .map(|m| m.norm().ln() / (period as f64 * sys_period(&sys)))
            .collect();
        mods.sort_by(|a, b| b.total_cmp(a));
        println!("  Floquet exponents {mods:?}");
        assert!(l.exponent < 0.0, "{name}");
        assert!(diff < 1e-6, "{name}: {diff:e}");
        // the convergence estimate is not smaller than the actual error by much
        assert!(
            diff <= 10.0 * l.error + 1e-9,
            "{name}: {diff:e} vs {:e}",
            l.error
        );
        let start = engine.state(&sys.static_state(), 0).unwrap();
        let c = classify(&mut engine, start, &sopts, &opts).unwrap();
        assert_eq!(c.classification, Classification::Periodic { period });
    }
}

#[test]
fn section_record_of_a_periodic_orbit_repeats() {
    let p = case_params("paper/fig11.json", &[("omega", 0.8), ("eps", 0.2)]);
    let (sys, sopts) = steady(&p);
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let st = engine.state(&sys.static_state(), 0).unwrap();
    let end = march_to_steady(&mut engine, st, &sopts).unwrap();
    let mut st = end.state;
    let rec = section_record(&mut engine, &mut st, 5).unwrap();
    assert_eq!(rec.samples.len(), 5);
    assert_eq!(rec.samples[0].len(), 6);
    let p_samples = rec.coordinate(2);
    for v in &p_samples {
        assert!((v - p_samples[0]).abs() < 1e-9 * (1.0 + v.abs()));
    }
}

#[test]
fn exponent_positive_on_fig11_chaos() {
    // Fig. 11 (3-DOF, backlash b = 1), eps = 0.4, W = 1.5: inside the window
    // 1.25 < W < 1.7 where the paper reports chaotic and/or quasi-periodic responses.
    // From the static state the response is the period-1 single-sided orbit; from a
    // large-amplitude start (p + 3, p' + 3) it settles on a non-periodic attractor with
    // double-sided impacts and a clearly positive exponent. Independent source of the
    // label: chaos_ref::fig11_chaos_label_against_brute_force (separation rate 0.033 of
    // two brute-force RK4 trajectories).
    let w = 1.5;
    let p = case_params("paper/fig11.json", &[("omega", w), ("eps", 0.4)]);
    let (sys, sopts) = steady(&p);
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut x0 = sys.static_state();
    x0[2] += 3.0;
    x0[5] += 3.0;
    let st = engine.state(&x0, 0).unwrap();
    let opts = LyapunovOptions::default();
    let t0 = std::time::Instant::now();
    let c = classify(&mut engine, st, &sopts, &opts).unwrap();
    let l = c.lyapunov.clone().expect("not periodic: exponent computed");
    let mut s = c.state.clone();
    let rec = section_record(&mut engine, &mut s, 300).unwrap();
    let ps = rec.coordinate(2);
    let (lo, hi) = ps
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    println!(
        "fig11 eps 0.4 W {w}: {:?}, lambda = {:.5} +- {:.1e} (plain mean {:.5}), section p in [{lo:.3}, {hi:.3}], {:?}",
        c.classification,
        l.exponent,
        l.error,
        l.mean_rate,
        t0.elapsed()
    );
    assert_eq!(c.classification, Classification::Chaotic);
    assert!(l.exponent > 0.01, "{}", l.exponent);
    assert!(l.exponent > 3.0 * l.error + opts.zero_tol);
    // the section samples fill an interval instead of repeating
    assert!(hi - lo > 0.2, "[{lo}, {hi}]");
    // and the same point from the static state is the periodic single-sided orbit
    let start = engine.state(&sys.static_state(), 0).unwrap();
    let c0 = classify(&mut engine, start, &sopts, &opts).unwrap();
    assert_eq!(c0.classification, Classification::Periodic { period: 1 });
}

#[test]
fn bifurcation_diagram_period_doubling_to_chaos() {
    // fig11, eps = 0.4, from the start (p + 2, p' + 2): period 3 at W = 1.40, period 6
    // at 1.45, chaos at 1.50 (docs/three-dof.md)
    let base = case_params("paper/fig11.json", &[("eps", 0.4)]);
    let sys0 = GearSystem::new(&base.clone().into()).unwrap();
    let mut x0 = sys0.static_state();
    x0[2] += 2.0;
    x0[5] += 2.0;
    let opts = DiagramOptions {
        coord: 2,
        samples: 120,
        carry: false,
        flow: FlowOptions::default(),
        steady: SteadyOptions {
            tol: 1e-12,
            max_periods: 4000,
            ..SteadyOptions::default()
        },
        lyapunov: LyapunovOptions::default(),
    };
    let make = |w: f64| {
        let mut p = base.clone();
        p.mesh.omega = w;
        GearSystem::new(&p.clone().into()).unwrap()
    };
    let diagram = bifurcation_diagram(&[1.40, 1.45, 1.50], make, &x0, &opts).unwrap();
    let distinct = |v: &[f64]| {
        let mut u: Vec<f64> = v.to_vec();
        u.sort_by(f64::total_cmp);
        u.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        u.len()
    };
    for pt in &diagram {
        println!(
            "W {}: {:?}, exponent {:?}, {} distinct section values of p",
            pt.parameter,
            pt.classification,
            pt.exponent,
            distinct(&pt.samples)
        );
    }
    assert_eq!(
        diagram[0].classification,
        Classification::Periodic { period: 3 }
    );
    assert_eq!(distinct(&diagram[0].samples), 3);
    assert_eq!(
        diagram[1].classification,
        Classification::Periodic { period: 6 }
    );
    assert_eq!(distinct(&diagram[1].samples), 6);
    assert_eq!(diagram[2].classification, Classification::Chaotic);
    assert!(diagram[2].exponent.unwrap()[0] > 0.01);
    assert!(distinct(&diagram[2].samples) > 100);
}
