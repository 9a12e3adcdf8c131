//! The paper's C0 (3.2): the resampled hull G with every vertex moved outward along its
//! normal, so the sewn cover has room around the object. [`super::offset`] takes it where the
//! play is small against G's edges, and rounds the hull instead where it folds; it is also the
//! baseline the offset is measured against (`benches/cover.rs`, `examples/offset_compare`).
//!
//! G's vertices lie on the hull, but its flat triangles cut a little inside it, and at a crease
//! a face moves out by less than the vertices around it, so moving them out by the play alone
//! could leave hull points (object points) outside the cover. Vertices therefore move further
//! where the hull still comes closer than the play to C0, round after round: the play is room
//! over the hull, and C0 never ends up smaller than the object. Where pushing further stops
//! helping (a play large against G's edges tilts the faces around a corner as they move out),
//! the best C0 so far is kept, so no vertex shoots out; and a push that would make C0 pass
//! through itself (around a sharp tip, such as a teapot's spout) is not taken. On a draping cover the open
//! border moves only sideways, so it stays on the ground.

use crate::mesh::TriMesh;
use crate::mesh::parry_bridge::{Surface, SurfaceError};
use glam::Vec3;

/// Margin on the measured stand-out, for the normals not being exactly the face normals.
const STAND_OUT_MARGIN: f32 = 1.15;
/// Share of the play that every hull point must end up inside C0 (a little under all of it,
/// so the pushing ends).
pub(crate) const ROOM_SHARE: f32 = 0.99;
/// Rounds of pushing out the vertices that hull points still stand out of.
const PUSH_ROUNDS: usize = 4;
/// Smallest cosine between a vertex's direction of travel and a face it pushes out: at a sharp
/// crease the face moves out only by this share of the vertex's move.
const MIN_PUSH_COS: f32 = 0.2;

/// Moves each vertex of `g` outward along its angle-weighted normal by `play_mm`, and further
/// wherever `hull` comes closer than the play to the faces around it (at creases, where a face
/// moves out by less than its vertices, and where G cuts inside the hull), until every hull
/// vertex and every point sampled on the hull's edges and faces lies the play inside C0, or
/// until pushing further stops helping: where the play is large against G's edges, the least
/// room stays a little short of the play (on a 5 mm cube with 2 or 5 mm of play, 83 to 86%),
/// and where pushing further would make C0 pass through itself, the last push that did not
/// is kept. Returns C0 and the pairs of its faces that cross (none unless even the play alone
/// folds it).
/// Vertices on the border (a draping cover's bottom) move within the ground plane only.
pub fn along_normals(
    g: &TriMesh,
    hull: &TriMesh,
    play_mm: f32,
) -> Result<(TriMesh, Vec<[u32; 2]>), SurfaceError> {
    along_normals_around(g, &room_probes(g, hull), play_mm)
}

/// The points whose room C0 is measured by: the hull's points ([`hull_points`], a quarter of
/// G's mean edge apart) and G's own vertices, which lie on the hull too.
pub(crate) fn room_probes(g: &TriMesh, hull: &TriMesh) -> Vec<Vec3> {
    let spacing = crate::cover::metrics::quality(g)
        .mean_edge_mm
        .max(f32::MIN_POSITIVE)
        / 4.0;
    let mut points = hull_points(hull, spacing);
    points.extend_from_slice(&g.positions);
    points
}

/// [`along_normals`] with the room measured at `points` (the [`room_probes`]).
pub(crate) fn along_normals_around(
    g: &TriMesh,
    points: &[Vec3],
    play_mm: f32,
) -> Result<(TriMesh, Vec<[u32; 2]>), SurfaceError> {
    let normals = g.vertex_normals();
    let mut on_border = vec![false; g.positions.len()];
    for [a, b] in g.boundary_edges() {
        on_border[a as usize] = true;
        on_border[b as usize] = true;
    }
    let directions: Vec<Vec3> = normals
        .iter()
        .zip(&on_border)
        .map(|(&n, &border)| {
            if border {
                Vec3::new(n.x, 0.0, n.z).normalize_or_zero()
            } else {
                n
            }
        })
        .collect();
    let mut push = vec![play_mm; g.positions.len()];
    let moved = |push: &[f32]| TriMesh {
        positions: (0..g.positions.len())
            .map(|v| g.positions[v] + directions[v] * push[v])
            .collect(),
        faces: g.faces.clone(),
    };
    // Each round's C0 and the least room short of the play it left.
    let mut rounds: Vec<(f32, TriMesh)> = Vec::new();
    for round in 0..=PUSH_ROUNDS {
        let c0 = moved(&push);
        let out = stand_out(&c0, &directions, points, ROOM_SHARE * play_mm)?;
        let worst = out.iter().copied().fold(0.0f32, f32::max);
        // Where the play is large against G's edges, the faces around a crease or corner
        // tilt as their vertices move out, and pushing further brings them closer to the
        // hull: stop rather than let the pushing run away.
        let stalled = rounds.last().is_some_and(|(least, _)| worst >= *least);
        rounds.push((worst, c0));
        if worst <= 0.0 || stalled || round == PUSH_ROUNDS {
            break;
        }
        for (p, o) in push.iter_mut().zip(out) {
            *p += STAND_OUT_MARGIN * o;
        }
    }
    // The roomiest C0 that does not pass through itself (pushing hard around a sharp tip,
    // such as a spout, can fold it); the play alone, with its crossings, if every one does.
    let mut order: Vec<usize> = (0..rounds.len()).collect();
    order.sort_by(|&a, &b| rounds[a].0.total_cmp(&rounds[b].0));
    let mut play_alone = Vec::new();
    for i in order {
        let crossing = crate::cover::metrics::crossing_faces(&rounds[i].1);
        if crossing.is_empty() {
            return Ok((rounds.swap_remove(i).1, crossing));
        }
        if i == 0 {
            play_alone = crossing;
        }
    }
    Ok((rounds.swap_remove(0).1, play_alone))
}

/// Per vertex of `mesh`, how much further along its direction of travel it must move for every
/// point of `points` to lie at least `room` inside the faces that use the vertex or one of its
/// neighbours.
fn stand_out(
    mesh: &TriMesh,
    directions: &[Vec3],
    points: &[Vec3],
    room: f32,
) -> Result<Vec<f32>, SurfaceError> {
    let surface = Surface::new(mesh)?;
    let normals = mesh.face_normals();
    let mut face_out = vec![0.0f32; mesh.faces.len()];
    for &p in points {
        let (q, face) = surface.closest_point(p);
        let outside = (p - q).dot(normals[face as usize]) + room;
        face_out[face as usize] = face_out[face as usize].max(outside);
    }
    // Spread to the neighbouring faces, so a face is pushed out wholly, not at one corner.
    let mut vertex_out = vec![0.0f32; mesh.positions.len()];
    for (f, face) in mesh.faces.iter().enumerate() {
        for &v in face {
            vertex_out[v as usize] = vertex_out[v as usize].max(face_out[f]);
        }
    }
    let mut out = vec![0.0f32; mesh.positions.len()];
    for (f, face) in mesh.faces.iter().enumerate() {
        let needed = face
            .iter()
            .map(|&v| vertex_out[v as usize])
            .fold(0.0, f32::max);
        if needed > 0.0 {
            for &v in face {
                let cos = directions[v as usize].dot(normals[f]).max(MIN_PUSH_COS);
                out[v as usize] = out[v as usize].max(needed / cos);
            }
        }
    }
    Ok(out)
}

/// The hull's vertices, points along its edges about `spacing` apart (where its folds stand
/// out of a coarser mesh) and points inside its faces twice as far apart (where a slightly
/// dented C0 could let the object through).
fn hull_points(hull: &TriMesh, spacing: f32) -> Vec<Vec3> {
    let mut points = hull.positions.clone();
    for [a, b] in hull.edges() {
        let (pa, pb) = (hull.positions[a as usize], hull.positions[b as usize]);
        let n = ((pa - pb).length() / spacing).ceil().min(64.0) as usize;
        points.extend((1..n).map(|i| pa.lerp(pb, i as f32 / n as f32)));
    }
    // From the end of a face's shortest edge, a grid along that edge and the next: as many
    // points as the face's area needs, however thin the face.
    let step = 2.0 * spacing;
    for f in 0..hull.faces.len() {
        let [p0, p1, p2] = hull.triangle(f);
        let lengths = [(p1 - p0).length(), (p2 - p1).length(), (p0 - p2).length()];
        let shortest = (0..3)
            .min_by(|&i, &j| lengths[i].total_cmp(&lengths[j]))
            .unwrap_or(0);
        let corners = [p0, p1, p2];
        let (a, b, c) = (
            corners[shortest],
            corners[(shortest + 1) % 3],
            corners[(shortest + 2) % 3],
        );
        let n = ((b - a).length() / step).ceil().min(64.0) as usize;
        let m = ((c - a).length() / step).ceil().min(64.0) as usize;
        for i in 1..n {
            for j in 1..m {
                let (u, v) = (i as f32 / n as f32, j as f32 / m as f32);
                if u + v < 1.0 {
                    points.push(a + (b - a) * u + (c - a) * v);
                }
            }
        }
    }
    points
}
