//! The opening advisor: the openings it offers keep to the wishes, and what it suggests the
//! uncovering test confirms.

use crate::openings::{Sewn, sewn};
use coverwright::cloth::advisor::{self, Kind, Wishes, zipper_to_buy_cm};
use coverwright::mesh::Aabb;
use coverwright::segment::Seam;
use glam::Vec3;
use std::collections::HashMap;

/// The seams of `ids` among `seams`.
fn chosen<'a>(seams: &'a [Seam], ids: &[coverwright::segment::SeamId]) -> Vec<&'a Seam> {
    ids.iter()
        .map(|id| {
            seams
                .iter()
                .find(|s| s.id == *id)
                .expect("a seam of the cover")
        })
        .collect()
}

/// A cover sewn as `design` sews it, with the advisor's bound and G's box.
struct Asked {
    s: Sewn,
    bound: advisor::LowerBound,
    centre: Vec3,
    size: f32,
}

impl Asked {
    fn new(points: &[Vec3]) -> Asked {
        let s = sewn(points);
        let guide = &s.geometry.guide.mesh.positions;
        let bound = advisor::lower_bound(guide, 0.05).unwrap();
        let g = Aabb::of(guide).unwrap();
        let (centre, size) = (0.5 * (g.min + g.max), g.diagonal());
        Asked {
            s,
            bound,
            centre,
            size,
        }
    }

    /// The openings `wishes` allow.
    fn offered(&self, wishes: &Wishes) -> Vec<advisor::Candidate> {
        let positions = &self.s.geometry.target.positions;
        advisor::candidates(
            &self.s.seams,
            positions,
            wishes,
            &self.bound,
            self.centre,
            self.size,
        )
    }
}

#[test]
fn the_advisor_offers_only_openings_the_wishes_allow() {
    let asked = Asked::new(&coverwright::mesh::demo::camera().positions);
    let (s, bound, centre) = (&asked.s, &asked.bound, asked.centre);
    let positions = &s.geometry.target.positions;
    let all = asked.offered(&Wishes::default());
    assert!(!all.is_empty());
    let avoided = all[0].seams[0];
    let wishes = Wishes {
        prefer: Some(Vec3::NEG_Y),
        avoid: vec![avoided],
        ..Wishes::default()
    };
    let bottom = asked.offered(&wishes);
    assert!(!bottom.is_empty(), "some zipper runs along the bottom");
    for w in all.windows(2).chain(bottom.windows(2)) {
        assert!(w[0].length_mm <= w[1].length_mm, "shortest first");
    }
    for c in &bottom {
        let seams = chosen(&s.seams, &c.seams);
        assert!(
            !c.seams.contains(&avoided),
            "{:?} uses the avoided seam",
            c.seams
        );
        // Recomputed from the seams' edges: long enough to pass the girth stretched, below
        // the middle of G, and one continuous path (two ends, every other joint shared).
        let (mut length, mut height, mut ends) = (0.0, 0.0, HashMap::<u32, usize>::new());
        for seam in &seams {
            for &[a, b] in &seam.edges {
                let (pa, pb) = (positions[a as usize], positions[b as usize]);
                length += pa.distance(pb);
                height += 0.5 * (pa.y + pb.y) * pa.distance(pb);
            }
            *ends.entry(seam.edges[0][0]).or_default() += 1;
            *ends.entry(seam.edges[seam.edges.len() - 1][1]).or_default() += 1;
        }
        assert!(
            2.0 * length * 1.05 >= bound.girth_mm * 0.999,
            "{:?} too short",
            c.seams
        );
        assert!(
            height / length < centre.y,
            "{:?} is not in the lower half",
            c.seams
        );
        let once = ends.values().filter(|&&n| n == 1).count();
        assert!(
            ends.values().all(|&n| n <= 2) && once == 2,
            "{:?} is no path",
            c.seams
        );
    }
    // Never along an avoided patch: none of its seams opens.
    let patch = s.seams[0].patches[0];
    let away = Wishes {
        avoid_patches: vec![patch],
        ..Wishes::default()
    };
    let away = asked.offered(&away);
    assert!(!away.is_empty() && away.len() < all.len());
    for c in &away {
        for seam in chosen(&s.seams, &c.seams) {
            assert!(
                !seam.patches.contains(&patch),
                "{:?} runs along {patch:?}",
                c.seams
            );
        }
    }
    // No longer, or no shorter, than asked, from the seams' own lengths.
    let length = |c: &advisor::Candidate| -> f32 {
        chosen(&s.seams, &c.seams).iter().map(|x| x.length_mm).sum()
    };
    let short = Wishes {
        max_length_mm: Some(250.0),
        ..Wishes::default()
    };
    let short = asked.offered(&short);
    assert!(!short.is_empty() && short.len() < all.len());
    for c in &short {
        assert!(length(c) <= 250.0, "{:?} is {:.0} mm", c.seams, length(c));
    }
    let long = Wishes {
        min_length_mm: Some(250.0),
        ..Wishes::default()
    };
    let long = asked.offered(&long);
    assert_eq!(
        long.len() + short.len(),
        all.len(),
        "each is one or the other"
    );
    for c in &long {
        assert!(length(c) > 250.0, "{:?} is {:.0} mm", c.seams, length(c));
    }
    // A flap opens every seam of one patch but one.
    let flaps = Wishes {
        kind: Kind::Flap,
        ..Wishes::default()
    };
    for c in asked.offered(&flaps) {
        let seams = chosen(&s.seams, &c.seams);
        let patch = seams[0].patches.iter().copied().find(|p| {
            let around = s.seams.iter().filter(|x| x.patches.contains(p)).count();
            seams.iter().all(|x| x.patches.contains(p)) && around == seams.len() + 1
        });
        assert!(patch.is_some(), "{:?} is not a flap", c.seams);
    }
}

#[test]
fn the_zipper_to_buy_is_the_next_length_shops_sell() {
    for (mm, cm) in [
        (95.0, 10),
        (101.0, 12),
        (221.0, 23),
        (1500.0, 150),
        (1501.0, 160),
        (2000.0, 200),
    ] {
        assert_eq!(zipper_to_buy_cm(mm), cm, "{mm} mm");
    }
}

#[test]
fn every_zipper_of_one_or_two_seams_is_offered() {
    // Recomputed from the seams alone: a seam with two ends, or two that meet at one end,
    // long enough for the bound, must be among the zippers, whichever way round each runs.
    let asked = Asked::new(&coverwright::mesh::demo::camera().positions);
    let (s, bound) = (&asked.s, &asked.bound);
    let positions = &s.geometry.target.positions;
    let offered = asked.offered(&Wishes::default());
    let ends = |x: &Seam| [x.edges[0][0], x.edges[x.edges.len() - 1][1]];
    let length = |x: &Seam| -> f32 {
        x.edges
            .iter()
            .map(|&[a, b]| positions[a as usize].distance(positions[b as usize]))
            .sum()
    };
    let mut expected = 0;
    for (i, a) in s.seams.iter().enumerate() {
        for b in &s.seams[i..] {
            let [a0, a1] = ends(a);
            let [b0, b1] = ends(b);
            let shared = [b0, b1].iter().filter(|v| [a0, a1].contains(v)).count();
            let (mut ids, total) = if a.id == b.id {
                (vec![a.id], length(a))
            } else {
                (vec![a.id, b.id], length(a) + length(b))
            };
            let path = a0 != a1 && b0 != b1 && (a.id == b.id || shared == 1);
            if !path || total < bound.least_mm * 1.001 {
                continue;
            }
            ids.sort_unstable();
            expected += 1;
            assert!(
                offered.iter().any(|c| c.seams == ids),
                "{ids:?} ({total:.0} mm) is not offered"
            );
        }
    }
    assert!(
        expected >= 4,
        "only {expected} zippers of one or two seams to look for"
    );
}

#[test]
fn a_search_told_to_stop_stops_and_its_advice_does_not_depend_on_the_threads() {
    use coverwright::cloth::relax::RelaxParams;
    use coverwright::cloth::uncover::{UncoverParams, test_cover};
    use coverwright::sim::uncover::PREVIEW_TICKS;
    use std::sync::atomic::{AtomicBool, Ordering};
    let asked = Asked::new(&crate::shapes::box_points(Vec3::new(120.0, 60.0, 80.0), 3));
    let (s, bound) = (&asked.s, asked.bound);
    let guide = &s.geometry.guide.mesh;
    let offered = asked.offered(&Wishes::default());
    let stop = AtomicBool::new(false);
    let test = |open: &[coverwright::cloth::opening::OpenSeam]| {
        let opening = s.opening(open);
        let params = (UncoverParams::default(), RelaxParams::default());
        let run = test_cover(
            s.cloth_for(&opening),
            guide,
            &opening,
            PREVIEW_TICKS,
            &params.0,
            &params.1,
            |_| !stop.load(Ordering::Relaxed),
        );
        run.map(|(test, _)| test)
    };
    // Told to stop while its first tests run: none finishes, nothing is suggested.
    let stopping = |open: &[coverwright::cloth::opening::OpenSeam]| {
        stop.store(true, Ordering::Relaxed);
        test(open)
    };
    let stopped = advisor::suggest(bound, &offered, 1, 4, 2, stopping, &stop, |_| {}).unwrap();
    assert!(stopped.cancelled && stopped.suggestions.is_empty() && stopped.tested == 0);
    // Told before it starts: it tests nothing.
    let never = |_: &[coverwright::cloth::opening::OpenSeam]| -> Result<_, ()> {
        panic!("a search told to stop ran a test")
    };
    let before = advisor::suggest(bound, &offered, 1, 4, 2, never, &stop, |_| {}).unwrap();
    assert!(before.cancelled && before.tested == 0);
    // One thread or three: the same first passing opening.
    stop.store(false, Ordering::Relaxed);
    // It shows its progress after each test (one thread: one test a round), ending on the
    // advice it returns.
    let mut shown: Vec<advisor::Advice> = Vec::new();
    let one = advisor::suggest(bound, &offered, 1, 3, 1, test, &stop, |a| {
        shown.push(a.clone())
    })
    .unwrap();
    let counts: Vec<usize> = shown.iter().map(|a| a.tested).collect();
    assert_eq!(counts, (1..=one.tested).collect::<Vec<_>>());
    assert_eq!(shown.last(), Some(&one));
    assert!(
        !one.suggestions.is_empty(),
        "nothing passed: nothing to compare"
    );
    let three = advisor::suggest(bound, &offered, 1, 3, 3, test, &stop, |_| {}).unwrap();
    assert_eq!(one.suggestions, three.suggestions);
    assert!(!one.cancelled && one.tested >= 1);
}

#[test]
fn refining_trims_a_passing_zipper_at_its_ends_and_it_still_passes() {
    use coverwright::cloth::opening::OpenSeam;
    use coverwright::cloth::uncover::Verdict;
    use coverwright::sim::uncover::PREVIEW_TICKS;
    use std::sync::atomic::AtomicBool;
    // A zipper of four seams of the tall cylinder, a loop of over two girths (one of
    // `uncover::zippers_of_whole_seams_well_past_the_girth_come_out`): room to trim.
    let asked = Asked::new(&crate::shapes::cylinder_points(40.0, 100.0, 48));
    let (s, bench) = (&asked.s, asked.s.bench());
    let offered = asked.offered(&Wishes::default());
    let zipper = offered
        .iter()
        .find(|c| c.seams.iter().map(|id| id.0).eq([5, 7, 8, 9]))
        .expect("the four-seam zipper is offered");
    let test = |open: &[OpenSeam]| bench.test(open, PREVIEW_TICKS, |_| true).map(|t| t.test);
    let best = advisor::Suggestion {
        candidate: zipper.clone(),
        open: zipper.open(),
        length_mm: zipper.length_mm,
        zipper_cm: zipper_to_buy_cm(zipper.length_mm),
        verdict: Verdict::Success,
        iterations: 0,
    };
    let positions = &s.geometry.target.positions;
    let stop = AtomicBool::new(false);
    let refined = advisor::refine(
        &best,
        &s.seams,
        positions,
        asked.bound.least_mm,
        2,
        test,
        &stop,
    )
    .unwrap();
    // Recomputed from the openings: shorter, within the zipper, only the zipper's own edges,
    // and still one path (two ends, no vertex on more than two of its edges).
    let (whole, trimmed) = (s.opening(&best.open), s.opening(&refined.open));
    assert!(
        trimmed.length_mm < whole.length_mm - 10.0,
        "{:.0} mm of {:.0}: {:?}",
        trimmed.length_mm,
        whole.length_mm,
        refined.open
    );
    assert!((trimmed.length_mm - refined.length_mm).abs() < 1e-3);
    assert!(trimmed.edges.is_subset(&whole.edges));
    assert!(refined.zipper_cm as f32 * 10.0 >= trimmed.length_mm);
    let mut degree: HashMap<u32, usize> = HashMap::new();
    for v in trimmed.edges.iter().flatten() {
        *degree.entry(*v).or_default() += 1;
    }
    assert_eq!(degree.values().filter(|&&d| d == 1).count(), 2, "one path");
    assert!(degree.values().all(|&d| d <= 2), "one path");
    // And the trimmed zipper lets the object out when tested again.
    let again = bench.test(&refined.open, PREVIEW_TICKS, |_| true).unwrap();
    assert_eq!(again.test.verdict, Some(Verdict::Success));
}

#[test]
fn every_row_of_the_readme_suggestion_table_holds() {
    // Rows under the header naming the best zipper: | model | open | length | least |
    // critical | ratio | tested | s |. Each suggestion, tested again as users get it, lets
    // the object out; its length and the bound, recomputed, are the README's.
    use coverwright::cloth::opening::OpenSeam;
    use coverwright::cloth::uncover::Verdict;
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let rows: Vec<Vec<&str>> = readme
        .lines()
        .skip_while(|l| !l.contains("| best zipper (`--open`) |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.split('|').map(str::trim).collect())
        .collect();
    let mut checked = 0;
    for cells in &rows {
        let model = cells[1];
        let Some(points) = crate::common::named_model(model) else {
            continue;
        };
        let asked = Asked::new(&points);
        let open: Vec<OpenSeam> = cells[2]
            .split_whitespace()
            .map(|t| t.parse().expect("an opening as --open takes it"))
            .collect();
        let opening = asked.s.opening(&open);
        let cell = |i: usize| cells[i].parse::<f32>().expect("a number");
        assert_eq!(
            format!("{:.0}", opening.length_mm),
            cells[3],
            "{model}: length"
        );
        assert_eq!(
            format!("{:.0}", asked.bound.least_mm),
            cells[4],
            "{model}: least"
        );
        assert_eq!(
            format!("{:.0}", asked.bound.critical_mm),
            cells[5],
            "{model}: critical"
        );
        let ratio = opening.length_mm / asked.bound.critical_mm;
        assert!(
            (ratio - cell(6)).abs() <= 0.005 + 1e-4,
            "{model}: ratio {ratio:.3}"
        );
        let test = asked.s.test_as_users_get_it(&opening);
        assert_eq!(
            test.verdict,
            Some(Verdict::Success),
            "{model}: {}",
            cells[2]
        );
        checked += 1;
    }
    assert!(
        checked >= 4,
        "only {checked} rows of the suggestion table were checked"
    );
}

#[test]
fn when_none_of_the_shortest_passes_longer_ones_are_probed() {
    use coverwright::cloth::opening::OpenSeam;
    use coverwright::cloth::uncover::Verdict;
    use coverwright::sim::uncover::PREVIEW_TICKS;
    use std::sync::atomic::AtomicBool;
    // The tall cylinder's shortest zippers (within the bound) are all stuck: with a budget
    // of two, the search would suggest nothing; it probes longer ones instead.
    let asked = Asked::new(&crate::shapes::cylinder_points(40.0, 100.0, 48));
    let bench = asked.s.bench();
    let offered = asked.offered(&Wishes::default());
    let test = |open: &[OpenSeam]| bench.test(open, PREVIEW_TICKS, |_| true).map(|t| t.test);
    let stop = AtomicBool::new(false);
    let advice = advisor::suggest(asked.bound, &offered, 1, 2, 2, test, &stop, |_| {}).unwrap();
    let found = advice.suggestions.first().expect("a probe passes");
    assert!(
        advice.tested > 2 && advice.tested <= 2 + advisor::PROBES,
        "{}",
        advice.tested
    );
    // Recomputed: longer than 1.25 critical lengths, none of the two shortest, and it lets
    // the object out when tested again.
    let opening = asked.s.opening(&found.open);
    assert!(opening.length_mm >= 1.25 * asked.bound.critical_mm);
    assert!(
        offered[..2]
            .iter()
            .all(|c| c.seams != found.candidate.seams)
    );
    let again = bench.test(&found.open, PREVIEW_TICKS, |_| true).unwrap();
    assert_eq!(again.test.verdict, Some(Verdict::Success));
}
