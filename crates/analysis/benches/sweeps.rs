//! The sweeps of the speed goals: `geardyn sweep` of Fig. 4 at eps = 0.2, W 0.2..2.0
//! step 0.01, up and down (each point marched, then finished by Newton), one after the
//! other and the two directions in parallel ([`sweeps`]); and the fixed-period protocol
//! of the peer comparison ([`fixed_periods`], the `fixed_sweep` example: 301 periods per
//! point, up then down, the same W grid).

use criterion::{criterion_group, criterion_main, Criterion};
use geardyn_analysis::sweep::{fixed_periods, grid, sweep, sweeps, SweepSpec};
use geardyn_flow::{FlowOptions, SteadyOptions};
use geardyn_model::Case;
use std::hint::black_box;

fn fig04_sweep(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json");
    let mut case = Case::load(path).expect("fig04 case");
    case.apply_sets(&[("eps".into(), 0.2)]).expect("eps");
    let (flow, steady) = (FlowOptions::default(), SteadyOptions::default());
    let spec = SweepSpec {
        params: &case.params,
        param: "omega",
        flow: &flow,
        steady: &steady,
    };
    let up = grid(0.2, 2.0, 0.01).expect("grid");
    let down: Vec<f64> = up.iter().rev().copied().collect();
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function("fig04_eps0.2_up_then_down", |b| {
        b.iter(|| {
            let u = sweep(&spec, black_box(&up), None, &mut || {}).expect("up");
            let d = sweep(&spec, black_box(&down), None, &mut || {}).expect("down");
            black_box((u.len(), d.len()))
        })
    });
    let runs = [up.clone(), down.clone()];
    group.bench_function("fig04_eps0.2_up_and_down_parallel", |b| {
        b.iter(|| {
            let out = sweeps(&spec, black_box(&runs), &|| {});
            black_box(out.iter().filter(|r| r.is_ok()).count())
        })
    });
    group.bench_function("fig04_eps0.2_fixed_301_periods_up_then_down", |b| {
        b.iter(|| {
            let u = fixed_periods(&case.params, black_box(&up), None, 301, &flow).expect("up");
            let x = u.points.last().map(|p| p.end.as_slice());
            let d = fixed_periods(&case.params, black_box(&down), x, 301, &flow).expect("down");
            black_box((u.points.len(), d.points.len()))
        })
    });
    group.finish();
}

criterion_group!(benches, fig04_sweep);
criterion_main!(benches);
