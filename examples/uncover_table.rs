//! The uncovering test on the given models (or the demo camera): for each model's wrapping
//! cover, four openings (every seam around the top patch, around the two highest patches, the
//! first half of the seams, and the middle tenth of one seam of the top patch), one Markdown
//! row each with the opening's length, the verdict, iterations, ticks, covered hull vertices
//! before and after, the largest judged strain and the time. Each argument is `FILE`,
//! `FILE:UNIT` or `FILE:UNIT:UP`.

use coverwright::cloth::uncover::Verdict;
use std::time::Instant;

mod common;
#[path = "../tests/suite/openings.rs"]
#[allow(dead_code)]
mod openings;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    println!(
        "| model | opening | length (mm) | verdict | iterations | ticks | covered before → after | largest strain | ms |"
    );
    println!("|---|---|---:|---|---:|---:|---|---:|---:|");
    for (name, points) in common::models(&args) {
        let s = openings::sewn(&points);
        for (what, open) in openings::TABLE_OPENINGS {
            let opening = s.opening(&open(&s));
            let started = Instant::now();
            // As users get it: the CLI's defaults and 60 ticks of relaxation, then the cut.
            let test = s.test_as_users_get_it(&opening);
            let verdict = test.verdict.expect("verdict");
            let ms = started.elapsed().as_secs_f64() * 1000.0;
            let covered = &test.covered_history;
            let strain = test.strain_history.iter().fold(0.0f32, |a, &b| a.max(b));
            println!(
                "| {name} | {what} | {:.0} | {} | {} | {} | {} → {} of {} | {:+.1}% | {ms:.0} |",
                opening.length_mm,
                match verdict {
                    Verdict::Success => "success".to_string(),
                    Verdict::Stuck(reason) => format!("stuck: {reason}"),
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
