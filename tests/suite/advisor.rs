//! The opening advisor: the openings it offers keep to the wishes, and what it suggests the
//! uncovering test confirms.

use crate::openings::sewn;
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

#[test]
fn the_advisor_offers_only_openings_the_wishes_allow() {
    let s = sewn(&coverwright::mesh::demo::camera().positions);
    let (guide, positions) = (
        &s.geometry.guide.mesh.positions,
        &s.geometry.target.positions,
    );
    let bound = advisor::lower_bound(guide, 0.05).unwrap();
    let g = Aabb::of(guide).unwrap();
    let (centre, size) = (0.5 * (g.min + g.max), g.diagonal());
    let all = advisor::candidates(
        &s.seams,
        positions,
        &Wishes::default(),
        &bound,
        centre,
        size,
    );
    assert!(!all.is_empty());
    let avoided = all[0].seams[0];
    let wishes = Wishes {
        prefer: Some(Vec3::NEG_Y),
        avoid: vec![avoided],
        ..Wishes::default()
    };
    let bottom = advisor::candidates(&s.seams, positions, &wishes, &bound, centre, size);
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
    // No longer than asked, from the seams' own lengths.
    let short = Wishes {
        max_length_mm: Some(250.0),
        ..Wishes::default()
    };
    let short = advisor::candidates(&s.seams, positions, &short, &bound, centre, size);
    assert!(!short.is_empty() && short.len() < all.len());
    for c in &short {
        let length: f32 = chosen(&s.seams, &c.seams).iter().map(|x| x.length_mm).sum();
        assert!(length <= 250.0, "{:?} is {length:.0} mm", c.seams);
    }
    // A flap opens every seam of one patch but one.
    let flaps = Wishes {
        kind: Kind::Flap,
        ..Wishes::default()
    };
    for c in advisor::candidates(&s.seams, positions, &flaps, &bound, centre, size) {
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
