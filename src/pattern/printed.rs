//! The pattern as it will be cut. Smoothing and hand edits move the stitch lines off the
//! flattened patches' borders, and smoothing a zigzag shortens it: the pieces a sewer cuts
//! are not quite the flattened ones. [`as_printed`] carries each flattened patch onto its
//! printed outline (the border to the stitch line, the inside following harmonically), so
//! the cloth of the uncovering test is sewn from what gets cut; [`check_floor`] measures the
//! printed pieces against the shrink-free floor again and names every edge and every run (a
//! seam's side or a hem) that smoothing or an edit took below it.
//!
//! The floor is checked against the cover smoothed alike: a seam along mesh edges zigzags on
//! the cover too, and a smoothed stitch line is shorter than that zigzag without the cover
//! being any smaller (a zigzag drawn across a flat side, straightened, fits as well). So each
//! run is compared with the same smoothed line on the cover ([`OnPatch::smoothed_run`], the
//! line the pattern's smoothing put it through), and each edge with the same edge there: its
//! ends on that line, or inside the piece where the flattening puts them on the cover. An
//! edit that moves the stitch line off the cover's line (a dent pulled in) shows as edges
//! shorter than the floor along it.

use super::smooth::OnPatch;
use super::{EdgeKind, Piece, run_length, signed_area};
use crate::flatten::sparse::SpdSystem;
use crate::flatten::{FlattenError, Patterns};
use crate::mesh::parry_bridge::Surface;
use crate::mesh::sorted_edge;
use crate::segment::{Patch, PatchId};
use faer::Mat;
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeSet, HashMap};

/// What a warning says of a piece [`FloorCheck::lines`] names.
pub const TOO_SHORT: &str = "smoothing or a hand edit made it shorter than the cover allows";

/// The patterns as they will be cut, and what that did to the floor.
#[derive(Clone, Debug)]
pub struct Printed {
    /// The flattened patches carried onto their printed outlines ([`as_printed`]): what the
    /// uncovering test sews.
    pub patterns: Patterns,
    /// The printed pieces against the floor ([`check_floor`]).
    pub check: FloorCheck,
}

/// Why the printed pattern could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PrintedError {
    /// The outlines could not be traced.
    #[error(transparent)]
    Pattern(#[from] super::PatternError),
    /// The harmonic solve failed (it should not on a disk).
    #[error(transparent)]
    Solve(#[from] FlattenError),
}

/// The patterns of `cover` as the pattern `options` will print them with `opening` as hems
/// (smoothing and hand edits included), checked against the floor `floor`.
pub fn printed(
    cover: &crate::mesh::TriMesh,
    patterns: &Patterns,
    seams: &[crate::segment::Seam],
    opening: &BTreeSet<[u32; 2]>,
    options: &super::PatternOptions,
    floor: f64,
) -> Result<Printed, PrintedError> {
    let surface = Surface::new(cover).map_err(super::PatternError::from)?;
    let (pieces, _) = super::traced(cover, Some(&surface), patterns, seams, opening, options)?;
    let printed = as_printed(cover, patterns, &pieces)?;
    let check = check_floor(
        cover,
        &surface,
        patterns,
        &printed,
        &pieces,
        floor,
        options.smoothing,
    )?;
    Ok(Printed {
        patterns: printed,
        check,
    })
}

/// `patterns` with every patch's 2D points moved onto its piece's printed outline (`pieces`,
/// from [`super::outlines`], in patch order): each border point to its stitch-line point, each
/// inner point by the harmonic blend of the border's moves (so the triangles inside bend with
/// the outline; for the small moves of smoothing none turns over, which the tests check). A
/// patch without a piece keeps its pattern.
pub fn as_printed(
    cover: &crate::mesh::TriMesh,
    patterns: &Patterns,
    pieces: &[Piece],
) -> Result<Patterns, FlattenError> {
    let mut printed = patterns.clone();
    for ((patch, mesh, flat), out) in patterns.each().zip(&mut printed.flats) {
        let Some(piece) = pieces.iter().find(|p| p.patch == patch.id) else {
            continue;
        };
        let (_, local) = numbering(cover, patch);
        let border = on_patch(&local, piece, piece.vertices.iter().copied())?;
        // The piece is the flattened patch mirrored where its border ran clockwise.
        let traced: Vec<DVec2> = border.iter().map(|&v| flat.uv[v as usize]).collect();
        let mirror = if signed_area(&traced) < 0.0 {
            -1.0
        } else {
            1.0
        };
        let moves: Vec<(u32, DVec3)> = border
            .iter()
            .zip(&piece.stitch)
            .map(|(&v, s)| {
                let by = DVec2::new(mirror * s.x, s.y) - flat.uv[v as usize];
                (v, by.extend(0.0))
            })
            .collect();
        let moved = harmonic_moves(flat.uv.len(), &mesh.faces, &moves)?;
        out.uv = flat
            .uv
            .iter()
            .zip(moved)
            .map(|(p, by)| *p + by.truncate())
            .collect();
    }
    Ok(printed)
}

/// A patch's vertex numbering: per patch-mesh vertex its cover vertex, and back.
fn numbering(cover: &crate::mesh::TriMesh, patch: &Patch) -> (Vec<u32>, HashMap<u32, u32>) {
    let (_, global) = crate::flatten::extract_patch(cover, patch);
    let local = global
        .iter()
        .enumerate()
        .map(|(l, &g)| (g, l as u32))
        .collect();
    (global, local)
}

/// The patch-mesh vertices of the cover vertices `vertices` of `piece`'s outline; an error
/// when the outline names a vertex its patch does not have (outlines of other patterns).
fn on_patch(
    local: &HashMap<u32, u32>,
    piece: &Piece,
    vertices: impl Iterator<Item = u32>,
) -> Result<Vec<u32>, FlattenError> {
    vertices
        .map(|g| local.get(&g).copied())
        .collect::<Option<_>>()
        .ok_or_else(|| {
            FlattenError::Options(format!(
                "the outline of piece {} does not follow its patch's border",
                piece.patch.0 + 1
            ))
        })
}

/// Per point of a mesh of `vertices` points and `faces`, its move: its own for the points of
/// `moves`, and for every other point the harmonic (uniform-weight) blend of them, the mean of
/// its neighbours' moves.
fn harmonic_moves(
    vertices: usize,
    faces: &[[u32; 3]],
    moves: &[(u32, DVec3)],
) -> Result<Vec<DVec3>, FlattenError> {
    let mut fixed: Vec<Option<DVec3>> = vec![None; vertices];
    for &(v, by) in moves {
        fixed[v as usize] = Some(by);
    }
    // Unknowns: the inner points, numbered in order.
    let mut unknown = vec![usize::MAX; vertices];
    let mut count = 0;
    for (v, f) in fixed.iter().enumerate() {
        if f.is_none() {
            unknown[v] = count;
            count += 1;
        }
    }
    let mut out: Vec<DVec3> = fixed.iter().map(|f| f.unwrap_or(DVec3::ZERO)).collect();
    if count == 0 {
        return Ok(out);
    }
    let (mut stamps, mut values) = (Vec::new(), Vec::new());
    let mut rhs = Mat::<f64>::zeros(count, 3);
    for [a, b] in edges_of(faces) {
        let [ia, ib] = [unknown[a as usize], unknown[b as usize]];
        for (i, j, other) in [(ia, ib, b), (ib, ia, a)] {
            if i == usize::MAX {
                continue;
            }
            stamps.push((i, i));
            values.push(1.0);
            match fixed[other as usize] {
                Some(by) => {
                    for (c, x) in by.to_array().into_iter().enumerate() {
                        rhs[(i, c)] += x;
                    }
                }
                None if i > j => {
                    stamps.push((i, j));
                    values.push(-1.0);
                }
                None => {}
            }
        }
    }
    let system = SpdSystem::new(count, &stamps)?;
    system.factor(&values)?.solve(rhs.as_mut())?;
    for (v, &i) in unknown.iter().enumerate() {
        if i != usize::MAX {
            out[v] = DVec3::new(rhs[(i, 0)], rhs[(i, 1)], rhs[(i, 2)]);
        }
    }
    Ok(out)
}

/// Every edge of `faces` once, `[low, high]`, in order.
fn edges_of(faces: &[[u32; 3]]) -> BTreeSet<[u32; 2]> {
    faces
        .iter()
        .flat_map(|f| (0..3).map(move |k| sorted_edge(f[k], f[(k + 1) % 3])))
        .collect()
}

/// An edge of a printed piece shorter than the floor allows.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShortEdge {
    /// The piece's patch.
    pub patch: PatchId,
    /// Its cover vertices, `[low, high]`.
    pub vertices: [u32; 2],
    /// Its printed length over its 3D length.
    pub ratio: f64,
}

/// A run of a printed piece's stitch line (a seam's side or a hem) shorter than the floor
/// allows against its length on the cover.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShortRun {
    /// The piece's patch.
    pub patch: PatchId,
    /// The seam, or a hem.
    pub kind: EdgeKind,
    /// Its printed length over its length on the cover.
    pub ratio: f64,
}

/// What smoothing and hand edits did to the floor, measured on the printed pieces.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FloorCheck {
    /// The floor checked against (the design's `min_ratio`).
    pub floor: f64,
    /// Every edge of the printed pieces below the floor, shortest first.
    pub short_edges: Vec<ShortEdge>,
    /// Every run below the floor, shortest first.
    pub short_runs: Vec<ShortRun>,
}

impl FloorCheck {
    /// True when every printed edge and run meets the floor.
    pub fn holds(&self) -> bool {
        self.short_edges.is_empty() && self.short_runs.is_empty()
    }

    /// One line per piece that falls short: how many edges, the shortest, and its runs below
    /// the floor, e.g. `piece 3 (patch 2): 5 edges below 0.94 (shortest 0.910), seam 3 at
    /// 0.930` (seams by their id, as `--open` names them, and by the number printed).
    pub fn lines(&self) -> Vec<String> {
        let patches: BTreeSet<u32> = self
            .short_edges
            .iter()
            .map(|e| e.patch.0)
            .chain(self.short_runs.iter().map(|r| r.patch.0))
            .collect();
        patches
            .into_iter()
            .map(|patch| {
                let edges: Vec<&ShortEdge> = self
                    .short_edges
                    .iter()
                    .filter(|e| e.patch.0 == patch)
                    .collect();
                let mut parts = Vec::new();
                if let Some(shortest) = edges.first() {
                    parts.push(format!(
                        "{} edge{} below {} (shortest {})",
                        edges.len(),
                        if edges.len() == 1 { "" } else { "s" },
                        self.floor,
                        rounded_down(shortest.ratio)
                    ));
                }
                for run in self.short_runs.iter().filter(|r| r.patch.0 == patch) {
                    let what = match run.kind {
                        EdgeKind::Seam(id) => {
                            format!("seam {} (numbered {} on it)", id.0, id.0 + 1)
                        }
                        EdgeKind::Hem => "a hem".to_string(),
                    };
                    parts.push(format!("{what} at {}", rounded_down(run.ratio)));
                }
                // Named as printed (numbered from 1), and by the patch it is cut for.
                format!("piece {} (patch {patch}): {}", patch + 1, parts.join(", "))
            })
            .collect()
    }
}

/// `ratio` to three decimals, rounded down, so a ratio under the floor never reads as it.
fn rounded_down(ratio: f64) -> String {
    format!("{:.3}", (ratio * 1000.0).floor() / 1000.0)
}

/// Measures every edge and every run of the printed pieces (`printed`, see [`as_printed`], of
/// the patterns `flattened`, and their outlines `pieces`, of `cover`, whose `surface` the
/// smoothing puts points back on) against the floor `floor`: each run
/// against the line on the cover that smoothing by `smoothing` passes puts it through, each
/// edge against the same edge there, its ends on that line or, inside, where the flattening
/// puts the printed points (see the module's notes). A hair under the floor (one part in a
/// million) still meets it.
pub fn check_floor(
    cover: &crate::mesh::TriMesh,
    surface: &Surface,
    flattened: &Patterns,
    printed: &Patterns,
    pieces: &[Piece],
    floor: f64,
    smoothing: usize,
) -> Result<FloorCheck, FlattenError> {
    let below = |ratio: f64| ratio < floor * (1.0 - 1e-6);
    let mut check = FloorCheck {
        floor,
        ..FloorCheck::default()
    };
    for ((patch, mesh, flat), unsmoothed) in printed.each().zip(&flattened.flats) {
        let Some(piece) = pieces.iter().find(|p| p.patch == patch.id) else {
            continue;
        };
        let (global, local) = numbering(cover, patch);
        // The cover's runs smoothed as the pattern's were.
        let patch_on_cover = OnPatch::new(cover, patch, mesh, &global, &unsmoothed.uv, false);
        let n = piece.vertices.len();
        let mut on_line: Vec<Option<DVec3>> = vec![None; mesh.positions.len()];
        for run in &piece.runs {
            let ids = on_patch(
                &local,
                piece,
                (run.from..=run.to).map(|i| piece.vertices[i % n]),
            )?;
            let points: Vec<DVec3> = patch_on_cover
                .smoothed_run(surface, &ids, smoothing)
                .into_iter()
                .map(|(q, _)| q)
                .collect();
            let on_cover: f64 = points.windows(2).map(|w| w[0].distance(w[1])).sum();
            let ratio = run_length(&piece.stitch, run) / on_cover.max(f64::MIN_POSITIVE);
            if below(ratio) {
                check.short_runs.push(ShortRun {
                    patch: piece.patch,
                    kind: run.kind,
                    ratio,
                });
            }
            for (&v, p) in ids.iter().zip(points) {
                on_line[v as usize] = Some(p);
            }
        }
        // Inside, each printed point against where the flattening puts it on the cover.
        let reference: Vec<DVec3> = on_line
            .iter()
            .enumerate()
            .map(|(v, p)| p.unwrap_or_else(|| patch_on_cover.pulled_back(v as u32, flat.uv[v])))
            .collect();
        for [a, b] in edges_of(&mesh.faces) {
            let [a, b] = [a as usize, b as usize];
            let ratio = flat.uv[a].distance(flat.uv[b]) / reference[a].distance(reference[b]);
            if below(ratio) {
                check.short_edges.push(ShortEdge {
                    patch: patch.id,
                    vertices: sorted_edge(global[a], global[b]),
                    ratio,
                });
            }
        }
    }
    check
        .short_edges
        .sort_by(|a, b| a.ratio.total_cmp(&b.ratio));
    check.short_runs.sort_by(|a, b| a.ratio.total_cmp(&b.ratio));
    Ok(check)
}
