//! Engine throughput on steady, impacting orbits, in mesh periods per second:
//!
//! - `fig04_1dof`: the gear pair of Fig. 4, eps = 0.2, W = 0.9 (double crossings every
//!   period: separation and re-contact);
//! - `fig11_3dof`: the rotor-bearing system of Fig. 11, eps = 0.2, W = 1.3 (impacting).
//!
//! Each iteration advances the steady state by `PERIODS` periods with the cell
//! propagators already cached (the cost every period of a sweep or a march pays); the
//! one-time engine setup is measured separately in `setup`, and the measures of one
//! recorded steady period (`measures`: extrema, means by Gauss quadrature and the dynamic
//! factor's 17 samples per segment, from each segment's Taylor series) in `measures`.
//!
//! Run: `cargo bench --bench engine -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use geardyn_flow::measures::coordinate_stats;
use geardyn_flow::{march_to_steady, Engine, FlowOptions, Record, SteadyOptions};
use geardyn_model::{Case, GearSystem, Params};
use std::hint::black_box;

const PERIODS: usize = 100;

fn params(case: &str, sets: &[(&str, f64)]) -> Params {
    let path = format!("{}/data/paper/{case}.json", env!("CARGO_MANIFEST_DIR"));
    let mut case = Case::load(path).expect("shipped case");
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    case.apply_sets(&sets).expect("valid overrides");
    case.params.into_paper().unwrap()
}

fn steady_periods(c: &mut Criterion) {
    let mut group = c.benchmark_group("steady_periods");
    group.throughput(Throughput::Elements(PERIODS as u64));
    for (name, case, w) in [("fig04_1dof", "fig04", 0.9), ("fig11_3dof", "fig11", 1.3)] {
        let p = params(case, &[("eps", 0.2), ("omega", w)]);
        let sys = GearSystem::new(&p.clone().into()).expect("valid system");
        let mut eng = Engine::new(&sys, FlowOptions::default()).expect("engine");
        let st = eng.state(&sys.static_state(), 0).expect("state");
        let steady = march_to_steady(&mut eng, st, &SteadyOptions::default()).expect("steady");
        let mut probe = steady.state.clone();
        let adv = eng
            .advance(&mut probe, 1, Record::default())
            .expect("advance");
        assert!(
            !adv.crossings.is_empty(),
            "{name}: the benchmark orbit must impact"
        );
        eprintln!(
            "{name}: W = {w}, {} cells/period, {} crossings/period, {:?}",
            eng.n_cells(),
            adv.crossings.len(),
            steady.periodicity
        );
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut st = black_box(steady.state.clone());
                let adv = eng
                    .advance(&mut st, black_box(PERIODS), Record::default())
                    .expect("advance");
                black_box((st, adv.crossings.len()))
            })
        });
    }
    group.finish();
}

fn setup(c: &mut Criterion) {
    let mut group = c.benchmark_group("setup");
    for (name, case, w) in [("fig04_1dof", "fig04", 0.9), ("fig11_3dof", "fig11", 1.3)] {
        let p = params(case, &[("eps", 0.2), ("omega", w)]);
        let sys = GearSystem::new(&p.clone().into()).expect("valid system");
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut eng = Engine::new(black_box(&sys), FlowOptions::default()).expect("engine");
                let mut st = eng.state(&sys.static_state(), 0).expect("state");
                // one period fills the propagators of the regions it visits
                eng.advance(&mut st, 1, Record::default()).expect("advance");
                black_box(st)
            })
        });
    }
    group.finish();
}

fn measures(c: &mut Criterion) {
    let mut group = c.benchmark_group("measures");
    for (name, case, w) in [("fig04_1dof", "fig04", 0.9), ("fig11_3dof", "fig11", 1.3)] {
        let p = params(case, &[("eps", 0.2), ("omega", w)]);
        let sys = GearSystem::new(&p.clone().into()).expect("valid system");
        let mut eng = Engine::new(&sys, FlowOptions::default()).expect("engine");
        let st = eng.state(&sys.static_state(), 0).expect("state");
        let steady = march_to_steady(&mut eng, st, &SteadyOptions::default()).expect("steady");
        let mut st = steady.state.clone();
        let rec = Record {
            segments: true,
            monodromy: false,
        };
        let adv = eng.advance(&mut st, 1, rec).expect("advance");
        let mesh = sys.mesh_coord();
        let force = |t: f64, q: &[f64]| sys.mesh_force(t, q);
        group.bench_function(name, |b| {
            b.iter(|| {
                let out =
                    coordinate_stats(&mut eng, black_box(&adv.segments), &[mesh], Some(&force))
                        .expect("measures");
                black_box(out)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, steady_periods, setup, measures);
criterion_main!(benches);
