//! The complete Fig. 4 (eps = 0.2) branch over W 0.2..2.0: shooting, continuation,
//! Floquet multipliers and stability at every point, every special point located, and
//! the jumps (each landing simulated).

use criterion::{criterion_group, criterion_main, Criterion};
use geardyn_analysis::{core_branch, jumps_of, BranchOptions};
use geardyn_model::Case;
use std::hint::black_box;

fn fig04_branch(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json");
    let mut case = Case::load(path).expect("fig04 case");
    case.apply_sets(&[("eps".into(), 0.2)]).expect("eps");
    let opts = BranchOptions::default();
    let mut group = c.benchmark_group("continuation");
    group.sample_size(10);
    group.bench_function("fig04_eps0.2_branch_and_jumps", |b| {
        b.iter(|| {
            let core =
                core_branch(black_box(&case.params), "omega", 0.2, 2.0, &opts).expect("branch");
            let jumps = jumps_of(&case.params, &core, &opts).expect("jumps");
            assert_eq!(jumps.len(), 2);
            black_box((core.points.len(), jumps))
        })
    });
    group.finish();
}

criterion_group!(benches, fig04_branch);
criterion_main!(benches);
