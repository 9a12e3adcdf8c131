//! Benchmark of the opening advisor on the demo camera's cover sewn with the CLI's defaults:
//! the whole search for the best zipper (the candidates, the tests until one passes, and the
//! trimming of its ends), against the baseline of one uncovering test of the same cover (the
//! best zipper), measured in the same run. The issue asks the search to take under 2 s.

use coverwright::cloth::advisor::{self, DEFAULT_BUDGET, Wishes};
use coverwright::cloth::opening::OpenSeam;
use coverwright::mesh::Aabb;
use coverwright::sim::uncover::PREVIEW_TICKS;
use criterion::{Criterion, criterion_group, criterion_main};
use std::sync::atomic::AtomicBool;

#[path = "../tests/suite/openings.rs"]
#[allow(dead_code)]
mod openings;

fn bench_advisor(c: &mut Criterion) {
    let s = openings::sewn(&coverwright::mesh::demo::camera().positions);
    let bench = s.bench();
    let guide = &s.geometry.guide.mesh.positions;
    let positions = &s.geometry.target.positions;
    let bound = advisor::lower_bound(guide, bench.relax.max_stretch).expect("a bound");
    let g = Aabb::of(guide).expect("a hull");
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let stop = AtomicBool::new(false);
    let test = |open: &[OpenSeam]| bench.test(open, PREVIEW_TICKS, |_| true).map(|t| t.test);
    let best = || {
        let wishes = Wishes::default();
        let centre = 0.5 * (g.min + g.max);
        let candidates =
            advisor::candidates(&s.seams, positions, &wishes, &bound, centre, g.diagonal());
        let advice = advisor::suggest(
            bound,
            &candidates,
            1,
            DEFAULT_BUDGET,
            workers,
            test,
            &stop,
            |_| {},
        )
        .expect("the tests run");
        let first = advice.suggestions.first().expect("a zipper passes");
        advisor::refine(first, &s.seams, positions, &bound, workers, test, &stop)
            .expect("the tests run")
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
        b.iter(|| test(&found.open).expect("the test runs"))
    });
    group.bench_function("best_zipper", |b| b.iter(best));
    group.finish();
}

criterion_group!(benches, bench_advisor);
criterion_main!(benches);
