//! Outline points moved or smoothed by hand (paper 3.4: the user cleans up what automatic
//! smoothing leaves). An edit names a stitch-line point by its patch and cover vertex; its
//! change spreads along the run with a smooth falloff that vanishes at the run's corners, so
//! corners stay put. A seam has two sides that must sew together, so the same change is made
//! on the other side at the same fraction of the seam (in that side's own frame: along the
//! seam, out of the piece), and that side's change is then scaled until both sides keep the
//! share of their length they had: the seam's mismatch stays what it was before the edit.

use super::smooth::smooth_points;
use super::{EdgeKind, Piece, run_length, run_points};
use crate::segment::PatchId;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Half the length of outline a hand edit bends (mm along the run, less near its corners).
pub const EDIT_RADIUS_MM: f64 = 40.0;

/// One hand edit of a stitch line.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutlineEdit {
    /// The piece's patch.
    pub patch: PatchId,
    /// The cover vertex of the stitch-line point edited.
    pub vertex: u32,
    /// What is done there.
    pub change: OutlineChange,
}

/// What a hand edit does at its point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutlineChange {
    /// Moves the point by this much (mm, in the piece's frame before layout turns it).
    Move(DVec2),
    /// Smooths the outline about the point by this many Laplacian passes.
    Smooth(usize),
}

/// Adds `change` at `vertex` of `patch` to `edits`, folding it into an earlier edit of the same
/// kind at the same point (so one drag is one edit however many frames it takes).
pub fn add_edit(edits: &mut Vec<OutlineEdit>, patch: PatchId, vertex: u32, change: OutlineChange) {
    let earlier = edits
        .iter_mut()
        .find(|e| e.patch == patch && e.vertex == vertex);
    match (earlier.map(|e| &mut e.change), change) {
        (Some(OutlineChange::Move(total)), OutlineChange::Move(by)) => *total += by,
        (Some(OutlineChange::Smooth(total)), OutlineChange::Smooth(by)) => *total += by,
        _ => edits.push(OutlineEdit {
            patch,
            vertex,
            change,
        }),
    }
}

/// A run of one piece: `(piece, run)` indices.
type Side = (usize, usize);

/// Applies `edits` to the stitch lines of `pieces` (before layout): each bends its run, and
/// the other side of its seam follows. Edits naming no inner point of a run are skipped.
pub fn apply_edits(pieces: &mut [Piece], edits: &[OutlineEdit]) {
    if edits.is_empty() {
        return;
    }
    let base: Vec<Vec<DVec2>> = pieces.iter().map(|p| p.stitch.clone()).collect();
    let mut changes: Vec<Change> = Vec::new();
    for edit in edits {
        let Some((side, k)) = find(pieces, edit) else {
            continue;
        };
        let here = Frame::of(&run_of(pieces, side));
        let fraction = here.arc[k] / here.length;
        let own = bend(pieces, side, fraction, edit.change);
        Change::add(&mut changes, side, own, false);
        if let Some(other) = partner(pieces, side) {
            let there = Frame::of(&run_of(pieces, other));
            // The seam runs the other way round the other piece.
            let mapped = match edit.change {
                OutlineChange::Move(by) => {
                    let (along, out) = (by.dot(here.along), by.dot(here.out));
                    OutlineChange::Move(-along * there.along + out * there.out)
                }
                smooth => smooth,
            };
            let follow = bend(pieces, other, 1.0 - fraction, mapped);
            Change::add(&mut changes, other, follow, true);
        }
    }
    for change in &changes {
        change.place(pieces, &base, 1.0, 1.0);
    }
    // Per seam, the later side's following bends are scaled to match the earlier side; where
    // no scale of them can, the earlier side's whole change is scaled to match the later (a
    // side cannot lose length its partner cannot lose too).
    for change in &changes {
        let Some(other) = partner(pieces, change.side).filter(|&other| other < change.side) else {
            continue;
        };
        let Some(earlier) = changes.iter().find(|c| c.side == other) else {
            continue;
        };
        if !fit(pieces, &base, change, other, Part::Following) {
            fit(pieces, &base, earlier, change.side, Part::All);
        }
    }
}

/// What the edits do to one side: its own edits' bends, and the bends that follow edits of the
/// seam's other side (scaled to keep the seam matched), each point of the run moved by both.
struct Change {
    side: Side,
    own: Vec<DVec2>,
    follow: Vec<DVec2>,
}

impl Change {
    /// Adds a bend to `side`'s change (its own or a following one).
    fn add(changes: &mut Vec<Change>, side: Side, bend: Vec<DVec2>, follows: bool) {
        let i = match changes.iter().position(|c| c.side == side) {
            Some(i) => i,
            None => {
                let zero = vec![DVec2::ZERO; bend.len()];
                changes.push(Change {
                    side,
                    own: zero.clone(),
                    follow: zero,
                });
                changes.len() - 1
            }
        };
        let total = if follows {
            &mut changes[i].follow
        } else {
            &mut changes[i].own
        };
        total.iter_mut().zip(bend).for_each(|(t, b)| *t += b);
    }

    /// Puts the run's points at their place in `base` moved by `own` times its own bends and
    /// `follow` times the following ones.
    fn place(&self, pieces: &mut [Piece], base: &[Vec<DVec2>], own: f64, follow: f64) {
        let (p, r) = self.side;
        let run = pieces[p].runs[r];
        let n = pieces[p].stitch.len();
        for (k, (a, b)) in self.own.iter().zip(&self.follow).enumerate() {
            let i = (run.from + k) % n;
            pieces[p].stitch[i] = base[p][i] + *a * own + *b * follow;
        }
    }
}

/// The side whose edit is `edit`, and the point's index along its run (an inner point).
fn find(pieces: &[Piece], edit: &OutlineEdit) -> Option<(Side, usize)> {
    let p = pieces.iter().position(|p| p.patch == edit.patch)?;
    let piece = &pieces[p];
    let at = piece.vertices.iter().position(|&v| v == edit.vertex)?;
    let n = piece.stitch.len();
    piece.runs.iter().enumerate().find_map(|(r, run)| {
        let k = (at + n - run.from % n) % n;
        (k > 0 && k < run.to - run.from).then_some(((p, r), k))
    })
}

/// The points of a run.
fn run_of(pieces: &[Piece], (p, r): Side) -> Vec<DVec2> {
    run_points(&pieces[p].stitch, &pieces[p].runs[r]).collect()
}

/// The other side of a seam run: the run of the same seam on another piece along the same
/// cover edges (from this run's last vertex to its first). None for a hem.
fn partner(pieces: &[Piece], (p, r): Side) -> Option<Side> {
    let run = pieces[p].runs[r];
    if run.kind == EdgeKind::Hem {
        return None;
    }
    let ends = |piece: &Piece, run: &super::Run| {
        let n = piece.vertices.len();
        [piece.vertices[run.from % n], piece.vertices[run.to % n]]
    };
    let [first, last] = ends(&pieces[p], &run);
    pieces.iter().enumerate().find_map(|(q, piece)| {
        let s = piece.runs.iter().position(|other| {
            q != p && other.kind == run.kind && ends(piece, other) == [last, first]
        })?;
        Some((q, s))
    })
}

/// A run's frame: its arc length at every point, its length, the direction of its chord
/// (first to last point; for a closed run, first to its middle) and outward across it.
struct Frame {
    arc: Vec<f64>,
    length: f64,
    along: DVec2,
    out: DVec2,
}

impl Frame {
    fn of(points: &[DVec2]) -> Frame {
        let mut arc = vec![0.0];
        for w in points.windows(2) {
            arc.push(arc[arc.len() - 1] + w[0].distance(w[1]));
        }
        let length = arc[arc.len() - 1].max(f64::MIN_POSITIVE);
        let last = points[points.len() - 1];
        let chord = if points[0].distance(last) > 1e-6 * length {
            last - points[0]
        } else {
            points[points.len() / 2] - points[0]
        };
        let along = chord.normalize_or(DVec2::X);
        // Counter-clockwise outline: outward is to the right of the way it runs.
        Frame {
            arc,
            length,
            along,
            out: DVec2::new(along.y, -along.x),
        }
    }

    /// How much of a change at `fraction` of the run reaches each point: 1 there, easing to 0
    /// at [`EDIT_RADIUS_MM`] along the run or at its corner, whichever is nearer.
    fn falloff(&self, fraction: f64) -> Vec<f64> {
        let centre = fraction * self.length;
        let before = EDIT_RADIUS_MM.min(centre);
        let after = EDIT_RADIUS_MM.min(self.length - centre);
        let ease = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        self.arc
            .iter()
            .map(|&u| {
                let reach = if u <= centre { before } else { after };
                if reach <= 0.0 {
                    0.0
                } else {
                    ease(1.0 - (u - centre).abs() / reach)
                }
            })
            .collect()
    }
}

/// The change `change` at `fraction` of `side`'s run makes to each of its points.
fn bend(pieces: &[Piece], side: Side, fraction: f64, change: OutlineChange) -> Vec<DVec2> {
    let points = run_of(pieces, side);
    let weights = Frame::of(&points).falloff(fraction);
    match change {
        OutlineChange::Move(by) => weights.iter().map(|&w| by * w).collect(),
        OutlineChange::Smooth(passes) => {
            let mut smoothed = points.clone();
            smooth_points(&mut smoothed, passes);
            weights
                .iter()
                .zip(smoothed.iter().zip(&points))
                .map(|(&w, (s, p))| (*s - *p) * w)
                .collect()
        }
    }
}

/// Scales of a change tried when fitting, around 1 (the change as made).
const SCALES: [f64; 10] = [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0];

/// Which bends of a side [`fit`] scales.
#[derive(Clone, Copy, PartialEq)]
enum Part {
    /// Those following the other side's edits.
    Following,
    /// Its own and the following.
    All,
}

/// Scales `part` of `change` until its run keeps the share of its length that `other`'s
/// kept (bisection in the bracket nearest the bends as made). Without a bracket, leaves them
/// as made and returns false.
fn fit(
    pieces: &mut [Piece],
    base: &[Vec<DVec2>],
    change: &Change,
    other: Side,
    part: Part,
) -> bool {
    let share = |pieces: &[Piece], (p, r): Side| {
        run_length(&pieces[p].stitch, &pieces[p].runs[r])
            / run_length(&base[p], &pieces[p].runs[r]).max(f64::MIN_POSITIVE)
    };
    let target = share(pieces, other);
    let miss = |pieces: &mut [Piece], scale: f64| {
        let own = if part == Part::All { scale } else { 1.0 };
        change.place(pieces, base, own, scale);
        share(pieces, change.side) - target
    };
    let misses: Vec<f64> = SCALES.iter().map(|&k| miss(pieces, k)).collect();
    let bracket = (0..SCALES.len() - 1)
        .filter(|&i| misses[i] == 0.0 || misses[i].signum() != misses[i + 1].signum())
        .min_by(|&a, &b| {
            let off = |i: usize| (0.5 * (SCALES[i] + SCALES[i + 1]) - 1.0).abs();
            off(a).total_cmp(&off(b))
        });
    let Some(i) = bracket else {
        miss(pieces, 1.0);
        return false;
    };
    let (mut low, mut high) = (SCALES[i], SCALES[i + 1]);
    let below = misses[i].signum();
    for _ in 0..50 {
        let mid = 0.5 * (low + high);
        if miss(pieces, mid).signum() == below {
            low = mid;
        } else {
            high = mid;
        }
    }
    miss(pieces, 0.5 * (low + high));
    true
}
