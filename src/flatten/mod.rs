//! Flattening each cloth patch into a 2D pattern piece (paper section 4).
//!
//! [`flatten`] takes one patch as its own small mesh and returns 2D coordinates per vertex,
//! in millimetres, with the measurements of [`metrics`]. Two methods:
//! - [`Method::ShrinkFree`], the paper's: a projected or conformal start ([`lscm`]), as-rigid-
//!   as-possible iterations ([`arap`]), then the shrink-free refinement ([`shrink_free`]) that
//!   re-weights shortened edges until no 2D edge is shorter than `min_ratio` x its 3D edge;
//! - [`Method::Lscm`], the baseline: least-squares conformal maps scaled to the patch's area.
//!
//! Each report says whether the patch flattens well ([`Flattenability`]: no edge stretched past
//! the stretch limit); [`split`] cuts the patches that do not.

pub mod anderson;
pub mod arap;
pub mod lscm;
pub mod metrics;
pub mod shrink_free;
pub(crate) mod sparse;
pub mod split;

use crate::mesh::union_find::UnionFind;
use crate::mesh::{TriMesh, sorted_edge};
use crate::segment::Patch;
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::time::Instant;

pub use metrics::{FlattenReport, Flattenability};

/// The paper's floor: a 2D edge may be at most 6% shorter than its 3D edge.
pub const PAPER_MIN_RATIO: f64 = 0.94;

/// A pattern that stretches some edge past this many times its 3D length is "too curved": the
/// cloth there bunches into big wrinkles, and the patch is better cut in two.
pub const DEFAULT_STRETCH_LIMIT: f64 = 1.5;

/// How a patch is flattened.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The paper's shrink-free flattening: ARAP with shortened edges weighted up.
    #[default]
    ShrinkFree,
    /// Least-squares conformal maps, scaled so the 2D area equals the 3D area (the baseline).
    Lscm,
}

/// Parameters of [`flatten`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FlattenOptions {
    /// The method.
    pub method: Method,
    /// Every 2D edge must be at least this fraction of its 3D edge (shrink-free only), 0.5 to 1.
    pub min_ratio: f64,
    /// Cap on the refinement iterations (each one a re-weighting and a solve).
    pub max_iterations: usize,
    /// A patch whose pattern stretches some edge past this multiple of its 3D length is judged
    /// too curved ([`Flattenability::TooCurved`]); above 1.
    pub stretch_limit: f64,
}

impl Default for FlattenOptions {
    fn default() -> Self {
        FlattenOptions {
            method: Method::ShrinkFree,
            min_ratio: PAPER_MIN_RATIO,
            max_iterations: 100,
            stretch_limit: DEFAULT_STRETCH_LIMIT,
        }
    }
}

/// A flattened patch: one 2D point per vertex of the patch mesh, and what it measured.
#[derive(Clone, Debug, PartialEq)]
pub struct FlatPatch {
    /// 2D coordinates in millimetres, counter-clockwise triangles (seen from outside the cover).
    pub uv: Vec<DVec2>,
    /// The measurements.
    pub report: FlattenReport,
}

/// Why a patch could not be flattened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlattenError {
    /// Fewer than one triangle.
    #[error("the patch has no triangles")]
    Empty,
    /// Not a topological disk: only a disk lies flat without cuts.
    #[error(
        "the patch is not a disk ({components} pieces, {boundaries} boundary loops, Euler characteristic {euler}): {}",
        disk_advice(*.components, *.boundaries)
    )]
    NotADisk {
        /// Connected pieces.
        components: usize,
        /// Boundary loops.
        boundaries: usize,
        /// V - E + F (1 for a disk).
        euler: i64,
    },
    /// A triangle with zero area, or an edge used by more than two triangles.
    #[error("the patch has {0}")]
    Degenerate(&'static str),
    /// Options out of range.
    #[error("{0}")]
    Options(String),
    /// The linear solver failed (should not happen on a valid disk).
    #[error("the linear solve failed: {0}")]
    Solver(String),
    /// The pattern has triangles turned over or an outline that crosses itself: cut out, it
    /// would not lie flat or would overlap itself, so it is refused rather than printed.
    #[error(
        "the pattern cannot be sewn: {flipped} triangle(s) turned over, its outline crosses itself at {crossings} place(s) (the cover folds there: is the model's unit right, or the play too large for it?)"
    )]
    Unsewable {
        /// Triangles whose 2D orientation is reversed or degenerate.
        flipped: usize,
        /// Pairs of outline segments that cross.
        crossings: usize,
    },
}

/// What to do with a patch that is not a disk.
fn disk_advice(components: usize, boundaries: usize) -> &'static str {
    match (components, boundaries) {
        (c, _) if c > 1 => "it is in several pieces: make each its own patch",
        (_, 0) => "it is closed: cut it open with a seam",
        _ => "it is a ring or has holes: cut it with a seam from one border to another",
    }
}

/// Flattens one patch mesh (a disk), refusing a pattern that cannot be sewn (a triangle turned
/// over, an outline crossing itself). Deterministic: same mesh and options, same result.
pub fn flatten(mesh: &TriMesh, options: &FlattenOptions) -> Result<FlatPatch, FlattenError> {
    if !(0.5..=1.0).contains(&options.min_ratio) {
        return Err(FlattenError::Options(format!(
            "min ratio {} is outside 0.5 to 1",
            options.min_ratio
        )));
    }
    if !(options.stretch_limit > 1.0 && options.stretch_limit.is_finite()) {
        return Err(FlattenError::Options(format!(
            "stretch limit {} is not a number above 1",
            options.stretch_limit
        )));
    }
    let started = Instant::now();
    let disk = Disk::new(mesh)?;
    let (uv, history, final_scale) = match options.method {
        Method::ShrinkFree => {
            let result = shrink_free::flatten(&disk, options)?;
            (result.uv, result.history, result.final_scale)
        }
        Method::Lscm => (lscm::flatten_area_scaled(&disk)?, Vec::new(), 1.0),
    };
    let ms = started.elapsed().as_secs_f64() * 1000.0;
    let report = metrics::measure(&disk, &uv, options, history, final_scale, ms);
    if report.flipped > 0 || report.overlaps > 0 {
        return Err(FlattenError::Unsewable {
            flipped: report.flipped,
            crossings: report.overlaps,
        });
    }
    Ok(FlatPatch { uv, report })
}

/// Every patch of a segmented cover, cut out and flattened: what the sewn cover, the pattern
/// and the uncovering test start from.
#[derive(Clone, Debug)]
pub struct Patterns {
    /// The patches.
    pub patches: Vec<Patch>,
    /// Each patch as its own mesh ([`extract_patch`]).
    pub meshes: Vec<TriMesh>,
    /// Each patch's pattern.
    pub flats: Vec<FlatPatch>,
}

impl Patterns {
    /// Each patch with its own mesh and its pattern, in order.
    pub fn each(&self) -> impl Iterator<Item = (&Patch, &TriMesh, &FlatPatch)> + '_ {
        let meshes = self.patches.iter().zip(&self.meshes);
        meshes.zip(&self.flats).map(|((p, m), f)| (p, m, f))
    }
}

/// The patches that could not be flattened, each with its reason.
#[derive(Debug, thiserror::Error)]
#[error("{}", describe(.failures))]
pub struct PatchFlattenError {
    /// Patch id and why, in patch order.
    pub failures: Vec<(u32, FlattenError)>,
}

/// "patch 3: why; patch 5: why".
fn describe(failures: &[(u32, FlattenError)]) -> String {
    failures
        .iter()
        .map(|(patch, why)| format!("patch {patch}: {why}"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Cuts out and flattens every patch of `segmentation` on `cover`, in patch order; fails
/// naming every patch that could not be flattened or sewn.
pub fn flatten_patches(
    cover: &TriMesh,
    segmentation: &crate::segment::Segmentation,
    options: &FlattenOptions,
) -> Result<Patterns, PatchFlattenError> {
    let patches = segmentation.patches(cover);
    let meshes: Vec<TriMesh> = patches.iter().map(|p| extract_patch(cover, p).0).collect();
    let mut flats = Vec::with_capacity(patches.len());
    let mut failures = Vec::new();
    for (patch, mesh) in patches.iter().zip(&meshes) {
        match flatten(mesh, options) {
            Ok(flat) => flats.push(flat),
            Err(why) => failures.push((patch.id.0, why)),
        }
    }
    if !failures.is_empty() {
        return Err(PatchFlattenError { failures });
    }
    Ok(Patterns {
        patches,
        meshes,
        flats,
    })
}

/// Cuts one patch out of the cover mesh as its own mesh; also returns, per patch vertex, its
/// index in the cover mesh.
pub fn extract_patch(mesh: &TriMesh, patch: &Patch) -> (TriMesh, Vec<u32>) {
    let mut local: HashMap<u32, u32> = HashMap::with_capacity(patch.vertices);
    let mut global = Vec::with_capacity(patch.vertices);
    let faces = patch
        .faces
        .iter()
        .map(|&f| {
            mesh.faces[f as usize].map(|v| {
                *local.entry(v).or_insert_with(|| {
                    global.push(v);
                    global.len() as u32 - 1
                })
            })
        })
        .collect();
    let positions = global.iter().map(|&v| mesh.positions[v as usize]).collect();
    (TriMesh { positions, faces }, global)
}

/// A patch checked to be a disk, in f64, with its edges indexed: what every method works on.
pub struct Disk {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Triangles.
    pub faces: Vec<[u32; 3]>,
    /// Every edge once, `[low, high]`.
    pub edges: Vec<[u32; 2]>,
    /// Per face, per corner `k`: the edge opposite it (from corner k+1 to k+2).
    pub face_edges: Vec<[u32; 3]>,
    /// The boundary loop, in order.
    pub boundary: Vec<u32>,
    /// Per face, the triangle laid flat in its own plane: corner 0 at the origin, corner 1 on
    /// +x, corner 2 above the x axis (counter-clockwise).
    pub local: Vec<[DVec2; 3]>,
    /// Per edge, its 3D length.
    pub lengths: Vec<f64>,
}

impl Disk {
    /// Checks that `mesh` is one disk without degenerate triangles and indexes its edges.
    pub fn new(mesh: &TriMesh) -> Result<Disk, FlattenError> {
        if mesh.faces.is_empty() {
            return Err(FlattenError::Empty);
        }
        let positions: Vec<DVec3> = mesh.positions.iter().map(|p| p.as_dvec3()).collect();
        let mut index: HashMap<[u32; 2], u32> = HashMap::with_capacity(mesh.faces.len() * 2);
        let mut edges = Vec::new();
        let mut uses: Vec<u32> = Vec::new();
        let mut face_edges = Vec::with_capacity(mesh.faces.len());
        for face in &mesh.faces {
            let [a, b, c] = face.map(|v| positions[v as usize]);
            if (b - a).cross(c - a).length() <= 1e-12 * (b - a).length_squared().max(1e-30) {
                return Err(FlattenError::Degenerate("a triangle with zero area"));
            }
            face_edges.push(std::array::from_fn(|k| {
                let edge = sorted_edge(face[(k + 1) % 3], face[(k + 2) % 3]);
                let e = *index.entry(edge).or_insert_with(|| {
                    edges.push(edge);
                    uses.push(0);
                    edges.len() as u32 - 1
                });
                uses[e as usize] += 1;
                e
            }));
        }
        if uses.iter().any(|&u| u > 2) {
            return Err(FlattenError::Degenerate(
                "an edge shared by more than two triangles",
            ));
        }
        let used: Vec<bool> = {
            let mut used = vec![false; positions.len()];
            mesh.faces
                .iter()
                .flatten()
                .for_each(|&v| used[v as usize] = true);
            used
        };
        let vertices = used.iter().filter(|&&u| u).count();
        let components = components(mesh, &edges, &used);
        let boundary_edges: Vec<[u32; 2]> = mesh
            .faces
            .iter()
            .flat_map(|f| (0..3).map(move |i| [f[i], f[(i + 1) % 3]]))
            .filter(|&[a, b]| uses[index[&sorted_edge(a, b)] as usize] == 1)
            .collect();
        let loops = boundary_loops(&boundary_edges);
        let euler = vertices as i64 - edges.len() as i64 + mesh.faces.len() as i64;
        if vertices != positions.len() {
            return Err(FlattenError::Degenerate("vertices used by no triangle"));
        }
        if components != 1 || loops.len() != 1 || euler != 1 {
            return Err(FlattenError::NotADisk {
                components,
                boundaries: loops.len(),
                euler,
            });
        }
        let local = flat_triangles(&positions, &mesh.faces);
        let lengths = edges
            .iter()
            .map(|&[a, b]| positions[a as usize].distance(positions[b as usize]))
            .collect();
        Ok(Disk {
            positions,
            faces: mesh.faces.clone(),
            edges,
            face_edges,
            boundary: loops.into_iter().next().unwrap_or_default(),
            local,
            lengths,
        })
    }
}

impl Disk {
    /// Each vertex's neighbours along edges.
    pub fn neighbours(&self) -> Vec<Vec<u32>> {
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); self.positions.len()];
        for &[a, b] in &self.edges {
            neighbours[a as usize].push(b);
            neighbours[b as usize].push(a);
        }
        neighbours
    }

    /// Each vertex's distance from the boundary in edges (0 on it).
    pub fn depths(&self, neighbours: &[Vec<u32>]) -> Vec<usize> {
        let mut depth = vec![usize::MAX; self.positions.len()];
        let mut queue = std::collections::VecDeque::new();
        for &v in &self.boundary {
            depth[v as usize] = 0;
            queue.push_back(v);
        }
        while let Some(v) = queue.pop_front() {
            for &w in &neighbours[v as usize] {
                if depth[w as usize] == usize::MAX {
                    depth[w as usize] = depth[v as usize] + 1;
                    queue.push_back(w);
                }
            }
        }
        depth
    }
}

/// Connected pieces among the used vertices, joined by edges.
fn components(mesh: &TriMesh, edges: &[[u32; 2]], used: &[bool]) -> usize {
    let mut sets = UnionFind::new(mesh.positions.len());
    for &[a, b] in edges {
        sets.union(a as usize, b as usize);
    }
    (0..mesh.positions.len())
        .filter(|&v| used[v] && sets.find(v) == v)
        .count()
}

/// Chains directed boundary edges into closed loops (each loop once, in edge direction).
/// A vertex where the boundary touches itself makes the loop count differ from one.
fn boundary_loops(edges: &[[u32; 2]]) -> Vec<Vec<u32>> {
    let mut next: HashMap<u32, Vec<u32>> = HashMap::with_capacity(edges.len());
    for &[a, b] in edges {
        next.entry(a).or_default().push(b);
    }
    if next.values().any(|n| n.len() > 1) {
        // A pinched boundary: report it as two loops meeting at a vertex.
        return vec![Vec::new(), Vec::new()];
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut seen: HashMap<u32, ()> = HashMap::with_capacity(edges.len());
    let mut loops = Vec::new();
    for start in starts {
        if seen.contains_key(&start) {
            continue;
        }
        let mut lp = Vec::new();
        let mut v = start;
        while seen.insert(v, ()).is_none() {
            lp.push(v);
            match next.get(&v) {
                Some(n) => v = n[0],
                None => break,
            }
        }
        loops.push(lp);
    }
    loops
}

/// Per face, the triangle laid flat in its own plane (see [`Disk::local`]).
fn flat_triangles(positions: &[DVec3], faces: &[[u32; 3]]) -> Vec<[DVec2; 3]> {
    faces
        .iter()
        .map(|face| {
            let [a, b, c] = face.map(|v| positions[v as usize]);
            let x = (b - a).normalize();
            let n = x.cross(c - a).normalize();
            let y = n.cross(x);
            [
                DVec2::ZERO,
                DVec2::new((b - a).length(), 0.0),
                DVec2::new((c - a).dot(x), (c - a).dot(y)),
            ]
        })
        .collect()
}

/// The two vertices the shrink-free method pins (paper 4.1): the vertex deepest inside the
/// patch (farthest from the boundary, in edges) and its deepest neighbour.
pub fn centre_edge(disk: &Disk) -> [u32; 2] {
    let n = disk.positions.len();
    let neighbours = disk.neighbours();
    let depth = disk.depths(&neighbours);
    // Deepest first, lowest index among equals.
    let deeper = |a: &u32, b: &u32| depth[*a as usize].cmp(&depth[*b as usize]).then(b.cmp(a));
    let centre = (0..n as u32).max_by(deeper).unwrap_or(0);
    let partner = neighbours[centre as usize]
        .iter()
        .copied()
        .max_by(deeper)
        .unwrap_or(centre);
    [centre, partner]
}

/// Makes the pattern counter-clockwise (mirrors it if the solve came out reflected) and moves
/// its bounding box's corner to the origin.
pub fn place_at_origin(disk: &Disk, uv: &mut [DVec2]) {
    let area: f64 = disk
        .faces
        .iter()
        .map(|f| lscm::signed_area(f.map(|v| uv[v as usize])))
        .sum();
    if area < 0.0 {
        uv.iter_mut().for_each(|p| p.x = -p.x);
    }
    let min = uv
        .iter()
        .fold(DVec2::splat(f64::INFINITY), |m, p| m.min(*p));
    uv.iter_mut().for_each(|p| *p -= min);
}

/// Numbers the vertices that are not pinned 0, 1, 2, ... (`usize::MAX` for the pins); also
/// returns how many there are.
fn unknown_indices(n: usize, pins: [u32; 2]) -> (Vec<usize>, usize) {
    let mut free = vec![usize::MAX; n];
    let mut count = 0;
    for (v, slot) in free.iter_mut().enumerate() {
        if !pins.contains(&(v as u32)) {
            *slot = count;
            count += 1;
        }
    }
    (free, count)
}
