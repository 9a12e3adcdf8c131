//! The target cover C0 (paper 3.2): the resampled hull G with every vertex moved outward along
//! its normal, so the sewn cover has room around the object.
//!
//! G's vertices lie on the hull, but its flat triangles cut a little inside it, so moving them
//! out by the play alone could leave hull points (object points) outside the cover on a large
//! or pointed model. Each vertex therefore moves by the play plus the amount the hull stands
//! out of G around it: the play is room over the hull, and C0 never ends up smaller than the
//! object. On a draping cover the open border moves only sideways, so it stays on the ground.

use crate::mesh::TriMesh;
use crate::mesh::parry_bridge::{Surface, SurfaceError};
use glam::Vec3;

/// Margin on the measured stand-out, for the normals not being exactly the face normals.
const STAND_OUT_MARGIN: f32 = 1.15;

/// Moves each vertex of `g` outward along its angle-weighted normal by `play_mm` plus how far
/// `hull` stands out of G's faces around it. Vertices on the border (a draping cover's bottom)
/// move within the ground plane only.
pub fn offset(g: &TriMesh, hull: &TriMesh, play_mm: f32) -> Result<TriMesh, SurfaceError> {
    let normals = g.vertex_normals();
    let stand_out = stand_out(g, hull)?;
    let mut on_border = vec![false; g.positions.len()];
    for [a, b] in g.boundary_edges() {
        on_border[a as usize] = true;
        on_border[b as usize] = true;
    }
    let positions = (0..g.positions.len())
        .map(|v| {
            let n = normals[v];
            let direction = if on_border[v] {
                Vec3::new(n.x, 0.0, n.z).normalize_or_zero()
            } else {
                n
            };
            g.positions[v] + direction * (play_mm + STAND_OUT_MARGIN * stand_out[v])
        })
        .collect();
    Ok(TriMesh {
        positions,
        faces: g.faces.clone(),
    })
}

/// Per vertex of `g`, the largest distance by which a hull vertex or a point on a hull edge
/// lies outside a face of G that uses the vertex or one of its neighbours.
fn stand_out(g: &TriMesh, hull: &TriMesh) -> Result<Vec<f32>, SurfaceError> {
    let surface = Surface::new(g)?;
    let normals = g.face_normals();
    let mut out = vec![0.0f32; g.positions.len()];
    let spacing = crate::cover::metrics::quality(g)
        .mean_edge_mm
        .max(f32::MIN_POSITIVE)
        / 4.0;
    for p in hull_points(hull, spacing) {
        let (q, face) = surface.closest_point(p);
        let outside = (p - q).dot(normals[face as usize]);
        if outside > 0.0 {
            for &v in &g.faces[face as usize] {
                out[v as usize] = out[v as usize].max(outside);
            }
        }
    }
    // Spread to the one-ring, so a face is pushed out wholly, not at one corner.
    let mut spread = out.clone();
    for f in &g.faces {
        let m = f.iter().map(|&v| out[v as usize]).fold(0.0, f32::max);
        for &v in f {
            spread[v as usize] = spread[v as usize].max(m);
        }
    }
    Ok(spread)
}

/// The hull's vertices and points along its edges about `spacing` apart: where its folds
/// stand out of a coarser mesh.
pub(crate) fn hull_points(hull: &TriMesh, spacing: f32) -> Vec<Vec3> {
    let mut points = hull.positions.clone();
    for [a, b] in hull.edges() {
        let (pa, pb) = (hull.positions[a as usize], hull.positions[b as usize]);
        let n = ((pa - pb).length() / spacing).ceil().min(64.0) as usize;
        points.extend((1..n).map(|i| pa.lerp(pb, i as f32 / n as f32)));
    }
    points
}
