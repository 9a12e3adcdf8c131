//! Pulling the object out of its cover by hand, as in real life: the cloth is held (like a
//! hand holds a bag) and the object (its hull G) is dragged; the cloth slides over it,
//! stretches, and either lets it out through the opening or holds it back.
//!
//! The cloth is simulated in G's frame, so G and its collider never move: a move of the
//! object by `d` is a move of everything else by `-d`. Each tick:
//! 1. the object steps toward where the hand wants it, by at most a fraction of an edge
//!    ([`PullParams::step`]), so the cloth can follow;
//! 2. every cloth vertex stays where it was in the world (it moves by `-d` in G's frame),
//!    the held ones exactly; a vertex the object's surface sweeps over is pushed out of it
//!    there and slides over it, off its rims ([`Contact::slide_off_edges`]), never through it
//!    to its far side;
//! 3. the cloth relaxes with the held vertices pinned ([`relax_held`]);
//! 4. if the cloth is now stretched past the fabric's limit (as the uncovering test judges it,
//!    [`UncoverParams::strain_limit`] on its [`UncoverParams::strain_quantile`]), or the object
//!    would push into the hand, the step is taken back: the object stops and resists, and the
//!    cloth only relaxes this tick;
//! 5. the object is out when no G vertex is covered any more ([`Coverage`], the test's own
//!    coverage) and some hole of the cut cloth, stretched by the fabric's limit, is at least
//!    as long as G's smallest girth (no shorter loop can pass a convex body, whatever the
//!    simulation shows).

use super::Cloth;
use super::opening::Opening;
use super::relax::{Contact, Hull, Pin, RelaxParams, relax_held};
use super::uncover::{
    Coverage, UncoverError, UncoverParams, cut_open, distance_through_cloth, finite, longest_hole,
    open_edges, vertices_of,
};
use crate::cover::girth::smallest_girth;
use crate::mesh::TriMesh;
use glam::Vec3;

/// How a pull by hand moves; read when it starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PullParams {
    /// The most the object moves in a tick, in mean edge lengths: a quarter, half the
    /// uncovering test's step, since here every vertex the object meets is swept along by it.
    pub step: f32,
    /// The radius of the disc of cloth a hold grips, in mean edge lengths through the cloth.
    pub hold_radius: f32,
    /// Ticks in a row the cloth may hold the object back before a straight pull
    /// ([`PullOut::run_straight`]) gives up: the uncovering test's patience with a cloth
    /// stretched too far.
    pub give_up_ticks: usize,
}

impl Default for PullParams {
    fn default() -> Self {
        PullParams {
            step: 0.25,
            hold_radius: 2.0,
            give_up_ticks: UncoverParams::STANDARD.settle_ticks,
        }
    }
}

/// Where the hand holds the cloth.
#[derive(Clone, Debug, PartialEq)]
pub enum Holds {
    /// A disc of cloth farthest from the opening (through the cloth), where a person holds a
    /// bag to pull its content out.
    Auto,
    /// Discs around these cover vertices.
    At(Vec<u32>),
}

/// Why a pull cannot start.
#[derive(Debug, thiserror::Error)]
pub enum PullError {
    /// The cloth, G or the simulation is broken.
    #[error(transparent)]
    Uncover(#[from] UncoverError),
    /// A hold names a vertex the cover does not have.
    #[error("no cover vertex {vertex} to hold: the cover has {count} (0 to {last})", last = count.saturating_sub(1))]
    NoSuchVertex {
        /// The vertex asked for.
        vertex: u32,
        /// How many the cover has.
        count: usize,
    },
    /// The holds grip no cloth (the cloth they were on fell away with a patch cut loose).
    #[error("the holds grip no cloth: every vertex asked for fell away with its patch")]
    NothingHeld,
    /// A step that is not a positive number, or a hold radius that is not a length.
    #[error("the pull's step ({}) must be a positive number of edges and its hold radius ({}) a length", .0.step, .0.hold_radius)]
    BadParams(PullParams),
}

/// A pull by hand under way: everything but the cloth it moves.
#[derive(Clone, Debug)]
pub struct PullOut {
    /// Per cloth vertex, the cover vertex it came from.
    pub origin: Vec<u32>,
    /// Per cloth face, the cover face it came from.
    pub face_origin: Vec<u32>,
    /// The held cloth vertices and where the hand holds each, in the world (which is G's
    /// frame before the object moved).
    pub held: Vec<Pin>,
    /// The cover vertices the holds are centred on (those on cloth the opening left).
    pub hold_centres: Vec<u32>,
    /// The opening's edges in the cut cloth (both sides).
    pub rim: Vec<[u32; 2]>,
    /// How far the object has moved from where it was (mm): its pose, a translation.
    pub offset: Vec3,
    /// The largest strain of any edge the cloth has been left at (taken-back steps aside).
    pub largest_strain: f32,
    /// The largest strain the pull has judged the cloth by (the uncovering test's quantile of
    /// its edges' strains), taken-back steps aside: never past the fabric's limit.
    pub judged_strain: f32,
    /// Whether the last step taken back was refused because the object would have pushed
    /// into the hand (else the cloth could not give).
    pub blocked_by_hand: bool,
    /// Ticks in a row the cloth has held the object back.
    pub resisting: usize,
    /// G vertices covered after the last tick.
    pub covered: usize,
    /// How far the object had moved (mm, straight from where it was) when it came out.
    pub out_at_mm: Option<f32>,
    /// Ticks run.
    pub ticks: usize,
    /// The rest length of the longest hole of the cut cloth (mm): with the fabric's stretch, it
    /// must reach G's smallest girth for the object to pass.
    pub hole_mm: f32,
    /// G's smallest girth (mm).
    pub girth_mm: f32,
    coverage: Coverage,
    step_mm: f32,
}

impl PullOut {
    /// Cuts `cloth` (the sewn cover, relaxed) open along `opening` in place and gets ready to
    /// pull the object (G, `guide`) out of it, held at `holds`; `contact` (the hull's memory
    /// of the cloth) follows the cut and from now on lets the cloth slide off G's rims. On an
    /// error both are left as they were.
    pub fn new(
        cloth: &mut Cloth,
        contact: &mut Contact,
        opening: &Opening,
        guide: &TriMesh,
        holds: &Holds,
        params: &PullParams,
    ) -> Result<PullOut, PullError> {
        let cover_vertices = cloth.positions.len();
        if let Holds::At(vertices) = holds
            && let Some(&vertex) = vertices.iter().find(|&&v| v as usize >= cover_vertices)
        {
            return Err(PullError::NoSuchVertex {
                vertex,
                count: cover_vertices,
            });
        }
        let sane = |x: f32, least: f32| x.is_finite() && x >= least;
        if !sane(params.step, f32::MIN_POSITIVE) || !sane(params.hold_radius, 0.0) {
            return Err(PullError::BadParams(*params));
        }
        let (mut cut, mut memory) = (cloth.clone(), contact.clone());
        let pull = PullOut::cut_and_hold(&mut cut, &mut memory, opening, guide, holds, params)?;
        (*cloth, *contact) = (cut, memory);
        Ok(pull)
    }

    /// [`PullOut::new`]'s work, on the cloth and contact it may then keep.
    fn cut_and_hold(
        cloth: &mut Cloth,
        contact: &mut Contact,
        opening: &Opening,
        guide: &TriMesh,
        holds: &Holds,
        params: &PullParams,
    ) -> Result<PullOut, PullError> {
        let (origin, face_origin) = cut_open(cloth, opening);
        contact.follow_cut(&origin);
        contact.slide_off_edges();
        let mean_edge = cloth.mean_rest_edge();
        let in_use = cloth.vertices_in_use();
        let open = open_edges(cloth, &origin, opening);
        let centres: Vec<u32> = match holds {
            Holds::Auto => {
                let distance = distance_through_cloth(cloth, &vertices_of(&open));
                // Farthest from the opening; with no opening, the top of the cover.
                let far = (0..cloth.positions.len() as u32)
                    .filter(|&v| in_use[v as usize])
                    .max_by(|&a, &b| {
                        let key = |v: u32| {
                            let d = distance[v as usize];
                            if d.is_finite() {
                                d
                            } else {
                                cloth.positions[v as usize].y
                            }
                        };
                        key(a).total_cmp(&key(b)).then(b.cmp(&a))
                    });
                far.into_iter().collect()
            }
            // (a hold on cloth the opening cut loose holds nothing)
            Holds::At(vertices) => (0..cloth.positions.len() as u32)
                .filter(|&v| in_use[v as usize] && vertices.contains(&origin[v as usize]))
                .collect(),
        };
        let mut gripped = vec![false; cloth.positions.len()];
        for &centre in &centres {
            let distance = distance_through_cloth(cloth, &[centre]);
            for (g, d) in gripped.iter_mut().zip(&distance) {
                *g |= *d <= params.hold_radius * mean_edge;
            }
        }
        let held: Vec<Pin> = (0..cloth.positions.len() as u32)
            .filter(|&v| gripped[v as usize] && in_use[v as usize])
            .map(|v| (v, cloth.positions[v as usize]))
            .collect();
        if held.is_empty() {
            return Err(PullError::NothingHeld);
        }
        let mut hold_centres: Vec<u32> = centres.iter().map(|&v| origin[v as usize]).collect();
        hold_centres.sort_unstable();
        hold_centres.dedup();
        let mut pull = PullOut {
            hole_mm: longest_hole(cloth),
            girth_mm: smallest_girth(&guide.positions).map_or(0.0, |g| g.perimeter_mm),
            coverage: Coverage::new(guide, mean_edge).map_err(UncoverError::from)?,
            origin,
            face_origin,
            held,
            hold_centres,
            rim: open.iter().map(|&[a, b, _]| [a, b]).collect(),
            offset: Vec3::ZERO,
            largest_strain: finite(cloth, cloth.max_strain(), 0)?,
            judged_strain: 0.0,
            blocked_by_hand: false,
            resisting: 0,
            covered: 0,
            out_at_mm: None,
            ticks: 0,
            step_mm: params.step * mean_edge,
        };
        pull.covered = pull
            .coverage
            .covered(cloth)
            .map_err(UncoverError::from)?
            .len();
        Ok(pull)
    }

    /// The held vertices and where they are held now, in G's frame.
    pub fn pins(&self) -> Vec<Pin> {
        self.pins_at(self.offset)
    }

    fn pins_at(&self, offset: Vec3) -> Vec<Pin> {
        self.held.iter().map(|&(v, at)| (v, at - offset)).collect()
    }

    /// How many G vertices the coverage looks at (all of them).
    pub fn ray_count(&self) -> usize {
        self.coverage.ray_count()
    }

    /// Whether the object is out.
    pub fn is_out(&self) -> bool {
        self.out_at_mm.is_some()
    }

    /// One tick of pulling the object toward `target` (where the hand wants its offset, mm),
    /// `cloth` being the cut cloth in G's frame and `contact` the hull's memory of it. The
    /// fabric's limit is the test's, read every tick.
    pub fn tick(
        &mut self,
        cloth: &mut Cloth,
        hull: &Hull,
        contact: &mut Contact,
        target: Vec3,
        test: &UncoverParams,
        relaxation: &RelaxParams,
    ) -> Result<(), UncoverError> {
        self.ticks += 1;
        // The last step lands on the target exactly.
        let to = if self.offset.distance(target) <= self.step_mm {
            target
        } else {
            self.offset + (target - self.offset).normalize() * self.step_mm
        };
        let still = to == self.offset;
        let moved = !still && self.try_step(cloth, hull, contact, to, test, relaxation)?;
        if !moved {
            relax_held(cloth, relaxation, hull, contact, &self.pins());
        }
        self.resisting = if moved || still {
            0
        } else {
            self.resisting + 1
        };
        let largest = finite(cloth, cloth.max_strain(), self.ticks)?;
        self.largest_strain = self.largest_strain.max(largest);
        self.covered = self.coverage.covered(cloth)?.len();
        let passes = self.hole_mm * (1.0 + relaxation.max_stretch) >= self.girth_mm;
        if self.out_at_mm.is_none() && self.covered == 0 && passes {
            self.out_at_mm = Some(self.offset.length());
        }
        Ok(())
    }

    /// Moves the object to `offset` if the cloth can give that much; else leaves everything
    /// as it was and returns false.
    fn try_step(
        &mut self,
        cloth: &mut Cloth,
        hull: &Hull,
        contact: &mut Contact,
        offset: Vec3,
        test: &UncoverParams,
        relaxation: &RelaxParams,
    ) -> Result<bool, UncoverError> {
        let step = offset - self.offset;
        let pins = self.pins_at(offset);
        self.blocked_by_hand = pins.iter().any(|&(_, at)| hull.nearest(at).2);
        if self.blocked_by_hand {
            return Ok(false);
        }
        let (positions, memory) = (cloth.positions.clone(), contact.clone());
        cloth.positions.iter_mut().for_each(|p| *p -= step);
        relax_held(cloth, relaxation, hull, contact, &pins);
        let strain = finite(
            cloth,
            cloth.strain_quantile(test.strain_quantile),
            self.ticks,
        )?;
        if strain > test.strain_limit(relaxation) {
            cloth.positions = positions;
            *contact = memory;
            return Ok(false);
        }
        self.offset = offset;
        self.judged_strain = self.judged_strain.max(strain);
        Ok(true)
    }

    /// Pulls the object straight to `target` (its offset, mm): tick by tick until it is out,
    /// the cloth has held it back for
    /// `params.give_up_ticks` ticks in a row, or it has reached the target. Calls `each`
    /// after every tick.
    #[allow(clippy::too_many_arguments)]
    pub fn run_straight(
        &mut self,
        cloth: &mut Cloth,
        hull: &Hull,
        contact: &mut Contact,
        target: Vec3,
        params: &PullParams,
        test: &UncoverParams,
        relaxation: &RelaxParams,
        mut each: impl FnMut(&PullOut, &Cloth),
    ) -> Result<(), UncoverError> {
        while !self.finished(target, params) {
            self.tick(cloth, hull, contact, target, test, relaxation)?;
            each(self, cloth);
        }
        Ok(())
    }

    /// Whether a straight pull to `target` is over: out, held back for good, or there.
    pub fn finished(&self, target: Vec3, params: &PullParams) -> bool {
        self.is_out() || self.resisting > params.give_up_ticks || self.offset == target
    }
}
