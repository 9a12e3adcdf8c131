//! The opening advisor on the given models (or the demo camera; `sphere`, `box` and
//! `cylinder` name the generated shapes of the tests): for each model's wrapping cover sewn
//! with the CLI's defaults, the best zipper the advisor suggests (searched with its defaults,
//! then trimmed: `PrintedCover::advise`), one Markdown row with the opening as `--open` takes it, its length, the lower
//! bound's least and critical lengths, the ratio of the length to the critical one, how many
//! openings were tested, and the search's wall time. Each argument is `FILE`, `FILE:UNIT`,
//! `FILE:UNIT:UP` or a shape's name.

use coverwright::cloth::advisor::{DEFAULT_BUDGET, Wishes};
use coverwright::pattern::tested::Search;
use glam::Vec3;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

mod common;
#[path = "../tests/suite/openings.rs"]
#[allow(dead_code)]
mod openings;
#[path = "../tests/suite/shapes.rs"]
#[allow(dead_code)]
mod shapes;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (shapes, files): (Vec<String>, Vec<String>) =
        args.into_iter().partition(|a| shapes::named(a).is_some());
    let mut models: Vec<(String, Vec<Vec3>)> = shapes
        .iter()
        .filter_map(|name| Some((name.clone(), shapes::named(name)?)))
        .collect();
    if !files.is_empty() || models.is_empty() {
        models.extend(common::models(&files));
    }
    println!(
        "| model | best zipper (`--open`) | length (mm) | least (mm) | critical (mm) | ratio | tested | s |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    let search = Search {
        count: 1,
        budget: DEFAULT_BUDGET,
        workers: std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    for (name, points) in models {
        let s = openings::sewn(&points);
        let started = Instant::now();
        let stop = AtomicBool::new(false);
        let advice = s
            .bench()
            .advise(&Wishes::default(), search, &stop, |_| {})
            .expect("the tests run");
        let bound = advice.bound;
        let Some(best) = advice.suggestions.first() else {
            let s = started.elapsed().as_secs_f64();
            println!(
                "| {name} | none of {} passes | | {:.0} | {:.0} | | {} | {s:.0} |",
                advice.candidates, bound.least_mm, bound.critical_mm, advice.tested
            );
            continue;
        };
        let seconds = started.elapsed().as_secs_f64();
        let open: Vec<String> = best.open.iter().map(|o| o.to_string()).collect();
        println!(
            "| {name} | {} | {:.0} | {:.0} | {:.0} | {:.2} | {} | {seconds:.0} |",
            open.join(" "),
            best.length_mm,
            bound.least_mm,
            bound.critical_mm,
            best.length_mm / bound.critical_mm,
            advice.tested
        );
    }
}
