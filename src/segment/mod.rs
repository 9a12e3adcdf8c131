//! Segmentation of the cover into cloth patches (paper 3.3): a patch id per face. Patches and
//! seams are derived from the labels, never stored beside them.
//!
//! - [`seams`]: the seams, each a maximal chain of edges between the same two patches;
//! - [`validate`]: every patch connected and a topological disk (one border loop);
//! - [`auto`]: automatic segmentation by planar proxies (variational shape approximation);
//! - [`edit`]: drawing and erasing seams by hand, with undo and redo;
//! - [`symmetry`]: a model's mirror plane, and segmentations made symmetric across it.

pub mod auto;
pub mod edit;
pub mod symmetry;

use crate::mesh::union_find::UnionFind;
use crate::mesh::{TriMesh, sorted_edge, triangle_area};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// A cloth patch's id.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct PatchId(pub u32);

/// A seam's id: its index in the list [`seams`] returns, which is ordered by patch pair and
/// then by the seam's first edge, so it is stable for the same labels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct SeamId(pub u32);

/// The patch of every face of the cover.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Segmentation {
    /// Patch of face `f` at index `f`.
    pub labels: Vec<PatchId>,
}

/// A patch, as derived from the labels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Patch {
    /// Its id.
    pub id: PatchId,
    /// Its faces, ascending.
    pub faces: Vec<u32>,
    /// Number of distinct vertices of its faces.
    pub vertices: usize,
    /// Area in square millimetres.
    pub area_mm2: f32,
}

/// A seam: a maximal chain of mesh edges between the same two patches.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Seam {
    /// Its id.
    pub id: SeamId,
    /// The two patches it joins, smaller id first.
    pub patches: [PatchId; 2],
    /// Its edges in order along the chain, each as `[from, to]` vertex ids.
    pub edges: Vec<[u32; 2]>,
    /// Its length in millimetres.
    pub length_mm: f32,
}

/// Why a segmentation is not a set of sewable patches.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SegmentError {
    /// The labels do not match the mesh.
    #[error("the segmentation has {labels} labels for {faces} faces")]
    LabelCount {
        /// Labels given.
        labels: usize,
        /// Faces of the mesh.
        faces: usize,
    },
    /// A patch falls into separate pieces.
    #[error("patch {patch:?} falls into {pieces} separate pieces")]
    Disconnected {
        /// The patch.
        patch: PatchId,
        /// How many pieces.
        pieces: usize,
    },
    /// A patch is not a disk: a ring (several border loops), a closed surface, or with handles.
    #[error(
        "patch {patch:?} is not a disk: {border_loops} border loop(s), Euler characteristic {euler}"
    )]
    NotADisk {
        /// The patch.
        patch: PatchId,
        /// Border loops found.
        border_loops: usize,
        /// V - E + F of the patch (1 for a disk).
        euler: i64,
    },
    /// More patches asked for than faces.
    #[error("cannot make {requested} patches from {faces} faces")]
    TooManyPatches {
        /// Asked for.
        requested: usize,
        /// Faces available.
        faces: usize,
    },
}

impl Segmentation {
    /// Every face in one patch.
    pub fn single(faces: usize) -> Self {
        Segmentation {
            labels: vec![PatchId(0); faces],
        }
    }

    /// An id no patch uses yet (one past the largest), for patches an edit creates.
    pub fn next_free_id(&self) -> u32 {
        self.labels.iter().map(|l| l.0).max().map_or(0, |m| m + 1)
    }

    /// The patches, ordered by id.
    pub fn patches(&self, mesh: &TriMesh) -> Vec<Patch> {
        let mut faces: BTreeMap<PatchId, Vec<u32>> = BTreeMap::new();
        for (f, &label) in self.labels.iter().enumerate() {
            faces.entry(label).or_default().push(f as u32);
        }
        faces
            .into_iter()
            .map(|(id, faces)| Patch::new(mesh, id, faces))
            .collect()
    }

    /// The patch `id` alone (one pass over the labels, not every patch), if it has faces.
    pub fn patch(&self, mesh: &TriMesh, id: PatchId) -> Option<Patch> {
        let faces: Vec<u32> = (0..self.labels.len() as u32)
            .filter(|&f| self.labels[f as usize] == id)
            .collect();
        (!faces.is_empty()).then(|| Patch::new(mesh, id, faces))
    }
}

impl Patch {
    /// The patch `id` made of `faces` (ascending) of `mesh`, with its counts and area.
    fn new(mesh: &TriMesh, id: PatchId, faces: Vec<u32>) -> Patch {
        let mut vertices: Vec<u32> = faces.iter().flat_map(|&f| mesh.faces[f as usize]).collect();
        vertices.sort_unstable();
        vertices.dedup();
        let area_mm2 = faces
            .iter()
            .map(|&f| triangle_area(mesh.triangle(f as usize)))
            .sum();
        Patch {
            id,
            faces,
            vertices: vertices.len(),
            area_mm2,
        }
    }
}

/// For every undirected edge, the faces using it (one or two).
fn edge_faces(mesh: &TriMesh) -> HashMap<[u32; 2], Vec<u32>> {
    let mut map: HashMap<[u32; 2], Vec<u32>> = HashMap::with_capacity(mesh.faces.len() * 2);
    for (f, face) in mesh.faces.iter().enumerate() {
        for i in 0..3 {
            map.entry(sorted_edge(face[i], face[(i + 1) % 3]))
                .or_default()
                .push(f as u32);
        }
    }
    map
}

/// The seams of a segmentation: the edges between two different patches, grouped by patch
/// pair and cut into chains at vertices where more than two seam edges meet (where three
/// patches meet, or a seam touches itself).
pub fn seams(mesh: &TriMesh, segmentation: &Segmentation) -> Vec<Seam> {
    let mut by_pair: BTreeMap<[PatchId; 2], Vec<[u32; 2]>> = BTreeMap::new();
    let mut seam_degree: HashMap<u32, usize> = HashMap::new();
    let mut edges: Vec<([u32; 2], Vec<u32>)> = edge_faces(mesh).into_iter().collect();
    edges.sort_unstable();
    for (edge, faces) in edges {
        if let [f, g] = faces[..] {
            let (a, b) = (
                segmentation.labels[f as usize],
                segmentation.labels[g as usize],
            );
            if a != b {
                by_pair.entry([a.min(b), a.max(b)]).or_default().push(edge);
                *seam_degree.entry(edge[0]).or_default() += 1;
                *seam_degree.entry(edge[1]).or_default() += 1;
            }
        }
    }
    let mut seams = Vec::new();
    for (patches, pair_edges) in by_pair {
        for chain in chains(&pair_edges, &seam_degree) {
            let length_mm = chain
                .iter()
                .map(|&[a, b]| (mesh.positions[a as usize] - mesh.positions[b as usize]).length())
                .sum();
            seams.push(Seam {
                id: SeamId(seams.len() as u32),
                patches,
                edges: chain,
                length_mm,
            });
        }
    }
    seams
}

/// Cuts a set of edges into maximal chains, breaking at vertices of `degree` other than 2.
fn chains(edges: &[[u32; 2]], degree: &HashMap<u32, usize>) -> Vec<Vec<[u32; 2]>> {
    let mut around: HashMap<u32, Vec<usize>> = HashMap::new();
    for (i, &[a, b]) in edges.iter().enumerate() {
        around.entry(a).or_default().push(i);
        around.entry(b).or_default().push(i);
    }
    let is_break = |v: u32| degree.get(&v).copied().unwrap_or(0) != 2 || around[&v].len() != 2;
    let mut used = vec![false; edges.len()];
    let mut out = Vec::new();
    // Chains with an end first (from break vertices), then the closed loops that remain.
    let starts: Vec<(u32, usize)> = edges
        .iter()
        .enumerate()
        .flat_map(|(i, &[a, b])| [(a, i), (b, i)])
        .filter(|&(v, _)| is_break(v))
        .chain(edges.iter().enumerate().map(|(i, &[a, _])| (a, i)))
        .collect();
    for (start, first) in starts {
        if used[first] {
            continue;
        }
        let mut chain = Vec::new();
        let (mut at, mut edge) = (start, first);
        loop {
            used[edge] = true;
            let [a, b] = edges[edge];
            let next = if a == at { b } else { a };
            chain.push([at, next]);
            at = next;
            if is_break(at) {
                break;
            }
            match around[&at].iter().copied().find(|&e| !used[e]) {
                Some(e) => edge = e,
                None => break,
            }
        }
        out.push(chain);
    }
    out
}

/// Checks that every patch is connected and a topological disk.
pub fn validate(mesh: &TriMesh, segmentation: &Segmentation) -> Result<(), SegmentError> {
    if segmentation.labels.len() != mesh.faces.len() {
        return Err(SegmentError::LabelCount {
            labels: segmentation.labels.len(),
            faces: mesh.faces.len(),
        });
    }
    let adjacency = face_adjacency(mesh);
    for patch in segmentation.patches(mesh) {
        let pieces = components(&patch.faces, &adjacency, &segmentation.labels);
        if pieces > 1 {
            return Err(SegmentError::Disconnected {
                patch: patch.id,
                pieces,
            });
        }
        let (border_loops, euler) = topology(mesh, &patch.faces);
        if border_loops != 1 || euler != 1 {
            return Err(SegmentError::NotADisk {
                patch: patch.id,
                border_loops,
                euler,
            });
        }
    }
    Ok(())
}

/// The faces across each edge of each face (`u32::MAX` on a border).
pub(crate) fn face_adjacency(mesh: &TriMesh) -> Vec<[u32; 3]> {
    let map = edge_faces(mesh);
    mesh.faces
        .iter()
        .enumerate()
        .map(|(f, face)| {
            std::array::from_fn(|i| {
                let edge = sorted_edge(face[i], face[(i + 1) % 3]);
                map[&edge]
                    .iter()
                    .copied()
                    .find(|&g| g != f as u32)
                    .unwrap_or(u32::MAX)
            })
        })
        .collect()
}

/// Number of connected pieces of `faces` (all with the same label) through shared edges.
pub(crate) fn components(faces: &[u32], adjacency: &[[u32; 3]], labels: &[PatchId]) -> usize {
    let Some(&first) = faces.first() else {
        return 0;
    };
    let label = labels[first as usize];
    let mut seen: HashMap<u32, ()> = HashMap::with_capacity(faces.len());
    let mut pieces = 0;
    for &start in faces {
        if seen.contains_key(&start) {
            continue;
        }
        pieces += 1;
        let mut stack = vec![start];
        seen.insert(start, ());
        while let Some(f) = stack.pop() {
            for &g in &adjacency[f as usize] {
                if g != u32::MAX && labels[g as usize] == label && seen.insert(g, ()).is_none() {
                    stack.push(g);
                }
            }
        }
    }
    pieces
}

/// Border loops and Euler characteristic (V - E + F) of the sub-mesh made of `faces`.
pub(crate) fn topology(mesh: &TriMesh, faces: &[u32]) -> (usize, i64) {
    topology_and_border(mesh, faces).0
}

/// Whether `faces` form one disk: one border loop, Euler characteristic 1, and no vertex where
/// the border touches itself.
pub(crate) fn is_disk(mesh: &TriMesh, faces: &[u32]) -> bool {
    let (shape, border) = topology_and_border(mesh, faces);
    let mut border_edges_at: HashMap<u32, u32> = HashMap::new();
    for v in border.into_iter().flatten() {
        *border_edges_at.entry(v).or_default() += 1;
    }
    shape == (1, 1) && border_edges_at.values().all(|&n| n == 2)
}

/// [`topology`], and the border edges it found.
fn topology_and_border(mesh: &TriMesh, faces: &[u32]) -> ((usize, i64), Vec<[u32; 2]>) {
    let mut edge_count: HashMap<[u32; 2], u32> = HashMap::new();
    let mut vertices: Vec<u32> = Vec::new();
    for &f in faces {
        let face = mesh.faces[f as usize];
        vertices.extend(face);
        for i in 0..3 {
            *edge_count
                .entry(sorted_edge(face[i], face[(i + 1) % 3]))
                .or_default() += 1;
        }
    }
    vertices.sort_unstable();
    vertices.dedup();
    let euler = vertices.len() as i64 - edge_count.len() as i64 + faces.len() as i64;
    let border: Vec<[u32; 2]> = edge_count
        .iter()
        .filter(|&(_, n)| *n == 1)
        .map(|(&e, _)| e)
        .collect();
    // Count border loops as connected components of the border edges.
    let mut sets = UnionFind::new(mesh.positions.len());
    for &[a, b] in &border {
        sets.union(a as usize, b as usize);
    }
    let mut roots: Vec<usize> = border
        .iter()
        .flatten()
        .map(|&v| sets.find(v as usize))
        .collect();
    roots.sort_unstable();
    roots.dedup();
    ((roots.len(), euler), border)
}
