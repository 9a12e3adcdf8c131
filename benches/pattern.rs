//! Benchmarks of the printable pattern of the demo camera's six patches (1000-vertex cover):
//! making it (boundaries, smoothing, seam allowance, notches, layout, numbers), and writing
//! it as SVG and as tiled A4 PDF. The baseline is flattening the same six patches, the step
//! before it, so the figures read as its share of a design's time.

use coverwright::cover::{self, CoverParams};
use coverwright::flatten::{FlattenOptions, flatten_patches};
use coverwright::pattern::pdf::{Paper, to_pdf};
use coverwright::pattern::svg::to_svg;
use coverwright::pattern::{PatternOptions, build};
use coverwright::segment::auto::{AutoOptions, auto_segment};
use criterion::{Criterion, criterion_group, criterion_main};
use std::collections::BTreeSet;

fn bench_pattern(c: &mut Criterion) {
    let camera = coverwright::mesh::demo::camera();
    let geometry = cover::build(&camera.positions, &CoverParams::default()).expect("cover");
    let cover = &geometry.target;
    let segmentation = auto_segment(cover, &AutoOptions::default()).expect("segmentation");
    let seams = coverwright::segment::seams(cover, &segmentation);
    let flatten = FlattenOptions::default();
    let patterns = flatten_patches(cover, &segmentation, &flatten).expect("flatten");
    let options = PatternOptions {
        sheet_width_mm: 400.0,
        ..PatternOptions::default()
    };
    let none = BTreeSet::new();
    let pattern = build(cover, &patterns, &seams, &none, &options).expect("pattern");
    let mut group = c.benchmark_group("pattern_demo");
    group.sample_size(20);
    group.bench_function("flatten_six_patches_baseline", |b| {
        b.iter(|| flatten_patches(cover, &segmentation, &flatten).expect("flatten"))
    });
    group.bench_function("build", |b| {
        b.iter(|| build(cover, &patterns, &seams, &none, &options).expect("pattern"))
    });
    group.bench_function("svg", |b| b.iter(|| to_svg(&pattern)));
    group.bench_function("pdf_a4", |b| b.iter(|| to_pdf(&pattern, Paper::A4)));
    group.finish();
}

criterion_group!(benches, bench_pattern);
criterion_main!(benches);
