//! The uncovering test (paper 5.1): virtually pull the object (its hull G) out of the cover
//! through the opening and say whether it comes out or gets stuck.
//!
//! Each iteration:
//! 1. [`Uncover::advance_opening`]: every vertex on the opening moves along G, perpendicular
//!    to the opening and away from it (the opening widens);
//! 2. [`Uncover::drag`]: every other cover vertex moves with the opening, an unconstrained
//!    3D vector as the paper chose, but fading with the distance and smooth across the cloth
//!    (the field of [`super::drag`], over the cut cloth, so each side follows its own edge of
//!    the opening; the paper's full-strength drag tears the cloth where neighbours follow
//!    different opening vertices);
//! 3. the cloth relaxes ([`relax_outside`]), pushed out of G after every pass;
//! 4. [`Uncover::detect`] counts the G vertices still covered: a ray from each along its
//!    normal that hits the cloth within a few edge lengths.
//!
//! Success: every covered vertex's normal within 90 degrees of one direction (their mean, as
//! the paper checks, or one found from it: see [`one_side`]), so the cloth lies on one side of
//! G, or none covered, and some hole of the cut cloth, stretched by the fabric's limit, at
//! least as long as G's smallest girth (else no loop could pass it). Stuck: the covered
//! count has not dropped for
//! `stuck_window` iterations, or the iteration cap is reached, or the cloth stays stretched
//! past the fabric's limit (and the test's tolerance; judged on all but the last percent of
//! its edges, see [`UncoverParams::strain_quantile`]): when an iteration leaves it so, the
//! opening waits
//! (up to `settle_ticks` ticks of relaxation alone, as a person pulls slowly where the cloth is
//! tight) and, if the cloth still cannot give, a real cloth would not either: the verdict errs
//! on the safe side. A patch whose seams are all open falls away before the test.
//!
//! The steps are separate so that the ECS ([`crate::sim::uncover`]) can run each in its own
//! system set; [`Uncover::step`] runs one whole tick for plain callers.

use super::Cloth;
use super::drag::DragField;
use super::opening::{Opening, cut};
use super::relax::{Contact, Hull, RelaxParams, relax_outside};
use crate::cover::girth::smallest_girth;
use crate::mesh::parry_bridge::{Surface, SurfaceError};
use crate::mesh::union_find::UnionFind;
use crate::mesh::{TriMesh, sorted_edge};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BinaryHeap;
use std::sync::Arc;

/// The test's parameters; read every tick, so they can change while it runs. The relaxation's
/// own parameters ([`RelaxParams`]) are separate: the preview and the test share them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct UncoverParams {
    /// How far the opening advances per iteration, as a fraction of the mean edge length.
    pub step: f32,
    /// Stuck when the covered count has not dropped for this many iterations (paper: 10).
    pub stuck_window: usize,
    /// Give up after this many iterations.
    pub max_iterations: usize,
    /// How far past the fabric's maximum stretch the cloth may be found and still count as
    /// plausible, as a share of that stretch (0.2: a woven cotton's 5% may read 6%, a
    /// canvas's 1% 1.2%): the relaxation holds the stretch limit against G only so closely.
    pub stretch_tolerance: f32,
    /// Which quantile of the edge strains judges plausibility (1: the largest). The test
    /// itself moves the opening's rim along G by a set step, and the relaxation takes back
    /// the stretch that puts into the rim and the ends of the cut only over several ticks: a
    /// few edges there (the last percent, at the default 0.99) stay past the limit while the
    /// cloth as a whole is not; judged by the one largest, 7 of the calibration's 25 plainly
    /// large zippers were called stuck. [`Uncover::largest_history`] keeps the largest too.
    /// (The cloth just cut is judged by its largest strain: see [`Uncover::new`].)
    pub strain_quantile: f32,
    /// Ticks of relaxation alone the opening waits for a cloth stretched too far to give,
    /// before the test calls it stuck.
    pub settle_ticks: usize,
    /// Covered normals may be this much (in cosine) past 90 degrees from their mean and still
    /// count as one side: a box's side faces are exactly at 90 degrees from its bottom, and
    /// the vertex normals along a sphere's equator scatter by a few degrees (0.09: 5 degrees).
    pub side_tolerance: f32,
    /// How far the drag reaches into the cloth, as a fraction of the cover's size: a vertex
    /// this far from a straight opening moves with it by about exp(-1) ([`super::drag`]).
    pub drag_radius: f32,
}

impl UncoverParams {
    /// The default: the paper's step (half an edge) and stuck window (10 iterations); the rest
    /// chosen on generated shapes and the demo (`examples/uncover_calibration --set`, the
    /// README's "How the defaults were chosen"), never on the shared meshes, which test them.
    pub const STANDARD: UncoverParams = UncoverParams {
        step: 0.5,
        stuck_window: 10,
        max_iterations: 600,
        stretch_tolerance: 0.2,
        strain_quantile: 0.99,
        settle_ticks: 30,
        side_tolerance: 0.09,
        drag_radius: 0.4,
    };
    /// Larger steps and less waiting: a verdict sooner, for trying openings out.
    pub const QUICK: UncoverParams = UncoverParams {
        step: 1.0,
        stuck_window: 6,
        settle_ticks: 10,
        ..UncoverParams::STANDARD
    };
    /// Smaller steps and more patience: for an opening close to the limit.
    pub const THOROUGH: UncoverParams = UncoverParams {
        step: 0.25,
        stuck_window: 20,
        max_iterations: 2000,
        settle_ticks: 60,
        ..UncoverParams::STANDARD
    };

    /// The largest strain the test accepts in a fabric of `relaxation`: its maximum stretch
    /// and the tolerance's share of it.
    pub fn strain_limit(&self, relaxation: &RelaxParams) -> f32 {
        relaxation.max_stretch * (1.0 + self.stretch_tolerance)
    }
}

/// The test's presets the designer offers, from quickest to most patient.
pub const TEST_PRESETS: [(&str, UncoverParams); 3] = [
    ("quick", UncoverParams::QUICK),
    ("standard", UncoverParams::STANDARD),
    ("thorough", UncoverParams::THOROUGH),
];

impl Default for UncoverParams {
    fn default() -> Self {
        UncoverParams::STANDARD
    }
}

/// How the test ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The object comes out.
    Success,
    /// The object is stuck: make the opening larger.
    Stuck(StuckReason),
}

impl Verdict {
    /// `success` or `stuck`, as reports name it.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Success => "success",
            Verdict::Stuck(_) => "stuck",
        }
    }
}

/// Why the test said stuck.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StuckReason {
    /// The covered count stopped dropping.
    NoProgress,
    /// The cloth would have to stretch too far.
    Overstretched,
    /// The iteration cap.
    IterationCap,
    /// The cloth seemed to come off, but no hole in the cut cloth is long enough to pass the
    /// object, even stretched by the fabric's limit: a loop passes a convex body only if it is
    /// at least as long as its smallest girth.
    TooSmall,
}

impl std::fmt::Display for StuckReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StuckReason::NoProgress => "the cover stopped coming off",
            StuckReason::Overstretched => "the cloth would have to stretch too far",
            StuckReason::IterationCap => "the iteration cap was reached",
            StuckReason::TooSmall => "the opening is too short to pass the object",
        })
    }
}

/// Why the test has no verdict to give.
#[derive(Debug, thiserror::Error)]
pub enum UncoverError {
    /// The cloth or G cannot be measured.
    #[error(transparent)]
    Surface(#[from] SurfaceError),
    /// The simulation blew up: a cloth vertex is no longer a finite point, or an edge's
    /// strain is NaN. Such a cloth would pass every comparison against the stretch limit and
    /// could be judged to come out, so it ends the test with no verdict instead.
    #[error(
        "the cloth went non-finite at tick {tick} (vertex {vertex}): the simulation blew up, so the test has no verdict (are the relaxation's parameters sensible?)"
    )]
    NonFinite {
        /// The tick it was found at.
        tick: usize,
        /// The first cloth vertex that is not finite (0 where only a strain is NaN).
        vertex: u32,
    },
    /// The stretch limit is not a number: every strain would pass it.
    #[error("the stretch limit is non-finite ({0}): no strain can be judged against it")]
    NonFiniteLimit(f32),
}

/// `strain` (the cloth's judged strain), or the error that the cloth or it is not finite.
pub(super) fn finite(cloth: &Cloth, strain: f32, tick: usize) -> Result<f32, UncoverError> {
    if let Some(vertex) = cloth.positions.iter().position(|p| !p.is_finite()) {
        return Err(UncoverError::NonFinite {
            tick,
            vertex: vertex as u32,
        });
    }
    if strain.is_nan() {
        return Err(UncoverError::NonFinite { tick, vertex: 0 });
    }
    Ok(strain)
}

/// A running uncovering test: everything but the cloth it moves (which lives with the
/// simulation, see [`Uncover::new`]).
#[derive(Clone, Debug)]
pub struct Uncover {
    /// Per cloth vertex, the cover vertex it came from.
    pub origin: Vec<u32>,
    /// Per cloth face, the cover face it came from (a patch cut loose is gone).
    pub face_origin: Vec<u32>,
    /// Vertices on the opening (both sides).
    pub opening_vertices: Vec<u32>,
    /// The opening's length in millimetres.
    pub opening_length_mm: f32,
    /// The rest length of the longest hole in the cut cloth (a loop of its border: a slit of
    /// length L opens one of 2 L), in millimetres.
    pub hole_mm: f32,
    /// G's smallest girth (the least perimeter of its projections), in millimetres: a hole
    /// shorter than it, stretched as far as the fabric gives, cannot let the object out.
    pub girth_mm: f32,
    /// G vertices still covered after each iteration (the first entry before any).
    pub covered_history: Vec<usize>,
    /// The judged strain (see [`UncoverParams::strain_quantile`]) after each iteration.
    pub strain_history: Vec<f32>,
    /// The largest strain of any edge after each iteration (the judged one leaves out the
    /// most stretched few).
    pub largest_history: Vec<f32>,
    /// The verdict, once reached.
    pub verdict: Option<Verdict>,
    /// Ticks run so far (iterations and the ticks spent waiting for the cloth to give).
    pub ticks: usize,
    coverage: Coverage,
    /// The reach (mm) of the last drag and the drag's field factored for it (`None` where the
    /// reach is not a positive number, or the factorisation failed: no drag then).
    field: Option<(f32, Option<Arc<DragField>>)>,
    /// The cover's bounding-box diagonal.
    size_mm: f32,
    /// Per cloth vertex, whether it is on the opening.
    is_opening: Vec<bool>,
    /// The opening's edges in the cut cloth, each with the corner of its face across it.
    open_edges: Vec<[u32; 3]>,
    /// Per cloth vertex, this tick's move of the opening vertices (scratch).
    moved: Vec<Vec3>,
    /// Ticks in a row the cloth has been stretched too far; the opening waits meanwhile.
    settling: usize,
    /// Whether the opening has moved yet (a cloth already stretched too far when cut, as a
    /// pattern smoothed too small can be, waits first).
    advanced: bool,
    step_mm: f32,
}

impl Uncover {
    /// Cuts `cloth` open along `opening` (in place: it becomes the cut cloth the test moves)
    /// and sets the test up against G (`guide`). A cloth with any edge already stretched past
    /// `limit` (the test's, [`UncoverParams::strain_limit`]) waits for the cloth to give
    /// before the opening first moves, as it does after every move (a tick at least: from
    /// then on the cloth is judged as [`UncoverParams::strain_quantile`] says).
    pub fn new(
        cloth: &mut Cloth,
        opening: &Opening,
        guide: &TriMesh,
        limit: f32,
    ) -> Result<Uncover, UncoverError> {
        let (origin, face_origin) = cut_open(cloth, opening);
        let hole_mm = longest_hole(cloth);
        let girth_mm = smallest_girth(&guide.positions).map_or(0.0, |g| g.perimeter_mm);
        let open_edges = open_edges(cloth, &origin, opening);
        let opening_vertices = vertices_of(&open_edges);
        let mean_edge = cloth.mean_rest_edge();
        let size_mm = crate::mesh::Aabb::of(&cloth.positions).map_or(1.0, |b| b.diagonal());
        let mut is_opening = vec![false; cloth.positions.len()];
        opening_vertices
            .iter()
            .for_each(|&v| is_opening[v as usize] = true);
        let coverage = Coverage::new(guide, mean_edge)?;
        let mut test = Uncover {
            moved: vec![Vec3::ZERO; cloth.positions.len()],
            is_opening,
            open_edges,
            origin,
            face_origin,
            opening_vertices,
            opening_length_mm: opening.length_mm,
            hole_mm,
            girth_mm,
            covered_history: Vec::new(),
            strain_history: Vec::new(),
            largest_history: Vec::new(),
            verdict: None,
            ticks: 0,
            coverage,
            field: None,
            size_mm,
            settling: 0,
            advanced: false,
            step_mm: mean_edge,
        };
        let strain = finite(cloth, cloth.max_strain(), 0)?;
        test.settling = usize::from(strain > limit);
        let covered = test.covered(cloth)?;
        test.covered_history.push(covered.len());
        Ok(test)
    }

    /// One whole tick on `cloth` (advance, drag, relax, push out of `hull`, detect); returns
    /// the verdict once there is one (and does nothing after).
    pub fn step(
        &mut self,
        cloth: &mut Cloth,
        hull: &Hull,
        contact: &mut Contact,
        params: &UncoverParams,
        relaxation: &RelaxParams,
    ) -> Result<Option<Verdict>, UncoverError> {
        if self.verdict.is_none() {
            self.advance_opening(cloth, hull, params);
            self.drag(cloth, params);
            relax_outside(cloth, relaxation, hull, contact);
        }
        self.detect(cloth, params, relaxation)
    }

    /// Runs to a verdict. `contact` is the hull's memory of the cloth, carried over from the
    /// relaxation before the cut where there was one (as the simulation's ticks carry it).
    pub fn run(
        &mut self,
        cloth: &mut Cloth,
        hull: &Hull,
        contact: &mut Contact,
        params: &UncoverParams,
        relaxation: &RelaxParams,
    ) -> Result<Verdict, UncoverError> {
        loop {
            if let Some(verdict) = self.step(cloth, hull, contact, params, relaxation)? {
                return Ok(verdict);
            }
        }
    }

    /// The opening's edges in the cut cloth (both sides).
    pub fn opening_edges(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        self.open_edges.iter().map(|&[a, b, _]| [a, b])
    }

    /// How many G vertices the coverage test casts a ray from (all of them).
    pub fn ray_count(&self) -> usize {
        self.coverage.ray_count()
    }

    /// Iterations run so far (ticks that moved the opening).
    pub fn iterations(&self) -> usize {
        self.covered_history.len() - 1
    }

    /// Whether this tick moves the opening: not once there is a verdict, nor while the cloth is
    /// given time to give.
    fn advancing(&self) -> bool {
        self.verdict.is_none() && self.settling == 0
    }

    /// Step 1: the opening's vertices move along G, away from the opening, by `params.step`
    /// mean edge lengths.
    pub fn advance_opening(&mut self, cloth: &mut Cloth, hull: &Hull, params: &UncoverParams) {
        self.moved.iter_mut().for_each(|a| *a = Vec3::ZERO);
        if !self.advancing() {
            return;
        }
        // Away from the opening: into the faces along it, across the open edges, as the mean
        // of the open edges' inward directions at the vertex. Not normalised: at the end of an
        // open chain the two sides' directions nearly cancel, and the end moves by what is
        // left (a full step there would tear the slit further and stretch the cloth round it).
        let mut away = vec![Vec3::ZERO; cloth.positions.len()];
        let mut edges = vec![0u32; cloth.positions.len()];
        for &[a, b, c] in &self.open_edges {
            let [pa, pb, pc] = [a, b, c].map(|v| cloth.positions[v as usize]);
            let along = (pb - pa).normalize_or_zero();
            let inward = ((pc - pa) - along * (pc - pa).dot(along)).normalize_or_zero();
            for v in [a, b] {
                away[v as usize] += inward;
                edges[v as usize] += 1;
            }
        }
        self.advanced = true;
        let distance = params.step * self.step_mm;
        for &v in &self.opening_vertices {
            let p = cloth.positions[v as usize];
            let a = away[v as usize] / edges[v as usize].max(1) as f32;
            // Along G. A move that ends just inside G (over a curve, or down the side from a
            // crease) goes to the nearest point there; projecting it onto the plane of the face
            // nearest to the vertex would, at a crease, take the other side's plane and turn a
            // move down the side into one off the edge, or cancel it. A move that ends deeper
            // (past the rim of a thin object, whose far side may be nearer) keeps to that plane
            // instead, less only a part into it.
            let to = p + a * distance;
            let to = match hull.nearest(to) {
                (q, _, true) if q.distance(to) > SHALLOW * distance => {
                    let (_, n, _) = hull.nearest(p);
                    p + (a - n * a.dot(n).min(0.0)) * distance
                }
                (q, _, true) => q,
                _ => to,
            };
            self.moved[v as usize] = to - p;
            cloth.positions[v as usize] = to;
        }
    }

    /// Step 2: every other vertex moves with the opening, by the drag's field of the opening
    /// vertices' moves ([`DragField`]: fading with the distance from the opening, smooth
    /// across the cloth).
    pub fn drag(&mut self, cloth: &mut Cloth, params: &UncoverParams) {
        if !self.advancing() {
            return;
        }
        let reach = params.drag_radius * self.size_mm;
        if self
            .field
            .as_ref()
            .is_none_or(|(made_for, _)| *made_for != reach)
        {
            let field = DragField::new(cloth, &self.is_opening, reach).map(Arc::new);
            self.field = Some((reach, field));
        }
        let Some((_, Some(field))) = &self.field else {
            return;
        };
        let moves = field.solve(&self.moved);
        for ((p, d), &fixed) in cloth.positions.iter_mut().zip(&moves).zip(&self.is_opening) {
            if !fixed {
                *p += *d;
            }
        }
    }

    /// Step 4, after relaxing and pushing out: measures the cloth and judges it; returns the
    /// verdict once there is one.
    pub fn detect(
        &mut self,
        cloth: &Cloth,
        params: &UncoverParams,
        relaxation: &RelaxParams,
    ) -> Result<Option<Verdict>, UncoverError> {
        if self.verdict.is_some() {
            return Ok(self.verdict);
        }
        self.ticks += 1;
        let strain = finite(
            cloth,
            cloth.strain_quantile(params.strain_quantile),
            self.ticks,
        )?;
        let limit = params.strain_limit(relaxation);
        if !limit.is_finite() {
            return Err(UncoverError::NonFiniteLimit(limit));
        }
        if strain > limit {
            self.settling += 1;
            if self.settling > params.settle_ticks {
                self.verdict = Some(Verdict::Stuck(StuckReason::Overstretched));
            }
            return Ok(self.verdict);
        }
        self.settling = 0;
        if !self.advanced {
            return Ok(None); // the cloth has given: the opening moves on the next tick
        }
        self.strain_history.push(strain);
        self.largest_history.push(cloth.max_strain());
        let covered = self.covered(cloth)?;
        self.covered_history.push(covered.len());
        self.verdict = self.judge(&covered, params);
        // What the cloth seems to do cannot beat geometry: no loop shorter than the girth
        // lets the object through (the cloth is kept out of G at its vertices only, and its
        // edges can cut a thin object's rim).
        if self.verdict == Some(Verdict::Success)
            && self.hole_mm * (1.0 + relaxation.max_stretch) < self.girth_mm
        {
            self.verdict = Some(Verdict::Stuck(StuckReason::TooSmall));
        }
        Ok(self.verdict)
    }

    fn judge(&self, covered: &[u32], params: &UncoverParams) -> Option<Verdict> {
        let normals: Vec<Vec3> = covered
            .iter()
            .map(|&v| self.coverage.normals[v as usize])
            .collect();
        if one_side(&normals, params.side_tolerance) {
            return Some(Verdict::Success);
        }
        let history = &self.covered_history;
        let n = history.len();
        if n > params.stuck_window {
            let best = |h: &[usize]| h.iter().min().copied().unwrap_or(usize::MAX);
            if best(&history[n - params.stuck_window..])
                >= best(&history[..n - params.stuck_window])
            {
                return Some(Verdict::Stuck(StuckReason::NoProgress));
            }
        }
        if self.iterations() >= params.max_iterations {
            return Some(Verdict::Stuck(StuckReason::IterationCap));
        }
        None
    }

    /// The G vertices the cloth still lies over.
    pub fn covered(&mut self, cloth: &Cloth) -> Result<Vec<u32>, SurfaceError> {
        self.coverage.covered(cloth)
    }
}

/// Which of G's vertices the cloth lies over: a ray from each along its normal that meets the
/// cloth within a few edges of G. The uncovering test and a pull by hand judge by it.
#[derive(Clone, Debug)]
pub struct Coverage {
    /// G's vertex normals.
    pub normals: Vec<Vec3>,
    /// Per G vertex, where its coverage ray starts: inside G, a little toward the middle of a
    /// face at the vertex, so the ray does not pass exactly through the cover's own vertex
    /// above it (C0 stands off G along the same normals), where a hit is a toss-up; and up to
    /// an edge deep (half G's thickness there at most), so that cloth whose edges cut across
    /// a sharp edge of G, as over the rim of a thin object, still covers the vertices there:
    /// the cloth is kept out of G at its vertices only.
    origins: Vec<Vec3>,
    /// Per G vertex, how far its coverage ray looks: from its origin out to a few edges
    /// past G.
    reach: Vec<f32>,
    /// The cloth last measured, its faces and its surface: the next measure of a cloth with
    /// the same faces (the one the test moves) refits that surface instead of building one.
    cloth: Option<(Vec<[u32; 3]>, Surface)>,
}

impl Coverage {
    /// The rays of G (`guide`), for a cloth whose mean edge is `mean_edge` mm.
    pub fn new(guide: &TriMesh, mean_edge: f32) -> Result<Coverage, SurfaceError> {
        let normals = guide.vertex_normals();
        let mut toward_face = vec![Vec3::ZERO; guide.positions.len()];
        for face in &guide.faces {
            let centre = face
                .map(|v| guide.positions[v as usize])
                .iter()
                .sum::<Vec3>()
                / 3.0;
            for &v in face {
                if toward_face[v as usize] == Vec3::ZERO {
                    toward_face[v as usize] = centre - guide.positions[v as usize];
                }
            }
        }
        let solid = Surface::new(guide)?;
        let (origins, reach) = guide
            .positions
            .iter()
            .zip(&normals)
            .zip(&toward_face)
            .map(|((&p, &n), &t)| {
                let start = p + 0.01 * t - n * (0.05 * mean_edge);
                let thickness = solid.ray_hit(start, -n, 2.0 * mean_edge).unwrap_or(0.0);
                let deeper = (0.5 * thickness).min(mean_edge);
                (start - n * deeper, deeper + COVER_REACH_EDGES * mean_edge)
            })
            .unzip();
        Ok(Coverage {
            normals,
            origins,
            reach,
            cloth: None,
        })
    }

    /// How many G vertices cast a ray (all of them).
    pub fn ray_count(&self) -> usize {
        self.origins.len()
    }

    /// The G vertices the cloth lies over.
    pub fn covered(&mut self, cloth: &Cloth) -> Result<Vec<u32>, SurfaceError> {
        let surface = match &mut self.cloth {
            Some((faces, surface))
                if *faces == cloth.faces && surface.vertex_count() == cloth.positions.len() =>
            {
                surface.set_positions(&cloth.positions);
                surface
            }
            cached => {
                let surface = Surface::new(&cloth.mesh())?;
                &mut cached.insert((cloth.faces.clone(), surface)).1
            }
        };
        Ok((0..self.origins.len() as u32)
            .filter(|&v| {
                let v = v as usize;
                surface
                    .ray_hit(self.origins[v], self.normals[v], self.reach[v])
                    .is_some()
            })
            .collect())
    }
}

/// Cuts `cloth` open along `opening` and drops what the cut set loose (see
/// [`keep_largest_piece`]); returns, per vertex of the cut cloth, the vertex it was, and per
/// face, the face it was.
pub fn cut_open(cloth: &mut Cloth, opening: &Opening) -> (Vec<u32>, Vec<u32>) {
    let origin = cut(cloth, opening);
    let face_origin = keep_largest_piece(cloth);
    (origin, face_origin)
}

/// The cut cloth's border edges that come from the opening (`origin` as [`cut_open`] returns
/// it), each with the corner of its face across it.
pub(super) fn open_edges(cloth: &Cloth, origin: &[u32], opening: &Opening) -> Vec<[u32; 3]> {
    cloth
        .edges
        .iter()
        .filter(|e| e.opposite[1] == u32::MAX)
        .filter(|e| {
            let [a, b] = e.vertices.map(|v| origin[v as usize]);
            opening.edges.contains(&sorted_edge(a, b))
        })
        .map(|e| [e.vertices[0], e.vertices[1], e.opposite[0]])
        .collect()
}

/// The vertices of `edges` (as [`open_edges`] gives them), sorted, each once.
pub(super) fn vertices_of(edges: &[[u32; 3]]) -> Vec<u32> {
    let mut vertices: Vec<u32> = edges.iter().flat_map(|&[a, b, _]| [a, b]).collect();
    vertices.sort_unstable();
    vertices.dedup();
    vertices
}

/// Whether some direction lies within 90 degrees (plus `tolerance` in cosine) of every normal:
/// the covered part of G then lies on one side, and the object comes out that way. The
/// paper tries the normals' mean; a cap left over one end of a box is one-sided too, but its
/// mean leans toward whichever sides it covers more of, so the direction is refined from the
/// mean toward the worst normal (subgradient ascent on the smallest dot product).
pub fn one_side(normals: &[Vec3], tolerance: f32) -> bool {
    let Some(mut direction) = normals.iter().sum::<Vec3>().try_normalize() else {
        return normals.is_empty();
    };
    for k in 0..SIDE_SEARCH_STEPS {
        let worst = normals
            .iter()
            .copied()
            .min_by(|a, b| a.dot(direction).total_cmp(&b.dot(direction)))
            .unwrap_or(direction);
        if worst.dot(direction) > -tolerance {
            return true;
        }
        let toward = worst - direction * worst.dot(direction);
        match (direction + toward * (0.5 / (k + 1) as f32)).try_normalize() {
            Some(next) => direction = next,
            None => return false,
        }
    }
    false
}

/// The deepest an opening vertex's move may end inside G, as a fraction of the move, and
/// still be brought back to the nearest point of G (see [`Uncover::advance_opening`]).
const SHALLOW: f32 = 0.25;

/// How far past G the coverage rays look for cloth, in mean edge lengths.
const COVER_REACH_EDGES: f32 = 4.0;

/// Refinement steps of [`one_side`]'s search for a direction.
const SIDE_SEARCH_STEPS: usize = 32;

/// Per vertex, its distance through the cloth's edges to the nearest of `sources` (Dijkstra
/// from all of them at once); infinite where none can be reached.
pub(super) fn distance_through_cloth(cloth: &Cloth, sources: &[u32]) -> Vec<f32> {
    let n = cloth.positions.len();
    let mut neighbours: Vec<Vec<(u32, f32)>> = vec![Vec::new(); n];
    for e in &cloth.edges {
        let [a, b] = e.vertices;
        let l = cloth.positions[a as usize].distance(cloth.positions[b as usize]);
        neighbours[a as usize].push((b, l));
        neighbours[b as usize].push((a, l));
    }
    let mut best = vec![f32::INFINITY; n];
    let mut heap = BinaryHeap::new();
    for &s in sources {
        best[s as usize] = 0.0;
        heap.push(Entry(0.0, s));
    }
    while let Some(Entry(d, v)) = heap.pop() {
        if d > best[v as usize] {
            continue;
        }
        for &(w, l) in &neighbours[v as usize] {
            let nd = d + l;
            if nd < best[w as usize] {
                best[w as usize] = nd;
                heap.push(Entry(nd, w));
            }
        }
    }
    best
}

/// A heap entry ordered by smallest distance first, then vertex.
#[derive(PartialEq)]
struct Entry(f32, u32);

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// The rest length of the longest loop of the cloth's border (edges with one face), each
/// loop found as the border edges joined at their vertices.
pub(super) fn longest_hole(cloth: &Cloth) -> f32 {
    let mut loops = UnionFind::new(cloth.positions.len());
    let border = || cloth.edges.iter().filter(|e| e.opposite[1] == u32::MAX);
    for e in border() {
        loops.union(e.vertices[0] as usize, e.vertices[1] as usize);
    }
    let mut length = vec![0.0f32; cloth.positions.len()];
    for e in border() {
        length[loops.find(e.vertices[0] as usize)] += e.rest;
    }
    length.into_iter().fold(0.0, f32::max)
}

/// Drops every part of the cloth that the opening cut loose (a patch whose seams are all open
/// is not sewn to anything: it falls away), keeping the largest connected part.
/// Returns, per face left, the face it was.
fn keep_largest_piece(cloth: &mut Cloth) -> Vec<u32> {
    let mut pieces = UnionFind::new(cloth.faces.len());
    let mut first_face: std::collections::HashMap<[u32; 2], usize> =
        std::collections::HashMap::new();
    for (f, face) in cloth.faces.iter().enumerate() {
        for k in 0..3 {
            let key = sorted_edge(face[k], face[(k + 1) % 3]);
            if let Some(&g) = first_face.get(&key) {
                pieces.union(f, g);
            } else {
                first_face.insert(key, f);
            }
        }
    }
    let mut size = vec![0usize; cloth.faces.len()];
    for f in 0..cloth.faces.len() {
        size[pieces.find(f)] += 1;
    }
    let all = || (0..cloth.faces.len() as u32).collect();
    let Some(largest) = (0..size.len()).max_by_key(|&r| (size[r], std::cmp::Reverse(r))) else {
        return all();
    };
    if size[largest] == cloth.faces.len() {
        return all();
    }
    let keep: Vec<bool> = (0..cloth.faces.len())
        .map(|f| pieces.find(f) == largest)
        .collect();
    let kept = |f: &usize| keep[*f];
    let faces: Vec<usize> = (0..cloth.faces.len()).filter(kept).collect();
    cloth.faces = faces.iter().map(|&f| cloth.faces[f]).collect();
    cloth.rest = faces.iter().map(|&f| cloth.rest[f]).collect();
    cloth.piece = faces.iter().map(|&f| cloth.piece[f]).collect();
    cloth.rebuild_edges();
    faces.into_iter().map(|f| f as u32).collect()
}

/// Ticks the sewn cover relaxes before the test cuts the opening: the test starts from the
/// sewn cover's shape, as it does in the window after the preview.
pub const PREVIEW_TICKS: usize = 60;

/// The whole uncovering test on a freshly sewn `cloth`, as plain functions: it relaxes
/// against G (`guide`) for `preview_ticks` ticks, is cut along `opening`, and is pulled off
/// tick by tick while `keep_going` (shown the test before each tick) says so, to a verdict.
/// The same steps as the simulation's systems, so the same verdict: what the window runs in
/// the background whenever the opening changes. Returns the test (without a verdict if
/// stopped) and the cut cloth as it ended.
pub fn test_cover(
    mut cloth: Cloth,
    guide: &TriMesh,
    opening: &Opening,
    preview_ticks: usize,
    params: &UncoverParams,
    relaxation: &RelaxParams,
    mut keep_going: impl FnMut(&Uncover) -> bool,
) -> Result<(Uncover, Cloth), UncoverError> {
    let hull = Hull::new(guide)?;
    let mut contact = Contact::default();
    for _ in 0..preview_ticks {
        relax_outside(&mut cloth, relaxation, &hull, &mut contact);
    }
    let mut test = Uncover::new(&mut cloth, opening, guide, params.strain_limit(relaxation))?;
    contact.follow_cut(&test.origin);
    while keep_going(&test)
        && test
            .step(&mut cloth, &hull, &mut contact, params, relaxation)?
            .is_none()
    {}
    Ok((test, cloth))
}
