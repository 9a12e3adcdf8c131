//! The opening: seam edges left unsewn, so the cover can be taken off (paper 3.5).
//!
//! [`Opening::from_seams`] picks whole seams, the middle fraction of a seam by length, or the
//! fraction from one of its ends (the CLI's `--open SEAM`, `--open SEAM:F`, `SEAM:F@end`); [`cut`] duplicates the vertices along the opening
//! so the cloth can part there.

use super::Cloth;
use crate::mesh::sorted_edge;
use crate::mesh::union_find::UnionFind;
use crate::segment::{Seam, SeamId};
use std::collections::{BTreeSet, HashMap};

/// One seam, or part of it, to leave open.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OpenSeam {
    /// The seam.
    pub seam: SeamId,
    /// The fraction of its length to open, in (0, 1].
    pub fraction: f32,
    /// Where along the seam that part lies.
    #[serde(default, skip_serializing_if = "Part::is_middle")]
    pub part: Part,
}

/// Where the open part of a seam lies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Part {
    /// In its middle (the part a user opens with `SEAM:F`).
    #[default]
    Middle,
    /// From its first end (the first vertex of its first edge).
    Start,
    /// From its last end: a zipper that runs on into the next seam there, trimmed at the
    /// other end.
    End,
}

impl Part {
    /// Whether it is the middle (what a design saved before parts had).
    pub fn is_middle(&self) -> bool {
        *self == Part::Middle
    }

    /// The part's span along the seam for an open `fraction`, as shares of its length.
    fn span(self, fraction: f32) -> (f32, f32) {
        match self {
            Part::Middle => (0.5 * (1.0 - fraction), 0.5 * (1.0 + fraction)),
            Part::Start => (0.0, fraction),
            Part::End => (1.0 - fraction, 1.0),
        }
    }
}

impl OpenSeam {
    /// All of seam `seam`.
    pub fn whole(seam: SeamId) -> OpenSeam {
        OpenSeam::middle(seam, 1.0)
    }

    /// The middle `fraction` of seam `seam`.
    pub fn middle(seam: SeamId, fraction: f32) -> OpenSeam {
        OpenSeam {
            seam,
            fraction,
            part: Part::Middle,
        }
    }
}

impl std::fmt::Display for OpenSeam {
    /// As `--open` reads it: `SEAM`, `SEAM:F`, `SEAM:F@start` or `SEAM:F@end`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.seam.0)?;
        if self.fraction < 1.0 {
            write!(f, ":{}", self.fraction)?;
            match self.part {
                Part::Middle => {}
                Part::Start => write!(f, "@start")?,
                Part::End => write!(f, "@end")?,
            }
        }
        Ok(())
    }
}

impl std::str::FromStr for OpenSeam {
    type Err = String;

    /// `SEAM` (all of it), `SEAM:F` (its middle fraction F), `SEAM:F@start` or
    /// `SEAM:F@end` (the fraction F from that end).
    fn from_str(text: &str) -> Result<Self, String> {
        let (seam, fraction, part) = match text.split_once(':') {
            Some((s, rest)) => {
                let (f, part) = match rest.split_once('@') {
                    None => (rest, Part::Middle),
                    Some((f, "start")) => (f, Part::Start),
                    Some((f, "end")) => (f, Part::End),
                    Some((_, other)) => {
                        return Err(format!("`@{other}`: a part runs from @start or @end"));
                    }
                };
                let fraction = f
                    .parse::<f32>()
                    .map_err(|_| format!("`{f}` is not a fraction"))?;
                (s, fraction, part)
            }
            None => (text, 1.0, Part::Middle),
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
            part,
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
    /// The opening made of these seams (or parts of them) of the cover.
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
            let (from, to) = choice.part.span(choice.fraction);
            let (from, to, mid) = (from * total, to * total, 0.5 * (from + to) * total);
            let mut along = 0.0;
            let mut middle_edge = None;
            for (&[a, b], &l) in seam.edges.iter().zip(&lengths) {
                let centre = along + 0.5 * l;
                if (from..=to).contains(&centre) {
                    opening.edges.insert(sorted_edge(a, b));
                }
                if middle_edge.is_none() && along + l >= mid {
                    middle_edge = Some(sorted_edge(a, b));
                }
                along += l;
            }
            // Even the smallest fraction opens at least the edge at the part's middle.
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
