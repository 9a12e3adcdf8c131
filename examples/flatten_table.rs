//! Reproduces the paper's Table 1: flattens every automatic patch of the given models (or of
//! the demo camera) shrink-free and with the LSCM baseline, and prints one Markdown row per
//! patch and method. Each argument is `FILE` or `FILE:UNIT` or `FILE:UNIT:UP`. Options:
//! `--min-ratio R` (default 0.94), `--vertices N` (default 1000), `--seed S` (the automatic
//! segmentation's, default 0), `--summary` (one row per
//! model and method instead of one per patch), `--generated` (also the generated box,
//! cylinder, sphere, cloud, cone and tetrahedron the tests flatten), `--pooled` (shrink-free only: one line with
//! the area of every pattern over the area of every patch, and the most stretched edge).

use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::flatten::{FlattenOptions, FlattenReport, Method, extract_patch, flatten};
use coverwright::segment::auto::{AutoOptions, auto_segment};

mod common;
#[path = "../tests/suite/shapes.rs"]
#[allow(dead_code)]
mod shapes;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let min_ratio = take_option(&mut args, "--min-ratio").map_or(0.94, |v| v.parse().unwrap());
    let vertices = take_option(&mut args, "--vertices").map_or(1000, |v| v.parse().unwrap());
    let seed = take_option(&mut args, "--seed").map_or(0, |v| v.parse().unwrap());
    let summary = take_flag(&mut args, "--summary");
    let generated = take_flag(&mut args, "--generated");
    let pooled = take_flag(&mut args, "--pooled");
    let mut models = common::models(&args);
    if generated {
        models.extend(generated_shapes());
    }
    if pooled {
        print_pooled(&models, vertices, seed, min_ratio);
        return;
    }
    println!(
        "| model | patch | method | vertices | ms | min ratio | p05 | mean | max | shortened | area 2D/3D | L2 | Linf | angle (rad) | flips | overlaps | iterations | final scale |"
    );
    println!(
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for (name, points) in models {
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            let (geometry, segmentation) = cut_cover(&points, kind, vertices, seed);
            for method in [Method::ShrinkFree, Method::Lscm] {
                let options = FlattenOptions {
                    method,
                    min_ratio,
                    ..Default::default()
                };
                let reports: Vec<FlattenReport> = segmentation
                    .patches(&geometry.target)
                    .iter()
                    .map(|patch| {
                        let (mesh, _) = extract_patch(&geometry.target, patch);
                        flatten(&mesh, &options).expect("flatten").report
                    })
                    .collect();
                let label = format!("{name} {kind:?}");
                if summary {
                    row(&label, "all", &combine(&reports));
                } else {
                    for (i, r) in reports.iter().enumerate() {
                        row(&label, &i.to_string(), r);
                    }
                }
            }
        }
    }
}

/// The cover of `points` with `vertices` vertices and its automatic patches (6 wrapping, 5
/// draping, seed 0).
fn cut_cover(
    points: &[glam::Vec3],
    kind: CoverKind,
    vertices: usize,
    seed: u64,
) -> (cover::CoverGeometry, coverwright::segment::Segmentation) {
    let params = CoverParams {
        kind,
        vertices,
        ..Default::default()
    };
    let geometry = cover::build(points, &params).expect("cover");
    let auto = AutoOptions {
        patches: if kind == CoverKind::Wrapping { 6 } else { 5 },
        seed,
        ..Default::default()
    };
    let segmentation = auto_segment(&geometry.target, &auto).expect("segmentation");
    (geometry, segmentation)
}

/// The shapes `tests/suite/flatten.rs` flattens.
fn generated_shapes() -> Vec<(String, Vec<glam::Vec3>)> {
    use glam::Vec3;
    vec![
        (
            "box".into(),
            shapes::box_points(Vec3::new(120.0, 60.0, 80.0), 1),
        ),
        ("cylinder".into(), shapes::cylinder_points(40.0, 100.0, 48)),
        ("sphere".into(), shapes::sphere_points(50.0, 1500, 2)),
        ("cloud".into(), shapes::random_cloud(3000, true, 4)),
        ("cone".into(), shapes::cone_points(40.0, 120.0, 48)),
        ("tetrahedron".into(), shapes::tetrahedron_points(120.0)),
    ]
}

/// Every automatic patch of every model's two covers flattened shrink-free to `min_ratio`:
/// one line per cover and one for them all, with pattern area over patch area (pooled), the
/// most stretched edge and the time, each recomputed from the patterns.
fn print_pooled(models: &[(String, Vec<glam::Vec3>)], vertices: usize, seed: u64, min_ratio: f64) {
    let options = FlattenOptions {
        min_ratio,
        ..Default::default()
    };
    let (mut area, mut worst, mut ms, mut count) = ([0.0f64; 2], 0.0f64, 0.0, 0);
    let mut patch_ratios = 0.0;
    for (name, points) in models {
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            let (geometry, segmentation) = cut_cover(points, kind, vertices, seed);
            let mesh = &geometry.target;
            let (mut cover_area, mut cover_worst) = ([0.0f64; 2], 0.0f64);
            for patch in segmentation.patches(mesh) {
                let (piece, _) = extract_patch(mesh, &patch);
                let flat = flatten(&piece, &options).expect("flatten");
                let [a2, a3, stretch] = measured(&piece, &flat.uv);
                cover_area[0] += a2;
                cover_area[1] += a3;
                cover_worst = cover_worst.max(stretch);
                patch_ratios += a2 / a3;
                ms += flat.report.ms;
                count += 1;
            }
            println!(
                "{name} {kind:?}: area {:.4}, worst edge {:.3}",
                cover_area[0] / cover_area[1],
                cover_worst
            );
            area[0] += cover_area[0];
            area[1] += cover_area[1];
            worst = worst.max(cover_worst);
        }
    }
    println!(
        "all {count} patches, floor {min_ratio}: area {:.4} (mean of the patches' {:.4}), worst edge {:.3}, {ms:.1} ms",
        area[0] / area[1],
        patch_ratios / count as f64,
        worst
    );
}

/// A pattern's area, its patch's area and its largest 2D/3D edge ratio, from the positions.
fn measured(piece: &coverwright::mesh::TriMesh, uv: &[glam::DVec2]) -> [f64; 3] {
    let (mut a2, mut a3, mut worst) = (0.0, 0.0, 0.0f64);
    for f in &piece.faces {
        let p = f.map(|v| piece.positions[v as usize].as_dvec3());
        let q = f.map(|v| uv[v as usize]);
        a3 += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        a2 += 0.5 * (q[1] - q[0]).perp_dot(q[2] - q[0]);
        for k in 0..3 {
            let (i, j) = (k, (k + 1) % 3);
            worst = worst.max(q[i].distance(q[j]) / p[i].distance(p[j]));
        }
    }
    [a2, a3, worst]
}

/// One table row.
fn row(model: &str, patch: &str, r: &FlattenReport) {
    println!(
        "| {model} | {patch} | {:?} | {} | {:.1} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} | {} | {:.4} |",
        r.method,
        r.vertices,
        r.ms,
        r.min_ratio,
        r.p05_ratio,
        r.mean_ratio,
        r.max_ratio,
        r.shortened_edges,
        r.area_ratio,
        r.l2_stretch,
        r.linf_stretch,
        r.angle_distortion,
        r.flipped,
        r.overlaps,
        r.iterations,
        r.final_scale
    );
}

/// The patches of one cover as one row: worst of the minima and maxima, means weighted by
/// vertices, sums of counts and times.
fn combine(reports: &[FlattenReport]) -> FlattenReport {
    let mut all = reports[0].clone();
    let total: f64 = reports.iter().map(|r| r.vertices as f64).sum();
    let mean = |f: fn(&FlattenReport) -> f64| {
        reports
            .iter()
            .map(|r| f(r) * r.vertices as f64)
            .sum::<f64>()
            / total
    };
    all.vertices = reports.iter().map(|r| r.vertices).sum();
    all.ms = reports.iter().map(|r| r.ms).sum();
    all.min_ratio = reports
        .iter()
        .map(|r| r.min_ratio)
        .fold(f64::INFINITY, f64::min);
    all.max_ratio = reports.iter().map(|r| r.max_ratio).fold(0.0, f64::max);
    all.p05_ratio = mean(|r| r.p05_ratio);
    all.mean_ratio = mean(|r| r.mean_ratio);
    all.area_ratio = mean(|r| r.area_ratio);
    all.l2_stretch = mean(|r| r.l2_stretch);
    all.linf_stretch = reports.iter().map(|r| r.linf_stretch).fold(0.0, f64::max);
    all.angle_distortion = mean(|r| r.angle_distortion);
    all.shortened_edges = reports.iter().map(|r| r.shortened_edges).sum();
    all.flipped = reports.iter().map(|r| r.flipped).sum();
    all.overlaps = reports.iter().map(|r| r.overlaps).sum();
    all.iterations = reports.iter().map(|r| r.iterations).max().unwrap_or(0);
    all.final_scale = reports.iter().map(|r| r.final_scale).fold(1.0, f64::max);
    all
}

fn take_option(args: &mut Vec<String>, name: &str) -> Option<String> {
    let i = args.iter().position(|a| a == name)?;
    args.remove(i);
    Some(args.remove(i))
}

fn take_flag(args: &mut Vec<String>, name: &str) -> bool {
    let found = args.iter().any(|a| a == name);
    args.retain(|a| a != name);
    found
}
