//! Benchmark of the opening advisor on the demo camera's cover sewn with the CLI's defaults:
//! the whole search for the best zipper (the candidates, the tests until one passes, and the
//! trimming of its ends), against the baseline of one uncovering test of the same cover (the
//! best zipper), measured in the same run. The issue asks the search to take under 2 s.

use coverwright::cloth::advisor::{DEFAULT_BUDGET, Wishes};
use coverwright::cloth::uncover::PREVIEW_TICKS;
use coverwright::pattern::tested::Search;
use criterion::{Criterion, criterion_group, criterion_main};
use std::sync::atomic::AtomicBool;

#[path = "../tests/suite/openings.rs"]
#[allow(dead_code)]
mod openings;

fn bench_advisor(c: &mut Criterion) {
    let s = openings::sewn(&coverwright::mesh::demo::camera().positions);
    let bench = s.bench();
    let search = Search {
        count: 1,
        budget: DEFAULT_BUDGET,
        workers: std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let stop = AtomicBool::new(false);
    let best = || {
        let advice = bench.advise(&Wishes::default(), search, &stop, |_| {});
        advice.expect("the tests run").suggestions.remove(0)
    };
    let found = best();
    eprintln!(
        "best zipper: {:?}, {:.0} mm",
        found.open.iter().map(|o| o.to_string()).collect::<Vec<_>>(),
        found.length_mm
    );
    let mut group = c.benchmark_group("advisor_demo");
    group.sample_size(10);
    group.bench_function("one_uncover_baseline", |b| {
        b.iter(|| {
            bench
                .test(&found.open, PREVIEW_TICKS, |_| true)
                .expect("the test runs")
        })
    });
    group.bench_function("best_zipper", |b| b.iter(best));
    group.finish();
}

criterion_group!(benches, bench_advisor);
criterion_main!(benches);
