//! Resampling the hull into near-equilateral, uniformly sized triangles (paper 3.2, after Turk
//! 1992), by isotropic remeshing (Botsch & Kobbelt 2004): split edges longer than 4/3 L,
//! collapse edges shorter than 4/5 L, flip edges toward valence 6, relax vertices tangentially
//! and project them back onto the hull. The hull's sharp edges (creases) and corners are kept:
//! crease vertices slide only along their own crease, corners never move. What counts as sharp
//! depends on the target size: a fold is a crease when triangles spanning it would cut off more
//! than the tolerance; thin bevels are merged into one fold first ([`super::prepare`]); and of
//! two creases running side by side too close for good triangles between them, only the
//! sharper is kept, or they meet in a corner. At the end, the faces that still cut across a
//! hull corner or fold by more than twice the tolerance are split, and needles collapse.

use crate::mesh::parry_bridge::{Surface, SurfaceError};
use crate::mesh::{TriMesh, sorted_edge, triangle_area, triangle_normal};
use glam::Vec3;
use std::collections::{HashMap, HashSet};

/// Parameters of [`remesh`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct RemeshOptions {
    /// Number of vertices to aim for (the result is within a few percent). Default 1000;
    /// 200 to 20000.
    pub target_vertices: usize,
    /// Split / collapse / flip / relax rounds. Default 12.
    pub iterations: usize,
    /// How far G may stray from the hull, as a share of the hull's bounding-box diagonal.
    /// Hull edges and vertices sharp enough to cause more at the target edge length are kept
    /// as creases and corners. Default 0.002.
    pub tolerance: f32,
}

impl Default for RemeshOptions {
    fn default() -> Self {
        RemeshOptions {
            target_vertices: 1000,
            iterations: 12,
            tolerance: 0.002,
        }
    }
}

/// Smallest and largest vertex counts [`remesh`] accepts.
pub const VERTEX_RANGE: std::ops::RangeInclusive<usize> = 200..=20_000;

/// When an edge flip counts as an improvement.
#[derive(Clone, Copy, PartialEq)]
enum FlipRule {
    /// The four vertices' valences get closer to 6 (4 on the open border).
    Valence,
    /// The edge is not locally Delaunay: a flat cap or a needle becomes two better triangles.
    Delaunay,
}

/// How a vertex of the remeshed surface may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum VertexKind {
    /// Anywhere on the surface.
    Free,
    /// Along a crease (a sharp hull edge, or the open border of a draping cover).
    Crease,
    /// Fixed: a sharp hull corner, where creases meet or turn.
    Corner,
}

/// The resampled hull G.
#[derive(Clone, Debug)]
pub struct Remeshed {
    /// The new mesh; every vertex lies on the hull.
    pub mesh: TriMesh,
    /// How each vertex was constrained.
    pub kinds: Vec<VertexKind>,
    /// The edge length aimed for, in millimetres.
    pub target_edge: f32,
}

/// Why remeshing failed.
#[derive(Debug, thiserror::Error)]
pub enum RemeshError {
    /// The requested vertex count is outside [`VERTEX_RANGE`].
    #[error("vertex count {requested} is outside the supported range {min} to {max}")]
    VertexCount {
        /// Asked for.
        requested: usize,
        /// Smallest allowed.
        min: usize,
        /// Largest allowed.
        max: usize,
    },
    /// The hull has no area.
    #[error("the hull has no area to remesh")]
    NoArea,
    /// The hull could not be prepared for projection.
    #[error(transparent)]
    Surface(#[from] SurfaceError),
}

/// Largest turn (degrees) of a crease line at a vertex before the vertex becomes a corner.
const CORNER_TURN_DEG: f32 = 30.0;
/// Folds sharper than this (degrees) are always creases that G keeps.
const CREASE_DEG: f32 = 30.0;
/// Folds sharper than this (degrees) may be creases, if the tolerance needs them.
const MIN_CREASE_DEG: f32 = 15.0;
/// The smallest edge the sizing field asks for, as a share of the target edge L.
const MIN_SIZE: f32 = 0.5;
/// How fast the sizing field may grow with distance from a curved spot.
const SIZE_GRADING: f32 = 0.5;
/// Hull edges shorter than this share of L are collapsed before remeshing (see
/// [`super::prepare`]).
const BEVEL: f32 = 0.3;
/// Crease vertices of two creases closer than this share of the target edge length merge.
const CLOSE_CREASES: f32 = 0.3;
/// Two crease edges meeting within this (degrees) of a straight line are one crease.
const CONTINUE_DEG: f32 = 15.0;
/// Edges shorter than this share of their wanted length are needles, collapsed at the end.
const NEEDLE: f32 = 1.0 / 3.0;
/// Faces that stray more than this many tolerances from the hull after the closing rounds
/// are refined.
const FAR: f32 = 2.0;
/// Refinement passes after the closing rounds.
const REFINE_PASSES: usize = 2;
/// Each refinement pass splits at most one edge per this many requested vertices, so it mends
/// a few faces and never remeshes a cover whose vertex count is too low for the tolerance.
const REFINE_SHARE: usize = 40;
/// Closing rounds of relaxation and Delaunay flips, after the last split and collapse.
const FINAL_ROUNDS: usize = 3;
/// Step size of the tangential relaxation.
const RELAX_STEP: f32 = 0.6;
/// Smallest cosine between face normals that a flip or collapse may create.
const MIN_NORMAL_COS: f32 = 0.9;

/// Resamples `hull` into near-equilateral triangles of uniform size.
pub fn remesh(hull: &TriMesh, opts: &RemeshOptions) -> Result<Remeshed, RemeshError> {
    if !VERTEX_RANGE.contains(&opts.target_vertices) {
        return Err(RemeshError::VertexCount {
            requested: opts.target_vertices,
            min: *VERTEX_RANGE.start(),
            max: *VERTEX_RANGE.end(),
        });
    }
    let area = hull.area();
    if area.is_nan() || area <= 0.0 {
        return Err(RemeshError::NoArea);
    }
    // Equilateral triangles of side L, about two per vertex, cover the area.
    let mut target = (2.0 * area / (3f32.sqrt() * opts.target_vertices as f32)).sqrt();
    let diagonal = crate::mesh::Aabb::of(&hull.positions).map_or(0.0, |b| b.diagonal());
    let tolerance = opts.tolerance * diagonal;
    let true_hull = Surface::new(hull)?;
    let true_probes = stand_out_probes(hull, target, tolerance);
    let hull = &super::prepare::merge_bevels(hull, BEVEL * target, tolerance);
    let surface = Surface::new(hull)?;
    let mut work = Work::from_hull(hull, target, tolerance);
    let probes = stand_out_probes(hull, target, tolerance);
    for iteration in 0..opts.iterations {
        // The first round starts from the hull itself, which has no error to measure.
        if iteration > 0 {
            let error = work.measure(&probes, &surface)?;
            work.update_sizes(&error, tolerance, target);
        }
        work.split_long();
        work.collapse_short(target, 4.0 / 5.0);
        work.flip(FlipRule::Valence, &surface, tolerance);
        work.relax(&surface, 2);
        work.snap_to_tips(&probes.vertices, tolerance, opts.target_vertices / 20)?;
        // Steer the edge length toward the requested vertex count while there are rounds left.
        if iteration + 3 < opts.iterations {
            let ratio = work.live_vertices() as f32 / opts.target_vertices as f32;
            target *= ratio.sqrt().clamp(0.8, 1.25);
        }
    }
    for _ in 0..FINAL_ROUNDS {
        work.relax(&surface, 2);
        work.flip(FlipRule::Delaunay, &surface, tolerance);
    }
    work.project_onto(&true_hull);
    // Mending what the closing rounds left: faces cutting across a hull corner or fold get
    // split, needles collapse, and every vertex ends on the hull.
    for _ in 0..REFINE_PASSES {
        work.refine_where_far(
            &true_probes,
            &true_hull,
            FAR * tolerance,
            opts.target_vertices / REFINE_SHARE,
        )?;
        work.flip(FlipRule::Delaunay, &true_hull, tolerance);
    }
    work.collapse_short(target, NEEDLE);
    work.project_onto(&true_hull);
    work.flip(FlipRule::Delaunay, &true_hull, tolerance);
    let (mesh, kinds) = work.into_mesh();
    Ok(Remeshed {
        mesh,
        kinds,
        target_edge: target,
    })
}

/// The mesh being remeshed, with its crease edges and vertex constraints.
struct Work {
    pos: Vec<Vec3>,
    /// Wanted edge length around each vertex.
    size: Vec<f32>,
    faces: Vec<[u32; 3]>,
    kind: Vec<VertexKind>,
    /// The crease edges, each with the crease curve (run of hull crease edges between two
    /// corners) it runs along.
    creases: HashMap<[u32; 2], u32>,
    /// The hull's crease edges of each curve, for projecting crease vertices.
    segments: HashMap<u32, Vec<(Vec3, Vec3)>>,
    /// Corners that came from the hull itself (not pinned by snapping).
    hull_corners: usize,
}

impl Work {
    /// Marks as creases the hull edges folded more than [`CREASE_DEG`], and as corners the
    /// crease junctions and the vertices pointed enough that triangles of side `edge` around
    /// them would cut more than `tolerance` off.
    fn from_hull(hull: &TriMesh, edge: f32, tolerance: f32) -> Work {
        // A fold of angle θ spanned by a triangle of side L stands out of it by about Lθ/4:
        // folds that would stand out more than the tolerance are creases too.
        let crease_angle =
            (4.0 * tolerance / edge).clamp(MIN_CREASE_DEG.to_radians(), CREASE_DEG.to_radians());
        let normals = hull.face_normals();
        let mut edge_faces: HashMap<[u32; 2], Vec<usize>> = HashMap::new();
        for (f, face) in hull.faces.iter().enumerate() {
            for i in 0..3 {
                edge_faces
                    .entry(sorted_edge(face[i], face[(i + 1) % 3]))
                    .or_default()
                    .push(f);
            }
        }
        // Each sharp edge with how sharp it is; a border (draping cover) or a non-manifold
        // edge counts as sharpest.
        let mut sharp: Vec<(f32, [u32; 2])> = edge_faces
            .iter()
            .filter_map(|(&edge, faces)| {
                let fold = match faces.as_slice() {
                    [a, b] if normals[*a] != Vec3::ZERO && normals[*b] != Vec3::ZERO => {
                        normals[*a].dot(normals[*b]).clamp(-1.0, 1.0).acos()
                    }
                    [_, _] => 0.0,
                    _ => f32::INFINITY,
                };
                (fold > crease_angle).then_some((fold, edge))
            })
            .collect();
        // Sorted (hash-map order differs from run to run, and G must be the same for the
        // same hull, bit for bit), sharpest first.
        sharp.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        let mut sorted_creases = apart_creases(hull, &sharp, BEVEL * edge);
        sorted_creases.sort_unstable();
        let mut crease_dirs: Vec<Vec<Vec3>> = vec![Vec::new(); hull.positions.len()];
        for &[a, b] in &sorted_creases {
            let d = (hull.positions[b as usize] - hull.positions[a as usize]).normalize_or_zero();
            crease_dirs[a as usize].push(d);
            crease_dirs[b as usize].push(-d);
        }
        let tips = pointed_vertices(hull, edge, tolerance);
        let kind: Vec<VertexKind> = crease_dirs
            .iter()
            .zip(&tips)
            .map(|(dirs, &tip)| match dirs.as_slice() {
                _ if tip => VertexKind::Corner,
                [] => VertexKind::Free,
                [d0, d1]
                    if (-d0.dot(*d1)).clamp(-1.0, 1.0).acos() < CORNER_TURN_DEG.to_radians() =>
                {
                    VertexKind::Crease
                }
                _ => VertexKind::Corner,
            })
            .collect();
        let curve = crease_curves(&sorted_creases, &kind);
        let creases: HashMap<[u32; 2], u32> = sorted_creases
            .iter()
            .copied()
            .zip(curve.iter().copied())
            .collect();
        let mut segments: HashMap<u32, Vec<(Vec3, Vec3)>> = HashMap::new();
        for (&[a, b], &c) in sorted_creases.iter().zip(&curve) {
            let segment = (hull.positions[a as usize], hull.positions[b as usize]);
            segments.entry(c).or_default().push(segment);
        }
        let size = vec![edge; hull.positions.len()];
        let hull_corners = kind.iter().filter(|&&k| k == VertexKind::Corner).count();
        Work {
            pos: hull.positions.clone(),
            size,
            faces: hull.faces.clone(),
            kind,
            creases,
            segments,
            hull_corners,
        }
    }

    fn live_vertices(&self) -> usize {
        self.pos.len()
    }

    /// Measures G against the hull, per vertex: the worst [`Work::face_errors`] of the faces
    /// around it.
    fn measure(&self, probes: &Probes, surface: &Surface) -> Result<Vec<f32>, SurfaceError> {
        let mut error = vec![0.0f32; self.pos.len()];
        for (face, e) in self.faces.iter().zip(self.face_errors(probes, surface)?) {
            for &v in face {
                error[v as usize] = error[v as usize].max(e);
            }
        }
        Ok(error)
    }

    /// Measures G against the hull, per face: how far its centroid and edge midpoints sag
    /// below the hull (`surface`), and how far the probed hull points closest to it stand
    /// out of it.
    fn face_errors(&self, probes: &Probes, surface: &Surface) -> Result<Vec<f32>, SurfaceError> {
        let mut error: Vec<f32> = self
            .faces
            .iter()
            .map(|face| {
                let [a, b, c] = face.map(|v| self.pos[v as usize]);
                [
                    (a + b + c) / 3.0,
                    0.5 * (a + b),
                    0.5 * (b + c),
                    0.5 * (c + a),
                ]
                .iter()
                .map(|&q| surface.distance(q))
                .fold(0.0, f32::max)
            })
            .collect();
        let current = Surface::new(&TriMesh {
            positions: self.pos.clone(),
            faces: self.faces.clone(),
        })?;
        for &p in probes.vertices.iter().chain(&probes.edge_points) {
            let (q, face) = current.closest_point(p);
            error[face as usize] = error[face as usize].max((q - p).length());
        }
        Ok(error)
    }

    /// Adapts the wanted edge length at every vertex to the `error` measured around it: where
    /// that exceeds `tolerance` the size shrinks (a chord's sag grows with the square of its
    /// length), down to [`MIN_SIZE`] of `target`; elsewhere it grows back toward `target`.
    /// Sizes then grade smoothly over the mesh.
    fn update_sizes(&mut self, error: &[f32], tolerance: f32, target: f32) {
        for (v, size) in self.size.iter_mut().enumerate() {
            let factor = (tolerance / error[v].max(f32::MIN_POSITIVE))
                .sqrt()
                .clamp(0.7, 1.2);
            *size = (*size * factor).clamp(MIN_SIZE * target, target);
        }
        let vf = self.vertex_faces();
        for _ in 0..2 {
            for (v, around) in vf.iter().enumerate() {
                for x in neighbours(&self.faces, around, v as u32) {
                    let graded = self.size[x as usize] + SIZE_GRADING * self.len(v as u32, x);
                    self.size[v] = self.size[v].min(graded);
                }
            }
        }
    }

    /// The wanted length of edge (a, b).
    fn wanted(&self, a: u32, b: u32) -> f32 {
        0.5 * (self.size[a as usize] + self.size[b as usize])
    }

    fn len(&self, a: u32, b: u32) -> f32 {
        (self.pos[a as usize] - self.pos[b as usize]).length()
    }

    fn vertex_faces(&self) -> Vec<Vec<u32>> {
        let mut vf = vec![Vec::new(); self.pos.len()];
        for (f, face) in self.faces.iter().enumerate() {
            for &v in face {
                vf[v as usize].push(f as u32);
            }
        }
        vf
    }

    /// Splits every edge longer than 4/3 of its wanted length at its midpoint, repeatedly,
    /// refining the faces around split edges red-green style.
    fn split_long(&mut self) {
        loop {
            let mut seen = HashSet::new();
            let long: Vec<[u32; 2]> = self
                .faces
                .iter()
                .flat_map(|f| (0..3).map(move |i| sorted_edge(f[i], f[(i + 1) % 3])))
                .filter(|&[a, b]| self.len(a, b) > 4.0 / 3.0 * self.wanted(a, b))
                .filter(|&edge| seen.insert(edge))
                .collect();
            if long.is_empty() {
                return;
            }
            self.split_edges(&long);
        }
    }

    /// Splits `edges` at their midpoints, refining the faces around them red-green style; the
    /// new vertices are crease vertices on crease edges and free elsewhere. Returns each new
    /// vertex with the crease curve it lies on, if any.
    fn split_edges(&mut self, edges: &[[u32; 2]]) -> Vec<(u32, Option<u32>)> {
        let mut midpoint: HashMap<[u32; 2], u32> = HashMap::new();
        let mut added = Vec::with_capacity(edges.len());
        for &[a, b] in edges {
            let m = self.pos.len() as u32;
            self.pos
                .push(0.5 * (self.pos[a as usize] + self.pos[b as usize]));
            self.size.push(self.wanted(a, b));
            let curve = self.creases.remove(&[a, b]);
            if let Some(curve) = curve {
                self.creases.insert(sorted_edge(a, m), curve);
                self.creases.insert(sorted_edge(m, b), curve);
            }
            self.kind.push(if curve.is_some() {
                VertexKind::Crease
            } else {
                VertexKind::Free
            });
            midpoint.insert([a, b], m);
            added.push((m, curve));
        }
        let old = std::mem::take(&mut self.faces);
        for face in old {
            let mid: [Option<u32>; 3] = std::array::from_fn(|i| {
                midpoint
                    .get(&sorted_edge(face[i], face[(i + 1) % 3]))
                    .copied()
            });
            self.refine_face(face, mid);
        }
        added
    }

    /// Replaces `face` by the triangles that its split edges (`mid[i]` on edge i→i+1) imply.
    fn refine_face(&mut self, face: [u32; 3], mid: [Option<u32>; 3]) {
        let split = mid.iter().filter(|m| m.is_some()).count();
        let v = |i: usize| face[i % 3];
        match split {
            0 => self.faces.push(face),
            1 => {
                let i = (0..3).find(|&i| mid[i].is_some()).unwrap_or(0);
                let m = mid[i].unwrap_or(face[0]);
                self.faces.push([v(i), m, v(i + 2)]);
                self.faces.push([m, v(i + 1), v(i + 2)]);
            }
            2 => {
                let i = (0..3).find(|&i| mid[i].is_none()).unwrap_or(0);
                let (a, b, c) = (v(i), v(i + 1), v(i + 2));
                let (m1, m2) = (mid[(i + 1) % 3].unwrap_or(b), mid[(i + 2) % 3].unwrap_or(c));
                self.faces.push([m1, c, m2]);
                if self.len(a, m1) < self.len(b, m2) {
                    self.faces.push([a, b, m1]);
                    self.faces.push([a, m1, m2]);
                } else {
                    self.faces.push([a, b, m2]);
                    self.faces.push([b, m1, m2]);
                }
            }
            _ => {
                let [m0, m1, m2] = mid.map(|m| m.unwrap_or(face[0]));
                self.faces.push([face[0], m0, m2]);
                self.faces.push([m0, face[1], m1]);
                self.faces.push([m2, m1, face[2]]);
                self.faces.push([m0, m1, m2]);
            }
        }
    }

    /// Collapses edges shorter than `shorter_than` times their wanted length (4/5 while
    /// remeshing, [`NEEDLE`] at the end), unless that would create an
    /// edge longer than 4/3 of its wanted length, change the topology, fold a face, or move a
    /// crease or a corner off its place. `target` is the round's edge length before the sizing
    /// field refines it.
    fn collapse_short(&mut self, target: f32, shorter_than: f32) {
        let mut vf = self.vertex_faces();
        let mut face_alive = vec![true; self.faces.len()];
        let mut vertex_alive = vec![true; self.pos.len()];
        let topology = TriMesh {
            positions: Vec::new(),
            faces: self.faces.clone(),
        };
        let mut on_border = vec![false; self.pos.len()];
        for v in topology.boundary_edges().into_iter().flatten() {
            on_border[v as usize] = true;
        }
        let mut short: Vec<(f32, [u32; 2])> = topology
            .edges()
            .into_iter()
            .map(|[a, b]| (self.len(a, b) / self.wanted(a, b), [a, b]))
            .filter(|(ratio, _)| *ratio < shorter_than)
            .collect();
        short.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for (_, [a, b]) in short {
            if !vertex_alive[a as usize]
                || !vertex_alive[b as usize]
                || self.len(a, b) >= shorter_than * self.wanted(a, b)
            {
                continue;
            }
            let shared: Vec<u32> = vf[a as usize]
                .iter()
                .copied()
                .filter(|&f| self.faces[f as usize].contains(&b))
                .collect();
            if shared.is_empty() {
                continue;
            }
            let Some((removed, kept, target)) = self.collapse_plan(a, b, &on_border, target) else {
                continue;
            };
            if !self.collapse_is_safe(removed, kept, target, &shared, &vf) {
                continue;
            }
            // Two creases meeting in one vertex make it a corner.
            if self.kind[removed as usize] == VertexKind::Crease
                && self.kind[kept as usize] == VertexKind::Crease
                && !self.creases.contains_key(&sorted_edge(a, b))
            {
                self.kind[kept as usize] = VertexKind::Corner;
            }
            // Carry the removed vertex's creases over to the kept one.
            for x in neighbours(&self.faces, &vf[removed as usize], removed) {
                if let Some(curve) = self.creases.remove(&sorted_edge(removed, x))
                    && x != kept
                {
                    self.creases.insert(sorted_edge(kept, x), curve);
                }
            }
            for &f in &shared {
                face_alive[f as usize] = false;
            }
            let moved: Vec<u32> = vf[removed as usize].clone();
            for f in moved {
                if face_alive[f as usize] {
                    for v in &mut self.faces[f as usize] {
                        if *v == removed {
                            *v = kept;
                        }
                    }
                    vf[kept as usize].push(f);
                }
            }
            for face in shared.iter().map(|&f| self.faces[f as usize]) {
                for v in face {
                    vf[v as usize].retain(|&f| face_alive[f as usize]);
                }
            }
            self.pos[kept as usize] = target;
            vertex_alive[removed as usize] = false;
            vf[removed as usize].clear();
        }
        self.compact(&face_alive, &vertex_alive);
    }

    /// Which end of edge (a, b) goes, which stays, and where the kept one ends up; `None` when
    /// the constraints forbid the collapse. A vertex on the open border (`on_border`) stays.
    fn collapse_plan(
        &self,
        a: u32,
        b: u32,
        on_border: &[bool],
        target: f32,
    ) -> Option<(u32, u32, Vec3)> {
        let (ka, kb) = (self.kind[a as usize], self.kind[b as usize]);
        let along_crease = self.creases.contains_key(&sorted_edge(a, b));
        let mid = 0.5 * (self.pos[a as usize] + self.pos[b as usize]);
        // Creases this close together leave only slivers between them: they meet instead, in
        // the vertex on the border if there is one. Measured against the target length, not
        // the refined one: the sizing field refines just where two creases run close (where a
        // hull face narrows to a point between two sharp edges), and against the refined size
        // the pair would no longer count as close, leaving a thin triangle where they fork.
        let close = self.len(a, b) < CLOSE_CREASES * target;
        let (ba, bb) = (on_border[a as usize], on_border[b as usize]);
        use VertexKind::*;
        match (ka, kb) {
            (Corner, Corner) => None,
            (Free, Free) => Some((a, b, mid)),
            (Crease, Crease) if along_crease => Some((a, b, mid)),
            (Crease, Crease) if close && !ba => Some((a, b, self.pos[b as usize])),
            (Crease, Crease) if close && !bb => Some((b, a, self.pos[a as usize])),
            (Crease, Corner) if close && !ba => Some((a, b, self.pos[b as usize])),
            (Corner, Crease) if close && !bb => Some((b, a, self.pos[a as usize])),
            (Crease, Crease) => None,
            (Free, _) => Some((a, b, self.pos[b as usize])),
            (_, Free) => Some((b, a, self.pos[a as usize])),
            (Crease, Corner) if along_crease => Some((a, b, self.pos[b as usize])),
            (Corner, Crease) if along_crease => Some((b, a, self.pos[a as usize])),
            _ => None,
        }
    }

    fn collapse_is_safe(
        &self,
        removed: u32,
        kept: u32,
        target: Vec3,
        shared: &[u32],
        vf: &[Vec<u32>],
    ) -> bool {
        let nr = neighbours(&self.faces, &vf[removed as usize], removed);
        let nk = neighbours(&self.faces, &vf[kept as usize], kept);
        // Link condition: the two ends share exactly the vertices opposite the edge.
        let common = nr.iter().filter(|x| nk.contains(x)).count();
        if common != shared.len() {
            return false;
        }
        let too_long =
            |x: u32| (self.pos[x as usize] - target).length() > 4.0 / 3.0 * self.wanted(kept, x);
        if nr
            .iter()
            .chain(&nk)
            .any(|&x| x != removed && x != kept && too_long(x))
        {
            return false;
        }
        for &f in vf[removed as usize].iter().chain(&vf[kept as usize]) {
            if shared.contains(&f) {
                continue;
            }
            let face = self.faces[f as usize];
            let before = face.map(|v| self.pos[v as usize]);
            let after = face.map(|v| {
                if v == removed || v == kept {
                    target
                } else {
                    self.pos[v as usize]
                }
            });
            let (n0, n1) = (triangle_normal(before), triangle_normal(after));
            // A face with no area yet has no normal to keep; the collapse may mend it.
            if n1 == Vec3::ZERO || (n0 != Vec3::ZERO && n0.dot(n1) < MIN_NORMAL_COS) {
                return false;
            }
        }
        true
    }

    /// Removes dead faces and vertices and renumbers the rest.
    fn compact(&mut self, face_alive: &[bool], vertex_alive: &[bool]) {
        let mut new_index = vec![u32::MAX; self.pos.len()];
        let mut pos = Vec::with_capacity(self.pos.len());
        let mut kind = Vec::with_capacity(self.pos.len());
        let mut size = Vec::with_capacity(self.pos.len());
        for v in 0..self.pos.len() {
            if vertex_alive[v] {
                new_index[v] = pos.len() as u32;
                pos.push(self.pos[v]);
                kind.push(self.kind[v]);
                size.push(self.size[v]);
            }
        }
        self.faces = self
            .faces
            .iter()
            .zip(face_alive)
            .filter(|(_, alive)| **alive)
            .map(|(f, _)| f.map(|v| new_index[v as usize]))
            .collect();
        self.creases = self
            .creases
            .iter()
            .map(|(&[a, b], &curve)| {
                let edge = sorted_edge(new_index[a as usize], new_index[b as usize]);
                (edge, curve)
            })
            .filter(|([a, b], _)| *a != u32::MAX && *b != u32::MAX)
            .collect();
        self.pos = pos;
        self.kind = kind;
        self.size = size;
    }

    /// Flips interior non-crease edges where `rule` finds an improvement, keeping the
    /// surface's shape. A valence flip whose new edge would sag more than `tolerance` further
    /// below `surface` than the old one is refused: it would cut across a fold of the hull too
    /// gentle to be kept as a crease, which the old edge followed.
    fn flip(&mut self, rule: FlipRule, surface: &Surface, tolerance: f32) {
        let mut vf = self.vertex_faces();
        let edges = TriMesh {
            positions: Vec::new(),
            faces: self.faces.clone(),
        }
        .edges();
        let border: HashSet<u32> = TriMesh {
            positions: Vec::new(),
            faces: self.faces.clone(),
        }
        .boundary_edges()
        .into_iter()
        .flatten()
        .collect();
        let mut valence = vec![0i32; self.pos.len()];
        for &[a, b] in &edges {
            valence[a as usize] += 1;
            valence[b as usize] += 1;
        }
        let target = |v: u32| if border.contains(&v) { 4 } else { 6 };
        for [a, b] in edges {
            if self.creases.contains_key(&[a, b]) {
                continue;
            }
            let shared: Vec<u32> = vf[a as usize]
                .iter()
                .copied()
                .filter(|&f| self.faces[f as usize].contains(&b))
                .collect();
            let [f1, f2] = shared[..] else { continue };
            let (Some(c1), Some(c2)) = (
                opposite(self.faces[f1 as usize], a, b),
                opposite(self.faces[f2 as usize], a, b),
            ) else {
                continue;
            };
            // f_ab has the directed edge a→b with opposite c; the other has b→a with opposite d.
            let (f_ab, c, f_ba, d) = if has_directed(self.faces[f1 as usize], a, b) {
                (f1, c1, f2, c2)
            } else {
                (f2, c2, f1, c1)
            };
            if c == d
                || vf[c as usize]
                    .iter()
                    .any(|&f| self.faces[f as usize].contains(&d))
            {
                continue;
            }
            let deviation = |va: i32, vb: i32, vc: i32, vd: i32| {
                (va - target(a)).abs()
                    + (vb - target(b)).abs()
                    + (vc - target(c)).abs()
                    + (vd - target(d)).abs()
            };
            let (va, vb, vc, vd) = (
                valence[a as usize],
                valence[b as usize],
                valence[c as usize],
                valence[d as usize],
            );
            let p = |v: u32| self.pos[v as usize];
            // Delaunay: the angles facing the edge sum to more than π (a flat cap or a
            // needle); the flip then improves the worst angle.
            let facing =
                (p(a) - p(c)).angle_between(p(b) - p(c)) + (p(a) - p(d)).angle_between(p(b) - p(d));
            let improves = match rule {
                FlipRule::Valence => {
                    deviation(va - 1, vb - 1, vc + 1, vd + 1) < deviation(va, vb, vc, vd)
                }
                FlipRule::Delaunay => facing > std::f32::consts::PI + 0.05,
            };
            if !improves {
                continue;
            }
            let (new1, new2) = ([a, d, c], [d, b, c]);
            let n_old = triangle_normal([p(a), p(b), p(c)]) + triangle_normal([p(b), p(a), p(d)]);
            let (n1, n2) = (triangle_normal(new1.map(p)), triangle_normal(new2.map(p)));
            let tiny = 1e-6 * self.len(a, b).powi(2);
            // A nearly flat cap has no trustworthy normal: then only the new pair must agree.
            let trust_old = rule == FlipRule::Valence;
            if n1.dot(n2) < MIN_NORMAL_COS
                || (trust_old && (n1.dot(n_old) <= 0.0 || n2.dot(n_old) <= 0.0))
                || triangle_area(new1.map(p)) < tiny
                || triangle_area(new2.map(p)) < tiny
            {
                continue;
            }
            let sag = |x: u32, y: u32| surface.distance(0.5 * (p(x) + p(y)));
            if rule == FlipRule::Valence && sag(c, d) > sag(a, b) + tolerance {
                continue;
            }
            self.faces[f_ab as usize] = new1;
            self.faces[f_ba as usize] = new2;
            vf[a as usize].retain(|&f| f != f_ba);
            vf[b as usize].retain(|&f| f != f_ab);
            vf[c as usize].push(f_ba);
            vf[d as usize].push(f_ab);
            valence[a as usize] -= 1;
            valence[b as usize] -= 1;
            valence[c as usize] += 1;
            valence[d as usize] += 1;
        }
    }

    /// Moves every free vertex toward the centroid of its neighbours within the tangent plane,
    /// and every crease vertex toward the middle of its two crease neighbours, then projects
    /// them back onto the hull (free) or onto the hull's creases (crease). Corners stay.
    fn relax(&mut self, surface: &Surface, rounds: usize) {
        for _ in 0..rounds {
            let vf = self.vertex_faces();
            let mesh = TriMesh {
                positions: self.pos.clone(),
                faces: self.faces.clone(),
            };
            let normals = mesh.vertex_normals();
            let mut next = self.pos.clone();
            for v in 0..self.pos.len() {
                let around = neighbours(&self.faces, &vf[v], v as u32);
                if around.is_empty() {
                    continue;
                }
                let p = self.pos[v];
                match self.kind[v] {
                    VertexKind::Free => {
                        let centroid = around.iter().map(|&x| self.pos[x as usize]).sum::<Vec3>()
                            / around.len() as f32;
                        let n = normals[v];
                        let step = centroid - p;
                        next[v] = surface
                            .closest_point(p + RELAX_STEP * (step - n * n.dot(step)))
                            .0;
                    }
                    VertexKind::Crease => {
                        let along: Vec<u32> = around
                            .into_iter()
                            .filter(|&x| self.creases.contains_key(&sorted_edge(v as u32, x)))
                            .collect();
                        if let [x, y] = along[..] {
                            let (px, py) = (self.pos[x as usize], self.pos[y as usize]);
                            let moved = p + RELAX_STEP * (0.5 * (px + py) - p);
                            let curves = [x, y].map(|z| self.creases[&sorted_edge(v as u32, z)]);
                            next[v] = self.project_to_crease(moved, curves);
                        }
                    }
                    VertexKind::Corner => {}
                }
            }
            self.pos = next;
        }
    }

    /// Pins G onto the probed hull vertices `tips` that still stand out of it by more than
    /// `tolerance`, worst first: the nearest free vertex of the face they stand out of moves
    /// onto the hull vertex, if it is within half its wanted edge length, and stays there as
    /// a corner. At most `budget` vertices are pinned in all, so pins never crowd out the
    /// remeshing.
    fn snap_to_tips(
        &mut self,
        tips: &[Vec3],
        tolerance: f32,
        budget: usize,
    ) -> Result<(), SurfaceError> {
        let pinned = self
            .kind
            .iter()
            .filter(|&&k| k == VertexKind::Corner)
            .count()
            - self.hull_corners;
        let mut budget = budget.saturating_sub(pinned);
        if budget == 0 || tips.is_empty() {
            return Ok(());
        }
        let current = Surface::new(&TriMesh {
            positions: self.pos.clone(),
            faces: self.faces.clone(),
        })?;
        let mut standing_out: Vec<(f32, Vec3, u32)> = tips
            .iter()
            .filter_map(|&h| {
                let (q, face) = current.closest_point(h);
                let out = (q - h).length();
                (out > tolerance).then_some((out, h, face))
            })
            .collect();
        standing_out.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (_, h, face) in standing_out {
            if budget == 0 {
                break;
            }
            let distance = |v: u32| (self.pos[v as usize] - h).length();
            let nearest = self.faces[face as usize]
                .into_iter()
                .min_by(|&a, &b| distance(a).total_cmp(&distance(b)));
            if let Some(v) = nearest
                && self.kind[v as usize] == VertexKind::Free
                && distance(v) < 0.5 * self.size[v as usize]
            {
                self.pos[v as usize] = h;
                self.kind[v as usize] = VertexKind::Corner;
                budget -= 1;
            }
        }
        Ok(())
    }

    /// Splits the longest edge of the faces that stray more than `threshold` from the hull
    /// (`surface`, with the `probes` standing out of it), worst first and at most `budget`
    /// of them, and puts the new vertices on the hull: the closing rounds of relaxation can
    /// leave a face across a corner or a fold that the sizing field had refined.
    fn refine_where_far(
        &mut self,
        probes: &Probes,
        surface: &Surface,
        threshold: f32,
        budget: usize,
    ) -> Result<(), SurfaceError> {
        let error = self.face_errors(probes, surface)?;
        let mut far: Vec<usize> = (0..self.faces.len())
            .filter(|&f| error[f] > threshold)
            .collect();
        far.sort_by(|&x, &y| error[y].total_cmp(&error[x]).then(x.cmp(&y)));
        far.truncate(budget);
        let mut longest: Vec<[u32; 2]> = far
            .into_iter()
            .filter_map(|f| {
                let face = self.faces[f];
                (0..3)
                    .map(|i| sorted_edge(face[i], face[(i + 1) % 3]))
                    .max_by(|x, y| self.len(x[0], x[1]).total_cmp(&self.len(y[0], y[1])))
            })
            .collect();
        longest.sort_unstable();
        longest.dedup();
        for (v, curve) in self.split_edges(&longest) {
            let p = self.pos[v as usize];
            self.pos[v as usize] = match curve {
                Some(c) => self.project_to_crease(p, [c, c]),
                None => surface.closest_point(p).0,
            };
        }
        Ok(())
    }

    /// Moves every vertex but the corners to its closest point on `hull`: G was remeshed
    /// on the hull with its bevels merged, which lies slightly inside the hull itself.
    fn project_onto(&mut self, hull: &Surface) {
        for (p, kind) in self.pos.iter_mut().zip(&self.kind) {
            if *kind != VertexKind::Corner {
                *p = hull.closest_point(*p).0;
            }
        }
    }

    /// The closest point on the hull crease curves `curves` (those of the vertex's two crease
    /// edges): a crease vertex stays on its own crease, even where another runs close by, and
    /// could otherwise slide onto it and lay faces flat along it.
    fn project_to_crease(&self, p: Vec3, curves: [u32; 2]) -> Vec3 {
        let mut best = (f32::INFINITY, p);
        let second = (curves[1] != curves[0]).then_some(curves[1]);
        let segments = [Some(curves[0]), second]
            .into_iter()
            .flatten()
            .filter_map(|c| self.segments.get(&c))
            .flatten();
        for &(a, b) in segments {
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared().max(f32::MIN_POSITIVE)).clamp(0.0, 1.0);
            let q = a + t * ab;
            let d = (q - p).length_squared();
            if d < best.0 {
                best = (d, q);
            }
        }
        best.1
    }

    fn into_mesh(self) -> (TriMesh, Vec<VertexKind>) {
        (
            TriMesh {
                positions: self.pos,
                faces: self.faces,
            },
            self.kind,
        )
    }
}

/// Points of the hull that may stand out of G by more than the tolerance.
struct Probes {
    /// Hull vertices off the open border that are pointed enough to matter.
    vertices: Vec<Vec3>,
    /// Points along hull edges longer than half the target edge.
    edge_points: Vec<Vec3>,
}

/// The hull vertices that could stand out of triangles of side `edge` by more than half of
/// `tolerance` (a cone of angle deficit δ rises about r·sqrt(δ/π) over a disc of radius
/// r = L/√3), and points along long hull edges. A dense hull of a smooth object has few of
/// either: its error is the sag of G's own triangles, measured separately.
fn stand_out_probes(hull: &TriMesh, edge: f32, tolerance: f32) -> Probes {
    let deficit = angle_deficits(hull);
    // The open border (a draping cover's ground line) is kept by its crease vertices.
    let border: HashSet<u32> = hull.boundary_edges().into_iter().flatten().collect();
    let vertices = (0..hull.positions.len())
        .filter(|&v| !border.contains(&(v as u32)))
        .filter(|&v| {
            edge / 3f32.sqrt() * (deficit[v].max(0.0) / std::f32::consts::PI).sqrt()
                > 0.5 * tolerance
        })
        .map(|v| hull.positions[v])
        .collect();
    let spacing = 0.5 * edge;
    let mut edge_points = Vec::new();
    for [a, b] in hull.edges() {
        let (pa, pb) = (hull.positions[a as usize], hull.positions[b as usize]);
        let n = ((pa - pb).length() / spacing).ceil().min(64.0) as usize;
        edge_points.extend((1..n).map(|i| pa.lerp(pb, i as f32 / n as f32)));
    }
    Probes {
        vertices,
        edge_points,
    }
}

/// 2π minus the sum of the face angles at each vertex (π minus it on a border): how pointed
/// the surface is there.
pub(super) fn angle_deficits(mesh: &TriMesh) -> Vec<f32> {
    let mut sum = vec![0.0f32; mesh.positions.len()];
    for f in 0..mesh.faces.len() {
        let tri = mesh.triangle(f);
        for (i, &v) in mesh.faces[f].iter().enumerate() {
            sum[v as usize] += crate::mesh::corner_angle(tri, i);
        }
    }
    let mut full = vec![std::f32::consts::TAU; mesh.positions.len()];
    for [a, b] in mesh.boundary_edges() {
        full[a as usize] = std::f32::consts::PI;
        full[b as usize] = std::f32::consts::PI;
    }
    sum.iter().zip(&full).map(|(s, f)| f - s).collect()
}

/// The hull vertices pointed enough that triangles of side `edge` around them would cut more
/// than `tolerance` off: a cone of angle deficit δ rises about r·sqrt(δ/π) over a disc of
/// radius r = L/√3. Of two such vertices closer than L/2 only the more pointed one is kept,
/// so fixed vertices never crowd into slivers.
fn pointed_vertices(hull: &TriMesh, edge: f32, tolerance: f32) -> Vec<bool> {
    let deficit = angle_deficits(hull);
    let mut order: Vec<usize> = (0..deficit.len()).collect();
    order.sort_by(|&a, &b| deficit[b].total_cmp(&deficit[a]).then(a.cmp(&b)));
    let mut chosen: Vec<usize> = Vec::new();
    let mut tip = vec![false; deficit.len()];
    for v in order {
        let rise =
            MIN_SIZE * edge / 3f32.sqrt() * (deficit[v].max(0.0) / std::f32::consts::PI).sqrt();
        if rise <= tolerance {
            break;
        }
        let p = hull.positions[v];
        if chosen
            .iter()
            .all(|&c| (hull.positions[c] - p).length() >= 0.5 * edge)
        {
            chosen.push(v);
            tip[v] = true;
        }
    }
    tip
}

/// The sharp edges `sharp` (sharpest first) that G keeps as creases: of two creases running
/// side by side closer than `apart`, G can keep only one without slivers between them, so
/// an edge lying mostly within `apart` of a sharper kept one is dropped.
fn apart_creases(hull: &TriMesh, sharp: &[(f32, [u32; 2])], apart: f32) -> Vec<[u32; 2]> {
    let segment = |[a, b]: [u32; 2]| (hull.positions[a as usize], hull.positions[b as usize]);
    let distance = |p: Vec3, (a, b): (Vec3, Vec3)| {
        let ab = b - a;
        let t = ((p - a).dot(ab) / ab.length_squared().max(f32::MIN_POSITIVE)).clamp(0.0, 1.0);
        (a + t * ab - p).length()
    };
    let mut kept: Vec<[u32; 2]> = Vec::new();
    for &(fold, edge) in sharp {
        let (a, b) = segment(edge);
        // Samples inside the edge, about `apart` apart; the ends are shared with neighbours.
        let n = ((a - b).length() / apart).ceil().max(2.0) as usize;
        // A kept edge that carries this one straight on is the same crease, not a neighbour.
        let beside: Vec<(Vec3, Vec3)> = kept
            .iter()
            .filter(|&&k| !continues(hull, edge, k))
            .map(|&k| segment(k))
            .collect();
        let near = (1..n)
            .filter(|&i| {
                let p = a.lerp(b, i as f32 / n as f32);
                beside.iter().any(|&k| distance(p, k) < apart)
            })
            .count();
        if fold.is_infinite() || 2 * near < n - 1 {
            kept.push(edge);
        }
    }
    kept
}

/// True when hull edges `e` and `k` share a vertex and run on from it within
/// [`CONTINUE_DEG`] of a straight line.
fn continues(hull: &TriMesh, e: [u32; 2], k: [u32; 2]) -> bool {
    let Some(&v) = e.iter().find(|v| k.contains(v)) else {
        return false;
    };
    let other = |[x, y]: [u32; 2]| if x == v { y } else { x };
    let p = hull.positions[v as usize];
    let d0 = (hull.positions[other(e) as usize] - p).normalize_or_zero();
    let d1 = (hull.positions[other(k) as usize] - p).normalize_or_zero();
    -d0.dot(d1) > CONTINUE_DEG.to_radians().cos()
}

/// Per crease edge of `creases`, its curve: the run of crease edges it belongs to, joined at
/// the hull vertices of kind crease (two crease edges meeting nearly straight) and ending at
/// corners. Numbered by the curve's first edge in `creases`.
fn crease_curves(creases: &[[u32; 2]], kind: &[VertexKind]) -> Vec<u32> {
    let mut at: HashMap<u32, Vec<usize>> = HashMap::new();
    for (i, edge) in creases.iter().enumerate() {
        for &v in edge {
            at.entry(v).or_default().push(i);
        }
    }
    let mut curves = crate::mesh::union_find::UnionFind::new(creases.len());
    for (&v, edges) in &at {
        if let [i, j] = edges[..]
            && kind[v as usize] == VertexKind::Crease
        {
            curves.union(i, j);
        }
    }
    (0..creases.len()).map(|i| curves.find(i) as u32).collect()
}

/// The vertices around `v`, from the faces `around` that use it, each once, in a stable order.
pub(super) fn neighbours(faces: &[[u32; 3]], around: &[u32], v: u32) -> Vec<u32> {
    let mut out: Vec<u32> = around
        .iter()
        .flat_map(|&f| faces[f as usize])
        .filter(|&x| x != v)
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// The vertex of `face` that is neither `a` nor `b`.
fn opposite(face: [u32; 3], a: u32, b: u32) -> Option<u32> {
    face.into_iter().find(|&v| v != a && v != b)
}

/// True when `face` runs a→b (rather than b→a).
fn has_directed(face: [u32; 3], a: u32, b: u32) -> bool {
    (0..3).any(|i| face[i] == a && face[(i + 1) % 3] == b)
}
