//! True-shape nesting: the pieces' cut lines packed along the fabric so they fit into each
//! other's hollows, where [`super::layout`] packs their bounding rectangles.
//!
//! Collision queries go to jagua-rs's collision-detection engine (each cut line grown by
//! half the gap, the sheet shrunk by it, so cut lines end at least a gap apart and a gap
//! from the edges). On top of it, our optimiser: a constructive bottom-left placement (each
//! piece in turn, in each turn the grain rule allows, where its top ends lowest: sampled
//! across the sheet, dropped as low as it goes) over a few orders of placement (one swap or
//! move from the best so far), then [`separate`]: the strip shortened step by step while the
//! pieces can be moved apart again. Two such searches run from two seeds, one on another
//! thread, and the shorter sheet wins. They are seeded and their work is counted in
//! collision queries: each stops when it stops improving or has made its budget of queries,
//! so the same pattern, options and seed give the same layout on any machine, unless the
//! time limit (`nest_seconds`) cuts a search short first, which [`Nested::timed_out`] tells.

use super::{PatternOptions, Piece};
use glam::DVec2;
use jagua_rs::collision_detection::CDEConfig;
use jagua_rs::collision_detection::hazards::filter::NoFilter;
use jagua_rs::entities::{Container, Item, Layout, PItemKey};
use jagua_rs::geometry::fail_fast::SPSurrogateConfig;
use jagua_rs::geometry::geo_enums::RotationRange;
use jagua_rs::geometry::geo_traits::TransformableFrom;
use jagua_rs::geometry::primitives::{Point, Rect, SPolygon};
use jagua_rs::geometry::shape_modification::{ShapeModifyConfig, ShapeModifyMode};
use jagua_rs::geometry::{AllowedOrientations, DTransformation, OriginalShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cell::Cell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Positions sampled across the sheet for each piece, before the best is refined.
const ACROSS: usize = 100;

/// A piece dropping onto the others is raised in steps of its height divided by this, until
/// it fits: a slot shallower than a step may be missed, and far fewer queries are made.
const DROP_STEPS: f64 = 8.0;

/// Halvings of the last step that find where a dropped piece first fits.
const HALVINGS: usize = 9;

/// Orders tried in a row without a shorter sheet before the first layout is taken.
const STALL_ORDERS: usize = 15;

/// Collision queries each search may make: its budget of work, which ends it at the same
/// point whatever the machine's speed (about 1.3 s for the demo's six pieces on this
/// project's 2-core machine, a release build, up to 1.8 s for larger patterns), so the time
/// limit binds only on a slower machine or a busier moment.
const QUERIES: u64 = 800_000;

/// What the second search's seed adds to the first's.
const SECOND_SEED: u64 = 0x9E37_79B9_7F4A_7C15;

/// The share of the budget of queries the first layout may take; separation gets the rest.
const ORDERS_SHARE: f64 = 0.15;

mod separate;

/// How a nesting went.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Nested {
    /// The sheet used: the given width and the length the pieces need (mm).
    pub sheet_mm: DVec2,
    /// Rounds of the two searches (orders of placement tried, and rounds of separation).
    pub rounds: usize,
    /// Whether the time limit ended the winning search (else it stopped improving or made
    /// its budget).
    pub timed_out: bool,
}

/// One piece ready to nest: its cut line grown by half the gap, in its first turn, as one
/// jagua-rs item, and each turn it may take as a rotation of that item (so the costly
/// growing and simplifying of an outline is done once a piece, not once a turn).
struct Candidate {
    /// The cut line grown by half the gap, in the first turn, its lower corner at the origin.
    item: Arc<Item>,
    /// Each turn the grain allows, the first first.
    turns: Vec<Turn>,
    /// Area of the cut line, for the first order.
    area: f64,
}

/// A turn a piece may take.
struct Turn {
    /// The turn (radians), as [`super::layout::turn`] takes it.
    angle: f64,
    /// The turned cut line's lower corner before the move, and its size.
    min: DVec2,
    size: DVec2,
    /// The item's rotation into this turn (from the first turn), and where the lower corner
    /// of its cut line is then: a placement moves that corner to the spot.
    rotation: f32,
    corner: DVec2,
}

impl Candidate {
    /// The move that puts the item in turn `spot.turn` with its cut line's lower corner at
    /// `spot.at`: every query and placement of the item goes through it, so a place found free
    /// is the very shape placed there.
    fn placement(&self, spot: Spot) -> DTransformation {
        self.turns[spot.turn].placement(spot.at)
    }
}

impl Turn {
    /// The move that puts the item in this turn with its cut line's lower corner at `at`.
    fn placement(&self, at: DVec2) -> DTransformation {
        let to = at - self.corner;
        DTransformation::new(self.rotation, (to.x as f32, to.y as f32))
    }
}

/// The sheet as the search sees it: its width, a length long enough for anything, and the
/// gap (mm).
struct Limits {
    width: f64,
    reach: f64,
    gap: f64,
    /// Collision queries made so far: the search's measure of work.
    queries: Cell<u64>,
}

impl Limits {
    /// Counts one collision query.
    fn query(&self) {
        self.queries.set(self.queries.get() + 1);
    }
}

/// How far inside its limits a piece is placed (mm): touching counts as colliding.
const HAIR: f64 = 0.01;

/// Where a piece went: the turn's index and the lower corner of its turned cut line.
#[derive(Clone, Copy, Debug)]
struct Spot {
    turn: usize,
    at: DVec2,
}

/// Nests the pieces not `pinned` around the pinned ones (which stay where they are), each
/// turned by one of its `turns`; turns and moves the pieces, and returns the sheet and how the
/// search went (`None` where the engine refuses a piece's outline or the time limit is not a
/// duration). `progress` hears the share of the search used and the best length so far (the
/// pieces' top, mm) at every round, and stops the search by returning false.
pub fn nest(
    pieces: &mut [Piece],
    turns: &[Vec<f64>],
    pinned: &[bool],
    options: &PatternOptions,
    progress: &mut dyn FnMut(f64, f64) -> bool,
) -> Option<Nested> {
    let started = Instant::now();
    let limit = Duration::try_from_secs_f64(options.nest_seconds.max(0.0)).ok()?;
    let gap = options.gap_mm;
    let width = options.sheet_width_mm;
    // Long enough for every piece stacked above the rest.
    let reach: f64 = pieces
        .iter()
        .map(|p| super::layout::extent(&p.cut).1.max_element() + gap)
        .sum::<f64>()
        + pieces
            .iter()
            .filter_map(|p| p.cut.iter().map(|q| q.y).reduce(f64::max))
            .fold(0.0, f64::max)
        + 2.0 * gap;
    let mut layout = Layout::new(sheet(width, reach, gap)?);
    let limits = |queries| Limits {
        width,
        reach,
        gap,
        queries: Cell::new(queries),
    };
    let budget = QUERIES;
    for (i, piece) in pieces.iter().enumerate() {
        if pinned[i] {
            let (min, _) = super::layout::extent(&piece.cut);
            let item = item(i, &piece.cut, min, gap, &[])?;
            layout.place_item(&item, translation(min));
        }
    }
    let free: Vec<usize> = (0..pieces.len()).filter(|&i| !pinned[i]).collect();
    let candidates = candidates(&free, pieces, turns, gap)?;
    // Two searches from two seeds, one on another thread; the shorter sheet wins (the
    // first on a tie), so the result does not depend on which ends first.
    let stop = AtomicBool::new(false);
    let run = |seed: u64, progress: &mut dyn FnMut(f64, f64) -> bool| {
        let limits = limits(0);
        let mut search = Search {
            started,
            limit,
            budget,
            limits: &limits,
            rounds: 0,
            timed_out: false,
            stop: &stop,
            progress,
        };
        let mut layout = layout.clone();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let first = by_orders(&mut layout, &candidates, &limits, &mut rng, &mut search)?;
        let mut packing = Packing::new(layout, &candidates, &first);
        separate::shrink(&mut packing, &candidates, &limits, &mut rng, &mut search);
        Some((
            packing.length(),
            packing.spots(),
            search.rounds,
            search.timed_out,
        ))
    };
    let (first, second) = std::thread::scope(|scope| {
        let other = scope.spawn(|| {
            run(options.nest_seed.wrapping_add(SECOND_SEED), &mut |_, _| {
                true
            })
        });
        let first = run(options.nest_seed, &mut |fraction, best| {
            let go = progress(fraction, best);
            if !go {
                stop.store(true, Ordering::Relaxed);
            }
            go
        });
        (first, other.join().ok().flatten())
    });
    let rounds = [&first, &second]
        .into_iter()
        .flatten()
        .map(|run| run.2)
        .sum();
    // The winner's layout, and whether the time limit cut the winner short.
    let (best, timed_out) = match (first, second) {
        (Some(a), Some(b)) if b.0 < a.0 - 1e-9 => (b.1, b.3),
        (Some(a), _) => (a.1, a.3),
        (None, Some(b)) => (b.1, b.3),
        (None, None) => return None,
    };
    for (k, &i) in free.iter().enumerate() {
        let spot = best[k];
        let turn = &candidates[k].turns[spot.turn];
        super::layout::turn(&mut pieces[i], turn.angle);
        super::layout::shift(&mut pieces[i], spot.at - turn.min);
    }
    let top = pieces
        .iter()
        .flat_map(|p| p.cut.iter().map(|q| q.y))
        .fold(0.0, f64::max);
    Some(Nested {
        sheet_mm: DVec2::new(width, top + gap),
        rounds,
        timed_out,
    })
}

/// The search's clock and count, and whom it tells how it goes.
struct Search<'a> {
    started: Instant,
    limit: Duration,
    /// The collision queries the search may make.
    budget: u64,
    /// Its limits, which count its queries.
    limits: &'a Limits,
    /// Rounds so far.
    rounds: usize,
    /// Whether the time limit ended it.
    timed_out: bool,
    /// Set when the search was asked to stop.
    stop: &'a AtomicBool,
    progress: &'a mut dyn FnMut(f64, f64) -> bool,
}

impl Search<'_> {
    /// The share of its budget of queries the search has used.
    fn used(&self) -> f64 {
        self.limits.queries.get() as f64 / self.budget.max(1) as f64
    }

    /// Counts a round; whether the search may go on (time left, and `progress` agrees),
    /// telling `progress` the best length so far.
    fn go_on(&mut self, best: f64) -> bool {
        self.rounds += 1;
        let time = self.started.elapsed().as_secs_f64() / self.limit.as_secs_f64().max(1e-9);
        if time >= 1.0 {
            self.timed_out = true;
            return false;
        }
        let fraction = self.used();
        if fraction >= 1.0 {
            return false;
        }
        let fraction = fraction.max(time);
        !self.stop.load(Ordering::Relaxed) && (self.progress)(fraction, best)
    }
}

/// The first layout: the pieces placed one by one, largest first, then in orders that differ
/// from the best so far by one swap or move, keeping an order that gives no longer a sheet,
/// until [`STALL_ORDERS`] orders in a row give none shorter. Returns each candidate's spot.
fn by_orders(
    layout: &mut Layout,
    candidates: &[Candidate],
    limits: &Limits,
    rng: &mut ChaCha8Rng,
    search: &mut Search,
) -> Option<Vec<Spot>> {
    let base = layout.save();
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by(|&a, &b| candidates[b].area.total_cmp(&candidates[a].area));
    let mut best = construct(layout, candidates, &order, limits)?;
    let mut best_order = order;
    let mut stall = 0;
    while stall < STALL_ORDERS
        && candidates.len() > 1
        && search.go_on(best.0)
        && search.used() < ORDERS_SHARE
    {
        let mut order = best_order.clone();
        let i = rng.random_range(0..order.len());
        let mut j = rng.random_range(0..order.len() - 1);
        if j >= i {
            j += 1;
        }
        if rng.random_bool(0.5) {
            order.swap(i, j);
        } else {
            let moved = order.remove(i);
            order.insert(j, moved);
        }
        layout.restore(&base).ok()?;
        let Some(tried) = construct(layout, candidates, &order, limits) else {
            stall += 1;
            continue;
        };
        stall = if tried.0 < best.0 - 1e-6 {
            0
        } else {
            stall + 1
        };
        if tried.0 <= best.0 + 1e-9 {
            best = tried;
            best_order = order;
        }
    }
    layout.restore(&base).ok()?;
    Some(best.1)
}

/// A layout being improved: the engine's layout and where each candidate is in it.
#[derive(Clone)]
struct Packing {
    layout: Layout,
    /// Each candidate's key in the layout, spot, and top.
    placed: Vec<(PItemKey, Spot, f64)>,
}

impl Packing {
    /// The candidates placed at `spots` on `layout` (which holds the pinned pieces only).
    fn new(mut layout: Layout, candidates: &[Candidate], spots: &[Spot]) -> Packing {
        let placed = candidates
            .iter()
            .zip(spots)
            .map(|(c, &spot)| {
                (
                    layout.place_item(&c.item, c.placement(spot)),
                    spot,
                    spot.at.y + c.turns[spot.turn].size.y,
                )
            })
            .collect();
        Packing { layout, placed }
    }

    /// The highest top of the candidates.
    fn length(&self) -> f64 {
        self.placed.iter().map(|p| p.2).fold(0.0, f64::max)
    }

    /// Each candidate's spot.
    fn spots(&self) -> Vec<Spot> {
        self.placed.iter().map(|p| p.1).collect()
    }

    /// Moves candidate `k` to `spot`.
    fn move_to(&mut self, k: usize, spot: Spot, candidates: &[Candidate]) {
        self.layout.remove_item(self.placed[k].0);
        self.put(k, spot, candidates);
    }

    /// Places candidate `k` (out of the layout) at `spot`.
    fn put(&mut self, k: usize, spot: Spot, candidates: &[Candidate]) {
        let c = &candidates[k];
        let key = self.layout.place_item(&c.item, c.placement(spot));
        self.placed[k] = (key, spot, spot.at.y + c.turns[spot.turn].size.y);
    }
}

/// Places the candidates in `order`, each where its top ends lowest; returns the highest
/// top and each candidate's spot (by candidate index).
fn construct(
    layout: &mut Layout,
    candidates: &[Candidate],
    order: &[usize],
    limits: &Limits,
) -> Option<(f64, Vec<Spot>)> {
    let mut spots = vec![
        Spot {
            turn: 0,
            at: DVec2::ZERO
        };
        candidates.len()
    ];
    let mut top = 0.0f64;
    for &k in order {
        let (end, spot) = best_spot(layout, &candidates[k], limits, None)?;
        layout.place_item(&candidates[k].item, candidates[k].placement(spot));
        spots[k] = spot;
        top = top.max(end);
    }
    Some((top, spots))
}

/// Where a candidate's top ends lowest, over its turns, if under `under`: the top and the
/// spot.
fn best_spot(
    layout: &Layout,
    candidate: &Candidate,
    limits: &Limits,
    under: Option<f64>,
) -> Option<(f64, Spot)> {
    let mut best: Option<(f64, Spot)> = None;
    for t in 0..candidate.turns.len() {
        let bound = best.map(|b| b.0).or(under);
        if let Some((at, end)) = lowest(layout, candidate, t, limits, bound)
            && best.is_none_or(|b| end < b.0 - 1e-9)
        {
            best = Some((end, Spot { turn: t, at }));
        }
    }
    best
}

/// The lowest place for `candidate` in its turn `turn`: sampled at [`ACROSS`] positions
/// across the sheet, each dropped as low as it goes without touching anything, then refined
/// about the best. Returns the lower corner and the top there, if some place has its top
/// under `under`.
fn lowest(
    layout: &Layout,
    candidate: &Candidate,
    turn: usize,
    limits: &Limits,
    under: Option<f64>,
) -> Option<(DVec2, f64)> {
    let size = candidate.turns[turn].size;
    // The lower corner goes from a gap in from one edge to where the piece ends a gap in
    // from the other (a hair inside, as touching the edge counts as a collision).
    let (gap, width) = (limits.gap + HAIR, limits.width);
    let room = width - gap - size.x;
    if room < gap {
        return None;
    }
    let step = (room - gap) / ACROSS as f64;
    let shape = &mut candidate.item.shape_cd().as_ref().clone();
    let mut best: Option<(DVec2, f64)> = None;
    let mut bound = under.unwrap_or(limits.reach);
    let mut try_at = |x: f64, best: &mut Option<(DVec2, f64)>, bound: &mut f64| {
        let from = Spot {
            turn,
            at: DVec2::new(x, gap),
        };
        if let Some(y) = drop(layout, candidate, shape, from, limits, *bound - size.y) {
            let end = y + size.y;
            if best.is_none_or(|b| end < b.1 - 1e-9 || (end < b.1 + 1e-9 && x < b.0.x)) {
                *best = Some((DVec2::new(x, y), end));
                *bound = bound.min(end + 1e-9);
            }
        }
    };
    for k in 0..=ACROSS {
        try_at(gap + step * k as f64, &mut best, &mut bound);
    }
    // Finer about the best sample.
    if let Some((at, _)) = best {
        for k in 1..8 {
            let d = step * k as f64 / 8.0;
            for x in [at.x - d, at.x + d] {
                if (gap..=room).contains(&x) {
                    try_at(x, &mut best, &mut bound);
                }
            }
        }
    }
    best
}

/// How low the candidate goes in its turn `from.turn` at `from.at.x` (its lower corner's
/// height), searching up from `from.at.y` (a gap in from the sheet's start) in steps of
/// [`DROP_STEPS`]ths of its height (at least 0.5 mm), then [`HALVINGS`] halvings back down;
/// `None` if it only fits with its corner at `above` or higher.
fn drop(
    layout: &Layout,
    candidate: &Candidate,
    shape: &mut SPolygon,
    from: Spot,
    limits: &Limits,
    above: f64,
) -> Option<f64> {
    let (x, gap) = (from.at.x, from.at.y);
    let step = (candidate.turns[from.turn].size.y / DROP_STEPS).max(0.5);
    let collides = |shape: &mut SPolygon, y: f64| {
        let at = Spot {
            turn: from.turn,
            at: DVec2::new(x, y),
        };
        shape.transform_from(
            candidate.item.shape_cd(),
            &candidate.placement(at).compose(),
        );
        limits.query();
        layout.cde().detect_poly_collision(shape, &NoFilter)
    };
    let mut y = gap;
    if !collides(shape, y) {
        return Some(y);
    }
    loop {
        y += step;
        if y >= above {
            return None;
        }
        if !collides(shape, y) {
            break;
        }
    }
    // The last step collided and this one does not: the lowest place is between.
    let (mut low, mut high) = (y - step, y);
    for _ in 0..HALVINGS {
        let mid = 0.5 * (low + high);
        if collides(shape, mid) {
            low = mid;
        } else {
            high = mid;
        }
    }
    Some(high)
}

/// The item of piece `index`'s cut line `cut` moved by `-min`, grown by half the gap, to be
/// placed turned by any of `rotations` (radians; none: as it is).
fn item(index: usize, cut: &[DVec2], min: DVec2, gap: f64, rotations: &[f64]) -> Option<Arc<Item>> {
    let points: Vec<Point> = cut
        .iter()
        .map(|p| Point((p.x - min.x) as f32, (p.y - min.y) as f32))
        .collect();
    let shape = OriginalShape {
        shape: SPolygon::new(points).ok()?,
        pre_transform: DTransformation::empty(),
        modify_mode: ShapeModifyMode::Inflate,
        modify_config: ShapeModifyConfig {
            simplify_tolerance: Some(0.001),
            offset: (gap > 0.0).then_some((0.5 * gap) as f32),
            narrow_concavity_cutoff: None,
        },
    };
    let rotations = RotationRange::Discrete(rotations.iter().map(|&r| r as f32).collect());
    let allowed = AllowedOrientations::new(rotations, Vec::new()).ok()?;
    Item::new(index, index as u64, shape, allowed, None, surrogates())
        .ok()
        .map(Arc::new)
}

/// The pieces `free` as candidates, each in its `turns`: made on two threads, every other
/// piece on each (growing and simplifying an outline takes tens of milliseconds, and
/// nothing can be placed before they are all made).
fn candidates(
    free: &[usize],
    pieces: &[Piece],
    turns: &[Vec<f64>],
    gap: f64,
) -> Option<Vec<Candidate>> {
    let make = |parity: usize| -> Option<Vec<Candidate>> {
        free.iter()
            .skip(parity)
            .step_by(2)
            .map(|&i| candidate(i, &pieces[i], &turns[i], gap))
            .collect()
    };
    let (even, odd) = std::thread::scope(|scope| {
        let odd = scope.spawn(|| make(1));
        let even = make(0);
        // A panic there is a bug, not a refused outline: passed on, as one here would be.
        let odd = odd
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (even, odd)
    });
    let (mut even, mut odd) = (even?.into_iter(), odd?.into_iter());
    (0..free.len())
        .map(|k| if k % 2 == 0 { even.next() } else { odd.next() })
        .collect()
}

/// The piece as an item in the first of `turns`, and every turn as a rotation of it.
fn candidate(index: usize, piece: &Piece, turns: &[f64], gap: f64) -> Option<Candidate> {
    let first = *turns.first()?;
    let cut = super::layout::turned_cut(piece, first);
    let (first_min, _) = super::layout::extent(&cut);
    let rotations: Vec<f64> = turns.iter().map(|&angle| angle - first).collect();
    let item = item(index, &cut, first_min, gap, &rotations)?;
    let turns = turns
        .iter()
        .zip(rotations)
        .map(|(&angle, rotation)| {
            let (min, size) = super::layout::extent(&super::layout::turned_cut(piece, angle));
            // The first turn's cut line, its lower corner at the origin, turned on by the
            // difference about the origin: the same rotation of the piece less a move.
            Turn {
                angle,
                min,
                size,
                rotation: rotation as f32,
                corner: min - DVec2::from_angle(rotation).rotate(first_min),
            }
        })
        .collect();
    Some(Candidate {
        item,
        turns,
        area: super::polygon_area(&piece.cut),
    })
}

/// The sheet `width` wide and `length` long as a container, shrunk by half the gap.
fn sheet(width: f64, length: f64, gap: f64) -> Option<Container> {
    let rect = Rect::try_new(0.0, 0.0, width as f32, length as f32).ok()?;
    let shape = OriginalShape {
        shape: SPolygon::try_from(rect).ok()?,
        pre_transform: DTransformation::empty(),
        modify_mode: ShapeModifyMode::Deflate,
        modify_config: ShapeModifyConfig {
            simplify_tolerance: None,
            offset: (gap > 0.0).then_some((0.5 * gap) as f32),
            narrow_concavity_cutoff: None,
        },
    };
    Container::new(
        shape,
        Vec::new(),
        CDEConfig {
            item_surrogate_config: surrogates(),
        },
    )
    .ok()
}

/// The fail-fast surrogates jagua-rs's examples use.
fn surrogates() -> SPSurrogateConfig {
    SPSurrogateConfig {
        n_pole_limits: [(100, 0.0), (20, 0.75), (10, 0.90)],
        ff_pole_area_ratio: 0.05,
    }
}

/// The move of a piece's lower corner to `at`, as jagua-rs takes it.
fn translation(at: DVec2) -> DTransformation {
    DTransformation::new(0.0, (at.x as f32, at.y as f32))
}
