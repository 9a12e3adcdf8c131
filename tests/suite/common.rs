//! Shapes, meshes and geometric checks the tests share. The checks are computed here, not
//! taken from the code under test.

use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::mesh::TriMesh;
use glam::Vec3;
use std::collections::HashMap;

pub use crate::shapes::*;
pub use crate::shared_meshes::{shared_mesh_list, shared_meshes};

/// The faces on each edge of `mesh`, by sorted edge.
pub fn edge_faces(mesh: &TriMesh) -> HashMap<[u32; 2], Vec<usize>> {
    let mut map: HashMap<[u32; 2], Vec<usize>> = HashMap::new();
    for (f, face) in mesh.faces.iter().enumerate() {
        for i in 0..3 {
            map.entry(coverwright::mesh::sorted_edge(face[i], face[(i + 1) % 3]))
                .or_default()
                .push(f);
        }
    }
    map
}

/// Generalised winding number of `p` with respect to a closed mesh: 1 inside, 0 outside.
pub fn winding_number(mesh: &TriMesh, p: Vec3) -> f64 {
    let mut total = 0.0f64;
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.triangle(f).map(|v| (v - p).as_dvec3());
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let numerator = a.dot(b.cross(c));
        let denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        total += 2.0 * numerator.atan2(denominator);
    }
    total / (4.0 * std::f64::consts::PI)
}

/// The mesh closed by a fan over its border loops at height `cap_y` (for open draping covers).
pub fn closed_with_cap(mesh: &TriMesh, cap_y: f32) -> TriMesh {
    let mut closed = mesh.clone();
    let border = mesh.boundary_edges();
    if border.is_empty() {
        return closed;
    }
    let centre_of_border: Vec3 = border
        .iter()
        .map(|e| mesh.positions[e[0] as usize])
        .sum::<Vec3>()
        / border.len() as f32;
    let centre = closed.positions.len() as u32;
    closed
        .positions
        .push(Vec3::new(centre_of_border.x, cap_y, centre_of_border.z));
    // Each border edge appears in one face a→b; the cap uses it the other way round.
    for face in &mesh.faces {
        for i in 0..3 {
            let (a, b) = (face[i], face[(i + 1) % 3]);
            let key = if a < b { [a, b] } else { [b, a] };
            if border.binary_search(&key).is_ok() {
                closed.faces.push([b, a, centre]);
            }
        }
    }
    closed
}

/// Distance from `p` to a triangle mesh, brute force.
pub fn distance_to_mesh(mesh: &TriMesh, p: Vec3) -> f32 {
    (0..mesh.faces.len())
        .map(|f| distance_to_triangle(p, mesh.triangle(f)))
        .fold(f32::INFINITY, f32::min)
}

/// Distance from `p` to triangle `[a, b, c]` (Ericson, Real-Time Collision Detection 5.1.5).
pub fn distance_to_triangle(p: Vec3, [a, b, c]: [Vec3; 3]) -> f32 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (p - (a + ab * (d1 / (d1 - d3)))).length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (p - (a + ac * (d2 / (d2 - d6)))).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).length();
    }
    let denom = 1.0 / (va + vb + vc);
    (p - (a + ab * (vb * denom) + ac * (vc * denom))).length()
}

/// At most `n` of `points`, evenly spread over the list.
pub fn subsample(points: &[Vec3], n: usize) -> Vec<Vec3> {
    let step = points.len().div_ceil(n.max(1)).max(1);
    points.iter().step_by(step).copied().collect()
}

/// A fresh empty folder for one test.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("coverwright-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The target cover C0 of `points`, with default parameters.
pub fn cover_of(points: &[Vec3], kind: CoverKind) -> TriMesh {
    cover::build(
        points,
        &CoverParams {
            kind,
            ..Default::default()
        },
    )
    .unwrap()
    .target
}

/// The points of a model a README table names: the demo camera, a generated shape
/// ([`crate::shapes::named`]) or a shared mesh. `None` for a shared mesh where they are absent
/// (see `shared_meshes`); panics on a name nothing knows.
pub fn named_model(name: &str) -> Option<Vec<glam::Vec3>> {
    if name == "demo camera" {
        return Some(coverwright::mesh::demo::camera().positions);
    }
    if let Some(points) = crate::shapes::named(name) {
        return Some(points);
    }
    let dir = shared_meshes()?;
    let (_, opts) = shared_mesh_list()
        .into_iter()
        .find(|(file, _)| *file == name)
        .unwrap_or_else(|| panic!("a README table names an unknown model {name}"));
    Some(
        coverwright::mesh::io::load(&dir.join(name), &opts)
            .unwrap()
            .points,
    )
}

/// How deep `p` lies inside the convex mesh `g` (its faces' planes, `normals` their outward
/// normals): negative outside.
pub fn depth_inside(g: &TriMesh, normals: &[Vec3], p: Vec3) -> f32 {
    (0..g.faces.len())
        .map(|f| (g.positions[g.faces[f][0] as usize] - p).dot(normals[f]))
        .fold(f32::INFINITY, f32::min)
}

/// The deepest inside the convex mesh `g` that the straight way from `q` to `p` goes (sampled
/// in sixteenths): a vertex's way between two ticks.
pub fn deepest_on_way(g: &TriMesh, normals: &[Vec3], q: Vec3, p: Vec3) -> f32 {
    (1..16)
        .map(|k| depth_inside(g, normals, q.lerp(p, k as f32 / 16.0)))
        .fold(f32::NEG_INFINITY, f32::max)
}

/// Of `points` (a cover around a slab lying on y = 0, say), the one over the middle of the
/// top: high, near the y axis.
pub fn over_the_middle_of_the_top(points: &[Vec3]) -> usize {
    let score = |v: usize| points[v].y - 0.1 * points[v].length();
    (0..points.len())
        .max_by(|&a, &b| score(a).total_cmp(&score(b)))
        .expect("points")
}

/// One tick of a cloth against the convex mesh `g` (`normals` its faces'), recomputed from the
/// positions: no vertex that `used` marks lies inside G, and none whose way from `before` to
/// `after` is at least `min_way` mm long went more than 1.5 mm deep through it on the way (a
/// slide over a corner cuts it by well under that; a hop through an 8 mm slab goes 4 mm deep).
/// `at` names the tick in a failure.
pub fn assert_kept_out(
    g: &TriMesh,
    normals: &[Vec3],
    (before, after): (&[Vec3], &[Vec3]),
    used: &[bool],
    min_way: f32,
    at: &str,
) {
    for (v, (&p, &q)) in after.iter().zip(before).enumerate() {
        if !used[v] {
            continue;
        }
        let inside = depth_inside(g, normals, p);
        assert!(inside < 1e-2, "{at}: vertex {v} {inside:.3} mm inside G");
        if p.distance(q) < min_way {
            continue;
        }
        let deepest = deepest_on_way(g, normals, q, p);
        assert!(
            deepest < 1.5,
            "{at}: vertex {v} went {deepest:.2} mm deep through G from {q} to {p}"
        );
    }
}
