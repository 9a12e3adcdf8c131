//! Lays the pieces out on a sheet of a given width, as a cutter lays them on fabric: each
//! piece turned as the fabric's grain allows (its grain line along the selvage; on a fabric
//! without grain, its smallest enclosing rectangle upright), then placed largest first where
//! its top ends lowest on the skyline of what is already placed (bottom-left skyline packing
//! of the rectangles; without grain each is tried both ways round). Where asked, the cut
//! lines are then nested ([`super::nest`]) and the shorter layout kept. A [`Layout`] records
//! where the pieces went, so the same pieces can go there again ([`keep`]), and a
//! [`LayoutCache`] keeps layouts by the [`key`] of what they laid out.

use super::grain::GrainRule;
use super::nest::Nested;
use super::{PatternError, PatternOptions, Piece};
use crate::segment::PatchId;
use geo::MinimumRotatedRect;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// Places `pieces` (turning and moving them) and returns the sheet used (the given width and
/// the length needed) and, where the nesting ran, how it went. Each piece is turned as `options.grain` allows; pieces placed by hand
/// stay where they were put. The bounding rectangles are packed first (the skyline); when
/// `options.nest_seconds` is positive the cut lines are then nested ([`super::nest`]) and the
/// shorter of the two layouts is kept. `progress` hears the nesting's progress (see
/// [`super::nest::nest`]).
/// `uprights` holds each piece's [`upright_angle`] (taken before hand edits of its outline, so
/// an edit does not turn the piece).
pub fn lay_out(
    pieces: &mut [Piece],
    uprights: &[f64],
    options: &PatternOptions,
    progress: &mut dyn FnMut(f64, f64) -> bool,
) -> Result<(DVec2, Option<super::nest::Nested>), PatternError> {
    let gap = options.gap_mm;
    let room = options.sheet_width_mm - 2.0 * gap;
    let rule = options.grain;
    // Each piece's turns, the skyline's first (for a free fabric, its smallest enclosing
    // rectangle upright, or a quarter from that when it is too wide that way).
    let turns: Vec<Vec<f64>> = pieces
        .iter()
        .zip(uprights)
        .map(|(piece, &upright)| match rule {
            GrainRule::Free => {
                let mut turns = vec![
                    -upright,
                    FRAC_PI_2 - upright,
                    PI - upright,
                    -FRAC_PI_2 - upright,
                ];
                if turned_size(piece, turns[0]).x > room {
                    turns.swap(0, 1);
                }
                turns.extend(rule.turns(piece.grain));
                turns
            }
            _ => rule.turns(piece.grain),
        })
        .collect();
    // The first piece too wide for the sheet in every turn it may take (patch, width,
    // height), and the sheet every piece would fit.
    let mut too_wide: Option<(u32, f64, f64)> = None;
    let mut needed = 0.0f64;
    // The turns the skyline tries (the first, and for a free fabric a quarter from it), so
    // that every piece the check lets through has a place on the skyline.
    let tried = if rule == GrainRule::Free { 2 } else { 1 };
    // Each piece's bounding box in each of its turns, before any is placed.
    let sizes: Vec<Vec<DVec2>> = pieces
        .iter()
        .zip(&turns)
        .map(|(piece, turns)| turns.iter().map(|&t| turned_size(piece, t)).collect())
        .collect();
    for (piece, sizes) in pieces.iter().zip(&sizes) {
        let sizes = &sizes[..tried];
        let narrowest = sizes.iter().map(|s| s.x).fold(f64::INFINITY, f64::min);
        needed = needed.max(narrowest + 2.0 * gap);
        if narrowest > room && too_wide.is_none() {
            too_wide = Some((piece.patch.0, narrowest, sizes[0].y));
        }
    }
    if let Some((patch, width, height)) = too_wide {
        return Err(PatternError::TooWide {
            patch,
            width,
            height,
            sheet: options.sheet_width_mm,
            needed: needed.ceil(),
        });
    }
    let mut pinned = vec![false; pieces.len()];
    for placement in &options.placements {
        let Some(i) = pieces.iter().position(|p| p.patch == placement.patch) else {
            continue;
        };
        let angle = rule.nearest_turn(pieces[i].grain, placement.angle);
        turn(&mut pieces[i], angle);
        let (min, size) = extent(&pieces[i].cut);
        let centre = min + 0.5 * size;
        // Its centre where it was put, but the whole piece on the sheet.
        let lowest = DVec2::splat(gap) + 0.5 * size;
        let highest = DVec2::new(gap + room - 0.5 * size.x, f64::INFINITY);
        let at = placement.centre.clamp(lowest, highest.max(lowest));
        shift(&mut pieces[i], at - centre);
        pinned[i] = true;
    }
    let mut packed = pieces.to_vec();
    let mut sheet = skyline(&mut packed, &turns, &pinned, options);
    // No layout is shorter than the tallest piece in its lowest turn: where the skyline is
    // that already (a wide sheet, every piece in one row), nesting cannot help.
    let floor = sizes
        .iter()
        .zip(&pinned)
        .filter(|(_, pinned)| !**pinned)
        .map(|(sizes, _)| sizes.iter().map(|s| s.y).fold(f64::INFINITY, f64::min))
        .fold(0.0, f64::max)
        + 2.0 * gap;
    let mut report = None;
    if options.nest_seconds > 0.0 && sheet.y > floor + 1e-6 {
        let mut nested = pieces.to_vec();
        report = super::nest::nest(&mut nested, &turns, &pinned, options, progress);
        if let Some(done) = &report
            && done.sheet_mm.y <= sheet.y + 1e-9
        {
            packed = nested;
            sheet = done.sheet_mm;
        }
    }
    pieces.clone_from_slice(&packed);
    Ok((sheet, report))
}

/// The skyline layout: the pieces not `pinned` largest first, each in the first of its
/// `turns` (a quarter from it too, for a free fabric), where its top ends lowest on the
/// skyline of what is already placed, leftmost on ties; the skyline rises over the pinned
/// pieces, so the others go around them.
fn skyline(
    pieces: &mut [Piece],
    turns: &[Vec<f64>],
    pinned: &[bool],
    options: &PatternOptions,
) -> DVec2 {
    let gap = options.gap_mm;
    let room = options.sheet_width_mm - 2.0 * gap;
    let mut skyline = Skyline::new(room);
    for piece in pieces
        .iter()
        .zip(pinned)
        .filter(|(_, p)| **p)
        .map(|(piece, _)| piece)
    {
        let (min, size) = extent(&piece.cut);
        // In the skyline's frame (the sheet less its margin), with a gap on either side.
        skyline.raise(min.x - 2.0 * gap, size.x + 2.0 * gap, min.y + size.y);
    }
    for (i, piece) in pieces.iter_mut().enumerate() {
        if !pinned[i] {
            turn(piece, turns[i][0]);
        }
    }
    let mut order: Vec<usize> = (0..pieces.len()).filter(|&i| !pinned[i]).collect();
    let area = |i: usize| {
        let size = extent(&pieces[i].cut).1;
        size.x * size.y
    };
    order.sort_by(|&a, &b| area(b).total_cmp(&area(a)).then(a.cmp(&b)));
    let quarter_too = options.grain == GrainRule::Free;
    for i in order {
        let upright = extent(&pieces[i].cut).1;
        let turned = DVec2::new(upright.y, upright.x);
        let best = [(upright, false), (turned, true)]
            .into_iter()
            .filter(|&(_, quarter)| quarter_too || !quarter)
            .filter(|(size, _)| size.x <= room)
            .filter_map(|(size, turn)| skyline.lowest(size).map(|(x, y)| (x, y, size, turn)))
            .min_by(|a, b| {
                (a.1 + a.2.y)
                    .total_cmp(&(b.1 + b.2.y))
                    .then(a.0.total_cmp(&b.0))
            });
        let Some((x, y, size, quarter)) = best else {
            continue; // every piece fits in its first turn: checked above
        };
        if quarter {
            turn(&mut pieces[i], FRAC_PI_2);
        }
        let min = extent(&pieces[i].cut).0;
        let offset = DVec2::new(gap + x, gap + y) - min;
        shift(&mut pieces[i], offset);
        skyline.place(x, size + DVec2::splat(gap));
    }
    let top = pieces
        .iter()
        .map(|p| {
            let (min, size) = extent(&p.cut);
            min.y + size.y
        })
        .fold(0.0, f64::max);
    DVec2::new(options.sheet_width_mm, top + gap)
}

/// A piece's cut line turned by `angle` about the origin.
pub(super) fn turned_cut(piece: &Piece, angle: f64) -> Vec<DVec2> {
    let by = DVec2::from_angle(angle);
    piece.cut.iter().map(|&p| by.rotate(p)).collect()
}

/// The size of a piece's cut line's bounding box once turned by `angle`.
fn turned_size(piece: &Piece, angle: f64) -> DVec2 {
    extent(&turned_cut(piece, angle)).1
}

/// Where a pattern's pieces lie: each piece's turn and shift from its own frame, the sheet,
/// and how the nesting went. Enough to lay the same pieces out again just so, without a new
/// search: a layout a time limit cut short comes back as it was, not as another.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    /// The sheet used (mm).
    pub sheet_mm: DVec2,
    /// Where each piece lies.
    pub places: Vec<Place>,
    /// How the nesting went, where it ran.
    pub nesting: Option<Nested>,
}

/// Where one piece lies: turned from its own frame, then shifted.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Place {
    /// The piece's patch.
    pub patch: PatchId,
    /// Its turn (radians, counter-clockwise).
    pub turn: f64,
    /// Its shift after the turn (mm).
    pub shift: DVec2,
}

impl Layout {
    /// Whether this layout can place `pieces` on a sheet `width` wide: one place per piece,
    /// and every number finite. A layout read back from a file for other pieces is not.
    pub fn fits(&self, pieces: &[Piece], width: f64) -> bool {
        let mut patches: Vec<PatchId> = self.places.iter().map(|p| p.patch).collect();
        let mut wanted: Vec<PatchId> = pieces.iter().map(|p| p.patch).collect();
        patches.sort_unstable();
        wanted.sort_unstable();
        patches == wanted
            && self.sheet_mm.x == width
            && self.sheet_mm.is_finite()
            && self
                .places
                .iter()
                .all(|p| p.turn.is_finite() && p.shift.is_finite())
    }
}

/// Layouts made before, found by the key of what they laid out ([`key`]): the CLI keeps the
/// last one beside the design, so that exporting the same pattern again (as SVG, then PDF)
/// lays it out the same way, at once.
pub trait LayoutCache {
    /// The layout made for `key`, if it is known (one that does not fit the pieces,
    /// [`Layout::fits`], is not taken: they are laid out anew and [`LayoutCache::put`]).
    fn get(&mut self, key: u64) -> Option<Layout>;
    /// Remembers the layout made for `key`.
    fn put(&mut self, key: u64, layout: &Layout);
}

/// What a layout depends on, hashed: the pieces' cut lines, grain lines and upright turns as
/// the layout gets them, and the options it reads (sheet, gap, grain rule, hand placements,
/// the nesting's time and seed). The same pieces and options give the same key.
pub fn key(pieces: &[Piece], uprights: &[f64], options: &PatternOptions) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut hash = std::hash::DefaultHasher::new();
    let mut floats = |values: &[f64]| values.iter().for_each(|v| v.to_bits().hash(&mut hash));
    for (piece, &upright) in pieces.iter().zip(uprights) {
        floats(&[piece.patch.0 as f64, upright, piece.grain.x, piece.grain.y]);
        piece.cut.iter().for_each(|p| floats(&[p.x, p.y]));
    }
    floats(&[
        options.sheet_width_mm,
        options.gap_mm,
        options.nest_seconds,
        options.grain as u8 as f64,
    ]);
    for p in &options.placements {
        floats(&[p.patch.0 as f64, p.centre.x, p.centre.y, p.angle]);
    }
    options.nest_seed.hash(&mut hash);
    hash.finish()
}

/// Places `pieces` as the same pieces are placed in `like` (same turn and shift): for a
/// pattern remade while an outline is being dragged, nothing moves under the pointer; for a
/// layout made before, the pieces go back where they were. Returns the sheet used: `like`'s,
/// longer if a piece now reaches past it.
pub fn keep(pieces: &mut [Piece], like: &Layout, gap: f64) -> DVec2 {
    for piece in pieces.iter_mut() {
        if let Some(place) = like.places.iter().find(|p| p.patch == piece.patch) {
            turn(piece, place.turn);
            shift(piece, place.shift);
        }
    }
    let top = pieces
        .iter()
        .map(|p| {
            let (min, size) = extent(&p.cut);
            min.y + size.y + gap
        })
        .fold(like.sheet_mm.y, f64::max);
    DVec2::new(like.sheet_mm.x, top)
}

/// The top edge of what has been placed, as steps across the sheet: `(x, width, height)`.
struct Skyline {
    steps: Vec<(f64, f64, f64)>,
    width: f64,
}

impl Skyline {
    fn new(width: f64) -> Self {
        Skyline {
            steps: vec![(0.0, width, 0.0)],
            width,
        }
    }

    /// Where a box of `size` rests lowest: the left end of some step, and the height there.
    fn lowest(&self, size: DVec2) -> Option<(f64, f64)> {
        self.steps
            .iter()
            .map(|&(x, _, _)| x)
            .filter(|&x| x + size.x <= self.width + 1e-9)
            .map(|x| (x, self.height_over(x, size.x)))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)))
    }

    /// The highest step under `[x, x + width]`.
    fn height_over(&self, x: f64, width: f64) -> f64 {
        self.steps
            .iter()
            .filter(|&&(sx, sw, _)| sx < x + width - 1e-9 && sx + sw > x + 1e-9)
            .map(|&(_, _, h)| h)
            .fold(0.0, f64::max)
    }

    /// Raises the skyline over `[x, x + size.x]` to the top of a box placed there.
    fn place(&mut self, x: f64, size: DVec2) {
        let top = self.height_over(x, size.x) + size.y;
        self.raise(x, size.x, top);
    }

    /// Raises the skyline over `[x, x + width]` to `top` (where it is lower).
    fn raise(&mut self, x: f64, width: f64, top: f64) {
        let top = top.max(self.height_over(x, width));
        let x = x.max(0.0);
        let end = (x + width).min(self.width);
        if end <= x {
            return;
        }
        let mut steps = Vec::with_capacity(self.steps.len() + 2);
        for &(sx, sw, h) in &self.steps {
            let se = sx + sw;
            if se <= x || sx >= end {
                steps.push((sx, sw, h));
                continue;
            }
            if sx < x {
                steps.push((sx, x - sx, h));
            }
            if se > end {
                steps.push((end, se - end, h));
            }
        }
        steps.push((x, end - x, top));
        steps.sort_by(|a, b| a.0.total_cmp(&b.0));
        self.steps = steps;
    }
}

/// The angle of the long side of an outline's smallest enclosing rectangle: the layout turns
/// a piece by minus this, so that side lies across the sheet.
pub fn upright_angle(outline: &[DVec2]) -> f64 {
    let points: geo::MultiPoint<f64> = outline
        .iter()
        .map(|p| geo::point!(x: p.x, y: p.y))
        .collect();
    let Some(rect) = points.minimum_rotated_rect() else {
        return 0.0;
    };
    let c: Vec<DVec2> = rect
        .exterior()
        .coords()
        .map(|c| DVec2::new(c.x, c.y))
        .collect();
    if c.len() < 3 {
        return 0.0;
    }
    let (a, b) = (c[1] - c[0], c[2] - c[1]);
    let long = if a.length() >= b.length() { a } else { b };
    long.y.atan2(long.x)
}

/// Turns a piece about the origin by `angle` (counter-clockwise), keeping count of its turn.
pub(super) fn turn(piece: &mut Piece, angle: f64) {
    let by = DVec2::from_angle(angle);
    transform(piece, |p| by.rotate(p));
    piece.turn += angle;
    piece.shift = by.rotate(piece.shift);
}

/// Moves a piece by `by`, keeping count of its shift.
pub(super) fn shift(piece: &mut Piece, by: DVec2) {
    transform(piece, |p| p + by);
    piece.shift += by;
}

/// Moves every point of a piece by `f` (a rotation or a translation; notch directions turn
/// with it).
fn transform(piece: &mut Piece, f: impl Fn(DVec2) -> DVec2) {
    let origin = f(DVec2::ZERO);
    for p in piece.stitch.iter_mut().chain(piece.cut.iter_mut()) {
        *p = f(*p);
    }
    for notch in &mut piece.notches {
        notch.at = f(notch.at);
        notch.outward = (f(notch.outward) - origin).normalize_or_zero();
    }
    piece.grain = (f(piece.grain) - origin).normalize_or_zero();
    piece.grain_line = piece.grain_line.map(&f);
    for label in &mut piece.labels {
        label.at = f(label.at);
    }
}

/// The lower corner and the size of a point set's bounding box.
pub fn extent(points: &[DVec2]) -> (DVec2, DVec2) {
    let min = points.iter().copied().fold(DVec2::INFINITY, DVec2::min);
    let max = points.iter().copied().fold(DVec2::NEG_INFINITY, DVec2::max);
    (min, max - min)
}
