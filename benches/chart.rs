//! The complete (W, eps) chart of Fig. 4 (data/paper/fig04.json, W 0.2..2, eps 0..0.5):
//!
//! - `curves`: every fold, period-doubling, Neimark–Sacker and grazing curve and the
//!   codimension-two points, by two-parameter continuation
//!   (`geardyn_analysis::trace_curves`, default options) — the boundaries of the
//!   chart;
//! - `grid_46x26`: the default coarse regime grid (`geardyn chart`'s `--grid 46:26`), by
//!   sweeps up and down per row (rows in parallel).
//!
//! The brute-force map of the same plane at 0.01 resolution (181 x 51 cells, 102 up and
//! down sweeps) takes minutes; it is timed once with
//! `time geardyn chart data/paper/fig04.json --x omega:0.2:2 --y eps:0:0.5 --grid 181:51 --no-curves`.
//!
//! Run: `cargo bench --bench chart` (each iteration takes seconds to minutes; 10 samples).

use criterion::{criterion_group, criterion_main, Criterion};
use geardyn_analysis::regime::{regime_rows, GridAxis, RegimeOptions};
use geardyn_analysis::{trace_curves, CurveOptions};
use geardyn_model::{Case, Params};
use std::hint::black_box;
use std::time::Duration;

fn fig04() -> Params {
    let path = format!("{}/data/paper/fig04.json", env!("CARGO_MANIFEST_DIR"));
    Case::load(path)
        .expect("shipped case")
        .params
        .into_paper()
        .unwrap()
}

fn chart(c: &mut Criterion) {
    let p = fig04();
    let mut group = c.benchmark_group("fig04_chart");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(60));
    group.warm_up_time(Duration::from_millis(1));
    group.bench_function("curves", |b| {
        b.iter(|| {
            let set = trace_curves(
                black_box(&p.clone().into()),
                ("omega", 0.2, 2.0),
                ("eps", 0.0, 0.5),
                &CurveOptions::default(),
            )
            .expect("curves");
            black_box(set.curves.len())
        });
    });
    let x = GridAxis {
        name: "omega".into(),
        from: 0.2,
        to: 2.0,
        n: 46,
    };
    let y = GridAxis {
        name: "eps".into(),
        from: 0.0,
        to: 0.5,
        n: 26,
    };
    let rows: Vec<usize> = (0..y.n).collect();
    group.bench_function("grid_46x26", |b| {
        b.iter(|| {
            let r = regime_rows(
                black_box(&p.clone().into()),
                &x,
                &y,
                &rows,
                &RegimeOptions::default(),
                &|| {},
            );
            black_box(r.len())
        });
    });
    group.finish();
}

criterion_group!(benches, chart);
criterion_main!(benches);
