//! The target cover C0 (paper 3.2): a surface standing the play off the hull, so the sewn
//! cover has room around the object, and one that does not fold back over itself whatever
//! the play and the object's size (`tests/suite/cover.rs` tries 5 mm to 5 m, 0.5 to 10 mm).
//!
//! Where the play is small against G's edges (the usual case: a 2 mm play on anything larger
//! than a few centimetres), C0 is the paper's: G's vertices moved out along their normals
//! ([`along_normals`]). Where the play is large against them (a small object, or a model read
//! in the wrong unit), faces moved out that way tilt around every corner, fold back over each
//! other and leave the object short of room. C0 is then built as the offset surface itself:
//! the hull rounded by the play (its Minkowski sum with a ball, convex and smooth), taken as
//! the convex hull of the hull's support points pushed out along sampled directions, and
//! remeshed into near-equilateral triangles, as many vertices as G was asked for, with any
//! triangle the remesher left turned over its neighbour smoothed back. The same is done
//! wherever G
//! moved out folds back, passes through itself (around a sharp tip, such as a teapot's
//! spout) or leaves less than [`ACCEPTED_ROOM`] of the play.
//!
//! The remeshed surface cuts a little inside the rounded hull (as G does inside the hull), so
//! its room is measured and the rounding grown by what is missing, until every hull point
//! lies [`ROOM_SHARE`] of the play inside it. On a draping cover the rounding keeps to the
//! directions that do not point down and is draped again, so its border lies on the ground.
//! Every candidate is measured alike (crossings, folds, room), and the best is kept.

use crate::cover::along_normals::{ROOM_SHARE, along_normals_around, room_probes};
use crate::cover::hull::{CoverKind, HullError, hull};
use crate::cover::metrics::{crossing_faces, inward_folds, sharpest_fold_deg};
use crate::cover::remesh::{RemeshError, RemeshOptions, remesh};
use crate::mesh::TriMesh;
use crate::mesh::parry_bridge::Surface;
use glam::Vec3;

/// Play, in G's mean edges, above which C0 is the rounded hull rather than G moved out (the
/// shared test meshes, in their units, reach 1.7).
const ROUND_ABOVE: f32 = 2.0;
/// Sharpest inward fold (degrees) between two faces of G moved out that is kept: past a right
/// angle the surface turns back over itself, and C0 is the rounded hull.
const MAX_FOLD_DEG: f64 = 90.0;
/// Least room, as a share of the play, that G moved out must leave every hull point to be
/// kept (where the play is large against the edges it stalls at 83% to 86%).
const ACCEPTED_ROOM: f32 = 0.95;
/// Rounds of growing the rounding by the room still missing.
const GROW_ROUNDS: usize = 4;
/// Rounds of moving folded-back corners of the remeshed rounding to their neighbours.
const UNFOLD_ROUNDS: usize = 3;
/// Most directions sampled to round the hull (about 3 degrees apart).
const MAX_DIRECTIONS: usize = 4096;

/// Why C0 could not be built.
#[derive(Debug, thiserror::Error)]
pub enum OffsetError {
    /// The rounded hull could not be measured or remeshed.
    #[error(transparent)]
    Remesh(#[from] RemeshError),
    /// The rounded hull's own hull failed.
    #[error(transparent)]
    Hull(#[from] HullError),
}

/// C0 for G `guide` (with `vertices` vertices asked for) over `hull`, a `kind` cover standing
/// `play_mm` (finite, at least 0) off the hull: G moved out along its normals where the play
/// is at most [`ROUND_ABOVE`] edges and that neither folds sharper than [`MAX_FOLD_DEG`],
/// passes through itself nor leaves less than [`ACCEPTED_ROOM`] of the play. Otherwise the
/// hull rounded by the play and remeshed, grown for [`GROW_ROUNDS`] rounds at most until every
/// hull point has [`ROOM_SHARE`] of the play: the best C0 found, sound (no crossing, no fold
/// past [`MAX_FOLD_DEG`]) before roomy, with the pairs of its faces that cross (none unless
/// every C0 tried crosses itself).
pub fn offset(
    guide: &TriMesh,
    hull: &TriMesh,
    kind: CoverKind,
    play_mm: f32,
    vertices: usize,
) -> Result<(TriMesh, Vec<[u32; 2]>), OffsetError> {
    let edge = guide.mean_edge_length().max(f32::MIN_POSITIVE);
    let probes = room_probes(guide, hull);
    let judge = |c0: TriMesh, crossing: Vec<[u32; 2]>| -> Result<Candidate, OffsetError> {
        Ok(Candidate {
            sound: crossing.is_empty() && sharpest_fold_deg(&c0) <= MAX_FOLD_DEG,
            room: least_room(&c0, &probes)?,
            c0,
            crossing,
        })
    };
    let mut best: Option<Candidate> = None;
    if play_mm <= ROUND_ABOVE * edge {
        let (c0, crossing) =
            along_normals_around(guide, &probes, play_mm).map_err(RemeshError::from)?;
        let paper = judge(c0, crossing)?;
        if paper.sound && paper.room >= ACCEPTED_ROOM * play_mm {
            return Ok((paper.c0, paper.crossing));
        }
        best = Some(paper);
    }
    let mut radius = play_mm;
    for _ in 0..GROW_ROUNDS {
        let c0 = rounded(hull, kind, radius, edge, vertices)?;
        let crossing = crossing_faces(&c0);
        let candidate = judge(c0, crossing)?;
        let (enough, room) = (
            candidate.sound && candidate.room >= ROOM_SHARE * play_mm,
            candidate.room,
        );
        if best.as_ref().is_none_or(|b| candidate.beats(b)) {
            best = Some(candidate);
        }
        if enough || !room.is_finite() {
            break;
        }
        radius += play_mm - room;
    }
    let best = best.expect("at least one round");
    Ok((best.c0, best.crossing))
}

/// A C0 the offset may choose, with what it measured of it.
struct Candidate {
    c0: TriMesh,
    /// The pairs of its faces that cross.
    crossing: Vec<[u32; 2]>,
    /// No two faces cross and no fold passes [`MAX_FOLD_DEG`].
    sound: bool,
    /// The least room of any hull point inside it.
    room: f32,
}

impl Candidate {
    /// Sound before roomy: a fold or a crossing is worse than a little room short.
    fn beats(&self, other: &Candidate) -> bool {
        (self.sound, self.room) > (other.sound, other.room)
    }
}

/// The hull rounded by `radius`, remeshed into near-equilateral triangles with `vertices`
/// vertices: the convex hull of the hull's support point in each of many directions moved out
/// along that direction, and of its large faces moved out (so flat parts stay flat).
/// Directions are sampled about half an edge (`edge`) of the rounding apart, and an edge of
/// the hull, at most [`MAX_DIRECTIONS`]; a draping
/// cover's rounding keeps to the directions that do not point down, and its hull is draped
/// again, so its border lies on the ground.
fn rounded(
    hull_mesh: &TriMesh,
    kind: CoverKind,
    radius: f32,
    edge: f32,
    vertices: usize,
) -> Result<TriMesh, OffsetError> {
    // Half an edge along the rounding, and no coarser than an edge across the hull itself,
    // so a large hull's support points follow it as closely as G does.
    let reach = crate::mesh::Aabb::of(&hull_mesh.positions).map_or(radius, |b| 0.5 * b.diagonal());
    let spacing = (0.5 * edge / radius).min(edge / reach);
    let count =
        ((4.0 * std::f32::consts::PI / (spacing * spacing)) as usize).clamp(64, MAX_DIRECTIONS);
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let mut points = Vec::new();
    for i in 0..count {
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / count as f32;
        let ring = (1.0 - y * y).max(0.0).sqrt();
        let turn = golden * i as f32;
        let d = Vec3::new(ring * turn.cos(), y, ring * turn.sin());
        if kind == CoverKind::Draping && d.y < 0.0 {
            continue;
        }
        let support = hull_mesh
            .positions
            .iter()
            .copied()
            .max_by(|a, b| a.dot(d).total_cmp(&b.dot(d)))
            .expect("a hull has vertices");
        points.push(support + d * radius);
    }
    // Faces larger than a triangle of C0 are moved out whole, so flat sides stay exactly
    // flat (moving out every small face, or every vertex, of a curved hull adds clusters of
    // near-duplicate points instead, and the remesher leaves slivers among them).
    for (f, n) in hull_mesh.face_normals().into_iter().enumerate() {
        let triangle = hull_mesh.triangle(f);
        if crate::mesh::triangle_area(triangle) > edge * edge {
            points.extend(triangle.map(|p| p + n * radius));
        }
    }
    if kind == CoverKind::Draping {
        // The rounding's shadow on the ground, so the border lies on the ground plane itself.
        // The walls stand upright: points within a quarter edge of the ground go down onto
        // it, rather than stand beside their shadows in slivers.
        let ground = hull_mesh
            .positions
            .iter()
            .map(|p| p.y)
            .fold(f32::INFINITY, f32::min);
        for p in &mut points {
            if p.y < ground + 0.25 * edge {
                p.y = ground;
            }
        }
        let shadows: Vec<Vec3> = points
            .iter()
            .filter(|p| p.y > ground)
            .map(|p| Vec3::new(p.x, ground, p.z))
            .collect();
        points.extend(shadows);
    }
    let body = hull(&points, kind)?;
    let mut c0 = remesh(
        &body.mesh,
        &RemeshOptions {
            target_vertices: vertices,
            ..Default::default()
        },
    )?
    .mesh;
    unfold(&mut c0, &body.mesh)?;
    Ok(c0)
}

/// Moves the corners of every pair of faces of `c0` that fold back over each other (the
/// remesher, on a rounding much tighter than the object, now and then leaves a triangle
/// turned over its neighbour) to the middle of their neighbours, back on `surface`, for a few
/// rounds. The open border stays where it is.
fn unfold(c0: &mut TriMesh, surface: &TriMesh) -> Result<(), OffsetError> {
    let surface = Surface::new(surface).map_err(RemeshError::from)?;
    let mut neighbours = vec![Vec::new(); c0.positions.len()];
    for [a, b] in c0.edges() {
        neighbours[a as usize].push(b);
        neighbours[b as usize].push(a);
    }
    let border: std::collections::HashSet<u32> =
        c0.boundary_edges().into_iter().flatten().collect();
    for _ in 0..UNFOLD_ROUNDS {
        let folded: std::collections::BTreeSet<u32> = inward_folds(c0)
            .into_iter()
            .filter(|fold| fold.degrees > MAX_FOLD_DEG)
            .flat_map(|fold| fold.quad)
            .filter(|v| !border.contains(v))
            .collect();
        if folded.is_empty() {
            break;
        }
        for v in folded {
            let around = &neighbours[v as usize];
            let middle = around
                .iter()
                .map(|&n| c0.positions[n as usize])
                .sum::<Vec3>()
                / around.len().max(1) as f32;
            c0.positions[v as usize] = surface.closest_point(middle).0;
        }
    }
    Ok(())
}

/// The least room any of `probes` has inside `c0`: its distance to the surface, negative for
/// a point outside.
fn least_room(c0: &TriMesh, probes: &[Vec3]) -> Result<f32, OffsetError> {
    let surface = Surface::new(c0).map_err(RemeshError::from)?;
    let normals = c0.face_normals();
    Ok(probes
        .iter()
        .map(|&p| {
            let (q, face) = surface.closest_point(p);
            let room = (q - p).length();
            if (q - p).dot(normals[face as usize]) >= 0.0 {
                room
            } else {
                -room
            }
        })
        .fold(f32::INFINITY, f32::min))
}
