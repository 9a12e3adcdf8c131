//! The uncovering test on the given models (or the demo camera): for each model's wrapping
//! cover, four openings (every seam around the top patch, around the two highest patches, the
//! first half of the seams, and the middle tenth of one seam of the top patch), one Markdown
//! row each with the opening's length, the verdict, iterations, ticks, covered hull vertices
//! before and after, the largest judged strain and the time. Each argument is `FILE`,
//! `FILE:UNIT` or `FILE:UNIT:UP`.

use coverwright::cloth::Cloth;
use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::cloth::relax::RelaxParams;
use coverwright::cloth::uncover::{UncoverParams, test_cover};
use coverwright::cover::{self, CoverParams};
use coverwright::flatten::{FlattenOptions, flatten_patches};
use coverwright::segment::auto::{AutoOptions, auto_segment};
use coverwright::segment::{self, Seam};
use coverwright::sim::uncover::PREVIEW_TICKS;
use std::time::Instant;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    println!(
        "| model | opening | length (mm) | verdict | iterations | ticks | covered before → after | largest strain | ms |"
    );
    println!("|---|---|---:|---|---:|---:|---|---:|---:|");
    for (name, points) in common::models(&args) {
        let geometry = cover::build(&points, &CoverParams::default()).expect("cover");
        let segmentation =
            auto_segment(&geometry.target, &AutoOptions::default()).expect("segmentation");
        let patterns = flatten_patches(&geometry.target, &segmentation, &FlattenOptions::default())
            .expect("flatten");
        let cloth = Cloth::from_patterns(&geometry.target, &patterns).expect("sewn");
        let seams = segment::seams(&geometry.target, &segmentation);
        let height = |faces: &[u32]| {
            let sum: f32 = faces
                .iter()
                .map(|&f| geometry.target.triangle(f as usize)[0].y)
                .sum();
            sum / faces.len() as f32
        };
        let mut by_height: Vec<_> = patterns.patches.iter().collect();
        by_height.sort_by(|a, b| height(&b.faces).total_cmp(&height(&a.faces)));
        let whole = |s: &Seam| OpenSeam {
            seam: s.id,
            fraction: 1.0,
        };
        // Every seam around the `n` highest patches.
        let around_highest = |n: usize| -> Vec<OpenSeam> {
            let highest: Vec<_> = by_height[..n].iter().map(|p| p.id).collect();
            seams
                .iter()
                .filter(|s| s.patches.iter().any(|p| highest.contains(p)))
                .map(whole)
                .collect()
        };
        let (around_top, around_two) = (around_highest(1), around_highest(2));
        let half: Vec<OpenSeam> = seams[..seams.len() / 2].iter().map(whole).collect();
        let slit = vec![OpenSeam {
            fraction: 0.1,
            ..around_top[0]
        }];
        for (what, open) in [
            ("around the top patch", around_top),
            ("around the two highest patches", around_two),
            ("half the seams", half),
            ("a tenth of one seam", slit),
        ] {
            let opening =
                Opening::from_seams(&geometry.target.positions, &seams, &open).expect("opening");
            let started = Instant::now();
            // As users get it: the CLI's 60 ticks of relaxation, then the cut.
            let (test, _) = test_cover(
                cloth.clone(),
                &geometry.guide.mesh,
                &opening,
                PREVIEW_TICKS,
                &UncoverParams::default(),
                &RelaxParams::default(),
                |_| true,
            )
            .expect("test");
            let verdict = test.verdict.expect("verdict");
            let ms = started.elapsed().as_secs_f64() * 1000.0;
            let covered = &test.covered_history;
            let strain = test.strain_history.iter().fold(0.0f32, |a, &b| a.max(b));
            println!(
                "| {name} | {what} | {:.0} | {} | {} | {} | {} → {} of {} | {:+.1}% | {ms:.0} |",
                opening.length_mm,
                match verdict {
                    coverwright::cloth::uncover::Verdict::Success => "success".to_string(),
                    coverwright::cloth::uncover::Verdict::Stuck(reason) =>
                        format!("stuck: {reason}"),
                },
                test.iterations(),
                test.ticks,
                covered[0],
                covered[covered.len() - 1],
                test.ray_count(),
                100.0 * strain
            );
        }
    }
}
