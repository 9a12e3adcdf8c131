//! The target cover C0 (paper 3.2): the resampled hull G with every vertex moved outward along
//! its normal by the play, so the sewn cover has room around the object. On a draping cover the
//! open border moves only sideways, so it stays on the ground.

use crate::mesh::TriMesh;
use glam::Vec3;

/// Moves each vertex of `g` outward along its angle-weighted normal by `play_mm`. Vertices
/// on the border (a draping cover's bottom) move within the ground plane only.
pub fn offset(g: &TriMesh, play_mm: f32) -> TriMesh {
    let normals = g.vertex_normals();
    let mut on_border = vec![false; g.positions.len()];
    for [a, b] in g.boundary_edges() {
        on_border[a as usize] = true;
        on_border[b as usize] = true;
    }
    let positions = g
        .positions
        .iter()
        .zip(&normals)
        .zip(&on_border)
        .map(|((&p, &n), &border)| {
            let direction = if border {
                Vec3::new(n.x, 0.0, n.z).normalize_or_zero()
            } else {
                n
            };
            p + direction * play_mm
        })
        .collect();
    TriMesh {
        positions,
        faces: g.faces.clone(),
    }
}
