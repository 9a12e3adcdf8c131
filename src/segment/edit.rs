//! Hand editing of a segmentation, as the window's draw and erase tools call it: draw a seam
//! along a stroke of surface points, erase a seam (undo and redo: [`crate::document`]). An edit that would leave a
//! patch that is not a disk is refused with the reason, and the segmentation stays as it was.

use super::symmetry::Mirror;
use super::{PatchId, SeamId, SegmentError, Segmentation, face_adjacency, seams, validate};
use crate::mesh::{TriMesh, sorted_edge};
use glam::Vec3;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};

/// Why an edit was refused.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EditError {
    /// The stroke has fewer than two points.
    #[error("a seam needs a stroke of at least two points")]
    ShortStroke,
    /// The stroke's path cuts no patch in two (it ends inside a patch, or runs along seams).
    #[error("the stroke does not cut a patch in two: close it, or run it from seam to seam")]
    NoSplit,
    /// No such seam.
    #[error("there is no seam {0:?}")]
    NoSuchSeam(SeamId),
    /// Nothing to erase.
    #[error("there is no seam to erase")]
    NoSeam,
    /// The edit would break the disk rule.
    #[error("refused: {0}")]
    Invalid(#[from] SegmentError),
}

/// Draws a seam along `stroke` (points on or near the surface): each point snaps to its nearest
/// vertex, consecutive vertices are joined by the shortest edge path, and every patch that
/// the path cuts into pieces is split, the largest piece keeping the patch's id.
pub fn draw_seam(
    mesh: &TriMesh,
    segmentation: &Segmentation,
    stroke: &[Vec3],
) -> Result<Segmentation, EditError> {
    if stroke.len() < 2 {
        return Err(EditError::ShortStroke);
    }
    let graph = EdgeGraph::new(mesh);
    let snapped: Vec<u32> = stroke.iter().map(|&p| nearest_vertex(mesh, p)).collect();
    let mut cut: HashSet<[u32; 2]> = HashSet::new();
    for pair in snapped.windows(2) {
        for edge in graph.shortest_path(mesh, pair[0], pair[1]) {
            cut.insert(edge);
        }
    }
    cut_along(mesh, segmentation, &cut)
}

/// Cuts along the mesh edges `cut` (each `[low, high]`): every patch they cut into pieces is
/// split, the largest piece keeping the patch's id; refused when no patch is cut in two or a
/// piece would not be a disk.
pub fn cut_along(
    mesh: &TriMesh,
    segmentation: &Segmentation,
    cut: &HashSet<[u32; 2]>,
) -> Result<Segmentation, EditError> {
    let split = split_by_cut(mesh, segmentation, cut);
    if split.patches(mesh).len() == segmentation.patches(mesh).len() {
        return Err(EditError::NoSplit);
    }
    validate(mesh, &split)?;
    Ok(split)
}

/// Erases a seam: the two patches it joins become one (the smaller id stays).
pub fn erase_seam(
    mesh: &TriMesh,
    segmentation: &Segmentation,
    seam: SeamId,
) -> Result<Segmentation, EditError> {
    let all = seams(mesh, segmentation);
    let found = all
        .iter()
        .find(|s| s.id == seam)
        .ok_or(EditError::NoSuchSeam(seam))?;
    let [keep, gone] = found.patches;
    let merged = Segmentation {
        labels: segmentation
            .labels
            .iter()
            .map(|&l| if l == gone { keep } else { l })
            .collect(),
    };
    validate(mesh, &merged)?;
    Ok(merged)
}

/// The seam nearest to the point `p` and its distance, for picking a seam with the mouse.
pub fn seam_near(mesh: &TriMesh, segmentation: &Segmentation, p: Vec3) -> Option<(SeamId, f32)> {
    let distance = |[a, b]: [u32; 2]| {
        let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
        let t = ((p - pa).dot(pb - pa) / (pb - pa).length_squared().max(f32::MIN_POSITIVE))
            .clamp(0.0, 1.0);
        (pa + t * (pb - pa) - p).length()
    };
    seams(mesh, segmentation)
        .into_iter()
        .map(|s| {
            (
                s.edges
                    .iter()
                    .map(|&e| distance(e))
                    .fold(f32::INFINITY, f32::min),
                s.id,
            )
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(distance, id)| (id, distance))
}

/// Draws a seam along `stroke` and, given a mirror, along the stroke's mirror image too (a
/// stroke that is its own mirror image is drawn once).
pub fn draw_seam_mirrored(
    mesh: &TriMesh,
    segmentation: &Segmentation,
    stroke: &[Vec3],
    mirror: Option<&Mirror>,
) -> Result<Segmentation, EditError> {
    let drawn = draw_seam(mesh, segmentation, stroke)?;
    let Some(mirror) = mirror else {
        return Ok(drawn);
    };
    let image: Vec<Vec3> = stroke.iter().map(|&p| mirror.reflect(p)).collect();
    match draw_seam(mesh, &drawn, &image) {
        Err(EditError::NoSplit) => Ok(drawn),
        other => other,
    }
}

/// Erases the seam nearest `p` and, given a mirror, the seam nearest its mirror image (when
/// that is as near: not the same seam crossing the plane).
pub fn erase_seam_mirrored(
    mesh: &TriMesh,
    segmentation: &Segmentation,
    p: Vec3,
    mirror: Option<&Mirror>,
) -> Result<Segmentation, EditError> {
    let (seam, distance) = seam_near(mesh, segmentation, p).ok_or(EditError::NoSeam)?;
    let erased = erase_seam(mesh, segmentation, seam)?;
    let Some(mirror) = mirror else {
        return Ok(erased);
    };
    match seam_near(mesh, &erased, mirror.reflect(p)) {
        Some((twin, twin_distance)) if twin_distance <= 2.0 * distance + MIRROR_PICK_SLACK_MM => {
            erase_seam(mesh, &erased, twin)
        }
        _ => Ok(erased),
    }
}

/// How much farther than the picked seam its mirror twin may lie and still be picked.
const MIRROR_PICK_SLACK_MM: f32 = 1.0;

/// Pieces cut off a patch with fewer faces than this share of its largest piece stay in it.
const MIN_PIECE_SHARE: f32 = 0.02;

/// Relabels so that faces separated by `cut` edges (or by existing seams) are in different
/// patches: each old patch's largest piece keeps its id, the other pieces get new ids, except
/// scraps (under [`MIN_PIECE_SHARE`] of the largest piece), which stay with the patch.
fn split_by_cut(
    mesh: &TriMesh,
    segmentation: &Segmentation,
    cut: &HashSet<[u32; 2]>,
) -> Segmentation {
    let adjacency = face_adjacency(mesh);
    let n = mesh.faces.len();
    let mut piece = vec![u32::MAX; n];
    let mut sizes: Vec<(PatchId, usize)> = Vec::new();
    for start in 0..n {
        if piece[start] != u32::MAX {
            continue;
        }
        let id = sizes.len() as u32;
        let label = segmentation.labels[start];
        let mut count = 0;
        let mut stack = vec![start as u32];
        piece[start] = id;
        while let Some(f) = stack.pop() {
            count += 1;
            let face = mesh.faces[f as usize];
            for (i, &g) in adjacency[f as usize].iter().enumerate() {
                let edge = sorted_edge(face[i], face[(i + 1) % 3]);
                if g != u32::MAX
                    && piece[g as usize] == u32::MAX
                    && segmentation.labels[g as usize] == label
                    && !cut.contains(&edge)
                {
                    piece[g as usize] = id;
                    stack.push(g);
                }
            }
        }
        sizes.push((label, count));
    }
    // The largest piece of each patch keeps the patch's id.
    let mut keeper: HashMap<PatchId, u32> = HashMap::new();
    for (id, &(label, count)) in sizes.iter().enumerate() {
        let best = keeper.entry(label).or_insert(id as u32);
        if count > sizes[*best as usize].1 {
            *best = id as u32;
        }
    }
    let mut next = segmentation.next_free_id();
    let mut new_id: HashMap<u32, PatchId> = HashMap::new();
    for (id, &(label, count)) in sizes.iter().enumerate() {
        let keeper_size = sizes[keeper[&label] as usize].1;
        // A scrap cut off where the stroke ran close to a seam stays with its patch.
        let scrap = (count as f32) < MIN_PIECE_SHARE * keeper_size as f32;
        let assigned = if keeper[&label] == id as u32 || scrap {
            label
        } else {
            next += 1;
            PatchId(next - 1)
        };
        new_id.insert(id as u32, assigned);
    }
    Segmentation {
        labels: piece.iter().map(|p| new_id[p]).collect(),
    }
}

fn nearest_vertex(mesh: &TriMesh, p: Vec3) -> u32 {
    (0..mesh.positions.len() as u32)
        .min_by(|&a, &b| {
            (mesh.positions[a as usize] - p)
                .length_squared()
                .total_cmp(&(mesh.positions[b as usize] - p).length_squared())
        })
        .unwrap_or(0)
}

/// The mesh's vertex graph, for shortest edge paths.
struct EdgeGraph {
    neighbours: Vec<Vec<u32>>,
}

impl EdgeGraph {
    fn new(mesh: &TriMesh) -> Self {
        let mut neighbours = vec![Vec::new(); mesh.positions.len()];
        for [a, b] in mesh.edges() {
            neighbours[a as usize].push(b);
            neighbours[b as usize].push(a);
        }
        EdgeGraph { neighbours }
    }

    /// The edges of a shortest path from `from` to `to` (Dijkstra on edge lengths).
    fn shortest_path(&self, mesh: &TriMesh, from: u32, to: u32) -> Vec<[u32; 2]> {
        let n = self.neighbours.len();
        let mut distance = vec![f32::INFINITY; n];
        let mut previous = vec![u32::MAX; n];
        let mut queue = BinaryHeap::new();
        distance[from as usize] = 0.0;
        queue.push(Reverse((0u32, from)));
        while let Some(Reverse((d_bits, v))) = queue.pop() {
            let d = f32::from_bits(d_bits);
            if v == to {
                break;
            }
            if d > distance[v as usize] {
                continue;
            }
            for &w in &self.neighbours[v as usize] {
                let nd = d + (mesh.positions[v as usize] - mesh.positions[w as usize]).length();
                if nd < distance[w as usize] {
                    distance[w as usize] = nd;
                    previous[w as usize] = v;
                    queue.push(Reverse((nd.to_bits(), w)));
                }
            }
        }
        let mut path = Vec::new();
        let mut at = to;
        while at != from && previous[at as usize] != u32::MAX {
            let p = previous[at as usize];
            path.push(sorted_edge(p, at));
            at = p;
        }
        path
    }
}
