//! Benchmarks of flattening one patch: a ~300-vertex patch (the paper's sizes) and a
//! ~5000-vertex patch, shrink-free at the paper's floor and at 1.0; the LSCM baseline, one
//! sparse solve on the same patch, is measured alongside so the figures read as ratios.

use coverwright::cover::{self, CoverParams};
use coverwright::flatten::{FlattenOptions, Method, extract_patch, flatten};
use coverwright::mesh::TriMesh;
use coverwright::segment::auto::{AutoOptions, auto_segment};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// The automatic patch of the demo camera's cover whose vertex count is nearest `size`.
fn patch_near(size: usize, cover_vertices: usize, patches: usize) -> TriMesh {
    let camera = coverwright::mesh::demo::camera();
    let params = CoverParams {
        vertices: cover_vertices,
        ..Default::default()
    };
    let cover = cover::build(&camera.positions, &params)
        .expect("cover")
        .target;
    let auto = AutoOptions {
        patches,
        ..Default::default()
    };
    let segmentation = auto_segment(&cover, &auto).expect("segmentation");
    segmentation
        .patches(&cover)
        .iter()
        .map(|p| extract_patch(&cover, p).0)
        .min_by_key(|m| m.positions.len().abs_diff(size))
        .expect("a patch")
}

fn bench_flatten(c: &mut Criterion) {
    for (name, patch) in [
        ("300", patch_near(300, 1800, 6)),
        ("5000", patch_near(5000, 20000, 4)),
    ] {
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
