//! What a flattening measured: the paper's Table 1 and Sander et al. 2001's stretch norms.

use super::lscm::signed_area;
use super::shrink_free::edge_ratios;
use super::{Disk, FlattenOptions, Method};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// The measurements of one flattened patch (report.json's `flatten`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlattenReport {
    /// The method used.
    pub method: Method,
    /// The floor asked for: every 2D edge >= floor x its 3D edge (shrink-free).
    pub floor: f64,
    /// Vertices of the patch.
    pub vertices: usize,
    /// Refinement iterations run (0 for LSCM).
    pub iterations: usize,
    /// Wall time in milliseconds.
    pub ms: f64,
    /// Smallest 2D/3D edge length ratio.
    pub min_ratio: f64,
    /// 5th percentile of the ratios.
    pub p05_ratio: f64,
    /// Mean ratio.
    pub mean_ratio: f64,
    /// Largest ratio.
    pub max_ratio: f64,
    /// Mean of |ratio - 1|: the edge length distortion.
    pub edge_distortion: f64,
    /// Edges shorter than the floor.
    pub shortened_edges: usize,
    /// Pattern area / patch area.
    pub area_ratio: f64,
    /// Sander's L2 stretch of the pattern scaled to the patch's area (1: isometric).
    pub l2_stretch: f64,
    /// Sander's L-infinity stretch, scaled the same way.
    pub linf_stretch: f64,
    /// Mean absolute difference of corner angles, 2D against 3D, in radians.
    pub angle_distortion: f64,
    /// Triangles whose 2D orientation is reversed or degenerate.
    pub flipped: usize,
    /// Pairs of boundary segments of the pattern that cross each other.
    pub overlaps: usize,
    /// Edges shorter than the floor after the ARAP start and after each refinement iteration.
    pub history: Vec<usize>,
    /// The uniform scale the shrink-free method applied at the end to meet the floor (1: none).
    pub final_scale: f64,
    /// The stretch limit judged against ([`FlattenOptions::stretch_limit`]).
    #[serde(default = "default_stretch_limit")]
    pub stretch_limit: f64,
    /// Whether the pattern lies flat with little stretch, or some edge passes the limit.
    #[serde(default)]
    pub flattenability: Flattenability,
}

/// What a report written before the stretch limit existed was judged against.
fn default_stretch_limit() -> f64 {
    super::DEFAULT_STRETCH_LIMIT
}

/// Whether a patch flattens well: its pattern stretches no edge past the stretch limit. A
/// too curved patch still meets the floor, but the cloth over it bunches into big wrinkles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Flattenability {
    /// Every edge within the limit.
    #[default]
    Good,
    /// Some edge stretched past the limit: cut the patch in two (`--split-curved`, Split).
    TooCurved,
}

impl FlattenReport {
    /// Whether the pattern stretches some edge past the limit.
    pub fn too_curved(&self) -> bool {
        self.flattenability == Flattenability::TooCurved
    }
}

/// Measures the pattern `uv` of `disk`.
pub fn measure(
    disk: &Disk,
    uv: &[DVec2],
    options: &FlattenOptions,
    history: Vec<usize>,
    final_scale: f64,
    ms: f64,
) -> FlattenReport {
    let mut ratios = edge_ratios(disk, uv);
    ratios.sort_unstable_by(f64::total_cmp);
    let count = ratios.len() as f64;
    let local = &disk.local;
    let area_3d: f64 = local.iter().map(|t| signed_area(*t)).sum();
    let flat: Vec<[DVec2; 3]> = disk
        .faces
        .iter()
        .map(|f| f.map(|v| uv[v as usize]))
        .collect();
    let area_2d: f64 = flat.iter().map(|t| signed_area(*t)).sum();
    let (l2, linf) = stretch(local, &flat, area_3d, area_2d);
    let angle_error: f64 = local
        .iter()
        .zip(&flat)
        .map(|(a, b)| {
            (0..3)
                .map(|k| (angle(a, k) - angle(b, k)).abs())
                .sum::<f64>()
        })
        .sum();
    FlattenReport {
        method: options.method,
        floor: options.min_ratio,
        vertices: disk.positions.len(),
        iterations: history.len().saturating_sub(1),
        ms,
        min_ratio: ratios[0],
        p05_ratio: ratios[((count - 1.0) * 0.05) as usize],
        mean_ratio: ratios.iter().sum::<f64>() / count,
        max_ratio: ratios[ratios.len() - 1],
        edge_distortion: ratios.iter().map(|r| (r - 1.0).abs()).sum::<f64>() / count,
        shortened_edges: ratios.iter().filter(|&&r| r < options.min_ratio).count(),
        area_ratio: area_2d / area_3d,
        l2_stretch: l2,
        linf_stretch: linf,
        angle_distortion: angle_error / (3.0 * disk.faces.len() as f64),
        flipped: flat.iter().filter(|t| signed_area(**t) <= 0.0).count(),
        overlaps: boundary_crossings(&disk.boundary, uv),
        history,
        final_scale,
        stretch_limit: options.stretch_limit,
        flattenability: if ratios[ratios.len() - 1] > options.stretch_limit {
            Flattenability::TooCurved
        } else {
            Flattenability::Good
        },
    }
}

/// Sander et al.'s L2 and L-infinity stretch of the map from the pattern to the surface, with
/// the pattern scaled to the surface's area.
fn stretch(local: &[[DVec2; 3]], flat: &[[DVec2; 3]], area_3d: f64, area_2d: f64) -> (f64, f64) {
    let normalise = (area_2d / area_3d).sqrt();
    let (mut sum, mut worst) = (0.0, 0.0f64);
    for (q, p) in local.iter().zip(flat) {
        let two_a = 2.0 * signed_area(*p);
        // Partial derivatives of the surface point by the pattern's s and t.
        let ss = (q[0] * (p[1].y - p[2].y) + q[1] * (p[2].y - p[0].y) + q[2] * (p[0].y - p[1].y))
            / two_a;
        let st = (q[0] * (p[2].x - p[1].x) + q[1] * (p[0].x - p[2].x) + q[2] * (p[1].x - p[0].x))
            / two_a;
        let (a, b, c) = (ss.dot(ss), ss.dot(st), st.dot(st));
        let big = (0.5 * ((a + c) + ((a - c).powi(2) + 4.0 * b * b).sqrt())).sqrt();
        sum += 0.5 * (a + c) * signed_area(*q);
        worst = worst.max(big);
    }
    ((sum / area_3d).sqrt() * normalise, worst * normalise)
}

/// The angle of a 2D triangle at corner `k`.
fn angle(t: &[DVec2; 3], k: usize) -> f64 {
    let a = t[(k + 1) % 3] - t[k];
    let b = t[(k + 2) % 3] - t[k];
    a.perp_dot(b).atan2(a.dot(b)).abs()
}

/// Pairs of boundary segments that cross (segments sharing a vertex are not compared).
pub fn boundary_crossings(boundary: &[u32], uv: &[DVec2]) -> usize {
    let n = boundary.len();
    let segment = |i: usize| (uv[boundary[i] as usize], uv[boundary[(i + 1) % n] as usize]);
    let mut crossings = 0;
    for i in 0..n {
        let (a, b) = segment(i);
        let (lo, hi) = (a.min(b), a.max(b));
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (c, d) = segment(j);
            if c.max(d).cmpge(lo).all() && c.min(d).cmple(hi).all() && crosses(a, b, c, d) {
                crossings += 1;
            }
        }
    }
    crossings
}

/// Whether segments ab and cd intersect (touching counts).
fn crosses(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let (d1, d2) = (side(a, b, c), side(a, b, d));
    let (d3, d4) = (side(c, d, a), side(c, d, b));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0
}
