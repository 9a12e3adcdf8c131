//! Openings the uncovering tests and the calibration example cut: straight slits across the
//! cover along a plane (of any length, not tied to the seams), and simple paths of whole seams
//! along the seam graph, as a zipper would run. No crate-internal paths, so an example can
//! include this file too.

use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::mesh::{TriMesh, sorted_edge};
use coverwright::segment::Seam;
use glam::Vec3;
use rand::Rng;
use std::collections::{BTreeSet, BinaryHeap, HashMap};

/// A slit about `length_mm` long, centred where `axis` (a unit direction from `centre`) leaves
/// the cover and running both ways from there along the plane spanned by `axis` and `across`:
/// a chain of cover edges, each half found as the path through the cover's edges that keeps
/// closest to that plane. The opening's length is the chain's own (a little more than asked
/// where the edges zigzag about the plane).
pub fn slit(cover: &TriMesh, centre: Vec3, axis: Vec3, across: Vec3, length_mm: f32) -> Opening {
    let normal = axis.cross(across).normalize();
    let height = |v: u32| (cover.positions[v as usize] - centre).dot(normal).abs();
    let mean_edge = cover.mean_edge_length();
    let start = (0..cover.positions.len() as u32)
        .filter(|&v| height(v) < mean_edge)
        .max_by(|&a, &b| {
            let up = |v: u32| (cover.positions[v as usize] - centre).dot(axis) - height(v);
            up(a).total_cmp(&up(b))
        })
        .expect("the plane meets the cover");
    let (distance, previous) = near_plane_paths(cover, start, &height, mean_edge);
    let side = |v: u32| (cover.positions[v as usize] - centre).dot(across.normalize());
    let half = 0.5 * length_mm;
    let mut edges = BTreeSet::new();
    for sign in [1.0f32, -1.0] {
        let end = (0..cover.positions.len() as u32)
            .filter(|&v| height(v) < 0.5 * mean_edge && side(v) * sign > 0.0)
            .filter(|&v| distance[v as usize].is_finite())
            .min_by(|&a, &b| {
                let miss = |v: u32| (distance[v as usize] - half).abs();
                miss(a).total_cmp(&miss(b))
            })
            .expect("the plane's section reaches both sides");
        let mut v = end;
        while v != start {
            let p = previous[v as usize];
            edges.insert(sorted_edge(p, v));
            v = p;
        }
    }
    let length_mm = edges
        .iter()
        .map(|&[a, b]| cover.positions[a as usize].distance(cover.positions[b as usize]))
        .sum();
    Opening { edges, length_mm }
}

/// Dijkstra from `start` over the cover's edges, each edge costing its length times a penalty
/// that grows with its ends' distance from the plane (`height`): paths that follow the plane.
/// Returns per vertex the path's length along the cover (not its cost) and its previous vertex.
fn near_plane_paths(
    cover: &TriMesh,
    start: u32,
    height: &dyn Fn(u32) -> f32,
    mean_edge: f32,
) -> (Vec<f32>, Vec<u32>) {
    let n = cover.positions.len();
    let mut neighbours: HashMap<u32, Vec<u32>> = HashMap::new();
    for [a, b] in cover.edges() {
        neighbours.entry(a).or_default().push(b);
        neighbours.entry(b).or_default().push(a);
    }
    let mut cost = vec![f32::INFINITY; n];
    let mut length = vec![f32::INFINITY; n];
    let mut previous = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    cost[start as usize] = 0.0;
    length[start as usize] = 0.0;
    heap.push(Entry(0.0, start));
    while let Some(Entry(c, v)) = heap.pop() {
        if c > cost[v as usize] {
            continue;
        }
        for &w in neighbours.get(&v).into_iter().flatten() {
            let l = cover.positions[v as usize].distance(cover.positions[w as usize]);
            let penalty = 1.0 + 8.0 * (height(v) + height(w)) / mean_edge;
            if c + l * penalty < cost[w as usize] {
                cost[w as usize] = c + l * penalty;
                length[w as usize] = length[v as usize] + l;
                previous[w as usize] = v;
                heap.push(Entry(cost[w as usize], w));
            }
        }
    }
    (length, previous)
}

/// A heap entry, smallest cost first.
#[derive(PartialEq)]
struct Entry(f32, u32);

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// A random simple path of up to `most` whole seams along the seam graph (seams meet at the
/// vertices where three or more patches do), as one continuous zipper: a seam picked at
/// random, extended at either end by a random seam that does not come back to a vertex the
/// path already visits. Closed seams (a ring between two patches) are never picked.
pub fn seam_path(seams: &[Seam], most: usize, rng: &mut impl Rng) -> Vec<OpenSeam> {
    let ends = |s: &Seam| [s.edges[0][0], s.edges[s.edges.len() - 1][1]];
    let open: Vec<&Seam> = seams
        .iter()
        .filter(|s| !s.edges.is_empty() && ends(s)[0] != ends(s)[1])
        .collect();
    if open.is_empty() {
        return Vec::new();
    }
    let first = open[rng.random_range(0..open.len())];
    let mut path = vec![first];
    let [mut head, mut tail] = ends(first);
    let mut visited: Vec<u32> = vec![head, tail];
    let target = rng.random_range(1..=most.max(1));
    while path.len() < target {
        let candidates: Vec<(&Seam, bool)> = open
            .iter()
            .filter(|s| !path.iter().any(|p| p.id == s.id))
            .filter_map(|&s| {
                let [a, b] = ends(s);
                let at_tail =
                    (a == tail && !visited.contains(&b)) || (b == tail && !visited.contains(&a));
                let at_head =
                    (a == head && !visited.contains(&b)) || (b == head && !visited.contains(&a));
                match (at_tail, at_head) {
                    (true, _) => Some((s, true)),
                    (false, true) => Some((s, false)),
                    _ => None,
                }
            })
            .collect();
        if candidates.is_empty() {
            break;
        }
        let (next, at_tail) = candidates[rng.random_range(0..candidates.len())];
        let [a, b] = ends(next);
        let joint = if at_tail { tail } else { head };
        let far = if a == joint { b } else { a };
        visited.push(far);
        if at_tail {
            tail = far;
        } else {
            head = far;
        }
        path.push(next);
    }
    path.iter()
        .map(|s| OpenSeam {
            seam: s.id,
            fraction: 1.0,
        })
        .collect()
}
