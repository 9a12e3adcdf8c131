//! From a model's points to the cover's geometry: the hull, its resampling G (the collider of
//! the later simulation) and the enlarged target cover C0.

pub mod along_normals;
pub mod girth;
pub mod hull;
mod hull_filter;
pub mod metrics;
pub mod offset;
mod prepare;
pub mod remesh;

pub use hull::{CoverKind, Hull, HullError, hull};
pub use offset::offset;
pub use remesh::{RemeshError, RemeshOptions, Remeshed, VertexKind, remesh};

use crate::mesh::TriMesh;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// What the user chooses about the cover's geometry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CoverParams {
    /// Wrapping or draping. Default wrapping.
    pub kind: CoverKind,
    /// Vertices of the resampled hull G. Default 1000 (200 to 20000).
    pub vertices: usize,
    /// Play: how far C0 stands off G, millimetres. Default 2.
    pub play_mm: f32,
}

impl Default for CoverParams {
    fn default() -> Self {
        CoverParams {
            kind: CoverKind::Wrapping,
            vertices: 1000,
            play_mm: 2.0,
        }
    }
}

/// The derived geometry of a cover.
#[derive(Clone, Debug)]
pub struct CoverGeometry {
    /// The convex hull the cover is made from (open at the bottom when draping).
    pub hull: Hull,
    /// G: the hull resampled into near-equilateral triangles.
    pub guide: Remeshed,
    /// C0: the surface standing the play off the hull (G moved out along its normals, or the
    /// hull rounded by the play and remeshed where the play is large against G's edges).
    pub target: TriMesh,
    /// How long each step took.
    pub timings: StageTimings,
}

/// Milliseconds spent in each stage.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimings {
    /// Reading the model file (filled in by the caller that read it).
    pub load: f64,
    /// Convex hull.
    pub hull: f64,
    /// Remeshing into G.
    pub remesh: f64,
    /// Offsetting into C0.
    pub offset: f64,
    /// Segmenting C0 into patches (filled in by the caller that segmented).
    #[serde(default)]
    pub segment: f64,
    /// Flattening every patch (filled in by the caller that flattened).
    #[serde(default)]
    pub flatten: f64,
}

/// Why a cover could not be built.
#[derive(Debug, thiserror::Error)]
pub enum CoverError {
    /// No hull.
    #[error(transparent)]
    Hull(#[from] HullError),
    /// No remesh.
    #[error(transparent)]
    Remesh(#[from] RemeshError),
    /// No C0.
    #[error(transparent)]
    Offset(#[from] offset::OffsetError),
    /// C0 passes through itself: sewn, it would fold inside out there.
    #[error(
        "the cover would pass through itself ({pairs} pair(s) of its triangles cross, first faces {first:?}) with {play_mm} mm of play around a model {size_mm:.3} mm across: try another play or vertex count, and check the model's unit"
    )]
    SelfCrossing {
        /// Pairs of faces of C0 that cross.
        pairs: usize,
        /// The first such pair.
        first: [u32; 2],
        /// The play asked for.
        play_mm: f32,
        /// The model's bounding-box diagonal.
        size_mm: f32,
    },
    /// A play that is not a finite, non-negative length.
    #[error("play must be a finite length of at least 0 mm, got {0}")]
    Play(f32),
}

/// A warning when the play is more than a tenth of the model's smallest dimension (a thin
/// object, or a model read in the wrong unit): the cover is still built, rounded, but it
/// stands well off the object.
pub fn play_warning(points: &[Vec3], play_mm: f32) -> Option<String> {
    let smallest = crate::mesh::Aabb::of(points)?.size().min_element();
    (play_mm > 0.1 * smallest).then(|| {
        format!(
            "the play ({play_mm} mm) is more than a tenth of the model's smallest dimension ({}): the cover stands well off it; is its unit right?",
            crate::mesh::io::units::length(smallest)
        )
    })
}

/// Builds hull, G and C0 for the model `points`, refusing a C0 that passes through itself.
pub fn build(points: &[Vec3], params: &CoverParams) -> Result<CoverGeometry, CoverError> {
    if !(params.play_mm.is_finite() && params.play_mm >= 0.0) {
        return Err(CoverError::Play(params.play_mm));
    }
    // Check the vertex count before the (possibly long) hull.
    if !remesh::VERTEX_RANGE.contains(&params.vertices) {
        return Err(RemeshError::VertexCount {
            requested: params.vertices,
            min: *remesh::VERTEX_RANGE.start(),
            max: *remesh::VERTEX_RANGE.end(),
        }
        .into());
    }
    let ms = |t: Instant| t.elapsed().as_secs_f64() * 1000.0;
    let t = Instant::now();
    let hull = hull(points, params.kind)?;
    let hull_ms = ms(t);
    let t = Instant::now();
    let guide = remesh(
        &hull.mesh,
        &RemeshOptions {
            target_vertices: params.vertices,
            ..Default::default()
        },
    )?;
    let remesh_ms = ms(t);
    let t = Instant::now();
    // The offset keeps the paper's C0 only where it does not cross itself and rounds the hull
    // otherwise; should every C0 it tried cross itself, it is refused here.
    let (target, crossing) = offset(
        &guide.mesh,
        &hull.mesh,
        params.kind,
        params.play_mm + hull.slack,
        params.vertices,
    )?;
    let offset_ms = ms(t);
    if let Some(&first) = crossing.first() {
        return Err(CoverError::SelfCrossing {
            pairs: crossing.len(),
            first,
            play_mm: params.play_mm,
            size_mm: crate::mesh::Aabb::of(points).map_or(0.0, |b| b.diagonal()),
        });
    }
    Ok(CoverGeometry {
        hull,
        guide,
        target,
        timings: StageTimings {
            load: 0.0,
            hull: hull_ms,
            remesh: remesh_ms,
            offset: offset_ms,
            ..Default::default()
        },
    })
}
