//! Boundary clean-up (paper 3.4): seams follow mesh edges, so piece outlines zigzag. Each run
//! of a stitch line (a seam's or a hem's stretch) is smoothed on the cover, where a seam's two
//! sides are one line: its points get Laplacian passes in 3D, its ends (the corners where runs
//! meet) held, go back onto the cover, and each piece's stitch line goes through them where
//! its flattening puts them (past its border, where the line ran into the next patch, that
//! patch's face is laid flat beside the piece). So both sides of a seam follow the same line,
//! each piece reaches it (what [`super::printed`] checks against the floor), and a seam's
//! mismatch is the two flattenings' along the line that is sewn.

use super::Piece;
use crate::mesh::TriMesh;
use crate::mesh::parry_bridge::Surface as CoverSurface;
use crate::segment::Patch;
use glam::{DVec2, DVec3};
use std::collections::HashMap;

/// How far one pass moves a point toward the middle of its neighbours.
const LAMBDA: f64 = 0.5;

/// A patch as the smoothing sees it: its points on the cover and flattened, its faces (and
/// which of the cover's they are), the faces round each point, and whether its piece is the
/// flattening mirrored.
pub struct OnPatch<'a> {
    /// The cover the patch is cut from.
    cover: &'a TriMesh,
    /// The patch's points on the cover.
    positions: Vec<DVec3>,
    /// Its points flattened.
    uv: &'a [DVec2],
    /// Its faces.
    faces: &'a [[u32; 3]],
    /// Its point of each of the cover's points it has.
    points: HashMap<u32, u32>,
    /// Its face of each of the cover's faces it has.
    own: HashMap<u32, u32>,
    /// The faces round each point.
    around: Vec<Vec<u32>>,
    /// Whether the piece is the flattened patch mirrored (x negated).
    mirrored: bool,
}

impl<'a> OnPatch<'a> {
    /// `patch` of `cover`, as `mesh` (its points numbered as `global`) flattened to `uv`.
    pub fn new(
        cover: &'a TriMesh,
        patch: &Patch,
        mesh: &'a TriMesh,
        global: &[u32],
        uv: &'a [DVec2],
        mirrored: bool,
    ) -> OnPatch<'a> {
        let mut around = vec![Vec::new(); mesh.positions.len()];
        for (f, face) in mesh.faces.iter().enumerate() {
            for &v in face {
                around[v as usize].push(f as u32);
            }
        }
        OnPatch {
            cover,
            positions: mesh.positions.iter().map(|p| p.as_dvec3()).collect(),
            uv,
            faces: &mesh.faces,
            points: global
                .iter()
                .enumerate()
                .map(|(l, &g)| (g, l as u32))
                .collect(),
            own: patch
                .faces
                .iter()
                .enumerate()
                .map(|(l, &g)| (g, l as u32))
                .collect(),
            around,
            mirrored,
        }
    }

    /// The run through the patch's points `ids` smoothed by `passes` passes on the cover,
    /// its ends held, each point put back on the cover (`surface`: smoothing cuts a run's
    /// bends) and found on the piece: where the flattening puts it, or where the line ran
    /// into the next patch, where that patch's face, laid flat beside the piece across the
    /// edge they share, puts it (the cloth carried on over the seam). Returns each point on
    /// the cover and on the piece.
    pub fn smoothed_run(
        &self,
        surface: &CoverSurface,
        ids: &[u32],
        passes: usize,
    ) -> Vec<(DVec3, DVec2)> {
        let mut points: Vec<DVec3> = ids.iter().map(|&v| self.positions[v as usize]).collect();
        smooth_points(&mut points, passes);
        let last = ids.len().saturating_sub(1);
        points
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                let own = ids[k] as usize;
                let (q, flat) = if p == self.positions[own] {
                    (p, self.uv[own])
                } else {
                    let (q, face) = surface.closest_point(p.as_vec3());
                    let q = q.as_dvec3();
                    let near = [k.saturating_sub(1), k, (k + 1).min(last)].map(|j| ids[j]);
                    (q, self.flat_point(q, face, &near))
                };
                let flat = if self.mirrored {
                    DVec2::new(-flat.x, flat.y)
                } else {
                    flat
                };
                (q, flat)
            })
            .collect()
    }

    /// Where the flattening puts the point `p` of the pattern, near its point `v`, on the
    /// cover: by its weights in the flattened face that holds it (looked for round `v` and its
    /// neighbours first), or where it lies past the border, in the face round them it lies
    /// most inside.
    pub fn pulled_back(&self, v: u32, p: DVec2) -> DVec3 {
        let flat = |c: u32| self.uv[c as usize].extend(0.0);
        let near = self.most_inside(
            self.around[v as usize]
                .iter()
                .flat_map(|&f| self.faces[f as usize])
                .flat_map(|c| self.around[c as usize].iter().copied()),
            flat,
            p.extend(0.0),
        );
        let inside = |found: &([u32; 3], DVec3)| found.1.min_element() >= -1e-9;
        let best = match near {
            Some(found) if inside(&found) => Some(found),
            _ => self
                .most_inside(0..self.faces.len() as u32, flat, p.extend(0.0))
                .filter(inside)
                .or(near),
        };
        match best {
            Some((corners, w)) => mix(corners.map(|c| self.positions[c as usize]), w),
            None => self.positions[v as usize],
        }
    }

    /// Of the patch's `faces` (corners placed by `at`), the one where `p` lies most inside
    /// (its least weight largest), with its corners and `p`'s weights there.
    fn most_inside(
        &self,
        faces: impl Iterator<Item = u32>,
        at: impl Fn(u32) -> DVec3,
        p: DVec3,
    ) -> Option<([u32; 3], DVec3)> {
        faces
            .map(|f| {
                let corners = self.faces[f as usize];
                (corners, weights(corners.map(&at), p))
            })
            .max_by(|a, b| a.1.min_element().total_cmp(&b.1.min_element()))
    }

    /// Where the point `q` of the cover's face `face` lies on the flattened patch: by its
    /// weights in the face where the face is the patch's; laid flat beside the patch where
    /// it shares an edge with it; else by its weights in the plane of the patch's face round
    /// the points `near` where it lies most inside.
    fn flat_point(&self, q: DVec3, face: u32, near: &[u32; 3]) -> DVec2 {
        if let Some(&f) = self.own.get(&face) {
            let corners = self.faces[f as usize];
            let w = weights(corners.map(|v| self.positions[v as usize]), q);
            return mix(corners.map(|v| self.uv[v as usize]), w);
        }
        let cover_face = self.cover.faces[face as usize];
        let shared: Vec<(usize, u32)> = cover_face
            .iter()
            .enumerate()
            .filter_map(|(i, g)| self.points.get(g).map(|&l| (i, l)))
            .collect();
        if let [(ia, a), (ib, b)] = shared[..] {
            let beside = self.around[a as usize]
                .iter()
                .find(|f| self.faces[**f as usize].contains(&b));
            if let Some(&f) = beside {
                let c = self.faces[f as usize]
                    .into_iter()
                    .find(|&v| v != a && v != b)
                    .unwrap_or(a);
                let ix = 3 - ia - ib;
                let x = self.cover.positions[cover_face[ix] as usize].as_dvec3();
                let (a3, b3) = (self.positions[a as usize], self.positions[b as usize]);
                let (a2, b2) = (self.uv[a as usize], self.uv[b as usize]);
                let x2 = laid_beside([a3, b3, x], [a2, b2], self.uv[c as usize]);
                let mut flat = [DVec2::ZERO; 3];
                flat[ia] = a2;
                flat[ib] = b2;
                flat[ix] = x2;
                let corners = cover_face.map(|v| self.cover.positions[v as usize].as_dvec3());
                return mix(flat, weights(corners, q));
            }
        }
        let around = near
            .iter()
            .flat_map(|&v| self.around[v as usize].iter().copied());
        match self.most_inside(around, |v| self.positions[v as usize], q) {
            Some((corners, w)) => mix(corners.map(|v| self.uv[v as usize]), w),
            None => self.uv[near[1] as usize],
        }
    }
}

/// The weights of the corners of triangle `corners` that give `p` projected onto its plane
/// (summing to 1; negative past its edges).
fn weights(corners: [DVec3; 3], p: DVec3) -> DVec3 {
    let [a, b, c] = corners;
    let (e0, e1, e2) = (b - a, c - a, p - a);
    let (d00, d01, d11) = (e0.dot(e0), e0.dot(e1), e1.dot(e1));
    let (d20, d21) = (e2.dot(e0), e2.dot(e1));
    let det = (d00 * d11 - d01 * d01).max(f64::MIN_POSITIVE);
    let v = (d11 * d20 - d01 * d21) / det;
    let w = (d00 * d21 - d01 * d20) / det;
    DVec3::new(1.0 - v - w, v, w)
}

/// The point of weights `w` in the triangle `corners` (on the pattern or on the cover).
fn mix<T>(corners: [T; 3], w: DVec3) -> T
where
    T: std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
{
    let [a, b, c] = corners;
    a * w.x + b * w.y + c * w.z
}

/// The third corner of triangle `[a, b, x]` (on the cover) laid flat beside the edge from
/// `a2` to `b2` (the flattened `a` and `b`), on the side away from `away`, its sides scaled
/// as the flattening scaled that edge.
fn laid_beside(triangle: [DVec3; 3], [a2, b2]: [DVec2; 2], away: DVec2) -> DVec2 {
    let [a, b, x] = triangle;
    let d = a2.distance(b2).max(f64::MIN_POSITIVE);
    let scale = d / a.distance(b).max(f64::MIN_POSITIVE);
    let (ra, rb) = (scale * x.distance(a), scale * x.distance(b));
    let along = (ra * ra - rb * rb + d * d) / (2.0 * d);
    let height = (ra * ra - along * along).max(0.0).sqrt();
    let dir = (b2 - a2) / d;
    let side = if (away - a2).perp_dot(dir) > 0.0 {
        1.0
    } else {
        -1.0
    };
    a2 + dir * along + dir.perp() * height * side
}

/// Smooths every run of every piece on the cover (`cover`; `patches`: each piece's patch,
/// and per stitch-line point its point of the patch) by `passes` passes.
pub fn smooth_pattern(
    pieces: &mut [Piece],
    cover: &CoverSurface,
    patches: &[(OnPatch, Vec<u32>)],
    passes: usize,
) {
    if passes == 0 {
        return;
    }
    for (piece, (patch, ids)) in pieces.iter_mut().zip(patches) {
        for i in 0..piece.runs.len() {
            let run = run_ids(piece, i);
            let through: Vec<u32> = run.iter().map(|&k| ids[k]).collect();
            let smoothed = patch.smoothed_run(cover, &through, passes);
            for (&k, (_, flat)) in run.iter().zip(smoothed) {
                piece.stitch[k] = flat;
            }
        }
    }
}

/// The stitch-line indices of run `index`, first to last.
fn run_ids(piece: &Piece, index: usize) -> Vec<usize> {
    let run = piece.runs[index];
    (run.from..=run.to)
        .map(|i| i % piece.stitch.len())
        .collect()
}

/// `passes` Laplacian passes over the inner points of a polyline, its ends held: a run on the
/// cover (3D), or a stretch of outline a hand edit smooths on the pattern (2D).
pub fn smooth_points<T>(points: &mut [T], passes: usize)
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>,
{
    if points.len() < 3 {
        return;
    }
    for _ in 0..passes {
        let before = points.to_vec();
        for k in 1..points.len() - 1 {
            let middle = (before[k - 1] + before[k + 1]) * 0.5;
            points[k] = before[k] + (middle - before[k]) * LAMBDA;
        }
    }
}
