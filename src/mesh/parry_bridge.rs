//! The one place where Coverwright's glam vectors meet parry3d's (parry uses another glam
//! version): a surface for closest-point queries and ray casts against a triangle mesh.

use super::TriMesh;
use glam::Vec3;
use parry3d::math::Vector as PVec;
use parry3d::query::{PointQueryWithLocation, Ray, RayCast};
use parry3d::shape::TriMesh as ParryMesh;

fn to_parry(v: Vec3) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

fn from_parry(v: PVec) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// A triangle mesh with a bounding-volume hierarchy, for nearest-point and ray queries.
#[derive(Clone, Debug)]
pub struct Surface {
    shape: ParryMesh,
}

/// Why a surface could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("cannot build a query structure for the surface: {0}")]
pub struct SurfaceError(String);

impl Surface {
    /// Builds the query structure for `mesh` (which needs at least one triangle).
    pub fn new(mesh: &TriMesh) -> Result<Self, SurfaceError> {
        let vertices = mesh.positions.iter().map(|&p| to_parry(p)).collect();
        let shape = ParryMesh::new(vertices, mesh.faces.clone())
            .map_err(|e| SurfaceError(format!("{e:?}")))?;
        Ok(Surface { shape })
    }

    /// Moves the surface's vertices to `positions` (one per vertex, the triangles unchanged)
    /// and refits its hierarchy's boxes in place, which for a surface that deforms a little at
    /// a time (the cloth, tick by tick) costs a fraction of building it again. Queries stay
    /// exact; only their speed depends on how well the old grouping suits the new shape.
    pub fn set_positions(&mut self, positions: &[Vec3]) {
        self.shape.update_vertices(|vertices| {
            for (v, &p) in vertices.iter_mut().zip(positions) {
                *v = to_parry(p);
            }
        });
    }

    /// The number of vertices the surface has.
    pub fn vertex_count(&self) -> usize {
        self.shape.vertices().len()
    }

    /// The closest point on the surface to `p` and the index of the face it lies on.
    pub fn closest_point(&self, p: Vec3) -> (Vec3, u32) {
        let (proj, (face, _)) = self
            .shape
            .project_local_point_and_get_location(to_parry(p), false);
        (from_parry(proj.point), face)
    }

    /// Distance from `p` to the surface.
    pub fn distance(&self, p: Vec3) -> f32 {
        (self.closest_point(p).0 - p).length()
    }

    /// Distance along the ray to the first hit, if any within `max_distance`.
    pub fn ray_hit(&self, origin: Vec3, direction: Vec3, max_distance: f32) -> Option<f32> {
        let ray = Ray::new(to_parry(origin), to_parry(direction));
        self.shape.cast_local_ray(&ray, max_distance, false)
    }

    /// Like [`Surface::ray_hit`], with the unit normal of the face hit, turned to face the
    /// ray's origin.
    pub fn ray_hit_normal(
        &self,
        origin: Vec3,
        direction: Vec3,
        max_distance: f32,
    ) -> Option<(f32, Vec3)> {
        let ray = Ray::new(to_parry(origin), to_parry(direction));
        let hit = self
            .shape
            .cast_local_ray_and_get_normal(&ray, max_distance, false)?;
        let normal = from_parry(hit.normal);
        let facing = if normal.dot(direction) > 0.0 {
            -normal
        } else {
            normal
        };
        Some((hit.time_of_impact, facing.normalize_or_zero()))
    }
}

/// Distance from `p` to the triangle `tri` (its closest point, edges and corners included).
pub fn triangle_distance(p: Vec3, [a, b, c]: [Vec3; 3]) -> f32 {
    use parry3d::query::PointQuery;
    let triangle = parry3d::shape::Triangle::new(to_parry(a), to_parry(b), to_parry(c));
    triangle.distance_to_local_point(to_parry(p), true)
}
