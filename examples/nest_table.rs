//! The fabric each model's pattern needs, packed as bounding rectangles (the skyline: with
//! the pieces turned freely, as before grain lines, and with the woven grain rule's half
//! turns) and nested as true shapes with either rule, at several fabric widths, the other
//! options the defaults: `cargo run --release --example nest_table --
//! [--widths 1400,500,300] [--patches N] [--seconds S] [--seed N] [--svg DIR] FILES...` (each `FILE[:UNIT[:UP]]`;
//! the demo camera without files). Prints a Markdown table.

#[path = "common/mod.rs"]
mod common;

use coverwright::cover::{self, CoverParams};
use coverwright::flatten::{FlattenOptions, flatten_patches};
use coverwright::pattern::grain::GrainRule;
use coverwright::pattern::{self, PatternOptions};
use coverwright::segment::auto::{AutoOptions, auto_segment};
use std::time::Instant;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut take = |flag: &str| {
        let at = args.iter().position(|a| a == flag)?;
        let value = args.get(at + 1).cloned();
        args.drain(at..(at + 2).min(args.len()));
        value
    };
    let widths: Vec<f64> = take("--widths")
        .unwrap_or_else(|| "1400,500,300".into())
        .split(',')
        .filter_map(|w| w.parse().ok())
        .collect();
    let svg_dir = take("--svg");
    let seed: u64 = take("--seed").and_then(|s| s.parse().ok()).unwrap_or(1);
    let patches: Option<usize> = take("--patches").and_then(|p| p.parse().ok());
    let seconds: f64 = take("--seconds")
        .and_then(|s| s.parse().ok())
        .unwrap_or(PatternOptions::default().nest_seconds);
    println!(
        "| model | patches | width (mm) | skyline, any turn (mm) | nested, any turn (mm) | skyline, woven (mm) | nested, woven (mm) | woven nested / any-turn skyline | nesting, woven (ms) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (name, points) in common::models(&args) {
        let geometry = match cover::build(&points, &CoverParams::default()) {
            Ok(g) => g,
            Err(e) => {
                eprintln!("{name}: {e}");
                continue;
            }
        };
        let auto = AutoOptions {
            patches: patches.unwrap_or(AutoOptions::default().patches),
            ..Default::default()
        };
        let cover = &geometry.target;
        let segmentation = auto_segment(cover, &auto).expect("segmentation");
        let seams = coverwright::segment::seams(cover, &segmentation);
        let patterns =
            flatten_patches(cover, &segmentation, &FlattenOptions::default()).expect("flatten");
        for &width in &widths {
            let mut options = PatternOptions {
                sheet_width_mm: width,
                nest_seconds: 0.0,
                ..PatternOptions::default()
            };
            let none = Default::default();
            let make = |o: &PatternOptions| pattern::build(cover, &patterns, &seams, &none, o);
            // The skyline as it was before grain lines: pieces turned freely.
            let mut free = PatternOptions {
                grain: GrainRule::Free,
                ..options.clone()
            };
            let any_turn = match pattern::on_a_wide_enough_sheet(&mut free, make) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("{name} at {width} mm: {e}");
                    continue;
                }
            };
            let skyline = match pattern::on_a_wide_enough_sheet(&mut options, make) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!("{name} at {width} mm: {e}");
                    continue;
                }
            };
            options.nest_seconds = seconds;
            options.nest_seed = seed;
            let started = Instant::now();
            let nested = make(&options).expect("nested");
            let ms = started.elapsed().as_secs_f64() * 1000.0;
            free.nest_seconds = seconds;
            free.nest_seed = seed;
            let nested_free = make(&free).expect("nested");
            if let Some(dir) = &svg_dir {
                let file = std::path::Path::new(dir).join(format!("{name}-{width:.0}.svg"));
                std::fs::write(&file, pattern::svg::to_svg(&nested)).expect("svg");
            }
            println!(
                "| {name} | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.2} | {ms:.0} |",
                patterns.patches.len(),
                options.sheet_width_mm,
                any_turn.sheet_mm.y,
                nested_free.sheet_mm.y,
                skyline.sheet_mm.y,
                nested.sheet_mm.y,
                nested.sheet_mm.y / any_turn.sheet_mm.y
            );
        }
    }
}
