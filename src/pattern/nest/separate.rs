//! Shrinking a feasible layout by separation, after Gardeyn and Wauters's overlap
//! minimisation (the idea behind sparrow, jagua-rs's own optimiser), much simplified: ask for
//! a sheet a little shorter, push the pieces that reach past it down into it, and move the
//! pieces that then collide, one at a time, to the place where they overlap the others
//! least; overlaps measured by the pieces' inscribed poles (jagua-rs's fail-fast surrogates)
//! and weighted up pair by pair while they persist, so pieces that keep colliding make room
//! for each other. A layout with no collision left (checked by the engine, exactly) is kept;
//! else the step halves.

use super::{Candidate, HAIR, Limits, Packing, Search, Spot, translation};
use glam::DVec2;
use jagua_rs::collision_detection::hazards::collector::BasicHazardCollector;
use jagua_rs::collision_detection::hazards::filter::HazardFilter;
use jagua_rs::collision_detection::hazards::{BasicHazardEntity, HazKey, PItemKey};
use jagua_rs::geometry::geo_traits::TransformableFrom;
use jagua_rs::geometry::primitives::SPolygon;
use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// The first and the smallest step by which the sheet is asked to shorten, as shares of its
/// length.
const STEP: (f64, f64) = (0.01, 0.001);

/// Failures in a row at the smallest step before the search stops.
const STALL: usize = 20;

/// Rounds of moves a separation gets before it gives up.
const ROUNDS: usize = 80;

/// Places sampled anywhere, and near the piece, for each move.
const SAMPLES: (usize, usize) = (30, 12);

/// How much a pair's weight grows each round it still collides.
const WEIGHT_GROWTH: f64 = 1.3;

/// The overlap charged to a colliding pair whose poles do not overlap (mm): a shallow
/// collision near the outlines.
const SHALLOW: f64 = 0.5;

/// Shrinks the sheet of `packing` while separations succeed and time is left.
pub(super) fn shrink(
    packing: &mut Packing,
    candidates: &[Candidate],
    limits: &Limits,
    rng: &mut ChaCha8Rng,
    search: &mut Search,
) {
    let n = candidates.len();
    let mut step = STEP.0;
    let mut failures = 0;
    while n > 1 && failures < STALL && search.go_on(packing.length()) {
        let target = packing.length() * (1.0 - step);
        let saved = packing.clone();
        for k in 0..n {
            if packing.placed[k].2 > target {
                let mut spot = packing.placed[k].1;
                let size = candidates[k].turns[spot.turn].2;
                spot.at.y = (target - size.y).max(limits.gap + HAIR);
                packing.move_to(k, spot, candidates);
            }
        }
        if separate(packing, candidates, limits, target, rng, search) {
            continue;
        }
        *packing = saved;
        if step > STEP.1 {
            step = (0.5 * step).max(STEP.1);
        } else {
            failures += 1;
        }
    }
}

/// Moves colliding pieces until none collides (true) or [`ROUNDS`] rounds have passed.
fn separate(
    packing: &mut Packing,
    candidates: &[Candidate],
    limits: &Limits,
    target: f64,
    rng: &mut ChaCha8Rng,
    search: &mut Search,
) -> bool {
    let n = candidates.len();
    let mut probe = Probe {
        weights: vec![1.0f64; n * n],
        collector: BasicHazardCollector::new(),
        shapes: candidates
            .iter()
            .map(|c| {
                c.turns
                    .iter()
                    .map(|t| t.3.shape_cd().as_ref().clone())
                    .collect()
            })
            .collect(),
        target,
    };
    for _ in 0..ROUNDS {
        let mut colliding: Vec<usize> = (0..n)
            .filter(|&k| {
                !probe
                    .hits(packing, candidates, limits, k, packing.placed[k].1)
                    .is_empty()
            })
            .collect();
        if colliding.is_empty() {
            return true;
        }
        if !search.go_on(packing.length()) {
            return false;
        }
        colliding.shuffle(rng);
        for &k in &colliding {
            let spot = probe.least_overlap(packing, candidates, limits, k, rng);
            packing.move_to(k, spot, candidates);
        }
        for k in 0..n {
            for l in probe
                .hits(packing, candidates, limits, k, packing.placed[k].1)
                .into_iter()
                .flatten()
            {
                probe.weights[k * n + l] *= WEIGHT_GROWTH;
                probe.weights[l * n + k] *= WEIGHT_GROWTH;
            }
        }
    }
    false
}

/// What a separation keeps between moves: each pair's weight, and buffers for the queries.
struct Probe {
    /// Weight of the overlap of candidates k and l, at `k * n + l`.
    weights: Vec<f64>,
    collector: BasicHazardCollector,
    /// Each candidate's shape in each turn, moved about for queries.
    shapes: Vec<Vec<SPolygon>>,
    /// The shortened sheet's length.
    target: f64,
}

/// Ignores the hazard of one placed item (the one being moved).
struct Except(PItemKey);

impl HazardFilter<BasicHazardEntity> for Except {
    fn is_irrelevant(&self, _: HazKey, entity: &BasicHazardEntity) -> bool {
        matches!(entity, BasicHazardEntity::PlacedItem { pk, .. } if *pk == self.0)
    }
}

impl Probe {
    /// What candidate `k` would collide with at `spot` (itself ignored): each other
    /// candidate's index, or `None` for a pinned piece or the sheet's edge.
    fn hits(
        &mut self,
        packing: &Packing,
        candidates: &[Candidate],
        limits: &Limits,
        k: usize,
        spot: Spot,
    ) -> Vec<Option<usize>> {
        let item = &candidates[k].turns[spot.turn].3;
        let shape = &mut self.shapes[k][spot.turn];
        shape.transform_from(item.shape_cd(), &translation(spot.at).compose());
        self.collector.clear();
        limits.query();
        packing.layout.cde().collect_poly_collisions(
            shape,
            &Except(packing.placed[k].0),
            &mut self.collector,
        );
        self.collector
            .iter()
            .map(|(_, entity)| match entity {
                BasicHazardEntity::PlacedItem { pk, .. } => {
                    packing.placed.iter().position(|p| p.0 == *pk)
                }
                _ => None,
            })
            .collect()
    }

    /// The weighted overlap of candidate `k` at `spot`, clamped into the shortened sheet, and
    /// the spot.
    fn overlap_at(
        &mut self,
        packing: &Packing,
        candidates: &[Candidate],
        limits: &Limits,
        k: usize,
        spot: Spot,
    ) -> (f64, Spot) {
        let n = candidates.len();
        let (_, _, size, item) = &candidates[k].turns[spot.turn];
        let (low, high) = room(limits, *size, self.target);
        let spot = Spot {
            turn: spot.turn,
            at: spot.at.clamp(low, high.max(low)),
        };
        let cost = self
            .hits(packing, candidates, limits, k, spot)
            .into_iter()
            .map(|l| match l {
                Some(l) => {
                    let other = &packing.placed[l].1;
                    let theirs = &candidates[l].turns[other.turn].3;
                    let depth = pole_overlap(item.shape_cd(), spot.at, theirs.shape_cd(), other.at);
                    self.weights[k * n + l] * (depth + SHALLOW)
                }
                None => 4.0 * SHALLOW,
            })
            .sum();
        (cost, spot)
    }

    /// The place for candidate `k` where its weighted overlap with the rest is least, inside
    /// the shortened sheet: the best of samples anywhere and near where it is, in each of
    /// its turns, refined by steps that halve.
    fn least_overlap(
        &mut self,
        packing: &Packing,
        candidates: &[Candidate],
        limits: &Limits,
        k: usize,
        rng: &mut ChaCha8Rng,
    ) -> Spot {
        let here = packing.placed[k].1;
        let mut best = (f64::INFINITY, here);
        let consider = |probe: &mut Probe, spot: Spot, best: &mut (f64, Spot)| {
            let tried = probe.overlap_at(packing, candidates, limits, k, spot);
            if tried.0 < best.0 {
                *best = tried;
            }
        };
        for (turn, (_, _, size, _)) in candidates[k].turns.iter().enumerate() {
            let (low, high) = room(limits, *size, self.target);
            if high.x < low.x || high.y < low.y {
                continue;
            }
            if turn == here.turn {
                consider(self, here, &mut best);
            }
            for _ in 0..SAMPLES.0 {
                let at = DVec2::new(
                    rng.random_range(low.x..=high.x),
                    rng.random_range(low.y..=high.y),
                );
                consider(self, Spot { turn, at }, &mut best);
            }
            for _ in 0..SAMPLES.1 {
                let jitter = DVec2::new(rng.random_range(-1.0..=1.0), rng.random_range(-1.0..=1.0));
                let at = here.at + jitter * (0.2 * *size);
                consider(self, Spot { turn, at }, &mut best);
            }
            if best.0 == 0.0 {
                break;
            }
        }
        let size = candidates[k].turns[best.1.turn].2;
        let mut step = 0.1 * size.max_element();
        while step > 0.05 && best.0 > 0.0 {
            let centre = best.1;
            let before = best.0;
            for d in [DVec2::X, -DVec2::X, DVec2::Y, -DVec2::Y] {
                let spot = Spot {
                    turn: centre.turn,
                    at: centre.at + d * step,
                };
                consider(self, spot, &mut best);
            }
            if best.0 >= before {
                step *= 0.5;
            }
        }
        best.1
    }
}

/// Where the lower corner of a piece of `size` may go in the sheet shortened to `target`.
fn room(limits: &Limits, size: DVec2, target: f64) -> (DVec2, DVec2) {
    let low = DVec2::splat(limits.gap + HAIR);
    let high = DVec2::new(limits.width - limits.gap - HAIR - size.x, target - size.y);
    (low, high)
}

/// Poles of each shape that measure an overlap: the largest (jagua-rs makes them largest
/// first).
const POLES: usize = 12;

/// How deep two shapes (moved by `a` and `b`) overlap, by their largest poles: the summed
/// depth of every pair of overlapping poles (mm).
fn pole_overlap(first: &SPolygon, a: DVec2, second: &SPolygon, b: DVec2) -> f64 {
    let offset = a - b;
    let mut depth = 0.0;
    for c in first.surrogate().poles.iter().take(POLES) {
        let centre = DVec2::new(c.center.0 as f64, c.center.1 as f64) + offset;
        for d in second.surrogate().poles.iter().take(POLES) {
            let other = DVec2::new(d.center.0 as f64, d.center.1 as f64);
            let gap = centre.distance(other) - (c.radius + d.radius) as f64;
            if gap < 0.0 {
                depth -= gap;
            }
        }
    }
    depth
}
