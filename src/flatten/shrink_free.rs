//! The paper's shrink-free flattening (section 4.1), and how we go past its floor.
//!
//! 1. A start with the patch's centre edge pinned at its 3D length: the patch projected onto its
//!    mean plane where every triangle faces that plane (hull patches, cut by planar proxies,
//!    nearly always do), else the free-scale conformal map. ARAP converges to the same pattern
//!    from either, and the projection costs no solve (the conformal map's system is twice the
//!    size of ARAP's: it was half the time of a whole flattening).
//! 2. ARAP iterations with every edge weight 1, until the energy settles, sped up by Anderson
//!    mixing ([`super::anderson`]: half the iterations on large patches).
//! 3. Refinement: each iteration weighs every edge by its 2D/3D length ratio ([`edge_weight`]:
//!    1 when elongated, [`FULL_WEIGHT`] when shortened past [`FULL_WEIGHT_BELOW`], smooth in
//!    between; a weight never drops), refits the rotations and solves again. It stops when every
//!    edge is at least `min_ratio` x its 3D length, unless the most stretched edge is still over
//!    [`STRETCH_WEIGHT_ABOVE`] and coming down: then it goes on (at most [`RELAX_ITERATIONS`])
//!    and keeps the least stretched unfolded pattern that met the floor. The matrix is
//!    refactored with the new weights only once enough of them have grown, or when the
//!    shortest edge stalls.
//!
//! The paper also stops when every problem edge already has the full weight; least squares then
//! leaves them a little short of their 3D length. To reach floors up to 1.0 we instead lengthen
//! such an edge's target by the ratio it misses (capped at [`MAX_TARGET`]), so its neighbours
//! make room for it. Once the shortest edge is within [`FINISH_SLACK`] of the floor (or at the
//! iteration cap), the pattern is scaled up uniformly just enough to meet the floor, so the
//! floor holds on every patch.
//!
//! Two more rules keep the cloth the floor costs small. A lengthened target comes back down
//! (never under 1) once its edge is clearly past the floor: an edge held long by a target it
//! no longer needs stretches its neighbours, and on hull patches at a floor of 1.0 this alone
//! takes the mean pattern area from 2.3% over the surface to 1.5%. And an edge stretched past
//! [`STRETCH_WEIGHT_ABOVE`] is weighted up too ([`stretch_weight`]), so the stretch the floor
//! forces spreads over more edges instead of piling onto the few left at weight 1 (the most
//! stretched edge of those patches goes from 1.27 to 1.22 x its 3D length).

use super::anderson::Anderson;
use super::arap::Arap;
use super::lscm::signed_area;
use super::sparse::Factor;
use super::{Disk, FlattenError, FlattenOptions, centre_edge, place_at_origin};
use glam::DVec2;

/// The weight of a badly shortened edge (paper: 1000).
pub const FULL_WEIGHT: f64 = 1000.0;
/// Edges shorter than this ratio of their 3D length get the full weight.
pub const FULL_WEIGHT_BELOW: f64 = 0.97;
/// ARAP iterations before the refinement, at most.
const ARAP_ITERATIONS: usize = 20;
/// ARAP stops early when an iteration lowers the energy by less than this fraction. With the
/// Anderson mixing, 1e-3 stops in 8 iterations on a 4844-vertex patch at a lower energy than
/// plain iterations reach in 17.
const ARAP_TOLERANCE: f64 = 1e-3;
/// The refinement stops once the shortest edge is within this fraction of the floor; the final
/// uniform scale (at most 1 / (1 - this)) closes the gap. The last few edges otherwise take
/// dozens of solves to creep up, and their lengthened targets stretch the patch around them.
const FINISH_SLACK: f64 = 0.002;
/// A lengthened target is at most this multiple of the 3D length.
const MAX_TARGET: f64 = 1.1;
/// Lengthened targets aim this much past the floor, so one solve usually clears it.
const TARGET_MARGIN: f64 = 0.002;
/// The refinement gives up (and leaves the rest to the uniform scale) when the shortest edge
/// has not grown by [`STALL_GAIN`] in this many iterations: its edges are held short by the
/// patch's shape (a patch too curved to flatten well), and more solves only cost time.
const STALL_ITERATIONS: usize = 20;
/// See [`STALL_ITERATIONS`].
const STALL_GAIN: f64 = 1e-4;
/// Iterations the refinement may go on for, once the floor is met, to bring the most
/// stretched edge down.
const RELAX_ITERATIONS: usize = 10;
/// A lengthened target comes back down once its edge is this much past the floor (twice the
/// margin, so an edge that just cleared the floor keeps the target that made it).
const RELEASE_ABOVE: f64 = 2.0 * TARGET_MARGIN;
/// An edge's wanted weight counts as grown once it is this many times the weight factored.
const REFACTOR_GROWTH: f64 = 1.5;
/// The refinement refactors the matrix with the wanted weights only once at least this share
/// of the edges have grown (or some have and the shortest edge stalls): after the first
/// reweighting the targets do most of the work, and on a 5000-vertex patch a factorisation
/// costs as much as five iterations.
const REFACTOR_SHARE: f64 = 0.002;
/// Edges stretched past this ratio are weighted up by [`stretch_weight`].
pub const STRETCH_WEIGHT_ABOVE: f64 = 1.2;
/// How fast [`stretch_weight`] grows past [`STRETCH_WEIGHT_ABOVE`], per unit of ratio.
const STRETCH_WEIGHT_SLOPE: f64 = 1000.0;

/// A shrink-free pattern and its history.
pub struct ShrinkFree {
    /// 2D coordinates per vertex.
    pub uv: Vec<DVec2>,
    /// Edges shorter than the floor after the ARAP start and after each refinement iteration
    /// up to the pattern kept (paper Figure 11).
    pub history: Vec<usize>,
    /// The uniform scale applied at the end to meet the floor (1 when the refinement met it).
    pub final_scale: f64,
    /// ARAP iterations run before the refinement.
    pub arap_iterations: usize,
    /// Factorisations of the matrix: the first, and one per refactoring with new weights.
    pub factorisations: usize,
}

/// The weight of an edge with 2D/3D length ratio `ratio` (paper Figure 9): 1 at or above 1,
/// [`FULL_WEIGHT`] at or below [`FULL_WEIGHT_BELOW`], and in between a smoothstep in log scale.
pub fn edge_weight(ratio: f64) -> f64 {
    if ratio >= 1.0 {
        return 1.0;
    }
    let t = ((1.0 - ratio) / (1.0 - FULL_WEIGHT_BELOW)).clamp(0.0, 1.0);
    FULL_WEIGHT.powf(t * t * (3.0 - 2.0 * t))
}

/// The weight of an edge stretched to `ratio`: 1 up to [`STRETCH_WEIGHT_ABOVE`], then growing
/// linearly, so the most stretched edges resist and pass the stretch on to their neighbours.
pub fn stretch_weight(ratio: f64) -> f64 {
    1.0 + STRETCH_WEIGHT_SLOPE * (ratio - STRETCH_WEIGHT_ABOVE).max(0.0)
}

/// Flattens `disk` shrink-free to `options.min_ratio`.
pub fn flatten(disk: &Disk, options: &FlattenOptions) -> Result<ShrinkFree, FlattenError> {
    let (arap, mut factor, settled) = arap_stage(disk, true)?;
    let mut factorisations = 1;
    let mut uv = settled.uv;
    let mut weights = vec![1.0f64; disk.edges.len()];
    let mut targets = vec![1.0f64; disk.edges.len()];
    // The weights the refinement asks for; `weights` (those factored) catch up in bulk.
    let mut wanted = weights.clone();

    let floor = options.min_ratio;
    let mut history = Vec::new();
    let mut best = f64::NEG_INFINITY;
    let mut stalled = 0;
    let mut least_stretch = f64::INFINITY;
    let (mut relaxed, mut kept) = (0, None::<Kept>);
    for iteration in 0..=options.max_iterations {
        let ratios = edge_ratios(disk, &uv);
        let shortened = ratios.iter().filter(|&&r| r < floor).count();
        history.push(shortened);
        // Also true when nothing is shortened.
        let worst = ratios.iter().copied().fold(f64::INFINITY, f64::min);
        let close_enough = worst >= floor * (1.0 - FINISH_SLACK);
        // Past the floor, more iterations are worth it (at most RELAX_ITERATIONS) while the
        // most stretched edge is over the stretch weights' threshold and coming down; the
        // least stretched unfolded pattern that reached the floor is the one kept.
        let most = ratios.iter().copied().fold(0.0, f64::max);
        let relaxing = most > STRETCH_WEIGHT_ABOVE
            && most < least_stretch - STALL_GAIN
            && relaxed < RELAX_ITERATIONS;
        if most > STRETCH_WEIGHT_ABOVE {
            least_stretch = least_stretch.min(most);
        }
        if close_enough {
            relaxed += 1;
            if kept.as_ref().is_none_or(|k| most < k.most) && !folds(disk, &uv) {
                kept = Some(Kept {
                    most,
                    uv: uv.clone(),
                    history: history.len(),
                });
            }
        }
        if worst > best + STALL_GAIN {
            (best, stalled) = (worst, 0);
        } else {
            stalled += 1;
        }
        if (close_enough && !relaxing)
            || stalled >= STALL_ITERATIONS
            || iteration == options.max_iterations
        {
            if let Some(kept) = kept {
                uv = kept.uv;
                history.truncate(kept.history);
            }
            break;
        }
        let mut grown = 0;
        for (e, &r) in ratios.iter().enumerate() {
            let aimed = targets[e] * (floor + TARGET_MARGIN) / r;
            if r < floor {
                targets[e] = aimed.min(MAX_TARGET);
            } else if r > floor + RELEASE_ABOVE {
                targets[e] = aimed.clamp(1.0, targets[e]);
            }
            wanted[e] = wanted[e].max(edge_weight(r).max(stretch_weight(r)));
            if wanted[e] > REFACTOR_GROWTH * weights[e] {
                grown += 1;
            }
        }
        // Refactor once enough weights have grown 1.5-fold, or, once any has, as soon as the
        // shortest edge stops growing: the few edges holding it back need their weights now.
        if grown > 0 && (stalled > 0 || grown as f64 >= REFACTOR_SHARE * ratios.len() as f64) {
            weights.copy_from_slice(&wanted);
            factor = arap.factor(&weights)?;
            factorisations += 1;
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
        arap_iterations: settled.iterations,
        factorisations,
    })
}

/// The least stretched pattern the refinement has found that meets the floor.
struct Kept {
    /// Its most stretched edge (2D / 3D length).
    most: f64,
    uv: Vec<DVec2>,
    /// The length of the history up to it.
    history: usize,
}

/// Whether some triangle of `uv` is flipped or degenerate.
fn folds(disk: &Disk, uv: &[DVec2]) -> bool {
    disk.faces
        .iter()
        .any(|f| signed_area(f.map(|v| uv[v as usize])) <= 0.0)
}

/// Where the ARAP iterations settled.
pub struct Settled {
    /// 2D coordinates per vertex.
    pub uv: Vec<DVec2>,
    /// The ARAP energy there.
    pub energy: f64,
    /// Iterations run.
    pub iterations: usize,
}

/// The ARAP stage of [`flatten`] alone (every edge weight 1, no floor), with or without the
/// Anderson mixing: what the mixing buys, measured on the same start.
pub fn arap_only(disk: &Disk, mixing: bool) -> Result<Settled, FlattenError> {
    Ok(arap_stage(disk, mixing)?.2)
}

/// The ARAP stage from the start, every edge weight 1: the problem, its matrix factored for
/// those weights, and where the iterations settled.
fn arap_stage(disk: &Disk, mixing: bool) -> Result<(Arap<'_>, Factor, Settled), FlattenError> {
    let pins = centre_edge(disk);
    let arap = Arap::new(disk, pins)?;
    let ones = vec![1.0; disk.edges.len()];
    let factor = arap.factor(&ones)?;
    let settled = settle(&arap, &factor, start(disk, pins)?, &ones, &ones, mixing)?;
    Ok((arap, factor, settled))
}

/// The start: `pins` at their 3D distance apart on the x axis, the patch projected onto its
/// mean plane when that is safe, else its free-scale conformal map.
fn start(disk: &Disk, pins: [u32; 2]) -> Result<Vec<DVec2>, FlattenError> {
    let pin_length = disk.positions[pins[0] as usize].distance(disk.positions[pins[1] as usize]);
    let at = [DVec2::ZERO, DVec2::new(pin_length, 0.0)];
    match projected_start(disk, pins, at) {
        Some(uv) => Ok(uv),
        None => super::lscm::solve(disk, pins, at),
    }
}

/// ARAP iterations from `uv` with the edge `weights` factored in `factor` and `targets`, until
/// an iteration lowers the energy by less than [`ARAP_TOLERANCE`] of it or [`ARAP_ITERATIONS`]
/// have run. With `mixing`, each iteration takes the Anderson mix of the last iterates instead
/// of the plain one whenever its energy is lower.
fn settle(
    arap: &Arap,
    factor: &Factor,
    mut uv: Vec<DVec2>,
    weights: &[f64],
    targets: &[f64],
    mixing: bool,
) -> Result<Settled, FlattenError> {
    // Each iteration's best rotations give both the energy and the next global step.
    let (mut rotations, mut energy) = arap.fit(&uv, weights, targets);
    let mut anderson = Anderson::default();
    let mut iterations = 0;
    loop {
        iterations += 1;
        let plain = arap.solve(factor, &uv, &rotations, weights, targets)?;
        let mix = if mixing {
            anderson.next(&as_floats(&uv), &as_floats(&plain))
        } else {
            None
        };
        let mixed = mix.and_then(|mixed| {
            let mixed = from_floats(&mixed);
            let (rotations, mixed_energy) = arap.fit(&mixed, weights, targets);
            if mixed_energy < energy {
                Some((mixed, rotations, mixed_energy))
            } else {
                anderson.reset();
                None
            }
        });
        let next;
        (uv, rotations, next) = mixed.unwrap_or_else(|| {
            let (rotations, energy) = arap.fit(&plain, weights, targets);
            (plain, rotations, energy)
        });
        let settled = energy - next <= ARAP_TOLERANCE * energy;
        energy = next;
        if settled || iterations == ARAP_ITERATIONS {
            return Ok(Settled {
                uv,
                energy,
                iterations,
            });
        }
    }
}

/// The patch projected onto its mean plane, moved, turned and scaled so that the pins lie at
/// `at`; `None` when some triangle is seen too edge-on from that plane (the patch bends round).
fn projected_start(disk: &Disk, pins: [u32; 2], at: [DVec2; 2]) -> Option<Vec<DVec2>> {
    let normals: Vec<glam::DVec3> = disk
        .faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| disk.positions[v as usize]);
            (b - a).cross(c - a)
        })
        .collect();
    let n = normals
        .iter()
        .copied()
        .sum::<glam::DVec3>()
        .try_normalize()?;
    if normals.iter().any(|m| m.dot(n) <= MIN_FACING * m.length()) {
        return None;
    }
    let x = n.any_orthonormal_vector();
    let y = n.cross(x);
    let flat: Vec<DVec2> = disk
        .positions
        .iter()
        .map(|p| DVec2::new(p.dot(x), p.dot(y)))
        .collect();
    let (p0, p1) = (flat[pins[0] as usize], flat[pins[1] as usize]);
    // The similarity taking p0 -> at[0], p1 -> at[1], as complex numbers: z -> s (z - p0) + at0.
    let from = p1 - p0;
    let to = at[1] - at[0];
    let s = DVec2::new(to.dot(from), from.perp_dot(to)) / from.length_squared();
    Some(flat.iter().map(|&p| at[0] + s.rotate(p - p0)).collect())
}

/// Triangles facing the mean plane less than this (cosine of the angle between normals) make
/// the projected start unsafe.
const MIN_FACING: f64 = 0.3;

/// 2D length / 3D length per edge.
pub fn edge_ratios(disk: &Disk, uv: &[DVec2]) -> Vec<f64> {
    disk.edges
        .iter()
        .zip(&disk.lengths)
        .map(|(&[a, b], &l)| uv[a as usize].distance(uv[b as usize]) / l)
        .collect()
}

/// The coordinates of `uv` as one slice, x and y interleaved.
fn as_floats(uv: &[DVec2]) -> Vec<f64> {
    uv.iter().flat_map(|p| [p.x, p.y]).collect()
}

/// The inverse of [`as_floats`].
fn from_floats(v: &[f64]) -> Vec<DVec2> {
    v.chunks_exact(2).map(|c| DVec2::new(c[0], c[1])).collect()
}
