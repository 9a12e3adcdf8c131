//! Boundary clean-up (paper 3.4): seams follow mesh edges, so piece outlines zigzag. Each run
//! of a stitch line (a seam's or a hem's stretch) is smoothed with Laplacian passes, its ends
//! (the corners where runs meet) held. Smoothing shortens a zigzag run more than a straight
//! one, which would leave the two sides of a seam different lengths; so on every seam the side
//! that lost more is eased back toward its unsmoothed line until both sides have lost the same
//! share of their length, and a seam sews as well after smoothing as before.

use super::{EdgeKind, Piece, run_length};
use crate::segment::Seam;
use glam::DVec2;

/// How far one pass moves a point toward the middle of its neighbours.
const LAMBDA: f64 = 0.5;

/// Smooths every run of every piece by `passes` passes, then evens out each seam's sides.
pub fn smooth_pattern(pieces: &mut [Piece], seams: &[Seam], passes: usize) {
    if passes == 0 {
        return;
    }
    let originals: Vec<Vec<DVec2>> = pieces.iter().map(|p| p.stitch.clone()).collect();
    for piece in pieces.iter_mut() {
        for i in 0..piece.runs.len() {
            smooth_run(piece, i, passes);
        }
    }
    for seam in seams {
        even_out(pieces, &originals, seam);
    }
}

/// The stitch-line indices of run `index`, first to last.
fn run_ids(piece: &Piece, index: usize) -> Vec<usize> {
    let run = piece.runs[index];
    (run.from..=run.to)
        .map(|i| i % piece.stitch.len())
        .collect()
}

/// `passes` Laplacian passes over the inner points of run `index`.
fn smooth_run(piece: &mut Piece, index: usize, passes: usize) {
    let ids = run_ids(piece, index);
    let mut points: Vec<DVec2> = ids.iter().map(|&i| piece.stitch[i]).collect();
    smooth_points(&mut points, passes);
    for (&i, p) in ids.iter().zip(points) {
        piece.stitch[i] = p;
    }
}

/// `passes` Laplacian passes over the inner points of a polyline, its ends held: on the
/// pattern (2D) and, for the reference the printed pattern is checked against, on the cover
/// (3D).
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

/// Blends the side of `seam` that smoothing shortened more back toward its unsmoothed line
/// until both sides keep the same share of their length (bisection on the blend).
fn even_out(pieces: &mut [Piece], originals: &[Vec<DVec2>], seam: &Seam) {
    let kind = EdgeKind::Seam(seam.id);
    let mut sides = Vec::new();
    for (p, piece) in pieces.iter().enumerate() {
        for (r, run) in piece.runs.iter().enumerate() {
            if run.kind == kind {
                let before = run_length(&originals[p], run);
                let after = run_length(&piece.stitch, run);
                sides.push((p, r, after / before.max(f64::MIN_POSITIVE)));
            }
        }
    }
    // An opened seam has no sides; one split into several runs is left as it is.
    let [(pa, ra, kept_a), (pb, rb, kept_b)] = sides[..] else {
        return;
    };
    let (p, r, target) = if kept_a < kept_b {
        (pa, ra, kept_b)
    } else {
        (pb, rb, kept_a)
    };
    let ids = run_ids(&pieces[p], r);
    let smoothed: Vec<DVec2> = ids.iter().map(|&i| pieces[p].stitch[i]).collect();
    let original: Vec<DVec2> = ids.iter().map(|&i| originals[p][i]).collect();
    let run = pieces[p].runs[r];
    let full = run_length(&originals[p], &run);
    let blend = |piece: &mut Piece, t: f64| {
        for (k, &i) in ids.iter().enumerate() {
            piece.stitch[i] = smoothed[k] + t * (original[k] - smoothed[k]);
        }
        run_length(&piece.stitch, &run) / full
    };
    let (mut low, mut high) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (low + high);
        if blend(&mut pieces[p], mid) < target {
            low = mid;
        } else {
            high = mid;
        }
    }
    blend(&mut pieces[p], high);
}
