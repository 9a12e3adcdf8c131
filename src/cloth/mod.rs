//! The sewn cover as cloth (paper sections 3.4 and 5): the cover mesh C0 with every triangle's
//! rest shape taken from its pattern piece, relaxed toward those shapes outside the hull G.
//!
//! - [`Cloth::sewn`] joins the flattened patches along their seams into one cloth;
//! - [`opening`] picks the seams left open and cuts the cloth along them;
//! - [`relax`] pulls stretched edges back (hard past a maximum stretch, compression allowed),
//!   keeps triangles near their rest shape, flattens folds except at seams, and pushes
//!   vertices that entered G back out;
//! - [`uncover`] is the uncovering test, which pulls the object out through the opening, and
//!   [`drag`] the field that carries the opening's moves into the rest of the cloth;
//! - [`pull`] draws a grabbed point of the cloth toward the pointer (pulling by hand);
//! - [`pull_out`] drags the object out of the cut cover held by a hand, as in real life;
//! - [`advisor`] finds the shortest openings that let the object out, by the uncovering test.

pub mod advisor;
pub mod drag;
pub mod opening;
pub mod pull;
pub mod pull_out;
pub mod relax;
pub mod uncover;

use crate::mesh::{TriMesh, sorted_edge};
use glam::{DVec2, Vec2, Vec3};
use std::collections::HashMap;

/// One edge of the cloth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClothEdge {
    /// Its two vertices, `[low, high]`.
    pub vertices: [u32; 2],
    /// Rest length in millimetres: its length in the pattern (on a seam, the shorter of the
    /// two pieces' lengths, so the test never lets the cloth give more than it has).
    pub rest: f32,
    /// The vertex opposite it in each of its faces (`u32::MAX` where there is no second face).
    pub opposite: [u32; 2],
    /// True where two patches are sewn together: the cloth may fold there.
    pub seam: bool,
}

/// The cover as cloth: current positions, and rest shapes from the pattern.
#[derive(Clone, Debug, PartialEq)]
pub struct Cloth {
    /// Current vertex positions (mm).
    pub positions: Vec<Vec3>,
    /// Triangles.
    pub faces: Vec<[u32; 3]>,
    /// Per face, its rest triangle in the pattern (mm).
    pub rest: Vec<[Vec2; 3]>,
    /// Per face, the pattern piece it comes from.
    pub piece: Vec<u32>,
    /// Every edge once.
    pub edges: Vec<ClothEdge>,
}

/// One flattened patch, as [`Cloth::sewn`] needs it.
pub struct SewnPiece<'a> {
    /// The cover faces of the patch, in the order of `local_faces`.
    pub faces: &'a [u32],
    /// The same faces in the patch mesh's own vertex numbering.
    pub local_faces: &'a [[u32; 3]],
    /// The pattern: 2D coordinates per patch-mesh vertex.
    pub uv: &'a [DVec2],
}

/// Why the pieces do not make a cloth of this cover.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SewError {
    /// A face of the cover is in no piece, or in two.
    #[error("face {0} of the cover is in {1} pattern pieces (it must be in one)")]
    Coverage(u32, usize),
    /// A piece lists a face that is not in the cover, or the counts disagree.
    #[error("a pattern piece does not match the cover: {0}")]
    Mismatch(String),
}

impl Cloth {
    /// Sews every flattened patch of `cover` (C0) into one cloth.
    pub fn from_patterns(
        cover: &TriMesh,
        patterns: &crate::flatten::Patterns,
    ) -> Result<Cloth, SewError> {
        let pieces: Vec<SewnPiece> = patterns
            .each()
            .map(|(patch, mesh, flat)| SewnPiece {
                faces: &patch.faces,
                local_faces: &mesh.faces,
                uv: &flat.uv,
            })
            .collect();
        Cloth::sewn(cover, &pieces)
    }

    /// Sews the pieces into one cloth over `cover` (C0), which gives the starting positions.
    pub fn sewn(cover: &TriMesh, pieces: &[SewnPiece]) -> Result<Cloth, SewError> {
        let mut rest: Vec<Option<[Vec2; 3]>> = vec![None; cover.faces.len()];
        let mut patch_of = vec![u32::MAX; cover.faces.len()];
        for (p, piece) in pieces.iter().enumerate() {
            if piece.faces.len() != piece.local_faces.len() {
                return Err(SewError::Mismatch(format!(
                    "{} faces against {} local faces",
                    piece.faces.len(),
                    piece.local_faces.len()
                )));
            }
            for (&f, local) in piece.faces.iter().zip(piece.local_faces) {
                let slot = rest
                    .get_mut(f as usize)
                    .ok_or_else(|| SewError::Mismatch(format!("face {f} is not in the cover")))?;
                if slot.is_some() {
                    return Err(SewError::Coverage(f, 2));
                }
                let uv = local.map(|v| piece.uv.get(v as usize).copied());
                let [Some(a), Some(b), Some(c)] = uv else {
                    return Err(SewError::Mismatch(format!("face {f} has no 2D corner")));
                };
                *slot = Some([a, b, c].map(|p| p.as_vec2()));
                patch_of[f as usize] = p as u32;
            }
        }
        let rest: Vec<[Vec2; 3]> = rest
            .into_iter()
            .enumerate()
            .map(|(f, r)| r.ok_or(SewError::Coverage(f as u32, 0)))
            .collect::<Result<_, _>>()?;
        let edges = cloth_edges(&cover.faces, &rest, &patch_of);
        Ok(Cloth {
            positions: cover.positions.clone(),
            faces: cover.faces.clone(),
            rest,
            piece: patch_of,
            edges,
        })
    }

    /// Recomputes the edges after the faces changed (as cutting an opening does).
    pub fn rebuild_edges(&mut self) {
        self.edges = cloth_edges(&self.faces, &self.rest, &self.piece);
    }

    /// The cloth's current shape as a mesh.
    pub fn mesh(&self) -> TriMesh {
        TriMesh {
            positions: self.positions.clone(),
            faces: self.faces.clone(),
        }
    }

    /// Per vertex, whether some face uses it (a patch the opening cut loose leaves its
    /// vertices behind, unused).
    pub fn vertices_in_use(&self) -> Vec<bool> {
        let mut used = vec![false; self.positions.len()];
        self.faces
            .iter()
            .flatten()
            .for_each(|&v| used[v as usize] = true);
        used
    }

    /// The mean rest length of the cloth's edges (mm; 1 for a cloth with none): the unit the
    /// simulation's steps are measured in.
    pub fn mean_rest_edge(&self) -> f32 {
        if self.edges.is_empty() {
            return 1.0;
        }
        self.edges.iter().map(|e| e.rest).sum::<f32>() / self.edges.len() as f32
    }

    /// Each edge's strain: current length / rest length - 1 (0 at rest, negative when slack).
    pub fn edge_strains(&self) -> impl Iterator<Item = f32> + '_ {
        self.edges.iter().map(|e| {
            let [a, b] = e.vertices;
            self.positions[a as usize].distance(self.positions[b as usize]) / e.rest - 1.0
        })
    }

    /// The `q` quantile (0 to 1) of the edges' strains (NaN when any strain is NaN).
    pub fn strain_quantile(&self, q: f32) -> f32 {
        if q >= 1.0 {
            // The largest, without sorting (the test judges by it every tick).
            return if self.edges.is_empty() {
                0.0
            } else {
                self.max_strain()
            };
        }
        let mut strains: Vec<f32> = self.edge_strains().collect();
        if strains.is_empty() {
            return 0.0;
        }
        if strains.iter().any(|s| s.is_nan()) {
            return f32::NAN; // as max_strain: a broken cloth never passes for a relaxed one
        }
        let k = ((strains.len() - 1) as f32 * q.clamp(0.0, 1.0)).round() as usize;
        *strains.select_nth_unstable_by(k, f32::total_cmp).1
    }

    /// The largest strain over all edges (negative when every edge is slack; NaN when any
    /// strain is NaN, so that a broken cloth never passes for a relaxed one).
    pub fn max_strain(&self) -> f32 {
        self.edge_strains().fold(f32::NEG_INFINITY, |largest, s| {
            if s.is_nan() || largest.is_nan() {
                f32::NAN
            } else {
                largest.max(s)
            }
        })
    }
}

/// The edges of the faces with their rest lengths, opposite vertices and seam flags.
fn cloth_edges(faces: &[[u32; 3]], rest: &[[Vec2; 3]], patch_of: &[u32]) -> Vec<ClothEdge> {
    let mut index: HashMap<[u32; 2], usize> = HashMap::with_capacity(faces.len() * 2);
    let mut edges: Vec<(ClothEdge, u32)> = Vec::with_capacity(faces.len() * 3 / 2);
    for (f, face) in faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b, c) = (face[(k + 1) % 3], face[(k + 2) % 3], face[k]);
            let length = rest[f][(k + 1) % 3].distance(rest[f][(k + 2) % 3]);
            let key = sorted_edge(a, b);
            match index.get(&key) {
                Some(&e) => {
                    let (edge, first_patch) = &mut edges[e];
                    edge.rest = edge.rest.min(length);
                    edge.opposite[1] = c;
                    edge.seam = *first_patch != patch_of[f];
                }
                None => {
                    index.insert(key, edges.len());
                    edges.push((
                        ClothEdge {
                            vertices: key,
                            rest: length,
                            opposite: [c, u32::MAX],
                            seam: false,
                        },
                        patch_of[f],
                    ));
                }
            }
        }
    }
    edges.into_iter().map(|(e, _)| e).collect()
}
