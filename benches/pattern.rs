//! Benchmarks of the printable pattern of the demo camera's six patches (1000-vertex cover):
//! making it (boundaries, smoothing, seam allowance, notches, layout, numbers), and writing
//! it as SVG, as tiled A4 PDF and as DXF; and remaking it in place with an outline point of
//! every piece moved by hand (what the window does every frame while a point is dragged).
//! The baseline is flattening the same six patches, the step
//! before it, so the figures read as its share of a design's time. The nesting's group
//! measures true-shape nesting against the rectangles' skyline of the same pieces.

use coverwright::cover::{self, CoverParams};
use coverwright::flatten::{FlattenOptions, flatten_patches};
use coverwright::pattern::dxf::to_dxf;
use coverwright::pattern::edit::{OutlineChange, OutlineEdit};
use coverwright::pattern::pdf::{Paper, to_pdf};
use coverwright::pattern::svg::to_svg;
use coverwright::pattern::{EdgeKind, PatternOptions, build, build_in_place};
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
    // The rectangles' skyline: the nesting has a group of its own below.
    let options = PatternOptions {
        sheet_width_mm: 400.0,
        nest_seconds: 0.0,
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
    // The middle point of every piece's first seam run, pulled 10 mm.
    let edits = pattern
        .pieces
        .iter()
        .filter_map(|piece| {
            let run = piece
                .runs
                .iter()
                .find(|r| matches!(r.kind, EdgeKind::Seam(_)) && r.to - r.from > 2)?;
            let at = (run.from + (run.to - run.from) / 2) % piece.stitch.len();
            Some(OutlineEdit {
                patch: piece.patch,
                vertex: piece.vertices[at],
                change: OutlineChange::Move(glam::DVec2::new(0.0, 10.0)),
            })
        })
        .collect();
    let edited = PatternOptions {
        outline_edits: edits,
        ..options.clone()
    };
    group.bench_function("build_in_place_with_edits", |b| {
        b.iter(|| {
            build_in_place(cover, &patterns, &seams, &none, &edited, &pattern).expect("pattern")
        })
    });
    group.bench_function("svg", |b| b.iter(|| to_svg(&pattern)));
    group.bench_function("pdf_a4", |b| b.iter(|| to_pdf(&pattern, Paper::A4)));
    group.bench_function("dxf", |b| b.iter(|| to_dxf(&pattern).expect("dxf")));
    group.finish();
}

/// True-shape nesting at the defaults (2 s time limit) on a 350 mm fabric: the demo's six
/// pieces, and twenty pieces of the demo cut into twenty patches, against the rectangles'
/// skyline of the same pieces (the baseline).
fn bench_nesting(c: &mut Criterion) {
    let camera = coverwright::mesh::demo::camera();
    let geometry = cover::build(&camera.positions, &CoverParams::default()).expect("cover");
    let cover = &geometry.target;
    let none = BTreeSet::new();
    let mut group = c.benchmark_group("pattern_nest");
    group.sample_size(10);
    for (name, patches) in [("demo_six_pieces", 6), ("twenty_pieces", 20)] {
        let auto = AutoOptions {
            patches,
            ..AutoOptions::default()
        };
        let segmentation = auto_segment(cover, &auto).expect("segmentation");
        let seams = coverwright::segment::seams(cover, &segmentation);
        let patterns =
            flatten_patches(cover, &segmentation, &FlattenOptions::default()).expect("flatten");
        let nested = PatternOptions {
            sheet_width_mm: 350.0,
            ..PatternOptions::default()
        };
        let skyline = PatternOptions {
            nest_seconds: 0.0,
            ..nested.clone()
        };
        group.bench_function(format!("{name}_skyline_baseline"), |b| {
            b.iter(|| build(cover, &patterns, &seams, &none, &skyline).expect("pattern"))
        });
        group.bench_function(format!("{name}_nested"), |b| {
            b.iter(|| build(cover, &patterns, &seams, &none, &nested).expect("pattern"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_pattern, bench_nesting);
criterion_main!(benches);
