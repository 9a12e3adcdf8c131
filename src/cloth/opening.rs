//! The opening: seam edges left unsewn, so the cover can be taken off (paper 3.5).
//!
//! [`Opening::from_seams`] picks whole seams or the middle fraction of a seam by length (the
//! CLI's `--open SEAM` and `--open SEAM:F`); [`cut`] duplicates the vertices along the opening
//! so the cloth can part there.

use super::Cloth;
use crate::mesh::sorted_edge;
use crate::mesh::union_find::UnionFind;
use crate::segment::{Seam, SeamId};
use std::collections::{BTreeSet, HashMap};

/// One seam, or the middle part of it, to leave open.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OpenSeam {
    /// The seam.
    pub seam: SeamId,
    /// The middle fraction of its length to open, in (0, 1].
    pub fraction: f32,
}

impl std::str::FromStr for OpenSeam {
    type Err = String;

    /// `SEAM` (all of it) or `SEAM:F` (its middle fraction F).
    fn from_str(text: &str) -> Result<Self, String> {
        let (seam, fraction) = match text.split_once(':') {
            Some((s, f)) => (
                s,
                f.parse::<f32>()
                    .map_err(|_| format!("`{f}` is not a fraction"))?,
            ),
            None => (text, 1.0),
        };
        let seam = seam
            .trim()
            .parse::<u32>()
            .map_err(|_| format!("`{seam}` is not a seam number"))?;
        if !(fraction > 0.0 && fraction <= 1.0) {
            return Err(format!("the fraction {fraction} is not in (0, 1]"));
        }
        Ok(OpenSeam {
            seam: SeamId(seam),
            fraction,
        })
    }
}

/// The opening: cover edges (`[low, high]` vertex pairs) left unsewn.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Opening {
    /// The edges, sorted.
    pub edges: BTreeSet<[u32; 2]>,
    /// Their total length in millimetres.
    pub length_mm: f32,
}

impl Opening {
    /// The opening made of these seams (or their middle parts) of the cover.
    pub fn from_seams(
        positions: &[glam::Vec3],
        seams: &[Seam],
        open: &[OpenSeam],
    ) -> Result<Opening, String> {
        let mut opening = Opening::default();
        for choice in open {
            let seam = seams.iter().find(|s| s.id == choice.seam).ok_or_else(|| {
                format!(
                    "there is no seam {} (the cover has {})",
                    choice.seam.0,
                    seams.len()
                )
            })?;
            let lengths: Vec<f32> = seam
                .edges
                .iter()
                .map(|&[a, b]| positions[a as usize].distance(positions[b as usize]))
                .collect();
            let total: f32 = lengths.iter().sum();
            let (from, to) = (
                0.5 * total * (1.0 - choice.fraction),
                0.5 * total * (1.0 + choice.fraction),
            );
            let mut along = 0.0;
            let mut middle_edge = None;
            for (&[a, b], &l) in seam.edges.iter().zip(&lengths) {
                let centre = along + 0.5 * l;
                if (from..=to).contains(&centre) {
                    opening.edges.insert(sorted_edge(a, b));
                }
                if middle_edge.is_none() && along + l >= 0.5 * total {
                    middle_edge = Some(sorted_edge(a, b));
                }
                along += l;
            }
            // Even the smallest fraction opens at least the middle edge.
            if let Some(edge) = middle_edge {
                opening.edges.insert(edge);
            }
        }
        opening.length_mm = opening
            .edges
            .iter()
            .map(|&[a, b]| positions[a as usize].distance(positions[b as usize]))
            .sum();
        Ok(opening)
    }
}

/// Cuts the cloth open along `opening`: a vertex on the opening gets one copy per side (the
/// faces around it that stay joined across sewn edges); the ends of an open stretch stay
/// joined. Returns, per vertex of the cut cloth, the cover vertex it came from.
pub fn cut(cloth: &mut Cloth, opening: &Opening) -> Vec<u32> {
    let mut origin: Vec<u32> = (0..cloth.positions.len() as u32).collect();
    let mut around: HashMap<u32, Vec<usize>> = HashMap::new();
    for &[a, b] in &opening.edges {
        around.entry(a).or_default();
        around.entry(b).or_default();
    }
    for (f, face) in cloth.faces.iter().enumerate() {
        for v in face {
            if let Some(faces) = around.get_mut(v) {
                faces.push(f);
            }
        }
    }
    let mut vertices: Vec<u32> = around.keys().copied().collect();
    vertices.sort_unstable();
    for v in vertices {
        let faces = &around[&v];
        // Group the faces around v: two faces stay together when they share an edge at v
        // that is not open.
        let mut group = UnionFind::new(faces.len());
        for i in 0..faces.len() {
            for j in i + 1..faces.len() {
                let shared = shared_edge_at(&cloth.faces[faces[i]], &cloth.faces[faces[j]], v);
                if let Some(w) = shared
                    && !opening.edges.contains(&sorted_edge(v, w))
                {
                    group.union(i, j);
                }
            }
        }
        let mut copy_of_root: HashMap<usize, u32> = HashMap::new();
        let keeper = group.find(0);
        for (i, &f) in faces.iter().enumerate() {
            let r = group.find(i);
            if r == keeper {
                continue; // the first side keeps the vertex
            }
            let copy = *copy_of_root.entry(r).or_insert_with(|| {
                cloth.positions.push(cloth.positions[v as usize]);
                origin.push(v);
                cloth.positions.len() as u32 - 1
            });
            for corner in cloth.faces[f].iter_mut() {
                if *corner == v {
                    *corner = copy;
                }
            }
        }
    }
    cloth.rebuild_edges();
    origin
}

/// The other vertex of an edge at `v` that faces `f` and `g` (both around `v`) share, if any.
fn shared_edge_at(f: &[u32; 3], g: &[u32; 3], v: u32) -> Option<u32> {
    f.iter().copied().find(|&w| w != v && g.contains(&w))
}
