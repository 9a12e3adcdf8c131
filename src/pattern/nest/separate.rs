//! Shrinking a feasible layout by separation, after Gardeyn and Wauters's overlap
//! minimisation ("An open-source heuristic to reboot 2D nesting research", the method behind
//! sparrow, jagua-rs's own optimiser), scaled down to a budget of seconds: ask for a sheet a
//! little shorter (the pieces above a random line across it slid down by the difference),
//! then move the colliding pieces, one at a time, to where their weighted overlap with the
//! others is least, until nothing collides. Overlaps are estimated from the pieces'
//! inscribed poles (jagua-rs's fail-fast surrogates) with a tail that still ranks near misses,
//! and each colliding pair's weight grows while it lasts (a guided local search), so pieces
//! that keep colliding make room for each other. Collisions themselves are the engine's,
//! exact, so a separated layout is feasible. A separation that stops improving gets a few
//! strikes from its best layout; when it fails, the next starts from one of the failures'
//! least overlapping layouts with two large pieces swapped, and after a few such failures at
//! one length the last feasible layout comes back and the step halves.

use super::{Candidate, HAIR, Limits, Packing, Search, Spot, Turn};
use glam::DVec2;
use jagua_rs::collision_detection::hazards::collector::BasicHazardCollector;
use jagua_rs::collision_detection::hazards::filter::HazardFilter;
use jagua_rs::collision_detection::hazards::{BasicHazardEntity, HazKey, PItemKey};
use jagua_rs::geometry::geo_traits::{Transformable, TransformableFrom};
use jagua_rs::geometry::primitives::SPolygon;
use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// The first and the smallest step by which the sheet is asked to shorten, as shares of its
/// length.
const STEP: (f64, f64) = (0.01, 0.001);

/// Lengths given up at the smallest step (each after [`ATTEMPTS`] failed separations) before
/// the search stops.
const STALL: usize = 20;

/// Failed separations at one length before the step halves.
const ATTEMPTS: usize = 6;

/// How the pool's layouts are picked: the deviation of a half normal over the pool.
const POOL_SPREAD: f64 = 0.25;

/// The large pieces a disruption swaps: those making this share of the area, largest first.
const LARGE_SHARE: f64 = 0.75;

/// Rounds of moves without a clearly smaller overlap before a separation takes a strike.
const PATIENCE: usize = 12;

/// Strikes (attempts from the best layout that bring no clear gain) before a separation fails.
const STRIKES: usize = 3;

/// What counts as a clear gain: the overlap down to this share of the best so far.
const CLEAR_GAIN: f64 = 0.98;

/// Places sampled anywhere in the sheet, and near the piece, in each of its turns, for each
/// move.
const SAMPLES: (usize, usize) = (40, 20);

/// The best samples refined by coordinate descent.
const DESCENTS: usize = 3;

/// How a colliding pair's weight grows each round: from the first, for the pair that overlaps
/// least, to the second, for the one that overlaps most.
const WEIGHT_GROWTH: (f64, f64) = (1.2, 2.0);

/// How a pair's weight decays back toward 1 each round it does not collide.
const WEIGHT_DECAY: f64 = 0.95;

/// Poles of each shape that measure an overlap: the largest (jagua-rs makes them largest
/// first).
const POLES: usize = 16;

/// The near-miss scale of the overlap estimate, as a share of the larger shape's diameter.
const NEAR_MISS: f64 = 0.01;

/// Shrinks the sheet of `packing` while separations succeed and the search may go on. A
/// separation that fails leaves its least overlapping layout in a pool; the next starts from
/// one of the pool's (the better, the likelier) with two large pieces swapped. After
/// [`ATTEMPTS`] failures at one length the last feasible layout comes back and the step
/// halves.
pub(super) fn shrink(
    packing: &mut Packing,
    candidates: &[Candidate],
    limits: &Limits,
    rng: &mut ChaCha8Rng,
    search: &mut Search,
) {
    let n = candidates.len();
    if n < 2 {
        return;
    }
    let mut step = STEP.0;
    let mut failures = 0;
    let mut probe = Probe::new(packing, candidates);
    let mut feasible = packing.clone();
    let mut pool: Vec<(f64, Packing)> = Vec::new();
    probe.target = feasible.length() * (1.0 - step);
    squeeze(packing, candidates, limits, probe.target, rng);
    while failures < STALL && search.go_on(feasible.length()) {
        // A piece too tall for the shortened sheet stays past its end with nothing in its
        // way: no shorter sheet, so that counts as a failure.
        if probe.separate(packing, candidates, limits, rng, search)
            && packing.length() <= probe.target + 1e-9
        {
            feasible = packing.clone();
            pool.clear();
        } else {
            let at = pool.partition_point(|p| p.0 <= probe.total());
            pool.insert(at, (probe.total(), packing.clone()));
            if pool.len() < ATTEMPTS {
                *packing = pool[pick(rng, pool.len())].1.clone();
                disrupt(packing, candidates, limits, probe.target, rng);
                continue;
            }
            pool.clear();
            *packing = feasible.clone();
            if step > STEP.1 {
                step = (0.5 * step).max(STEP.1);
            } else {
                failures += 1;
            }
        }
        probe.target = feasible.length() * (1.0 - step);
        squeeze(packing, candidates, limits, probe.target, rng);
    }
    *packing = feasible;
}

/// An index into a pool of `len` sorted best first: the better, the likelier (a half normal
/// of deviation [`POOL_SPREAD`] over the pool).
fn pick(rng: &mut ChaCha8Rng, len: usize) -> usize {
    // Box and Muller's normal sample.
    let (u, v): (f64, f64) = (rng.random_range(f64::EPSILON..1.0), rng.random());
    let normal = (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos();
    ((normal.abs() * POOL_SPREAD).min(0.999) * len as f64) as usize
}

/// Swaps the places of two pieces, each keeping its turn, to leave the basin a failed
/// separation ended in: a large one (among those that make three quarters of the area) and
/// another large one of another size, or where there is none any other piece.
fn disrupt(
    packing: &mut Packing,
    candidates: &[Candidate],
    limits: &Limits,
    target: f64,
    rng: &mut ChaCha8Rng,
) {
    let mut by_area: Vec<usize> = (0..candidates.len()).collect();
    by_area.sort_by(|&a, &b| candidates[b].area.total_cmp(&candidates[a].area));
    let total: f64 = candidates.iter().map(|c| c.area).sum();
    let mut sum = 0.0;
    let large = by_area
        .iter()
        .position(|&k| {
            sum += candidates[k].area;
            sum >= LARGE_SHARE * total
        })
        .map_or(by_area.len(), |i| i + 1)
        .max(2);
    let first = by_area[rng.random_range(0..large)];
    let others: Vec<usize> = by_area[..large]
        .iter()
        .copied()
        .filter(|&k| {
            (candidates[k].area - candidates[first].area).abs() > 0.01 * candidates[first].area
        })
        .collect();
    let second = if others.is_empty() {
        let k = rng.random_range(0..candidates.len() - 1);
        if k >= first { k + 1 } else { k }
    } else {
        others[rng.random_range(0..others.len())]
    };
    let centre = |k: usize| {
        let spot = packing.placed[k].1;
        spot.at + 0.5 * candidates[k].turns[spot.turn].size
    };
    let (a, b) = (centre(first), centre(second));
    for (k, to) in [(first, b), (second, a)] {
        let turn = packing.placed[k].1.turn;
        let size = candidates[k].turns[turn].size;
        let (low, high) = room(limits, size, target);
        let at = (to - 0.5 * size).clamp(low, high.max(low));
        packing.move_to(k, Spot { turn, at }, candidates);
    }
}

/// Shortens the sheet to `target`: the pieces whose middle lies above a random line across it
/// slide down by the difference, and any piece still reaching past the end comes down into it.
fn squeeze(
    packing: &mut Packing,
    candidates: &[Candidate],
    limits: &Limits,
    target: f64,
    rng: &mut ChaCha8Rng,
) {
    let length = packing.length();
    let cut = rng.random_range(0.0..=length);
    for k in 0..candidates.len() {
        let mut spot = packing.placed[k].1;
        let size = candidates[k].turns[spot.turn].size;
        if spot.at.y + 0.5 * size.y > cut {
            spot.at.y -= length - target;
        }
        let (low, high) = room(limits, size, target);
        spot.at = spot.at.clamp(low, high.max(low));
        if spot.at != packing.placed[k].1.at {
            packing.move_to(k, spot, candidates);
        }
    }
}

/// What a separation keeps: each pair's overlap and weight, and buffers for the queries.
struct Probe {
    /// Candidates.
    n: usize,
    /// Overlap of candidates k and l at `k * n + l` (both ways); at `k * n + k`, the
    /// overlap of candidate k with the pinned pieces and the sheet's edge.
    overlap: Vec<f64>,
    /// The weights of the same pairs, kept across separations (they decay while a pair is
    /// apart).
    weights: Vec<f64>,
    collector: BasicHazardCollector,
    /// Each candidate's shape, moved about for queries.
    shapes: Vec<SPolygon>,
    /// Each candidate's poles in each turn, unmoved.
    poles: Vec<Vec<Poles>>,
    /// The pinned pieces' poles, where they are, by their keys in the layout.
    pinned: Vec<(PItemKey, Poles)>,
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
    /// A probe for the `candidates` of `packing`, every weight 1 (its target set before each
    /// separation).
    fn new(packing: &Packing, candidates: &[Candidate]) -> Probe {
        let n = candidates.len();
        Probe {
            n,
            overlap: vec![0.0; n * n],
            weights: vec![1.0; n * n],
            collector: BasicHazardCollector::new(),
            shapes: candidates
                .iter()
                .map(|c| c.item.shape_cd().as_ref().clone())
                .collect(),
            poles: candidates
                .iter()
                .map(|c| {
                    // Each turn's shape with its cut line's lower corner at the origin.
                    let at_origin = |t: &Turn| t.placement(DVec2::ZERO).compose();
                    let shape = |t| c.item.shape_cd().transform_clone(&at_origin(t));
                    c.turns.iter().map(|t| Poles::of(&shape(t))).collect()
                })
                .collect(),
            pinned: packing
                .layout
                .placed_items()
                .iter()
                .filter(|(key, _)| packing.placed.iter().all(|p| p.0 != *key))
                .map(|(key, item)| (key, Poles::of(item.shape())))
                .collect(),
            target: 0.0,
        }
    }

    /// Moves colliding pieces until none collides (true), or the strikes run out or the
    /// search may not go on (false, `packing` left at the least overlap found).
    fn separate(
        &mut self,
        packing: &mut Packing,
        candidates: &[Candidate],
        limits: &Limits,
        rng: &mut ChaCha8Rng,
        search: &mut Search,
    ) -> bool {
        for k in 0..self.n {
            self.measure(packing, candidates, limits, k);
        }
        let mut best = (self.total(), packing.clone(), self.overlap.clone());
        let mut strikes = 0;
        while strikes < STRIKES {
            let start = best.0;
            let mut idle = 0;
            while idle < PATIENCE {
                if best.0 == 0.0 {
                    *packing = best.1;
                    return true;
                }
                if !search.go_on(packing.length()) {
                    *packing = best.1;
                    self.overlap = best.2;
                    return false;
                }
                self.round(packing, candidates, limits, rng);
                let now = self.total();
                if now < best.0 {
                    if now < CLEAR_GAIN * best.0 {
                        idle = 0;
                    } else {
                        idle += 1;
                    }
                    best = (now, packing.clone(), self.overlap.clone());
                } else {
                    idle += 1;
                }
                self.reweigh();
            }
            if best.0 == 0.0 {
                *packing = best.1;
                return true;
            }
            strikes = if best.0 < CLEAR_GAIN * start {
                0
            } else {
                strikes + 1
            };
            *packing = best.1.clone();
            self.overlap.clone_from(&best.2);
        }
        false
    }

    /// One round: every colliding candidate, in a random order, moved to where its weighted
    /// overlap is least (if that is less than where it is).
    fn round(
        &mut self,
        packing: &mut Packing,
        candidates: &[Candidate],
        limits: &Limits,
        rng: &mut ChaCha8Rng,
    ) {
        let mut colliding: Vec<usize> = (0..self.n).filter(|&k| self.of(k) > 0.0).collect();
        colliding.shuffle(rng);
        for k in colliding {
            if self.of(k) == 0.0 {
                continue;
            }
            if let Some(spot) = self.least_overlap(packing, candidates, limits, k, rng) {
                packing.move_to(k, spot, candidates);
                self.measure(packing, candidates, limits, k);
            }
        }
    }

    /// The overlap of candidate `k` with everything.
    fn of(&self, k: usize) -> f64 {
        self.overlap[k * self.n..(k + 1) * self.n].iter().sum()
    }

    /// The overlap of the whole layout.
    fn total(&self) -> f64 {
        (0..self.n)
            .map(|k| {
                self.overlap[k * self.n + k]
                    + self.overlap[k * self.n + k + 1..(k + 1) * self.n]
                        .iter()
                        .sum::<f64>()
            })
            .sum()
    }

    /// Weighs up the pairs that collide (the more, the more they overlap) and lets the
    /// others decay toward 1.
    fn reweigh(&mut self) {
        let most = self.overlap.iter().copied().fold(0.0, f64::max);
        for (w, &o) in self.weights.iter_mut().zip(&self.overlap) {
            let factor = if o > 0.0 {
                WEIGHT_GROWTH.0 + (WEIGHT_GROWTH.1 - WEIGHT_GROWTH.0) * o / most
            } else {
                WEIGHT_DECAY
            };
            *w = (*w * factor).max(1.0);
        }
    }

    /// Records the overlaps of candidate `k` where it is placed.
    fn measure(&mut self, packing: &Packing, candidates: &[Candidate], limits: &Limits, k: usize) {
        let n = self.n;
        for l in 0..n {
            self.overlap[k * n + l] = 0.0;
            self.overlap[l * n + k] = 0.0;
        }
        let spot = packing.placed[k].1;
        let mut overlaps = std::mem::take(&mut self.overlap);
        self.each_overlap(packing, candidates, limits, k, spot, |l, overlap| {
            overlaps[k * n + l] += overlap;
            if l != k {
                overlaps[l * n + k] += overlap;
            }
            true
        });
        self.overlap = overlaps;
    }

    /// Tells `visit` what candidate `k` would collide with at `spot` (itself ignored), and
    /// by how much: each other candidate by its index, a pinned piece or the sheet's edge as
    /// `k`; stops where `visit` returns false.
    fn each_overlap(
        &mut self,
        packing: &Packing,
        candidates: &[Candidate],
        limits: &Limits,
        k: usize,
        spot: Spot,
        mut visit: impl FnMut(usize, f64) -> bool,
    ) {
        let candidate = &candidates[k];
        let shape = &mut self.shapes[k];
        shape.transform_from(
            candidate.item.shape_cd(),
            &candidate.placement(spot).compose(),
        );
        self.collector.clear();
        limits.query();
        let (poles, pinned) = (&self.poles, &self.pinned);
        let mine = &poles[k][spot.turn];
        // Each hazard found, as the candidate it is and how much it overlaps; false once
        // `visit` has heard enough.
        let mut heard = |entity: BasicHazardEntity| {
            let (l, overlap) = match entity {
                BasicHazardEntity::PlacedItem { pk, .. } => {
                    match packing.placed.iter().position(|p| p.0 == pk) {
                        Some(l) => {
                            let theirs = packing.placed[l].1;
                            let other = &poles[l][theirs.turn];
                            (l, overlap(mine, spot.at, other, theirs.at))
                        }
                        None => {
                            let pinned = pinned.iter().find(|p| p.0 == pk);
                            let other = &pinned.expect("a pinned piece's poles").1;
                            (k, overlap(mine, spot.at, other, DVec2::ZERO))
                        }
                    }
                }
                _ => (k, overlap(mine, spot.at, mine, spot.at)),
            };
            !visit(l, overlap)
        };
        // The poles find the deep collisions cheaply, so a sample already past its bound
        // stops before the exact pass, which checks only what they missed.
        let cde = packing.layout.cde();
        let filter = Except(packing.placed[k].0);
        if !cde.collect_surrogate_collisions_until(shape, &filter, &mut self.collector, &mut heard)
        {
            let _ = cde.collect_poly_collisions_until(shape, &filter, &mut self.collector, heard);
        }
    }

    /// The weighted overlap of candidate `k` at `spot`, or some value past `bound` once it
    /// passes it.
    fn weighted(
        &mut self,
        packing: &Packing,
        candidates: &[Candidate],
        limits: &Limits,
        k: usize,
        spot: Spot,
        bound: f64,
    ) -> f64 {
        let row = k * self.n;
        let weights = std::mem::take(&mut self.weights);
        let mut sum = 0.0;
        self.each_overlap(packing, candidates, limits, k, spot, |l, overlap| {
            sum += weights[row + l] * overlap;
            sum <= bound
        });
        self.weights = weights;
        sum
    }

    /// The place for candidate `k` inside the shortened sheet where its weighted overlap with
    /// the rest is least, if less than where it is: the best few of samples anywhere and near
    /// where it is, in each of its turns, each refined by coordinate descent.
    fn least_overlap(
        &mut self,
        packing: &Packing,
        candidates: &[Candidate],
        limits: &Limits,
        k: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<Spot> {
        let here = packing.placed[k].1;
        let now = self.weighted(packing, candidates, limits, k, here, f64::INFINITY);
        // The best samples so far, best first.
        let mut samples: Vec<(f64, Spot)> = Vec::with_capacity(DESCENTS + 1);
        for (turn, Turn { size, .. }) in candidates[k].turns.iter().enumerate() {
            let (low, high) = room(limits, *size, self.target);
            if high.x < low.x || high.y < low.y {
                continue;
            }
            let near = |rng: &mut ChaCha8Rng| {
                let jitter = DVec2::new(rng.random_range(-1.0..=1.0), rng.random_range(-1.0..=1.0));
                (here.at + jitter * (0.25 * *size)).clamp(low, high)
            };
            for s in 0..SAMPLES.0 + SAMPLES.1 {
                let at = if s < SAMPLES.0 {
                    DVec2::new(
                        rng.random_range(low.x..=high.x),
                        rng.random_range(low.y..=high.y),
                    )
                } else {
                    near(rng)
                };
                let spot = Spot { turn, at };
                let bound = if samples.len() < DESCENTS {
                    f64::INFINITY
                } else {
                    samples[DESCENTS - 1].0
                };
                let cost = self.weighted(packing, candidates, limits, k, spot, bound);
                if cost < bound {
                    let at = samples.partition_point(|s| s.0 <= cost);
                    samples.insert(at, (cost, spot));
                    samples.truncate(DESCENTS);
                }
            }
        }
        let mut best = (now, here);
        for &(cost, spot) in &samples {
            let refined = self.descend(packing, candidates, limits, k, (cost, spot));
            if refined.0 < best.0 {
                best = refined;
            }
            if best.0 == 0.0 {
                break;
            }
        }
        (best.0 < now).then_some(best.1)
    }

    /// Refines a place for candidate `k` by steps along the axes, halving when none helps.
    fn descend(
        &mut self,
        packing: &Packing,
        candidates: &[Candidate],
        limits: &Limits,
        k: usize,
        start: (f64, Spot),
    ) -> (f64, Spot) {
        let size = candidates[k].turns[start.1.turn].size;
        let (low, high) = room(limits, size, self.target);
        let mut best = start;
        let mut step = 0.1 * size.max_element();
        while step > 0.05 && best.0 > 0.0 {
            let centre = best.1;
            for d in [DVec2::X, -DVec2::X, DVec2::Y, -DVec2::Y] {
                let at = (centre.at + d * step).clamp(low, high.max(low));
                let spot = Spot {
                    turn: centre.turn,
                    at,
                };
                let cost = self.weighted(packing, candidates, limits, k, spot, best.0);
                if cost < best.0 {
                    best = (cost, spot);
                }
            }
            if best.1.at == centre.at {
                step *= 0.5;
            }
        }
        best
    }
}

/// Where the lower corner of a piece of `size` may go in the sheet shortened to `target`.
fn room(limits: &Limits, size: DVec2, target: f64) -> (DVec2, DVec2) {
    let low = DVec2::splat(limits.gap + HAIR);
    let high = DVec2::new(limits.width - limits.gap - HAIR - size.x, target - size.y);
    (low, high)
}

/// A shape's largest poles (jagua-rs makes them largest first) as columns of centres and
/// radii (so the loops over them vectorise), its diameter and the square root of its convex
/// hull's area: what [`overlap`] reads.
struct Poles {
    x: Vec<f32>,
    y: Vec<f32>,
    r: Vec<f32>,
    diameter: f32,
    size: f32,
}

/// Lanes of the overlap's inner loop: each shape's poles are padded to a multiple of this
/// with poles of radius 0 (which add nothing), so the loop runs on whole chunks and vectorises
/// (four, the width of the SSE registers every x86-64 has: eight wasted a quarter of the
/// lanes on average on the 10 to 14 poles most pieces have).
const LANES: usize = 4;

impl Poles {
    /// The poles of `shape`, where it is.
    fn of(shape: &SPolygon) -> Poles {
        let poles = &shape.surrogate().poles[..shape.surrogate().poles.len().min(POLES)];
        let padded = poles.len().div_ceil(LANES) * LANES;
        let column = |f: fn(&jagua_rs::geometry::primitives::Circle) -> f32| {
            let mut column: Vec<f32> = poles.iter().map(f).collect();
            column.resize(padded, 0.0);
            column
        };
        Poles {
            x: column(|c| c.center.0),
            y: column(|c| c.center.1),
            r: column(|c| c.radius),
            diameter: shape.diameter(),
            size: shape.surrogate().convex_hull_area.sqrt(),
        }
    }
}

/// How much two shapes (moved by `a` and `b`) overlap, estimated from their largest poles:
/// each pair of poles adds its depth of overlap times the smaller radius, and pairs that
/// miss add a little that fades with the distance between them, so that the estimate ranks
/// near misses too; scaled by the shapes' sizes, so a collision of large pieces weighs more.
fn overlap(first: &Poles, a: DVec2, second: &Poles, b: DVec2) -> f64 {
    let near = NEAR_MISS as f32 * first.diameter.max(second.diameter);
    let offset = (a - b).as_vec2();
    let mut sum = 0.0f32;
    for ((&x, &y), &r) in first.x.iter().zip(&first.y).zip(&first.r) {
        if r == 0.0 {
            continue;
        }
        let (x, y) = (x + offset.x, y + offset.y);
        let mut lanes = [0.0f32; LANES];
        let columns = second
            .x
            .chunks_exact(LANES)
            .zip(second.y.chunks_exact(LANES));
        for ((u, v), s) in columns.zip(second.r.chunks_exact(LANES)) {
            for l in 0..LANES {
                let depth = r + s[l] - ((x - u[l]) * (x - u[l]) + (y - v[l]) * (y - v[l])).sqrt();
                let fading = near * near / (2.0 * near - depth.min(near));
                lanes[l] += depth.max(fading) * r.min(s[l]);
            }
        }
        sum += lanes.iter().sum::<f32>();
    }
    f64::from((std::f32::consts::PI * sum + near * near).sqrt() * (first.size * second.size).sqrt())
}
