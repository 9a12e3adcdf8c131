//! Benchmarks of flattening one patch: a ~300-vertex patch (the paper's sizes) and a
//! ~5000-vertex patch, shrink-free at the paper's floor and at 1.0; the LSCM baseline, one
//! sparse solve on the same patch, is measured alongside so the figures read as ratios.

use coverwright::flatten::{FlattenOptions, Method, flatten};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "../examples/common/bench_patches.rs"]
mod bench_patches;

fn bench_flatten(c: &mut Criterion) {
    for (name, patch) in bench_patches::bench_patches() {
        eprintln!("patch {name}: {} vertices", patch.positions.len());
        let mut group = c.benchmark_group(format!("flatten_{name}"));
        group.sample_size(if name == "300" { 50 } else { 10 });
        for (label, method, min_ratio) in [
            ("lscm_baseline", Method::Lscm, 0.94),
            ("shrink_free_0.94", Method::ShrinkFree, 0.94),
            ("shrink_free_1.0", Method::ShrinkFree, 1.0),
        ] {
            let options = FlattenOptions {
                method,
                min_ratio,
                ..Default::default()
            };
            group.bench_function(label, |b| {
                b.iter(|| flatten(black_box(&patch), &options).expect("flatten"))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench_flatten);
criterion_main!(benches);
