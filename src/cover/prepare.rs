//! Preparing the hull for remeshing.
//!
//! The hull of a polygon soup or of a scan often turns a sharp edge through a band of long,
//! thin faces, each fold too gentle to count as a crease although the band as a whole turns
//! sharply. Triangles of the target size span the band and cut it off. Collapsing the band's
//! short cross edges ([`merge_bevels`]) leaves one fold where the band was, which the remesher
//! then keeps as a crease.

use crate::mesh::parry_bridge::triangle_distance;
use crate::mesh::{TriMesh, sorted_edge, triangle_normal};
use glam::Vec3;
use std::collections::HashSet;

/// Collapses the hull edges shorter than `shortest`, shortest first, as long as the surface
/// moves less than `tolerance` and no face flips. Each collapse keeps the end with the larger
/// angle deficit (the more pointed one), so every vertex of the result is a vertex of `hull`;
/// an end on the open border (a draping cover's ground line) is always kept, and the border
/// itself only shortens along its own edges.
pub fn merge_bevels(hull: &TriMesh, shortest: f32, tolerance: f32) -> TriMesh {
    let mut merge = Merge::new(hull);
    while merge.pass(shortest, tolerance) {}
    merge.into_mesh()
}

/// The hull while its short edges collapse.
struct Merge {
    pos: Vec<Vec3>,
    faces: Vec<[u32; 3]>,
    face_alive: Vec<bool>,
    /// The faces around each vertex (live ones only).
    vertex_faces: Vec<Vec<u32>>,
    /// Angle deficit per vertex, summed over the vertices merged into it.
    deficit: Vec<f32>,
    on_border: Vec<bool>,
    border_edges: HashSet<[u32; 2]>,
}

impl Merge {
    fn new(hull: &TriMesh) -> Merge {
        let mut vertex_faces = vec![Vec::new(); hull.positions.len()];
        for (f, face) in hull.faces.iter().enumerate() {
            for &v in face {
                vertex_faces[v as usize].push(f as u32);
            }
        }
        let border_edges: HashSet<[u32; 2]> = hull.boundary_edges().into_iter().collect();
        let mut on_border = vec![false; hull.positions.len()];
        for &[a, b] in &border_edges {
            on_border[a as usize] = true;
            on_border[b as usize] = true;
        }
        Merge {
            pos: hull.positions.clone(),
            faces: hull.faces.clone(),
            face_alive: vec![true; hull.faces.len()],
            vertex_faces,
            deficit: super::remesh::angle_deficits(hull),
            on_border,
            border_edges,
        }
    }

    /// One sweep over the short edges, each vertex moved at most once; true if any collapsed.
    fn pass(&mut self, shortest: f32, tolerance: f32) -> bool {
        let mut short: Vec<(f32, [u32; 2])> = self
            .live_edges()
            .into_iter()
            .map(|[a, b]| {
                (
                    (self.pos[a as usize] - self.pos[b as usize]).length(),
                    [a, b],
                )
            })
            .filter(|(length, _)| *length < shortest)
            .collect();
        short.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let mut touched = vec![false; self.pos.len()];
        let mut any = false;
        for (_, [a, b]) in short {
            if touched[a as usize] || touched[b as usize] {
                continue;
            }
            let Some((removed, kept)) = self.plan(a, b) else {
                continue;
            };
            if self.collapse(removed, kept, tolerance) {
                for x in self.neighbours(kept) {
                    touched[x as usize] = true;
                }
                touched[kept as usize] = true;
                touched[removed as usize] = true;
                any = true;
            }
        }
        any
    }

    /// Which end of (a, b) goes and which stays, or `None` when the border forbids it.
    fn plan(&self, a: u32, b: u32) -> Option<(u32, u32)> {
        let (ba, bb) = (self.on_border[a as usize], self.on_border[b as usize]);
        let by_deficit = || {
            if self.deficit[a as usize] >= self.deficit[b as usize] {
                (b, a)
            } else {
                (a, b)
            }
        };
        match (ba, bb) {
            (true, true) if self.border_edges.contains(&sorted_edge(a, b)) => Some(by_deficit()),
            (true, true) => None,
            (true, false) => Some((b, a)),
            (false, true) => Some((a, b)),
            (false, false) => Some(by_deficit()),
        }
    }

    /// Moves `removed` onto `kept` if that keeps the surface a manifold within `tolerance`
    /// of where it was, with no face flipped.
    fn collapse(&mut self, removed: u32, kept: u32, tolerance: f32) -> bool {
        let around = self.vertex_faces[removed as usize].clone();
        let (shared, moved): (Vec<u32>, Vec<u32>) = around
            .iter()
            .partition(|&&f| self.faces[f as usize].contains(&kept));
        if shared.is_empty() {
            return false;
        }
        // Link condition: the two ends share exactly the vertices opposite the edge.
        let (nr, nk) = (self.neighbours(removed), self.neighbours(kept));
        if nr.iter().filter(|x| nk.contains(x)).count() != shared.len() {
            return false;
        }
        let mut new_faces = Vec::with_capacity(moved.len());
        for &f in &moved {
            let face = self.faces[f as usize];
            let before = triangle_normal(face.map(|v| self.pos[v as usize]));
            let after_face = face.map(|v| if v == removed { kept } else { v });
            let after = triangle_normal(after_face.map(|v| self.pos[v as usize]));
            if after == Vec3::ZERO || after.dot(before) <= 0.0 {
                return false;
            }
            new_faces.push(after_face);
        }
        // The removed vertex must stay within tolerance of the faces that now cover it.
        let p = self.pos[removed as usize];
        let covered = new_faces
            .iter()
            .map(|face| triangle_distance(p, face.map(|v| self.pos[v as usize])))
            .fold(f32::INFINITY, f32::min);
        if covered > tolerance {
            return false;
        }
        for &f in &shared {
            self.face_alive[f as usize] = false;
            for v in self.faces[f as usize] {
                self.vertex_faces[v as usize].retain(|&g| g != f);
            }
        }
        for (&f, face) in moved.iter().zip(new_faces) {
            self.faces[f as usize] = face;
            self.vertex_faces[kept as usize].push(f);
        }
        self.vertex_faces[removed as usize].clear();
        self.deficit[kept as usize] += self.deficit[removed as usize];
        if self.on_border[removed as usize] {
            self.border_edges = self
                .border_edges
                .iter()
                .map(|&[x, y]| {
                    let r = |v: u32| if v == removed { kept } else { v };
                    sorted_edge(r(x), r(y))
                })
                .filter(|[x, y]| x != y)
                .collect();
        }
        true
    }

    fn neighbours(&self, v: u32) -> Vec<u32> {
        super::remesh::neighbours(&self.faces, &self.vertex_faces[v as usize], v)
    }

    fn live_edges(&self) -> Vec<[u32; 2]> {
        let mut edges: Vec<[u32; 2]> = self
            .faces
            .iter()
            .zip(&self.face_alive)
            .filter(|(_, alive)| **alive)
            .flat_map(|(f, _)| (0..3).map(move |i| sorted_edge(f[i], f[(i + 1) % 3])))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        edges
    }

    /// The live faces over the vertices still used, renumbered.
    fn into_mesh(self) -> TriMesh {
        let live: Vec<[u32; 3]> = self
            .faces
            .iter()
            .zip(&self.face_alive)
            .filter(|(_, alive)| **alive)
            .map(|(f, _)| *f)
            .collect();
        let mut index = vec![u32::MAX; self.pos.len()];
        let mut positions = Vec::new();
        for face in &live {
            for &v in face {
                if index[v as usize] == u32::MAX {
                    index[v as usize] = positions.len() as u32;
                    positions.push(self.pos[v as usize]);
                }
            }
        }
        TriMesh {
            positions,
            faces: live.iter().map(|f| f.map(|v| index[v as usize])).collect(),
        }
    }
}
