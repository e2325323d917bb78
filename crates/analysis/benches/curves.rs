//! The complete (W, eps) chart of Fig. 4's case: W 0.2..2, eps 0..0.5, every curve kind
//! with its codimension-two points and the regimes on both sides of every curve.

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use geardyn_analysis::{trace_curves, CurveOptions};
use geardyn_model::Case;
use std::hint::black_box;

fn fig04_curves(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json");
    let case = Case::load(path).expect("fig04 case");
    let opts = CurveOptions::default();
    let mut group = c.benchmark_group("curves");
    // one run per sample: a run takes seconds
    group.sample_size(10);
    group.sampling_mode(SamplingMode::Flat);
    group.warm_up_time(std::time::Duration::from_millis(1));
    group.bench_function("fig04_w0.2-2_eps0-0.5", |b| {
        b.iter(|| {
            let set = trace_curves(
                black_box(&case.params),
                ("omega", 0.2, 2.0),
                ("eps", 0.0, 0.5),
                &opts,
            )
            .expect("curves");
            assert!(!set.curves.is_empty());
            black_box(set.curves.len())
        })
    });
    group.finish();
}

criterion_group!(benches, fig04_curves);
criterion_main!(benches);
