//! The paper's shrink-free flattening (section 4.1), and how we go past its floor.
//!
//! 1. A free-scale start: the conformal map with the patch's centre edge pinned at its 3D length.
//! 2. ARAP iterations with every edge weight 1, until the energy settles.
//! 3. Refinement: each iteration weighs every edge by its 2D/3D length ratio ([`edge_weight`]:
//!    1 when elongated, [`FULL_WEIGHT`] when shortened past [`FULL_WEIGHT_BELOW`], smooth in
//!    between; a weight never drops), refits the rotations and solves again. It stops when every
//!    edge is at least `min_ratio` x its 3D length.
//!
//! The paper also stops when every problem edge already has the full weight; least squares then
//! leaves them a little short of their 3D length. To reach floors up to 1.0 we instead lengthen
//! such an edge's target by the ratio it misses (capped at [`MAX_TARGET`]), so its neighbours
//! make room for it. Once the shortest edge is within [`FINISH_SLACK`] of the floor (or at the
//! iteration cap), the pattern is scaled up uniformly just enough to meet the floor, so the
//! floor holds on every patch.

use super::arap::Arap;
use super::{Disk, FlattenError, FlattenOptions, centre_edge, place_at_origin};
use glam::DVec2;

/// The weight of a badly shortened edge (paper: 1000).
pub const FULL_WEIGHT: f64 = 1000.0;
/// Edges shorter than this ratio of their 3D length get the full weight.
pub const FULL_WEIGHT_BELOW: f64 = 0.97;
/// ARAP iterations before the refinement, at most.
const ARAP_ITERATIONS: usize = 20;
/// ARAP stops early when an iteration lowers the energy by less than this fraction.
const ARAP_TOLERANCE: f64 = 1e-4;
/// The refinement stops once the shortest edge is within this fraction of the floor; the final
/// uniform scale (at most 1 / (1 - this)) closes the gap. The last few edges otherwise take
/// dozens of solves to creep up, and their lengthened targets stretch the patch around them.
const FINISH_SLACK: f64 = 0.002;
/// A lengthened target is at most this multiple of the 3D length.
const MAX_TARGET: f64 = 1.1;
/// Lengthened targets aim this much past the floor, so one solve usually clears it.
const TARGET_MARGIN: f64 = 0.002;

/// A shrink-free pattern and its history.
pub struct ShrinkFree {
    /// 2D coordinates per vertex.
    pub uv: Vec<DVec2>,
    /// Edges shorter than the floor after the ARAP start and after each refinement iteration
    /// (paper Figure 11).
    pub history: Vec<usize>,
    /// The uniform scale applied at the end to meet the floor (1 when the refinement met it).
    pub final_scale: f64,
}

/// The weight of an edge with 2D/3D length ratio `ratio` (paper Figure 9): 1 at or above 1,
/// [`FULL_WEIGHT`] at or below [`FULL_WEIGHT_BELOW`], and in between a smoothstep in log scale.
pub fn edge_weight(ratio: f64) -> f64 {
    let t = ((1.0 - ratio) / (1.0 - FULL_WEIGHT_BELOW)).clamp(0.0, 1.0);
    FULL_WEIGHT.powf(t * t * (3.0 - 2.0 * t))
}

/// Flattens `disk` shrink-free to `options.min_ratio`.
pub fn flatten(disk: &Disk, options: &FlattenOptions) -> Result<ShrinkFree, FlattenError> {
    let pins = centre_edge(disk);
    let pin_length = disk.positions[pins[0] as usize].distance(disk.positions[pins[1] as usize]);
    let mut uv = super::lscm::solve(disk, pins, [DVec2::ZERO, DVec2::new(pin_length, 0.0)])?;
    let arap = Arap::new(disk, pins)?;
    let mut weights = vec![1.0; disk.edges.len()];
    let mut targets = vec![1.0; disk.edges.len()];

    let mut factor = arap.factor(&weights)?;
    let mut energy = arap.energy(&uv, &weights, &targets);
    for _ in 0..ARAP_ITERATIONS {
        uv = arap.step(&factor, &uv, &weights, &targets)?;
        let next = arap.energy(&uv, &weights, &targets);
        let settled = energy - next <= ARAP_TOLERANCE * energy;
        energy = next;
        if settled {
            break;
        }
    }

    let floor = options.min_ratio;
    let mut history = Vec::new();
    for iteration in 0..=options.max_iterations {
        let ratios = edge_ratios(disk, &uv);
        let shortened = ratios.iter().filter(|&&r| r < floor).count();
        history.push(shortened);
        // Also true when nothing is shortened.
        let worst = ratios.iter().copied().fold(f64::INFINITY, f64::min);
        let close_enough = worst >= floor * (1.0 - FINISH_SLACK);
        if close_enough || iteration == options.max_iterations {
            break;
        }
        let mut reweighted = false;
        for (e, &r) in ratios.iter().enumerate() {
            if r < floor {
                targets[e] = (targets[e] * (floor + TARGET_MARGIN) / r).min(MAX_TARGET);
            }
            let weight = edge_weight(r);
            if weight > weights[e] {
                weights[e] = weight;
                reweighted = true;
            }
        }
        if reweighted {
            factor = arap.factor(&weights)?;
        }
        uv = arap.step(&factor, &uv, &weights, &targets)?;
    }

    place_at_origin(disk, &mut uv);
    let worst = edge_ratios(disk, &uv)
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    // The tiny excess keeps rounding from leaving the worst edge a hair under the floor.
    let final_scale = if worst < floor {
        floor / worst * (1.0 + 1e-9)
    } else {
        1.0
    };
    uv.iter_mut().for_each(|p| *p *= final_scale);
    Ok(ShrinkFree {
        uv,
        history,
        final_scale,
    })
}

/// 2D length / 3D length per edge.
pub fn edge_ratios(disk: &Disk, uv: &[DVec2]) -> Vec<f64> {
    disk.edges
        .iter()
        .zip(&disk.lengths)
        .map(|(&[a, b], &l)| uv[a as usize].distance(uv[b as usize]) / l)
        .collect()
}
