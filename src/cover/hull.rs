//! The cover's raw geometry (paper 3.2): the convex hull CH(M) of the model's points for a
//! wrapping cover; for a draping cover, the hull of the points plus their projections onto the
//! ground plane, with the faces on the ground removed (an open bottom).

use crate::mesh::{Aabb, TriMesh};
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// The two kinds of cover the paper supports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum CoverKind {
    /// Encloses the object completely (a camera case, a bottle cover).
    #[default]
    Wrapping,
    /// Covers the top and the sides and leaves the bottom open (a tea cozy, a piano cover).
    Draping,
}

/// A convex hull ready to be remeshed.
#[derive(Clone, Debug)]
pub struct Hull {
    /// The hull's triangles, outward-facing; open at the bottom for a draping cover.
    pub mesh: TriMesh,
    /// Which cover it is for.
    pub kind: CoverKind,
    /// Height (y) of the ground plane for a draping cover.
    pub ground: Option<f32>,
    /// How far an input point may lie outside `mesh` (millimetres): 0 for a small input,
    /// a ten-thousandth of the diagonal for a big cloud, whose sub-slack bumps are dropped.
    pub slack: f32,
}

/// Why no hull could be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum HullError {
    /// Fewer than four distinct points.
    #[error(
        "the model has {count} distinct point(s); a cover needs at least 4 that are not coplanar"
    )]
    TooFewPoints {
        /// Distinct points found.
        count: usize,
    },
    /// All points on one line.
    #[error("all points lie on one line: a cover needs a solid object")]
    Collinear,
    /// All points in one plane.
    #[error(
        "all points lie in one plane (thickness {thickness_mm:.3e} mm across a {diagonal_mm:.3} mm object): \
         a {kind} cover needs a solid object"
    )]
    Coplanar {
        /// Largest distance of a point from the best plane found.
        thickness_mm: f32,
        /// Bounding box diagonal.
        diagonal_mm: f32,
        /// The cover asked for.
        kind: &'static str,
    },
    /// The hull algorithm itself failed.
    #[error("convex hull failed: {0}")]
    Failed(String),
}

/// Relative size below which an extent counts as zero.
const FLAT_TOLERANCE: f32 = 1e-5;
/// How far (relative to the diagonal) a big cloud's points may stand out of its hull.
const BIG_CLOUD_SLACK: f32 = 1e-3;

/// Computes the hull a cover of `kind` is made from.
pub fn hull(points: &[Vec3], kind: CoverKind) -> Result<Hull, HullError> {
    let kind_name = match kind {
        CoverKind::Wrapping => "wrapping",
        CoverKind::Draping => "draping",
    };
    let (input, ground) = match kind {
        CoverKind::Wrapping => (points.to_vec(), None),
        CoverKind::Draping => {
            let ground = points.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
            let mut all = points.to_vec();
            all.extend(points.iter().map(|p| Vec3::new(p.x, ground, p.z)));
            (all, Some(ground))
        }
    };
    check_solid(&input, kind_name)?;
    let diagonal = Aabb::of(&input).map_or(0.0, |b| b.diagonal());
    let slack = if super::hull_filter::filters(input.len()) {
        BIG_CLOUD_SLACK * diagonal
    } else {
        0.0
    };
    let candidates = super::hull_filter::extreme_candidates(&input, slack);
    let converted: Vec<parry3d::math::Vector> = candidates
        .iter()
        .map(|p| parry3d::math::Vector::new(p.x, p.y, p.z))
        .collect();
    let (vertices, faces) = parry3d::transformation::try_convex_hull(&converted)
        .map_err(|e| HullError::Failed(format!("{e:?}")))?;
    let mut mesh = TriMesh {
        positions: vertices.iter().map(|v| Vec3::new(v.x, v.y, v.z)).collect(),
        faces,
    };
    orient_outward(&mut mesh);
    if let Some(ground) = ground {
        let eps = FLAT_TOLERANCE * 10.0 * diagonal;
        let positions = mesh.positions.clone();
        mesh.faces.retain(|f| {
            !f.iter()
                .all(|&v| (positions[v as usize].y - ground).abs() <= eps)
        });
        // Ground vertices on the open border sit exactly on the plane.
        for p in &mut mesh.positions {
            if (p.y - ground).abs() <= eps {
                p.y = ground;
            }
        }
    }
    let mesh = compact(mesh);
    if mesh.faces.is_empty() {
        return Err(HullError::Coplanar {
            thickness_mm: 0.0,
            diagonal_mm: 0.0,
            kind: kind_name,
        });
    }
    Ok(Hull {
        mesh,
        kind,
        ground,
        slack,
    })
}

/// Rejects inputs that have no volume before the hull algorithm sees them (parry's hull has
/// panicked on degenerate input in the past).
fn check_solid(points: &[Vec3], kind: &'static str) -> Result<(), HullError> {
    let Some(bbox) = Aabb::of(points) else {
        return Err(HullError::TooFewPoints { count: 0 });
    };
    let diagonal = bbox.diagonal();
    let tol = FLAT_TOLERANCE * diagonal;
    // Four distinct points are needed; stop looking once they are found.
    let mut distinct: Vec<Vec3> = Vec::with_capacity(4);
    for &p in points {
        if !distinct.contains(&p) {
            distinct.push(p);
            if distinct.len() == 4 {
                break;
            }
        }
    }
    if distinct.len() < 4 {
        return Err(HullError::TooFewPoints {
            count: distinct.len(),
        });
    }
    let a = points[0];
    let b = *points
        .iter()
        .max_by(|p, q| {
            (**p - a)
                .length_squared()
                .total_cmp(&(**q - a).length_squared())
        })
        .unwrap_or(&a);
    let axis = (b - a).normalize_or_zero();
    let off_line = |p: Vec3| {
        let d = p - a;
        (d - axis * d.dot(axis)).length()
    };
    let c = *points
        .iter()
        .max_by(|p, q| off_line(**p).total_cmp(&off_line(**q)))
        .unwrap_or(&a);
    if (b - a).length() <= tol || off_line(c) <= tol {
        return Err(HullError::Collinear);
    }
    let normal = (b - a).cross(c - a).normalize();
    let thickness = points
        .iter()
        .map(|p| (*p - a).dot(normal).abs())
        .fold(0.0, f32::max);
    if thickness <= tol {
        return Err(HullError::Coplanar {
            thickness_mm: thickness,
            diagonal_mm: diagonal,
            kind,
        });
    }
    Ok(())
}

/// Makes the faces wind counter-clockwise seen from outside (positive signed volume).
fn orient_outward(mesh: &mut TriMesh) {
    let centre = mesh.positions.iter().copied().sum::<Vec3>() / mesh.positions.len().max(1) as f32;
    let volume: f32 = (0..mesh.faces.len())
        .map(|f| {
            let [a, b, c] = mesh.triangle(f);
            (a - centre).dot((b - centre).cross(c - centre))
        })
        .sum();
    if volume < 0.0 {
        for f in &mut mesh.faces {
            f.swap(1, 2);
        }
    }
}

/// Drops vertices that no face uses.
fn compact(mesh: TriMesh) -> TriMesh {
    let mut new_index = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    let faces = mesh
        .faces
        .iter()
        .map(|f| {
            f.map(|v| {
                if new_index[v as usize] == u32::MAX {
                    new_index[v as usize] = positions.len() as u32;
                    positions.push(mesh.positions[v as usize]);
                }
                new_index[v as usize]
            })
        })
        .collect();
    TriMesh { positions, faces }
}
