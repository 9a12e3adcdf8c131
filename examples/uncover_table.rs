//! The uncovering test on the given models (or the demo camera): for each model's wrapping
//! cover, four openings (every seam around the top patch, around the two highest patches, the
//! first half of the seams, and the middle tenth of one seam of the top patch), one Markdown
//! row each with the opening's length, the verdict, iterations, ticks, covered hull vertices
//! before and after, the largest judged strain and the time. Each argument is `FILE`,
//! `FILE:UNIT` or `FILE:UNIT:UP`.

use std::time::Instant;

mod common;
#[path = "../tests/suite/openings.rs"]
#[allow(dead_code)]
mod openings;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    println!(
        "| model | opening | length (mm) | verdict | iterations | ticks | covered before → after | judged strain | ms |"
    );
    println!("|---|---|---:|---|---:|---:|---|---:|---:|");
    for (name, points) in common::models(&args) {
        let s = openings::sewn(&points);
        for (what, open) in openings::TABLE_OPENINGS {
            let opening = s.opening(&open(&s));
            let started = Instant::now();
            // As users get it: the CLI's defaults and 60 ticks of relaxation, then the cut.
            let test = s.test_as_users_get_it(&opening);
            let ms = started.elapsed().as_secs_f64() * 1000.0;
            let cells = openings::table_cells(&opening, &test).join(" | ");
            println!("| {name} | {what} | {cells} | {ms:.0} |");
        }
    }
}
