//! Automatic segmentation (paper 3.3): K planar proxies placed at random (seeded, spread out
//! k-means++ style), faces grown into regions around them by how well they fit the proxy
//! plane, proxies refitted to their regions, repeated until the labels stop changing
//! (variational shape approximation, Cohen-Steiner et al. 2004, with the L2,1 normal metric).
//! Patches that come out as rings or closed surfaces are split until every patch is a disk.

use super::{PatchId, SegmentError, Segmentation, components, face_adjacency, is_disk, topology};
use crate::mesh::{TriMesh, triangle_area};
use glam::Vec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Parameters of [`auto_segment`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct AutoOptions {
    /// Number of proxies, so of patches before disk repairs. Default 6 (the paper's choice for
    /// wrapping covers; it uses 5 for draping ones).
    pub patches: usize,
    /// Seed of the random proxy placement: the same seed gives the same result. Default 0.
    pub seed: u64,
    /// Most partition / refit rounds. Default 50.
    pub iterations: usize,
}

impl Default for AutoOptions {
    fn default() -> Self {
        AutoOptions {
            patches: 6,
            seed: 0,
            iterations: 50,
        }
    }
}

/// Most rounds of splitting patches that are not disks.
const MAX_REPAIRS: usize = 16;

/// Segments `mesh` into about `opts.patches` near-planar patches, each a topological disk.
pub fn auto_segment(mesh: &TriMesh, opts: &AutoOptions) -> Result<Segmentation, SegmentError> {
    let faces = mesh.faces.len();
    if opts.patches == 0 || opts.patches > faces {
        return Err(SegmentError::TooManyPatches {
            requested: opts.patches,
            faces,
        });
    }
    let fit = FaceFit::new(mesh);
    let adjacency = face_adjacency(mesh);
    let everything: Vec<u32> = (0..faces as u32).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let seeds = spread_seeds(&fit, &everything, opts.patches, &mut rng);
    let labels = lloyd(&fit, &adjacency, &everything, seeds, opts.iterations);
    let mut segmentation = repair(mesh, &fit, &adjacency, labels);
    smooth_seams(mesh, &adjacency, &mut segmentation.labels);
    Ok(segmentation)
}

/// Most rounds of [`smooth_seams`].
const SMOOTHING_ROUNDS: usize = 8;

/// Evens out jagged seams: a face whose neighbours across two or three of its edges lie in one
/// other patch moves to that patch, as long as both patches stay disks. Region growing leaves
/// such ears and notches along seams; a flattened notch nearly closes on itself, and an ear
/// is a spike to cut and sew.
fn smooth_seams(mesh: &TriMesh, adjacency: &[[u32; 3]], labels: &mut [PatchId]) {
    let mut faces_of: std::collections::BTreeMap<PatchId, Vec<u32>> = Default::default();
    for (f, &label) in labels.iter().enumerate() {
        faces_of.entry(label).or_default().push(f as u32);
    }
    for _ in 0..SMOOTHING_ROUNDS {
        let mut moved = false;
        for f in 0..labels.len() {
            let own = labels[f];
            let others: Vec<PatchId> = adjacency[f]
                .iter()
                .filter(|&&g| g != u32::MAX && labels[g as usize] != own)
                .map(|&g| labels[g as usize])
                .collect();
            let Some(&into) = others.first() else {
                continue;
            };
            if others.len() < 2 || others.iter().any(|&o| o != into) {
                continue;
            }
            let left: Vec<u32> = faces_of[&own]
                .iter()
                .copied()
                .filter(|&g| g != f as u32)
                .collect();
            let mut grown = faces_of[&into].clone();
            grown.push(f as u32);
            if !left.is_empty() && is_disk(mesh, &left) && is_disk(mesh, &grown) {
                labels[f] = into;
                faces_of.insert(own, left);
                faces_of.insert(into, grown);
                moved = true;
            }
        }
        if !moved {
            return;
        }
    }
}

/// Splits the patches of `segmentation` that are not disks until every patch is one (or the
/// repair rounds run out), and renumbers the patches in order of first appearance.
pub fn repair_to_disks(mesh: &TriMesh, segmentation: Segmentation) -> Segmentation {
    let labels = segmentation.labels.iter().map(|l| l.0).collect();
    repair(mesh, &FaceFit::new(mesh), &face_adjacency(mesh), labels)
}

fn repair(
    mesh: &TriMesh,
    fit: &FaceFit,
    adjacency: &[[u32; 3]],
    mut labels: Vec<u32>,
) -> Segmentation {
    for _ in 0..MAX_REPAIRS {
        if !split_non_disks(mesh, fit, adjacency, &mut labels) {
            break;
        }
    }
    merge_slivers(mesh, fit, adjacency, &mut labels);
    Segmentation {
        labels: renumber(&labels),
    }
}

/// Patches smaller than this share of the total area are slivers, too small to sew.
const SLIVER_SHARE: f32 = 0.01;

/// Merges each sliver patch into the neighbour it shares the longest seam with, when the
/// merged patch is still a disk.
fn merge_slivers(mesh: &TriMesh, fit: &FaceFit, adjacency: &[[u32; 3]], labels: &mut [u32]) {
    let total: f32 = fit.areas.iter().sum();
    loop {
        let mut area: std::collections::BTreeMap<u32, f32> = Default::default();
        for (f, &l) in labels.iter().enumerate() {
            *area.entry(l).or_default() += fit.areas[f];
        }
        let mut merged = false;
        for (&sliver, _) in area.iter().filter(|(_, a)| **a < SLIVER_SHARE * total) {
            // Seam length to each neighbouring patch.
            let mut shared: std::collections::BTreeMap<u32, f32> = Default::default();
            for f in (0..labels.len()).filter(|&f| labels[f] == sliver) {
                let face = mesh.faces[f];
                for (i, &g) in adjacency[f].iter().enumerate() {
                    if g != u32::MAX && labels[g as usize] != sliver {
                        let length = (mesh.positions[face[i] as usize]
                            - mesh.positions[face[(i + 1) % 3] as usize])
                            .length();
                        *shared.entry(labels[g as usize]).or_default() += length;
                    }
                }
            }
            let Some((&into, _)) = shared.iter().max_by(|a, b| a.1.total_cmp(b.1)) else {
                continue;
            };
            let faces: Vec<u32> = (0..labels.len() as u32)
                .filter(|&f| labels[f as usize] == sliver || labels[f as usize] == into)
                .collect();
            if topology(mesh, &faces) == (1, 1) {
                for f in &faces {
                    labels[*f as usize] = into;
                }
                merged = true;
                break; // areas changed: look again
            }
        }
        if !merged {
            return;
        }
    }
}

/// Per face: unit normal and area, for the L2,1 error a·|n - N|².
struct FaceFit {
    normals: Vec<Vec3>,
    areas: Vec<f32>,
    centroids: Vec<Vec3>,
}

impl FaceFit {
    fn new(mesh: &TriMesh) -> Self {
        let normals = mesh.face_normals();
        let areas = (0..mesh.faces.len())
            .map(|f| triangle_area(mesh.triangle(f)))
            .collect();
        let centroids = (0..mesh.faces.len())
            .map(|f| mesh.triangle(f).iter().sum::<Vec3>() / 3.0)
            .collect();
        FaceFit {
            normals,
            areas,
            centroids,
        }
    }

    fn error(&self, face: u32, proxy: Vec3) -> f32 {
        self.areas[face as usize] * (self.normals[face as usize] - proxy).length_squared()
    }
}

/// k-means++ placement: the first seed uniformly among `faces`, each next one with a
/// probability growing with how badly the proxies so far fit it.
fn spread_seeds(fit: &FaceFit, faces: &[u32], k: usize, rng: &mut ChaCha8Rng) -> Vec<u32> {
    let mut seeds = vec![faces[rng.random_range(0..faces.len())]];
    while seeds.len() < k {
        let weights: Vec<f32> = faces
            .iter()
            .map(|&f| {
                seeds
                    .iter()
                    .map(|&s| fit.error(f, fit.normals[s as usize]))
                    .fold(f32::INFINITY, f32::min)
            })
            .collect();
        let total: f32 = weights.iter().sum();
        let pick = if total > 0.0 {
            let mut target = rng.random_range(0.0..total);
            faces.iter().zip(&weights).find(|&(_, &w)| {
                target -= w;
                target < 0.0
            })
        } else {
            None
        };
        // On a flat region every face fits: spread by position instead.
        let next = match pick {
            Some((&f, _)) if !seeds.contains(&f) => f,
            _ => farthest(fit, faces, &seeds),
        };
        if seeds.contains(&next) {
            break;
        }
        seeds.push(next);
    }
    seeds
}

/// The face of `faces` whose centroid is farthest from every seed's.
fn farthest(fit: &FaceFit, faces: &[u32], seeds: &[u32]) -> u32 {
    let distance = |f: u32| {
        seeds
            .iter()
            .map(|&s| (fit.centroids[f as usize] - fit.centroids[s as usize]).length())
            .fold(f32::INFINITY, f32::min)
    };
    faces
        .iter()
        .copied()
        .max_by(|&a, &b| distance(a).total_cmp(&distance(b)))
        .unwrap_or(faces[0])
}

/// Lloyd iterations over the faces `region`: grow regions around `seeds`, refit each proxy
/// normal to its region, reseed at the best-fitting face, until the labels repeat. Returns a
/// label per face of the mesh (`u32::MAX` outside `region`).
fn lloyd(
    fit: &FaceFit,
    adjacency: &[[u32; 3]],
    region: &[u32],
    mut seeds: Vec<u32>,
    iterations: usize,
) -> Vec<u32> {
    let mut proxies: Vec<Vec3> = seeds.iter().map(|&s| fit.normals[s as usize]).collect();
    let mut inside = vec![false; adjacency.len()];
    for &f in region {
        inside[f as usize] = true;
    }
    let mut labels = grow(fit, adjacency, &inside, &seeds, &proxies);
    for _ in 0..iterations {
        for (i, proxy) in proxies.iter_mut().enumerate() {
            let sum: Vec3 = region
                .iter()
                .filter(|&&f| labels[f as usize] == i as u32)
                .map(|&f| fit.normals[f as usize] * fit.areas[f as usize])
                .sum();
            *proxy = sum.normalize_or(*proxy);
        }
        for (i, seed) in seeds.iter_mut().enumerate() {
            let best = region
                .iter()
                .copied()
                .filter(|&f| labels[f as usize] == i as u32)
                .min_by(|&a, &b| {
                    fit.error(a, proxies[i])
                        .total_cmp(&fit.error(b, proxies[i]))
                        .then(a.cmp(&b))
                });
            if let Some(best) = best {
                *seed = best;
            }
        }
        let next = grow(fit, adjacency, &inside, &seeds, &proxies);
        if next == labels {
            break;
        }
        labels = next;
    }
    labels
}

/// Region growing: from each seed, faces are claimed in order of their error to the proxy of
/// the region that reaches them first through a shared edge.
fn grow(
    fit: &FaceFit,
    adjacency: &[[u32; 3]],
    inside: &[bool],
    seeds: &[u32],
    proxies: &[Vec3],
) -> Vec<u32> {
    let mut labels = vec![u32::MAX; adjacency.len()];
    let mut queue: BinaryHeap<Reverse<(u32, u32, u32)>> = BinaryHeap::new();
    for (i, &s) in seeds.iter().enumerate() {
        if labels[s as usize] == u32::MAX {
            labels[s as usize] = i as u32;
            for &g in &adjacency[s as usize] {
                if g != u32::MAX && inside[g as usize] {
                    // Non-negative f32 bits order like the numbers.
                    queue.push(Reverse((fit.error(g, proxies[i]).to_bits(), g, i as u32)));
                }
            }
        }
    }
    while let Some(Reverse((_, f, i))) = queue.pop() {
        if labels[f as usize] != u32::MAX {
            continue;
        }
        labels[f as usize] = i;
        for &g in &adjacency[f as usize] {
            if g != u32::MAX && inside[g as usize] && labels[g as usize] == u32::MAX {
                queue.push(Reverse((fit.error(g, proxies[i as usize]).to_bits(), g, i)));
            }
        }
    }
    labels
}

/// Splits each patch that is not a disk (a ring, a closed surface, a piece with handles) in
/// two with a two-proxy Lloyd run seeded at faces far apart. Returns whether anything split.
fn split_non_disks(
    mesh: &TriMesh,
    fit: &FaceFit,
    adjacency: &[[u32; 3]],
    labels: &mut [u32],
) -> bool {
    let mut next_label = labels
        .iter()
        .copied()
        .filter(|&l| l != u32::MAX)
        .max()
        .map_or(0, |l| l + 1);
    let mut by_label: std::collections::BTreeMap<u32, Vec<u32>> = Default::default();
    for (f, &l) in labels.iter().enumerate() {
        by_label.entry(l).or_default().push(f as u32);
    }
    let patch_labels: Vec<PatchId> = labels.iter().map(|&l| PatchId(l)).collect();
    let mut split_any = false;
    for (_, faces) in by_label {
        let (loops, euler) = topology(mesh, &faces);
        let connected = components(&faces, adjacency, &patch_labels) == 1;
        if connected && loops == 1 && euler == 1 || faces.len() < 2 {
            continue;
        }
        let first = faces[0];
        let far = farthest(fit, &faces, &[first]);
        let other = farthest(fit, &faces, &[far]);
        let halves = lloyd(fit, adjacency, &faces, vec![far, other], 10);
        for &f in &faces {
            if halves[f as usize] == 1 {
                labels[f as usize] = next_label;
            }
        }
        next_label += 1;
        split_any = true;
    }
    split_any
}

/// Labels renumbered 0, 1, 2, … in order of first appearance.
fn renumber(labels: &[u32]) -> Vec<PatchId> {
    let mut map = std::collections::HashMap::new();
    labels
        .iter()
        .map(|&l| {
            let n = map.len() as u32;
            PatchId(*map.entry(l).or_insert(n))
        })
        .collect()
}
