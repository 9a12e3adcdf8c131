//! Pulling the object out of its cover by hand: the cloth held, the object dragged, with the
//! settings `coverwright pull` uses. Whether the cloth enters G is recomputed from the
//! positions, tick by tick, independently of the pull's own collision.

use crate::common::{assert_kept_out, over_the_middle_of_the_top};
use crate::openings::{Sewn, sewn};
use crate::shapes::box_points;
use bevy::prelude::*;
use coverwright::cloth::Cloth;
use coverwright::cloth::opening::OpenSeam;
use coverwright::cloth::pull_out::{Holds, PullOut, PullParams};
use coverwright::cloth::relax::{Contact, Hull, RelaxParams, relax_outside};
use coverwright::cloth::uncover::{PREVIEW_TICKS, UncoverParams};
use coverwright::sim::pull::{HeadlessPull, run_headless};

/// A pull set up as `coverwright pull` sets it up: the printed cover of `open` relaxed for
/// the preview's ticks, then cut, held at `holds`.
struct Pulling {
    pull: PullOut,
    cloth: Cloth,
    contact: Contact,
    hull: Hull,
}

impl Pulling {
    fn new(s: &Sewn, open: &[OpenSeam], holds: &Holds) -> Pulling {
        let opening = s.opening(open);
        let mut cloth = s.cloth_for(&opening);
        let guide = &s.geometry.guide.mesh;
        let hull = Hull::new(guide).unwrap();
        let mut contact = Contact::default();
        for _ in 0..PREVIEW_TICKS {
            relax_outside(&mut cloth, &RelaxParams::default(), &hull, &mut contact);
        }
        let params = PullParams::default();
        let pull = PullOut::new(&mut cloth, &mut contact, &opening, guide, holds, &params).unwrap();
        Pulling {
            pull,
            cloth,
            contact,
            hull,
        }
    }

    /// One tick toward `target`.
    fn tick(&mut self, target: Vec3) {
        let (test, relax) = (UncoverParams::default(), RelaxParams::default());
        self.pull
            .tick(
                &mut self.cloth,
                &self.hull,
                &mut self.contact,
                target,
                &test,
                &relax,
            )
            .unwrap();
    }

    /// Straight to `target`, as `coverwright pull` goes, calling `each` after every tick.
    fn run(&mut self, target: Vec3, each: impl FnMut(&PullOut, &Cloth)) {
        let (test, relax) = (UncoverParams::default(), RelaxParams::default());
        let Pulling {
            pull,
            cloth,
            contact,
            hull,
        } = self;
        let params = PullParams::default();
        pull.run_straight(cloth, hull, contact, target, &params, &test, &relax, each)
            .unwrap();
    }

    /// The cloth vertices any face uses, with their place in the world (the object moved).
    fn world(&self) -> Vec<(usize, Vec3)> {
        let used = self.cloth.vertices_in_use();
        let offset = self.pull.offset;
        (0..self.cloth.positions.len())
            .filter(|&v| used[v])
            .map(|v| (v, self.cloth.positions[v] + offset))
            .collect()
    }
}

/// The way out through `open`: from the cover's middle toward the opening's.
fn toward(s: &Sewn, open: &[OpenSeam]) -> Vec3 {
    let opening = s.opening(open);
    let cover = &s.geometry.target.positions;
    let rim: Vec3 = opening
        .edges
        .iter()
        .map(|&[a, _]| cover[a as usize])
        .sum::<Vec3>()
        / opening.edges.len() as f32;
    let middle = cover.iter().sum::<Vec3>() / cover.len() as f32;
    (rim - middle).normalize()
}

/// How far `s`'s object has to go along `direction` to leave where it was entirely (mm).
fn length_along(s: &Sewn, direction: Vec3) -> f32 {
    let along = s
        .geometry
        .guide
        .mesh
        .positions
        .iter()
        .map(|p| p.dot(direction));
    let (low, high) = along.fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), a| {
        (l.min(a), h.max(a))
    });
    high - low
}

/// The largest strain of the cloth's edges, measured from its positions and rest triangles.
fn largest_strain(cloth: &Cloth) -> f32 {
    let mut largest = f32::NEG_INFINITY;
    for (face, rest) in cloth.faces.iter().zip(&cloth.rest) {
        for k in 0..3 {
            let [a, b] = [face[k], face[(k + 1) % 3]].map(|v| cloth.positions[v as usize]);
            let rest_length = rest[k].distance(rest[(k + 1) % 3]);
            largest = largest.max(a.distance(b) / rest_length - 1.0);
        }
    }
    largest
}

fn cube() -> Sewn {
    sewn(&coverwright::mesh::demo::cuboid(Vec3::splat(-50.0), Vec3::splat(50.0)).positions)
}

#[test]
fn a_box_pulled_through_a_large_opening_away_from_the_hold_comes_out() {
    let flat_box = sewn(&box_points(Vec3::new(160.0, 60.0, 100.0), 1));
    for (name, s) in [("cube", cube()), ("box", flat_box)] {
        for (what, open) in [
            ("the top", s.around_top()),
            ("two patches", s.around_highest(2)),
        ] {
            let direction = toward(&s, &open);
            let distance = 2.0 * length_along(&s, direction);
            let target = direction * distance;
            let mut pulling = Pulling::new(&s, &open, &Holds::Auto);
            let held: Vec<(u32, Vec3)> = pulling.pull.held.clone();
            // Held where a hand holds a bag to pull its content out: on the far side.
            let far = held
                .iter()
                .map(|&(_, at)| at.dot(direction))
                .fold(f32::NEG_INFINITY, f32::max);
            let middle = s.geometry.guide.mesh.positions.iter().sum::<Vec3>()
                / s.geometry.guide.mesh.positions.len() as f32;
            assert!(
                far < middle.dot(direction),
                "{name} through {what}: the hand holds the cloth on the opening's side"
            );
            pulling.run(target, |_, _| {});
            let pull = &pulling.pull;
            assert!(
                pull.is_out(),
                "{name} through {what}: held back after {:.0} mm, {} hull vertices covered",
                pull.offset.length(),
                pull.covered
            );
            // Pulled on to the end: every cloth vertex is then behind the object's back, in
            // the world.
            while pulling.pull.offset != target {
                pulling.tick(target);
            }
            let back = s
                .geometry
                .guide
                .mesh
                .positions
                .iter()
                .map(|&p| (p + target).dot(direction))
                .fold(f32::INFINITY, f32::min);
            let world = pulling.world();
            let front = world
                .iter()
                .map(|&(_, p)| p.dot(direction))
                .fold(f32::NEG_INFINITY, f32::max);
            assert!(
                front < back,
                "{name} through {what}: the cloth reaches {front:.0} mm along the pull, the object's back is at {back:.0}"
            );
            // The hand never let go: the held cloth is where it was held, in the world.
            let moved = held
                .iter()
                .map(|&(v, at)| (pulling.cloth.positions[v as usize] + target).distance(at))
                .fold(0.0f32, f32::max);
            assert!(
                moved < 1e-3,
                "{name} through {what}: the held cloth moved {moved} mm"
            );
        }
    }
}

#[test]
fn a_slit_holds_the_object_back_with_the_cloth_at_its_limit() {
    let s = cube();
    let open = s.slit();
    let direction = toward(&s, &open);
    let target = direction * 2.0 * length_along(&s, direction);
    let mut pulling = Pulling::new(&s, &open, &Holds::Auto);
    pulling.run(target, |_, _| {});
    let pull = &pulling.pull;
    assert!(!pull.is_out(), "a slit let the cube out");
    assert!(
        pull.resisting > PullParams::default().give_up_ticks,
        "the pull ended without being held back: {} ticks resisting",
        pull.resisting
    );
    let edge = pulling.cloth.mean_rest_edge();
    assert!(
        pull.offset.length() < 4.0 * edge,
        "the object went {:.0} mm through a slit",
        pull.offset.length()
    );
    let relax = RelaxParams::default();
    let strain = largest_strain(&pulling.cloth);
    assert!(
        strain >= 0.9 * relax.max_stretch,
        "held back with the cloth slack: its largest strain is {strain:.3}"
    );
    assert!(
        strain <= 2.0 * UncoverParams::default().strain_limit(&relax),
        "the cloth tore instead: strain {strain:.3}"
    );
}

#[test]
fn no_cloth_vertex_enters_the_object_during_a_pull() {
    // The tablet is thinner (8 mm) than the cover's edges (about 10 mm): a vertex pushed to
    // the nearest face would come out on its far side.
    let tablet = sewn(&box_points(Vec3::new(250.0, 8.0, 175.0), 11));
    for (name, s) in [("tablet", tablet), ("cube", cube())] {
        let g = &s.geometry.guide.mesh;
        let normals = g.face_normals();
        for (what, open) in [("the top", s.around_top()), ("a slit", s.slit())] {
            let direction = toward(&s, &open);
            let target = direction * 2.0 * length_along(&s, direction);
            let mut pulling = Pulling::new(&s, &open, &Holds::Auto);
            let mut before = pulling.cloth.positions.clone();
            let used = pulling.cloth.vertices_in_use();
            pulling.run(target, |pull, cloth| {
                // Each way since the last tick is in the object's frame.
                let at = format!("{name} through {what}, tick {}", pull.ticks);
                let ways = (&before[..], &cloth.positions[..]);
                assert_kept_out(g, &normals, ways, &used, 0.0, &at);
                before.clone_from(&cloth.positions);
            });
        }
    }
}

/// `coverwright pull`'s run of `s` through `open` along `direction`, in a headless app.
fn headless(s: &Sewn, open: &[OpenSeam], holds: Holds, target: Vec3) -> (PullOut, Cloth) {
    let opening = s.opening(open);
    run_headless(HeadlessPull {
        cloth: s.cloth_for(&opening),
        guide: &s.geometry.guide.mesh,
        opening,
        preview_ticks: PREVIEW_TICKS,
        holds,
        target,
        params: PullParams::default(),
        test: UncoverParams::default(),
        relaxation: RelaxParams::default(),
    })
    .unwrap()
}

#[test]
fn the_ecs_pulls_as_the_plain_functions_do_and_the_same_pull_twice_alike() {
    let s = cube();
    let open = s.around_top();
    let target = toward(&s, &open) * 2.0 * length_along(&s, toward(&s, &open));
    let (first, cloth) = headless(&s, &open, Holds::Auto, target);
    let (again, cloth_again) = headless(&s, &open, Holds::Auto, target);
    let same = |a: &PullOut, b: &PullOut| {
        (a.offset, a.ticks, a.out_at_mm) == (b.offset, b.ticks, b.out_at_mm)
    };
    assert!(
        same(&first, &again) && cloth.positions == cloth_again.positions,
        "the same pull twice: {:?} after {} ticks, then {:?} after {}",
        first.offset,
        first.ticks,
        again.offset,
        again.ticks
    );
    let mut plain = Pulling::new(&s, &open, &Holds::Auto);
    plain.run(target, |_, _| {});
    assert!(
        same(&plain.pull, &first) && plain.cloth.positions == cloth.positions,
        "the plain functions: {:?} after {} ticks; the ECS: {:?} after {}",
        plain.pull.offset,
        plain.pull.ticks,
        first.offset,
        first.ticks
    );
    assert!(first.is_out());
}

#[test]
fn the_hand_holds_where_it_is_told_and_the_object_cannot_pass_through_it() {
    let s = cube();
    let open = s.around_top();
    let up = toward(&s, &open);
    // The cover vertex lowest on the cover: its cloth is held, by the chosen hold only.
    let cover = &s.geometry.target.positions;
    let lowest = (0..cover.len() as u32)
        .min_by(|&a, &b| {
            cover[a as usize]
                .dot(up)
                .total_cmp(&cover[b as usize].dot(up))
        })
        .unwrap();
    let pulling = Pulling::new(&s, &open, &Holds::At(vec![lowest]));
    assert_eq!(pulling.pull.hold_centres, vec![lowest]);
    // The held disc is around that vertex, a few edges across, measured on the cloth.
    let at = cover[lowest as usize];
    let reach = pulling
        .pull
        .held
        .iter()
        .map(|&(_, p)| p.distance(at))
        .fold(0.0f32, f32::max);
    let edge = pulling.cloth.mean_rest_edge();
    assert!(
        reach < 3.0 * edge && pulling.pull.held.len() > 3,
        "{} vertices held, up to {reach:.0} mm from the hold",
        pulling.pull.held.len()
    );
    // Pulled down, into the hand: the object stops at once.
    let mut pulling = pulling;
    pulling.run(-up * 100.0, |_, _| {});
    assert!(
        pulling.pull.offset.length() < 2.0 * pulling.cloth.mean_rest_edge(),
        "the object went {:.0} mm into the hand holding the cover under it",
        pulling.pull.offset.length()
    );
    assert!(
        pulling.pull.blocked_by_hand,
        "held back, but not by the hand"
    );
    // A vertex the cover does not have is refused, by name.
    let opening = s.opening(&open);
    let mut cloth = s.cloth_for(&opening);
    let error = PullOut::new(
        &mut cloth,
        &mut Contact::default(),
        &opening,
        &s.geometry.guide.mesh,
        &Holds::At(vec![cover.len() as u32]),
        &PullParams::default(),
    )
    .err()
    .map(|e| e.to_string())
    .unwrap_or_default();
    assert!(
        error.contains(&format!("no cover vertex {}", cover.len())),
        "{error}"
    );
}

#[test]
fn cloth_sliding_off_the_rims_still_never_hops_through_a_thin_object() {
    // The tablet of `no_cloth_vertex_enters_the_object_during_a_pull`, 8 mm thick.
    let s = sewn(&box_points(Vec3::new(250.0, 8.0, 175.0), 11));
    let g = &s.geometry.guide.mesh;
    let hull = Hull::new(g).unwrap();
    let mut cloth = s.cloth.clone();
    let mut contact = Contact::default();
    contact.slide_off_edges();
    hull.push_out(&mut cloth, &mut contact);
    let top = over_the_middle_of_the_top(&cloth.positions);
    // From above the top (C0 stands 2 mm off it) down to 1.5 mm under the middle: nearer
    // the bottom face than the top, where the nearest point of G lies.
    let start = cloth.positions[top];
    cloth.positions[top] = Vec3::new(start.x, -1.5, start.z);
    hull.push_out(&mut cloth, &mut contact);
    let back = cloth.positions[top];
    assert!(
        back.y > 3.9,
        "a vertex that went in through the top came out at y = {:.2} (from {start})",
        back.y
    );
    // Pushed in a little near a rim, it slides off over the rim to the side.
    let rim = (0..cloth.positions.len())
        .filter(|&v| cloth.positions[v].y > 3.9)
        .max_by(|&a, &b| cloth.positions[a].x.total_cmp(&cloth.positions[b].x))
        .unwrap();
    let edge_x = g
        .positions
        .iter()
        .map(|p| p.x)
        .fold(f32::NEG_INFINITY, f32::max);
    let at = Vec3::new(edge_x - 0.5, 4.0, cloth.positions[rim].z);
    cloth.positions[rim] = at;
    hull.push_out(&mut cloth, &mut contact);
    cloth.positions[rim] = at - Vec3::Y * 1.0;
    hull.push_out(&mut cloth, &mut contact);
    let slid = cloth.positions[rim];
    assert!(
        slid.x > edge_x - 0.01 && slid.y < 4.0,
        "pushed 1 mm into the top 0.5 mm from its rim, it stays on the top: {at} -> {slid}"
    );
}
