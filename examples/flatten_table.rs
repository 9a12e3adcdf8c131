//! Reproduces the paper's Table 1: flattens every automatic patch of the given models (or of
//! the demo camera) shrink-free and with the LSCM baseline, and prints one Markdown row per
//! patch and method. Each argument is `FILE` or `FILE:UNIT` or `FILE:UNIT:UP`. Options:
//! `--min-ratio R` (default 0.94), `--vertices N` (default 1000), `--summary` (one row per
//! model and method instead of one per patch).

use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::flatten::{FlattenOptions, FlattenReport, Method, extract_patch, flatten};
use coverwright::segment::auto::{AutoOptions, auto_segment};

mod common;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let min_ratio = take_option(&mut args, "--min-ratio").map_or(0.94, |v| v.parse().unwrap());
    let vertices = take_option(&mut args, "--vertices").map_or(1000, |v| v.parse().unwrap());
    let summary = take_flag(&mut args, "--summary");
    let models = common::models(&args);
    println!(
        "| model | patch | method | vertices | ms | min ratio | p05 | mean | max | shortened | area 2D/3D | L2 | Linf | angle (rad) | flips | overlaps | iterations | final scale |"
    );
    println!(
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for (name, points) in models {
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            let params = CoverParams {
                kind,
                vertices,
                ..Default::default()
            };
            let geometry = cover::build(&points, &params).expect("cover");
            let auto = AutoOptions {
                patches: if kind == CoverKind::Wrapping { 6 } else { 5 },
                ..Default::default()
            };
            let segmentation = auto_segment(&geometry.target, &auto).expect("segmentation");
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
