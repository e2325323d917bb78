//! A 400 x 400 Floquet map of the undamped Mathieu equation (the gear pair of fig03,
//! W 0.1..3, eps 0..1): the grid alone, and the grid with the traced, labelled tongue
//! boundaries.

use criterion::{criterion_group, criterion_main, Criterion};
use geardyn_stability::{floquet_map, Axis, MapOptions, Mathieu};
use std::hint::black_box;

fn gear_pair_map(c: &mut Criterion) {
    let pair = Mathieu { zeta: 0.0 };
    let x = Axis::new("omega", 0.1, 3.0, 400);
    let y = Axis::new("eps", 0.0, 1.0, 400);
    let mut g = c.benchmark_group("floquet_map_400x400");
    g.sample_size(10);
    let grid_only = MapOptions {
        boundaries: false,
        ..MapOptions::default()
    };
    g.bench_function("grid", |b| {
        b.iter(|| floquet_map(black_box(&pair), &x, &y, &grid_only).expect("map"))
    });
    g.bench_function("grid_and_boundaries", |b| {
        b.iter(|| floquet_map(black_box(&pair), &x, &y, &MapOptions::default()).expect("map"))
    });
    g.finish();
}

criterion_group!(benches, gear_pair_map);
criterion_main!(benches);
