//! A paper figure as `geardyn paper 4` computes it (numbers only, no drawing): Fig. 4's
//! sweeps up and down for every eps (0, 0.1, 0.2, 0.4; W 0.2..2.0 step 0.01) and the
//! four continuation branches with their jumps, jobs in parallel (rayon), default solver
//! settings and the CLI's defaults (`--step 0.01`, `--max-steps 1000`).
//!
//! Run: `cargo bench -p geardyn-analysis --bench paper -- --sample-size 10`.

use criterion::{criterion_group, criterion_main, Criterion};
use geardyn_analysis::paper::FigureJob;
use geardyn_analysis::Solver;
use geardyn_flow::{FlowOptions, SteadyOptions};
use geardyn_model::Case;
use std::hint::black_box;

fn fig04(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json");
    let case = Case::load(path).expect("fig04 case");
    let figure = case.figure.clone().expect("fig04 has a figure block");
    let solver = Solver {
        flow: FlowOptions::default(),
        steady: SteadyOptions::default(),
    };
    let job = FigureJob::new(&case, &figure, &solver, 0.01, 1000).expect("job");
    let mut group = c.benchmark_group("paper");
    group.sample_size(10);
    group.bench_function("fig04", |b| {
        b.iter(|| {
            let data = black_box(&job).run();
            assert_eq!(data.failures(), 0);
            black_box(data.curves.len())
        })
    });
    group.finish();
}

criterion_group!(benches, fig04);
criterion_main!(benches);
