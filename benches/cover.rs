//! Benchmarks of the cover stages: a million-point cloud from file to a 2000-vertex C0, the
//! convex hull with and without the extreme-point filter (parry alone is the baseline),
//! load + hull + remesh + offset for each shared mesh when `../shared/meshes` is present (in
//! the units the tests read them in), and
//! the automatic segmentation of a 2000-vertex cover (one region-growing pass is the baseline),
//! the check that C0 does not pass through itself (building the cover is the baseline), and
//! C0 itself on the demo camera at its size and shrunk to 25 mm across, where the play is
//! large against G's edges (the paper's offset along the normals is the baseline).

use coverwright::cover::{self, CoverParams};
use coverwright::mesh::io::{self, LoadOptions};
use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use std::hint::black_box;
use std::path::Path;

/// The shared meshes, each read in its own unit as the tests read it.
#[path = "../tests/suite/shared_meshes.rs"]
mod shared;

/// A scan-like cloud: points on and just under the surface of a rounded box, with noise.
fn scan_cloud(count: usize) -> Vec<Vec3> {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f32 / (1u64 << 53) as f32
    };
    (0..count)
        .map(|_| {
            let d = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or(Vec3::X);
            // A superellipsoid-like squircle: boxy with rounded edges.
            let s = (d.x.abs().powi(4) + d.y.abs().powi(4) + d.z.abs().powi(4)).powf(-0.25);
            let depth = 1.0 - 0.02 * next();
            d * s * depth * Vec3::new(120.0, 80.0, 60.0)
        })
        .collect()
}

/// Writes points as a binary little-endian PLY, the way a scanner would hand them over.
fn write_ply(path: &Path, points: &[Vec3]) {
    let mut bytes = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        points.len()
    )
    .into_bytes();
    for p in points {
        for c in p.to_array() {
            bytes.extend(c.to_le_bytes());
        }
    }
    std::fs::write(path, bytes).expect("write the benchmark cloud");
}

fn million_points(c: &mut Criterion) {
    let points = scan_cloud(1_000_000);
    let path = std::env::temp_dir().join("coverwright-bench-1m.ply");
    write_ply(&path, &points);
    let mut group = c.benchmark_group("cloud_1m");
    group.sample_size(10);
    group.bench_function("hull_parry_alone", |b| {
        let converted: Vec<parry3d::math::Vector> = points
            .iter()
            .map(|p| parry3d::math::Vector::new(p.x, p.y, p.z))
            .collect();
        b.iter(|| black_box(parry3d::transformation::try_convex_hull(&converted).expect("hull")))
    });
    group.bench_function("hull_filtered", |b| {
        b.iter(|| black_box(cover::hull(&points, cover::CoverKind::Wrapping).expect("hull")))
    });
    group.bench_function("load_hull_remesh_offset_2000", |b| {
        b.iter(|| {
            let model = io::load(&path, &LoadOptions::default()).expect("load");
            black_box(
                cover::build(
                    &model.points,
                    &CoverParams {
                        vertices: 2000,
                        ..Default::default()
                    },
                )
                .expect("cover"),
            )
        })
    });
    group.finish();
    let _ = std::fs::remove_file(path);
}

fn shared_meshes(c: &mut Criterion) {
    let Some(dir) = shared::shared_meshes() else {
        return;
    };
    let mut group = c.benchmark_group("shared_mesh_cover_1000");
    group.sample_size(10);
    for (name, options) in shared::shared_mesh_list() {
        let file = dir.join(name);
        group.bench_function(name, |b| {
            b.iter(|| {
                let model = io::load(&file, &options).expect("load");
                black_box(cover::build(&model.points, &CoverParams::default()).expect("cover"))
            })
        });
    }
    group.finish();
}

fn segmentation(c: &mut Criterion) {
    use coverwright::segment::auto::{AutoOptions, auto_segment};
    let camera = coverwright::mesh::demo::camera();
    let cover = cover::build(
        &camera.positions,
        &CoverParams {
            vertices: 2000,
            ..Default::default()
        },
    )
    .expect("cover");
    let mut group = c.benchmark_group("segment_2000");
    group.bench_function("one_pass", |b| {
        b.iter(|| {
            black_box(auto_segment(
                &cover.target,
                &AutoOptions {
                    iterations: 0,
                    ..Default::default()
                },
            ))
        })
    });
    group.bench_function("auto_6_patches", |b| {
        b.iter(|| black_box(auto_segment(&cover.target, &AutoOptions::default())))
    });
    group.finish();
}

/// What refusing a cover that passes through itself costs: the crossing check on the demo's
/// C0, against building that cover (hull, remesh and offset) as the baseline.
fn crossing_check(c: &mut Criterion) {
    let camera = coverwright::mesh::demo::camera();
    let params = CoverParams::default();
    let built = cover::build(&camera.positions, &params).expect("cover");
    let mut group = c.benchmark_group("crossing_check_1000");
    group.bench_function("build_cover", |b| {
        b.iter(|| black_box(cover::build(&camera.positions, &params).expect("cover")))
    });
    group.bench_function("crossing_faces", |b| {
        b.iter(|| black_box(cover::metrics::crossing_faces(&built.target)))
    });
    group.finish();
}

/// C0 from G: the offset against the paper's offset along the normals (the baseline), on the
/// demo camera at its size (the offset keeps the paper's C0 there, after checking it) and
/// shrunk to 25 mm across (a 2 mm play is then about two of G's edges: the offset rounds the
/// hull and remeshes it).
fn offset(c: &mut Criterion) {
    let camera = coverwright::mesh::demo::camera().positions;
    let diagonal = coverwright::mesh::Aabb::of(&camera)
        .expect("points")
        .diagonal();
    let small: Vec<Vec3> = camera.iter().map(|p| *p * 25.0 / diagonal).collect();
    for (name, points) in [("offset_demo_1000", camera), ("offset_25mm_1000", small)] {
        let kind = cover::CoverKind::Wrapping;
        let hull = cover::hull(&points, kind).expect("hull");
        let guide = cover::remesh(&hull.mesh, &cover::RemeshOptions::default()).expect("G");
        let mut group = c.benchmark_group(name);
        group.sample_size(10);
        group.bench_function("along_normals", |b| {
            b.iter(|| {
                black_box(cover::along_normals::along_normals(
                    &guide.mesh,
                    &hull.mesh,
                    2.0,
                ))
            })
        });
        group.bench_function("offset", |b| {
            b.iter(|| black_box(cover::offset(&guide.mesh, &hull.mesh, kind, 2.0, 1000)))
        });
        group.finish();
    }
}

criterion_group!(
    benches,
    million_points,
    shared_meshes,
    segmentation,
    crossing_check,
    offset
);
criterion_main!(benches);
