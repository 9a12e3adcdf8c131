//! Triangle meshes and point sets, and reading them from model files.
//!
//! Connectivity lives in plain index arrays; geometry in `glam::Vec3` (millimetres, y up once
//! loaded). Only the points of a model matter for a cover, so a polygon soup or a point cloud is
//! as good an input as a clean mesh.

pub mod demo;
pub mod io;
pub mod parry_bridge;
pub mod union_find;

use glam::Vec3;

/// An indexed triangle mesh: positions and counter-clockwise (outward) triangles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions, in millimetres.
    pub positions: Vec<Vec3>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub faces: Vec<[u32; 3]>,
}

impl TriMesh {
    /// The three corner positions of face `f`.
    pub fn triangle(&self, f: usize) -> [Vec3; 3] {
        self.faces[f].map(|v| self.positions[v as usize])
    }

    /// Every undirected edge once, as `[low, high]` vertex pairs, in a deterministic order.
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut edges: Vec<[u32; 2]> = self
            .faces
            .iter()
            .flat_map(|f| (0..3).map(move |i| sorted_edge(f[i], f[(i + 1) % 3])))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        edges
    }

    /// Edges used by exactly one face: the open border of a draping cover.
    pub fn boundary_edges(&self) -> Vec<[u32; 2]> {
        let mut edges: Vec<[u32; 2]> = self
            .faces
            .iter()
            .flat_map(|f| (0..3).map(move |i| sorted_edge(f[i], f[(i + 1) % 3])))
            .collect();
        edges.sort_unstable();
        let mut boundary = Vec::new();
        let mut i = 0;
        while i < edges.len() {
            let mut j = i + 1;
            while j < edges.len() && edges[j] == edges[i] {
                j += 1;
            }
            if j - i == 1 {
                boundary.push(edges[i]);
            }
            i = j;
        }
        boundary
    }

    /// The mean length of the edges (0 for a mesh with none): the scale the simulation's
    /// steps and tolerances are measured in.
    pub fn mean_edge_length(&self) -> f32 {
        let edges = self.edges();
        let total: f32 = edges
            .iter()
            .map(|&[a, b]| self.positions[a as usize].distance(self.positions[b as usize]))
            .sum();
        total / edges.len().max(1) as f32
    }

    /// Total surface area.
    pub fn area(&self) -> f32 {
        (0..self.faces.len())
            .map(|f| triangle_area(self.triangle(f)))
            .sum()
    }

    /// Unit normal of each face (zero for a degenerate face).
    pub fn face_normals(&self) -> Vec<Vec3> {
        (0..self.faces.len())
            .map(|f| triangle_normal(self.triangle(f)))
            .collect()
    }

    /// Angle-weighted unit vertex normals: the standard choice at creases, where area weights
    /// would lean toward the larger faces.
    pub fn vertex_normals(&self) -> Vec<Vec3> {
        let mut normals = vec![Vec3::ZERO; self.positions.len()];
        for f in 0..self.faces.len() {
            let tri = self.triangle(f);
            let n = triangle_normal(tri);
            for (i, &v) in self.faces[f].iter().enumerate() {
                normals[v as usize] += n * corner_angle(tri, i);
            }
        }
        normals.iter().map(|n| n.normalize_or_zero()).collect()
    }
}

/// An undirected edge key with the smaller index first.
pub fn sorted_edge(a: u32, b: u32) -> [u32; 2] {
    if a < b { [a, b] } else { [b, a] }
}

/// Area of a triangle.
pub fn triangle_area([a, b, c]: [Vec3; 3]) -> f32 {
    0.5 * (b - a).cross(c - a).length()
}

/// Unit normal of a counter-clockwise triangle, zero when degenerate.
pub fn triangle_normal([a, b, c]: [Vec3; 3]) -> Vec3 {
    (b - a).cross(c - a).normalize_or_zero()
}

/// Interior angle (radians) of a triangle at corner `i`.
pub fn corner_angle(tri: [Vec3; 3], i: usize) -> f32 {
    let p = tri[i];
    let u = tri[(i + 1) % 3] - p;
    let v = tri[(i + 2) % 3] - p;
    u.angle_between(v)
}

/// Axis-aligned bounding box of a point set.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The box around `points`, or `None` for no points.
    pub fn of(points: &[Vec3]) -> Option<Self> {
        let first = *points.first()?;
        Some(points.iter().fold(
            Aabb {
                min: first,
                max: first,
            },
            |b, &p| Aabb {
                min: b.min.min(p),
                max: b.max.max(p),
            },
        ))
    }

    /// Length of the diagonal: the scale that tolerances are relative to.
    pub fn diagonal(&self) -> f32 {
        (self.max - self.min).length()
    }

    /// Edge lengths along x, y, z.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }
}
