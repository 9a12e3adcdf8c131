//! Quality figures of a cover mesh, as report.json and the tests state them.

use crate::mesh::{TriMesh, corner_angle};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Triangle shape and size statistics of a mesh.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshQuality {
    /// Smallest interior angle of any triangle, degrees.
    pub min_angle_deg: f32,
    /// Share of triangles whose every angle is at least 30 degrees.
    pub share_all_angles_30: f32,
    /// Mean edge length, millimetres.
    pub mean_edge_mm: f32,
    /// Standard deviation of the edge lengths over their mean.
    pub edge_length_cv: f32,
}

/// Measures `mesh`.
pub fn quality(mesh: &TriMesh) -> MeshQuality {
    let mut min_angle = f32::INFINITY;
    let mut good = 0usize;
    for f in 0..mesh.faces.len() {
        let tri = mesh.triangle(f);
        let smallest = (0..3)
            .map(|i| corner_angle(tri, i))
            .fold(f32::INFINITY, f32::min)
            .to_degrees();
        min_angle = min_angle.min(smallest);
        if smallest >= 30.0 {
            good += 1;
        }
    }
    let lengths: Vec<f64> = mesh
        .edges()
        .iter()
        .map(|&[a, b]| (mesh.positions[a as usize] - mesh.positions[b as usize]).length() as f64)
        .collect();
    let n = lengths.len().max(1) as f64;
    let mean = lengths.iter().sum::<f64>() / n;
    let variance = lengths.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / n;
    MeshQuality {
        min_angle_deg: if min_angle.is_finite() {
            min_angle
        } else {
            0.0
        },
        share_all_angles_30: good as f32 / mesh.faces.len().max(1) as f32,
        mean_edge_mm: mean as f32,
        edge_length_cv: if mean > 0.0 {
            (variance.sqrt() / mean) as f32
        } else {
            0.0
        },
    }
}

/// The largest distance from the surface of `from` to `to`, sampled on a barycentric grid of
/// about `spacing` millimetres on every face (plus all vertices).
pub fn one_sided_distance(
    from: &TriMesh,
    to: &crate::mesh::parry_bridge::Surface,
    spacing: f32,
) -> f32 {
    let mut worst = 0.0f32;
    for f in 0..from.faces.len() {
        let [a, b, c] = from.triangle(f);
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        let n = ((longest / spacing.max(f32::MIN_POSITIVE)).ceil() as usize).clamp(1, 64);
        for i in 0..=n {
            for j in 0..=n - i {
                let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                worst = worst.max(to.distance(a + u * (b - a) + v * (c - a)));
            }
        }
    }
    worst
}

/// Pairs of faces of `mesh` that cross each other (faces sharing a corner are not compared):
/// none for a surface that does not pass through itself (nor for one with a non-finite
/// position, which has no surface to speak of). A grid of cells about an edge long
/// finds the pairs close enough to test.
pub fn crossing_faces(mesh: &TriMesh) -> Vec<[u32; 2]> {
    use glam::{IVec3, Vec3};
    use std::collections::{HashMap, HashSet};
    let cell = mesh.mean_edge_length();
    if !(cell.is_finite() && cell > 0.0 && mesh.positions.iter().all(|p| p.is_finite())) {
        return Vec::new();
    }
    let mut cells: HashMap<IVec3, Vec<u32>> = HashMap::new();
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.triangle(f);
        let lo = (a.min(b).min(c) / cell).floor().as_ivec3();
        let hi = (a.max(b).max(c) / cell).floor().as_ivec3();
        // A face spanning absurdly many cells (a spike) is tested from its corners' cells.
        if (hi.as_dvec3() - lo.as_dvec3()).max_element() > 64.0 {
            for p in [a, b, c] {
                cells
                    .entry((p / cell).floor().as_ivec3())
                    .or_default()
                    .push(f as u32);
            }
            continue;
        }
        for x in lo.x..=hi.x {
            for y in lo.y..=hi.y {
                for z in lo.z..=hi.z {
                    cells.entry(IVec3::new(x, y, z)).or_default().push(f as u32);
                }
            }
        }
    }
    let segment_crosses = |p: Vec3, q: Vec3, [a, b, c]: [Vec3; 3]| {
        let n = (b - a).cross(c - a);
        let (dp, dq) = (n.dot(p - a), n.dot(q - a));
        if dp * dq > 0.0 || dp == dq {
            return false;
        }
        let x = p + (q - p) * (dp / (dp - dq));
        [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(x - u).dot(n) > 0.0)
    };
    let crosses = |f: usize, g: usize| {
        let (tf, tg) = (mesh.triangle(f), mesh.triangle(g));
        (0..3).any(|i| segment_crosses(tf[i], tf[(i + 1) % 3], tg))
            || (0..3).any(|i| segment_crosses(tg[i], tg[(i + 1) % 3], tf))
    };
    let mut tested = HashSet::new();
    let mut found = Vec::new();
    for faces in cells.values() {
        for (i, &f) in faces.iter().enumerate() {
            for &g in &faces[i + 1..] {
                let pair = [f.min(g), f.max(g)];
                let (ff, fg) = (mesh.faces[f as usize], mesh.faces[g as usize]);
                if ff.iter().any(|v| fg.contains(v)) || !tested.insert(pair) {
                    continue;
                }
                if crosses(f as usize, g as usize) {
                    found.push(pair);
                }
            }
        }
    }
    found.sort_unstable();
    found
}

/// How sharply the faces (a, b, c) and (b, a, d) (wound alike, sharing the edge ab) fold
/// inward, in degrees; 0 where they bend outward or lie flat.
fn inward_fold_deg([a, b, c, d]: [DVec3; 4]) -> f64 {
    let n = (b - a).cross(c - a).normalize_or_zero();
    let m = (a - b).cross(d - b).normalize_or_zero();
    if n.dot(d - a) > 0.0 {
        n.dot(m).clamp(-1.0, 1.0).acos().to_degrees()
    } else {
        0.0
    }
}

/// The face holding each directed edge a→b in its winding, keyed by [a, b].
fn directed_faces(mesh: &TriMesh) -> HashMap<[u32; 2], usize> {
    let mut face_of = HashMap::new();
    for (f, face) in mesh.faces.iter().enumerate() {
        for i in 0..3 {
            face_of.insert([face[i], face[(i + 1) % 3]], f);
        }
    }
    face_of
}

/// The corner of `face` that is neither `a` nor `b`.
fn third(face: [u32; 3], a: u32, b: u32) -> u32 {
    *face
        .iter()
        .find(|&&v| v != a && v != b)
        .expect("a face has three corners")
}

/// Two faces on an edge that fold inward: the edge's ends and the two far corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InwardFold {
    /// The edge `[a, b]` and the far corners `c` of the face (a, b, c) and `d` of (b, a, d).
    pub quad: [u32; 4],
    /// How sharply they fold, in degrees.
    pub degrees: f64,
}

/// Every interior edge of `mesh` whose two faces fold inward, in edge order. A
/// near-equilateral mesh of a convex surface ripples inward by a few degrees where its chords
/// cross a cylinder; moved out along its normals where the play is large against its edges,
/// it folds by tens of degrees, and past a right angle it turns back over itself.
pub fn inward_folds(mesh: &TriMesh) -> Vec<InwardFold> {
    let pos: Vec<DVec3> = mesh.positions.iter().map(|p| p.as_dvec3()).collect();
    let face_of = directed_faces(mesh);
    let mut folds: Vec<InwardFold> = face_of
        .iter()
        .filter(|(edge, _)| edge[0] < edge[1])
        .filter_map(|(&[a, b], &f)| {
            let g = *face_of.get(&[b, a])?;
            let quad = [a, b, third(mesh.faces[f], a, b), third(mesh.faces[g], a, b)];
            let degrees = inward_fold_deg(quad.map(|v| pos[v as usize]));
            (degrees > 0.0).then_some(InwardFold { quad, degrees })
        })
        .collect();
    folds.sort_unstable_by_key(|fold| [fold.quad[0], fold.quad[1]]);
    folds
}

/// The sharpest of [`inward_folds`], in degrees (0 where every edge bends outward).
pub fn sharpest_fold_deg(mesh: &TriMesh) -> f64 {
    inward_folds(mesh)
        .iter()
        .map(|fold| fold.degrees)
        .fold(0.0, f64::max)
}
