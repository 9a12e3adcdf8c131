//! Pulling by hand: a grabbed point of the cloth is drawn toward the pointer each tick, and
//! the cloth around it with it, fading with the distance through the cloth (so the other side
//! of a cut stays put). The move is capped per tick and stops while the cloth is stretched to
//! its limit, and the relaxation and the hull run after it, so they resist as they would a
//! hand: the cloth follows, gives no more than it may, and cannot pass through the object.

use super::Cloth;
use super::uncover::distance_through_cloth;
use glam::Vec3;

/// A point of the cloth held by the pointer.
#[derive(Clone, Debug, PartialEq)]
pub struct Grab {
    /// The cloth vertex held.
    pub vertex: u32,
    /// Where the pointer wants it (mm).
    pub target: Vec3,
    /// Per cloth vertex, how much of the held vertex's move it follows (1 at the vertex).
    weights: Vec<f32>,
    /// The most the held vertex moves in a tick (mm): half a mean edge, so the cloth never
    /// jumps through the object between two pushes out of it.
    max_step_mm: f32,
}

impl Grab {
    /// Holds `vertex` of `cloth`; the cloth within about `reach_mm` of it (through the cloth)
    /// follows its moves, by exp(-1) at that distance.
    pub fn new(cloth: &Cloth, vertex: u32, reach_mm: f32) -> Grab {
        let distance = distance_through_cloth(cloth, &[vertex]);
        let reach = reach_mm.max(f32::MIN_POSITIVE);
        Grab {
            max_step_mm: 0.5 * cloth.mean_rest_edge(),
            vertex,
            target: cloth.positions[vertex as usize],
            weights: distance
                .iter()
                .map(|d| (-(d / reach).powi(2)).exp())
                .collect(),
        }
    }

    /// One tick of pulling: the held vertex moves toward the target by at most half a mean
    /// edge, the cloth around it by its share of that move, unless some edge of the cloth is
    /// already stretched by `strain_limit` (0.1: 10%) or more: then the cloth holds the hand
    /// back. Does nothing to a cloth that is not the one grabbed (its vertex count changed, as
    /// when a test cuts it).
    pub fn pull(&self, cloth: &mut Cloth, strain_limit: f32) {
        if cloth.positions.len() != self.weights.len() || cloth.max_strain() >= strain_limit {
            return;
        }
        let to_target = self.target - cloth.positions[self.vertex as usize];
        let step = to_target.clamp_length_max(self.max_step_mm);
        for (p, w) in cloth.positions.iter_mut().zip(&self.weights) {
            *p += step * *w;
        }
    }
}
