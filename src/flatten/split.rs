//! Cutting the patches that cannot be flattened well: a patch whose best shrink-free pattern
//! stretches some edge past the stretch limit ([`super::Flattenability::TooCurved`]) is cut
//! in two along a short seam through its most curved region, the pieces are flattened again,
//! and this repeats while it helps, at most [`MAX_SPLITS_PER_PATCH`] times per patch.
//!
//! The most curved region is where the patch's Gaussian curvature (each inner vertex's angle
//! deficit) gathers: the deficits are smoothed over the patch by repeated averaging with the
//! neighbours, and the seam runs through the vertex where the smoothed value is largest, out to
//! the border on two sides: the nearest border vertex, then the border vertex that makes the
//! shortest seam for the border it splits off (a seam along a quarter of the border at least),
//! so a cap is halved rather than nicked.

use super::{Disk, FlattenError, FlattenOptions, PatchFlattenError, extract_patch, flatten};
use crate::mesh::{TriMesh, sorted_edge};
use crate::segment::edit::cut_along;
use crate::segment::{PatchId, Segmentation};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap, HashSet, VecDeque};

/// At most this many cuts are made into one patch of the segmentation given, counting the cuts
/// into the pieces cut from it.
pub const MAX_SPLITS_PER_PATCH: usize = 4;

/// A seam splits off at least this share of a patch's border, so neither piece is a sliver.
const MIN_BORDER_SHARE: f64 = 0.25;

/// One cut made by [`split_curved`].
#[derive(Clone, Debug, PartialEq)]
pub struct Cut {
    /// The patch cut; it keeps its id for the larger piece.
    pub patch: PatchId,
    /// The id of the piece cut off.
    pub piece: PatchId,
    /// The most stretched edge of the patch's pattern before the cut (2D / 3D length).
    pub before: f64,
    /// The most stretched edge of the two pieces' patterns after it.
    pub after: f64,
}

/// What [`split_curved`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitCurved {
    /// The segmentation with the too curved patches cut.
    pub segmentation: Segmentation,
    /// The cuts, in the order they were made.
    pub cuts: Vec<Cut>,
    /// The patches still too curved: no cut helped, or the cuts ran out.
    pub still_curved: Vec<PatchId>,
}

/// Cuts every too curved patch of `segmentation` on `cover` (judged with `options`, as
/// [`flatten`] judges it) in two, and the pieces again, while a cut lowers the most stretched
/// edge; every piece stays a disk. A patch whose pattern would fold over itself counts as
/// the most curved of all. Fails, naming them, when patches cannot be flattened for another
/// reason (not a disk, degenerate).
pub fn split_curved(
    cover: &TriMesh,
    segmentation: &Segmentation,
    options: &FlattenOptions,
) -> Result<SplitCurved, PatchFlattenError> {
    let mut segmentation = segmentation.clone();
    let patches = segmentation.patches(cover);
    // Per patch given, the cuts it and its pieces may still take; per piece, its patch given.
    let mut splits_left: HashMap<PatchId, usize> = patches
        .iter()
        .map(|p| (p.id, MAX_SPLITS_PER_PATCH))
        .collect();
    let mut root: HashMap<PatchId, PatchId> = patches.iter().map(|p| (p.id, p.id)).collect();
    // The most stretched edge of each patch whose pattern is known and still holds.
    let mut stretch: HashMap<PatchId, f64> = HashMap::new();
    let mut queue: VecDeque<PatchId> = patches.iter().map(|p| p.id).collect();
    let (mut cuts, mut still_curved, mut failures) = (Vec::new(), Vec::new(), Vec::new());
    while let Some(id) = queue.pop_front() {
        let before = match stretch.get(&id) {
            Some(&s) => s,
            None => match worst_stretch(cover, &segmentation, id, options) {
                Ok(s) => s,
                Err(why) => {
                    failures.push((id.0, why));
                    continue;
                }
            },
        };
        if before <= options.stretch_limit {
            continue;
        }
        let given = root[&id];
        let cut = (splits_left[&given] > 0)
            .then(|| try_cut(cover, &segmentation, id, before, options))
            .flatten();
        let Some((next, piece, pieces_stretch)) = cut else {
            still_curved.push(id);
            continue;
        };
        *splits_left.entry(given).or_default() -= 1;
        root.insert(piece, given);
        stretch.insert(id, pieces_stretch[0]);
        stretch.insert(piece, pieces_stretch[1]);
        cuts.push(Cut {
            patch: id,
            piece,
            before,
            after: pieces_stretch[0].max(pieces_stretch[1]),
        });
        segmentation = next;
        queue.push_back(id);
        queue.push_back(piece);
    }
    if !failures.is_empty() {
        return Err(PatchFlattenError { failures });
    }
    still_curved.sort_unstable();
    Ok(SplitCurved {
        segmentation,
        cuts,
        still_curved,
    })
}

/// The most stretched edge of patch `id`'s pattern; infinite when the pattern would fold over
/// itself (the most curved patches of all), so that it is cut too.
fn worst_stretch(
    cover: &TriMesh,
    segmentation: &Segmentation,
    id: PatchId,
    options: &FlattenOptions,
) -> Result<f64, FlattenError> {
    let patch = segmentation.patch(cover, id).ok_or(FlattenError::Empty)?;
    let (mesh, _) = extract_patch(cover, &patch);
    match flatten(&mesh, options) {
        Ok(flat) => Ok(flat.report.max_ratio),
        Err(FlattenError::Unsewable { .. }) => Ok(f64::INFINITY),
        Err(why) => Err(why),
    }
}

/// Cuts patch `id` through its most curved region; returns the new segmentation, the new
/// piece's id and the two pieces' most stretched edges (the patch's, the piece's), or `None`
/// when no cut can be made or the cut does not lower the stretch below `before`.
fn try_cut(
    cover: &TriMesh,
    segmentation: &Segmentation,
    id: PatchId,
    before: f64,
    options: &FlattenOptions,
) -> Option<(Segmentation, PatchId, [f64; 2])> {
    let patch = segmentation.patch(cover, id)?;
    let (mesh, global) = extract_patch(cover, &patch);
    let seam: HashSet<[u32; 2]> = curved_seam(&Disk::new(&mesh).ok()?)?
        .into_iter()
        .map(|[a, b]| sorted_edge(global[a as usize], global[b as usize]))
        .collect();
    let next = cut_along(cover, segmentation, &seam).ok()?;
    let piece = PatchId(segmentation.next_free_id());
    let kept = worst_stretch(cover, &next, id, options).ok()?;
    let cut_off = worst_stretch(cover, &next, piece, options).ok()?;
    (kept.max(cut_off) < before).then_some((next, piece, [kept, cut_off]))
}

/// The seam (edges in the disk's own vertex ids) from the border through the disk's most
/// curved vertex back to the border; `None` when the disk has no inner vertex or no second
/// way out.
fn curved_seam(disk: &Disk) -> Option<Vec<[u32; 2]>> {
    let n = disk.positions.len();
    let mut neighbours: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
    for (&[a, b], &length) in disk.edges.iter().zip(&disk.lengths) {
        neighbours[a as usize].push((b, length));
        neighbours[b as usize].push((a, length));
    }
    let mut border = vec![false; n];
    disk.boundary
        .iter()
        .for_each(|&v| border[v as usize] = true);
    let centre = most_curved(disk, &neighbours, &border)?;
    let first = ways_out(centre, &neighbours, &border, &[]);
    let (start, _) = disk
        .boundary
        .iter()
        .filter_map(|&b| first.distance(b).map(|d| (b, d)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let path = first.path(start);
    let blocked: Vec<u32> = path.iter().copied().filter(|&v| v != centre).collect();
    let second = ways_out(centre, &neighbours, &border, &blocked);
    let along = BorderArcs::new(disk);
    let (end, _) = disk
        .boundary
        .iter()
        .filter_map(|&b| {
            let share = along.share_between(start, b);
            let d = second.distance(b)?;
            (share >= MIN_BORDER_SHARE).then_some((b, d / share))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let mut seam: Vec<u32> = path;
    seam.reverse();
    seam.extend(second.path(end).into_iter().skip(1));
    Some(seam.windows(2).map(|w| sorted_edge(w[0], w[1])).collect())
}

/// The inner vertex where the angle deficits, smoothed over the disk, are largest.
fn most_curved(disk: &Disk, neighbours: &[Vec<(u32, f64)>], border: &[bool]) -> Option<u32> {
    let n = disk.positions.len();
    let mut angles = vec![0.0; n];
    for (face, tri) in disk.faces.iter().zip(&disk.local) {
        for k in 0..3 {
            let (a, b) = (tri[(k + 1) % 3] - tri[k], tri[(k + 2) % 3] - tri[k]);
            angles[face[k] as usize] += a.perp_dot(b).atan2(a.dot(b)).abs();
        }
    }
    let mut curvature: Vec<f64> = (0..n)
        .map(|v| {
            if border[v] {
                0.0
            } else {
                std::f64::consts::TAU - angles[v]
            }
        })
        .collect();
    // Smoothing over about half the disk's depth spreads a point's curvature over the region
    // it bends, so the seam goes through the region's middle rather than one spiky vertex.
    let deepest = disk
        .depths(&disk.neighbours())
        .into_iter()
        .max()
        .unwrap_or(0);
    for _ in 0..deepest.div_ceil(2) {
        curvature = (0..n)
            .map(|v| {
                let around: f64 = neighbours[v]
                    .iter()
                    .map(|&(w, _)| curvature[w as usize])
                    .sum();
                (curvature[v] + around) / (1 + neighbours[v].len()) as f64
            })
            .collect();
    }
    (0..n as u32)
        .filter(|&v| !border[v as usize])
        .max_by(|&a, &b| {
            curvature[a as usize]
                .total_cmp(&curvature[b as usize])
                .then(b.cmp(&a))
        })
}

/// Shortest paths from one vertex through inner vertices (border vertices end a path, and
/// `blocked` vertices are not entered).
struct WaysOut {
    distance: Vec<f64>,
    previous: Vec<u32>,
}

impl WaysOut {
    /// The distance to `v`, if it can be reached.
    fn distance(&self, v: u32) -> Option<f64> {
        let d = self.distance[v as usize];
        d.is_finite().then_some(d)
    }

    /// The vertices of the path from the start to `v`, the start first.
    fn path(&self, v: u32) -> Vec<u32> {
        let mut path = vec![v];
        let mut at = v;
        while self.previous[at as usize] != u32::MAX {
            at = self.previous[at as usize];
            path.push(at);
        }
        path.reverse();
        path
    }
}

/// A heap entry: a tentative distance (smallest first) and its vertex.
#[derive(PartialEq)]
struct Entry(f64, u32);

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Dijkstra from `start` on edge lengths, see [`WaysOut`].
fn ways_out(
    start: u32,
    neighbours: &[Vec<(u32, f64)>],
    border: &[bool],
    blocked: &[u32],
) -> WaysOut {
    let n = neighbours.len();
    let mut distance = vec![f64::INFINITY; n];
    let mut previous = vec![u32::MAX; n];
    let mut closed = vec![false; n];
    blocked.iter().for_each(|&v| closed[v as usize] = true);
    let mut heap = BinaryHeap::from([Entry(0.0, start)]);
    distance[start as usize] = 0.0;
    while let Some(Entry(d, v)) = heap.pop() {
        if closed[v as usize] {
            continue;
        }
        closed[v as usize] = true;
        if border[v as usize] && v != start {
            continue;
        }
        for &(w, length) in &neighbours[v as usize] {
            let next = d + length;
            if !closed[w as usize] && next < distance[w as usize] {
                distance[w as usize] = next;
                previous[w as usize] = v;
                heap.push(Entry(next, w));
            }
        }
    }
    WaysOut { distance, previous }
}

/// Positions along the disk's border loop, by length, for the share of border between two of
/// its vertices.
struct BorderArcs {
    at: HashMap<u32, f64>,
    perimeter: f64,
}

impl BorderArcs {
    fn new(disk: &Disk) -> Self {
        let position = |v: u32| disk.positions[v as usize];
        let mut at = HashMap::with_capacity(disk.boundary.len());
        let mut run = 0.0;
        for (i, &v) in disk.boundary.iter().enumerate() {
            at.insert(v, run);
            let next = disk.boundary[(i + 1) % disk.boundary.len()];
            run += position(v).distance(position(next));
        }
        BorderArcs { at, perimeter: run }
    }

    /// The shorter of the two border arcs between `a` and `b`, as a share of the perimeter.
    fn share_between(&self, a: u32, b: u32) -> f64 {
        let arc = (self.at[&a] - self.at[&b]).abs() / self.perimeter;
        arc.min(1.0 - arc)
    }
}
