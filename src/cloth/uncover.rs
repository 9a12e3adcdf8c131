//! The uncovering test (paper 5.1): virtually pull the object (its hull G) out of the cover
//! through the opening and say whether it comes out or gets stuck.
//!
//! Each [`Uncover::step`]:
//! 1. moves every vertex on the opening along G, perpendicular to the opening and away from
//!    it (the opening widens);
//! 2. moves every other cover vertex by the displacement of its nearest opening vertex (nearest
//!    through the cut cloth, so each side follows its own edge of the opening), an
//!    unconstrained 3D vector as the paper chose, but fading with the distance (the paper's
//!    full-strength drag tears the cloth where neighbours follow different opening vertices);
//! 3. relaxes the cloth ([`super::relax`]) and pushes it out of G after every pass;
//! 4. counts the G vertices still covered: a ray from each along its normal that hits the
//!    cloth within a few edge lengths.
//!
//! Success: every covered vertex's normal within 90 degrees of their mean (the cloth lies on
//! one side of G), or none covered. Stuck: the covered count has not dropped for
//! `stuck_window` iterations, or the cloth stayed stretched past the maximum stretch that long
//! (a real cloth would not give that much: the verdict errs on the safe side), or the
//! iteration cap is reached. A patch whose seams are all open falls away before the test.
//!
//! Status: right on the cases the tests check (an open box comes off, a slit is stuck), but on
//! most shared meshes it still says stuck where a top patch's seams are all open, so it is not
//! yet run by the ECS, the CLI or the window.

use super::Cloth;
use super::opening::{Opening, cut};
use super::relax::{Hull, RelaxParams, relax};
use crate::mesh::parry_bridge::{Surface, SurfaceError};
use crate::mesh::union_find::UnionFind;
use crate::mesh::{TriMesh, sorted_edge};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BinaryHeap;

/// The test's parameters; read every iteration, so they can change while it runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct UncoverParams {
    /// How far the opening advances per iteration, as a fraction of the mean edge length.
    pub step: f32,
    /// Stuck when the covered count has not dropped for this many iterations (paper: 10).
    pub stuck_window: usize,
    /// Give up after this many iterations.
    pub max_iterations: usize,
    /// Strain past the relaxation's maximum stretch that still counts as plausible.
    pub strain_tolerance: f32,
    /// Which quantile of the edge strains judges plausibility (1: the largest); a lower one
    /// lets a few edges at the ends of the opening, where the strain gathers, stretch more.
    pub strain_quantile: f32,
    /// Covered normals may be this much (in cosine) past 90 degrees from their mean and still
    /// count as one side: a box's side faces are exactly at 90 degrees from its bottom.
    pub side_tolerance: f32,
    /// How far the drag reaches into the cloth, as a fraction of the cover's size: a vertex
    /// this far from the opening (through the cloth) moves with it by exp(-1).
    pub drag_radius: f32,
    /// The relaxation run in each iteration.
    pub relax: RelaxParams,
}

impl Default for UncoverParams {
    fn default() -> Self {
        UncoverParams {
            step: 0.5,
            stuck_window: 10,
            max_iterations: 600,
            strain_tolerance: 0.05,
            side_tolerance: 0.05,
            strain_quantile: 1.0,
            drag_radius: 0.3,
            relax: RelaxParams::default(),
        }
    }
}

/// How the test ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The object comes out.
    Success,
    /// The object is stuck: make the opening larger.
    Stuck,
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
}

/// A running uncovering test.
pub struct Uncover {
    /// The cut cloth as it moves.
    pub cloth: Cloth,
    /// Per cloth vertex, the cover vertex it came from.
    pub origin: Vec<u32>,
    /// Vertices on the opening (both sides).
    pub opening_vertices: Vec<u32>,
    /// The opening's length in millimetres.
    pub opening_length_mm: f32,
    /// G vertices still covered after each iteration (the first entry before any).
    pub covered_history: Vec<usize>,
    /// The judged strain (see [`UncoverParams::strain_quantile`]) after each iteration.
    pub strain_history: Vec<f32>,
    /// The verdict, once reached.
    pub verdict: Option<(Verdict, Option<StuckReason>)>,
    guide: TriMesh,
    guide_normals: Vec<Vec3>,
    obstacle: Hull,
    witness: Vec<u32>,
    /// Per cloth vertex, the opening vertex it follows.
    leader: Vec<u32>,
    /// Per cloth vertex, its distance to that vertex through the cloth.
    distance: Vec<f32>,
    /// The cover's bounding-box diagonal.
    size_mm: f32,
    /// Per cloth vertex, whether it is on the opening.
    is_opening: Vec<bool>,
    /// The opening's edges in the cut cloth, each with the corner of its face across it.
    open_edges: Vec<[u32; 3]>,
    /// Per opening vertex, the sum of the directions away from the opening (scratch).
    away: Vec<Vec3>,
    step_mm: f32,
}

impl Uncover {
    /// Cuts `cloth` open along `opening` and sets the test up against G (`guide`).
    pub fn new(
        mut cloth: Cloth,
        opening: &Opening,
        guide: &TriMesh,
    ) -> Result<Uncover, SurfaceError> {
        let origin = cut(&mut cloth, opening);
        keep_largest_piece(&mut cloth);
        // The cut cloth's border edges that come from the opening, with the corner across each.
        let open_edges: Vec<[u32; 3]> = cloth
            .edges
            .iter()
            .filter(|e| e.opposite[1] == u32::MAX)
            .filter(|e| {
                let [a, b] = e.vertices.map(|v| origin[v as usize]);
                opening.edges.contains(&sorted_edge(a, b))
            })
            .map(|e| [e.vertices[0], e.vertices[1], e.opposite[0]])
            .collect();
        let mut opening_vertices: Vec<u32> =
            open_edges.iter().flat_map(|&[a, b, _]| [a, b]).collect();
        opening_vertices.sort_unstable();
        opening_vertices.dedup();
        let mean_edge =
            cloth.edges.iter().map(|e| e.rest).sum::<f32>() / cloth.edges.len().max(1) as f32;
        let (leader, distance) = nearest_through_cloth(&cloth, &opening_vertices);
        let size_mm = crate::mesh::Aabb::of(&cloth.positions).map_or(1.0, |b| b.diagonal());
        let mut is_opening = vec![false; cloth.positions.len()];
        opening_vertices
            .iter()
            .for_each(|&v| is_opening[v as usize] = true);
        let mut test = Uncover {
            away: vec![Vec3::ZERO; cloth.positions.len()],
            is_opening,
            open_edges,
            cloth,
            origin,
            opening_vertices,
            opening_length_mm: opening.length_mm,
            covered_history: Vec::new(),
            strain_history: Vec::new(),
            verdict: None,
            guide: guide.clone(),
            guide_normals: guide.vertex_normals(),
            obstacle: Hull::new(guide)?,
            witness: Vec::new(),
            leader,
            distance,
            size_mm,
            step_mm: mean_edge,
        };
        let covered = test.covered()?;
        test.covered_history.push(covered.len());
        Ok(test)
    }

    /// One iteration; returns the verdict once there is one (and does nothing after).
    pub fn step(
        &mut self,
        params: &UncoverParams,
    ) -> Result<Option<(Verdict, Option<StuckReason>)>, SurfaceError> {
        if self.verdict.is_some() {
            return Ok(self.verdict);
        }
        self.advance_opening(params.step * self.step_mm, params.drag_radius);
        let one_pass = RelaxParams {
            iterations: 1,
            ..params.relax
        };
        for _ in 0..params.relax.iterations {
            relax(&mut self.cloth, &one_pass);
            self.obstacle.push_out(&mut self.cloth, &mut self.witness);
        }
        let strain = self.cloth.strain_quantile(params.strain_quantile);
        self.strain_history.push(strain);
        let covered = self.covered()?;
        self.covered_history.push(covered.len());
        self.verdict = self.judge(&covered, params);
        Ok(self.verdict)
    }

    /// Runs to a verdict.
    pub fn run(
        &mut self,
        params: &UncoverParams,
    ) -> Result<(Verdict, Option<StuckReason>), SurfaceError> {
        loop {
            if let Some(verdict) = self.step(params)? {
                return Ok(verdict);
            }
        }
    }

    /// Iterations run so far.
    pub fn iterations(&self) -> usize {
        self.covered_history.len() - 1
    }

    fn judge(
        &self,
        covered: &[u32],
        params: &UncoverParams,
    ) -> Option<(Verdict, Option<StuckReason>)> {
        let limit = params.relax.max_stretch + params.strain_tolerance;
        let recent = &self.strain_history[self
            .strain_history
            .len()
            .saturating_sub(params.stuck_window)..];
        if recent.len() == params.stuck_window && recent.iter().all(|&s| s > limit) {
            return Some((Verdict::Stuck, Some(StuckReason::Overstretched)));
        }
        let mean: Vec3 = covered
            .iter()
            .map(|&v| self.guide_normals[v as usize])
            .sum();
        let one_side = covered.is_empty()
            || mean.try_normalize().is_some_and(|m| {
                covered
                    .iter()
                    .all(|&v| self.guide_normals[v as usize].dot(m) > -params.side_tolerance)
            });
        if one_side {
            return Some((Verdict::Success, None));
        }
        let history = &self.covered_history;
        let n = history.len();
        if n > params.stuck_window {
            let best_before = history[..n - params.stuck_window]
                .iter()
                .min()
                .copied()
                .unwrap_or(usize::MAX);
            let best_since = history[n - params.stuck_window..]
                .iter()
                .min()
                .copied()
                .unwrap_or(usize::MAX);
            if best_since >= best_before {
                return Some((Verdict::Stuck, Some(StuckReason::NoProgress)));
            }
        }
        if self.iterations() >= params.max_iterations {
            return Some((Verdict::Stuck, Some(StuckReason::IterationCap)));
        }
        None
    }

    /// Steps 1 and 2: the opening's vertices move along G away from the opening, every other
    /// vertex with the one it follows.
    fn advance_opening(&mut self, distance: f32, radius: f32) {
        self.away.iter_mut().for_each(|a| *a = Vec3::ZERO);
        // Away from the opening: into the faces along it, across the open edges.
        for &[a, b, c] in &self.open_edges {
            let [pa, pb, pc] = [a, b, c].map(|v| self.cloth.positions[v as usize]);
            let along = (pb - pa).normalize_or_zero();
            let inward = ((pc - pa) - along * (pc - pa).dot(along)).normalize_or_zero();
            self.away[a as usize] += inward;
            self.away[b as usize] += inward;
        }
        let mut moved = vec![Vec3::ZERO; self.cloth.positions.len()];
        for &v in &self.opening_vertices {
            let n = self.obstacle.normal_near(self.cloth.positions[v as usize]);
            let a = self.away[v as usize].normalize_or_zero();
            // Along G: the direction lies in the cloth, which lies on G; only a part pointing
            // into G is taken out (at a crease the nearest face's plane is the wrong one to
            // project onto: it would turn a move down the side into one off the edge).
            let along = (a - n * a.dot(n)).normalize_or_zero();
            moved[v as usize] = along * distance;
        }
        let reach = radius * self.size_mm;
        let mut field: Vec<Vec3> = self
            .leader
            .iter()
            .zip(&self.distance)
            .map(|(&l, &d)| {
                if l == u32::MAX {
                    Vec3::ZERO
                } else {
                    moved[l as usize] * (-(d / reach).powi(2)).exp()
                }
            })
            .collect();
        smooth_field(&self.cloth, &mut field, &self.is_opening, SMOOTHING_PASSES);
        for (p, d) in self.cloth.positions.iter_mut().zip(&field) {
            *p += *d;
        }
    }

    /// The G vertices the cloth still lies over.
    fn covered(&self) -> Result<Vec<u32>, SurfaceError> {
        let surface = Surface::new(&self.cloth.mesh())?;
        let reach = 4.0 * self.step_mm;
        Ok((0..self.guide.positions.len() as u32)
            .filter(|&v| {
                let n = self.guide_normals[v as usize];
                let origin = self.guide.positions[v as usize] - n * (0.05 * self.step_mm);
                surface.ray_hit(origin, n, reach).is_some()
            })
            .collect())
    }
}

/// Passes of neighbour averaging over the followers' displacements, so that where two parts
/// of the cloth follow differently moving stretches of the opening, the cloth bends rather than
/// tears.
const SMOOTHING_PASSES: usize = 10;

/// Averages each free vertex's displacement with its neighbours' (`passes` Jacobi passes);
/// the opening's own vertices keep theirs.
fn smooth_field(cloth: &Cloth, field: &mut [Vec3], fixed: &[bool], passes: usize) {
    let mut sum = vec![Vec3::ZERO; field.len()];
    let mut count = vec![0.0f32; field.len()];
    for _ in 0..passes {
        sum.iter_mut().for_each(|s| *s = Vec3::ZERO);
        count.iter_mut().for_each(|c| *c = 0.0);
        for e in &cloth.edges {
            let [a, b] = e.vertices.map(|v| v as usize);
            sum[a] += field[b];
            sum[b] += field[a];
            count[a] += 1.0;
            count[b] += 1.0;
        }
        for v in 0..field.len() {
            if !fixed[v] && count[v] > 0.0 {
                field[v] = 0.5 * field[v] + 0.5 * sum[v] / count[v];
            }
        }
    }
}

/// Per vertex, the opening vertex nearest to it through the cloth's edges (Dijkstra from all
/// opening vertices at once); `u32::MAX` where none can be reached.
fn nearest_through_cloth(cloth: &Cloth, sources: &[u32]) -> (Vec<u32>, Vec<f32>) {
    let n = cloth.positions.len();
    let mut neighbours: Vec<Vec<(u32, f32)>> = vec![Vec::new(); n];
    for e in &cloth.edges {
        let [a, b] = e.vertices;
        let l = cloth.positions[a as usize].distance(cloth.positions[b as usize]);
        neighbours[a as usize].push((b, l));
        neighbours[b as usize].push((a, l));
    }
    let mut best = vec![f32::INFINITY; n];
    let mut leader = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    for &s in sources {
        best[s as usize] = 0.0;
        leader[s as usize] = s;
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
                leader[w as usize] = leader[v as usize];
                heap.push(Entry(nd, w));
            }
        }
    }
    (leader, best)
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

/// Drops every part of the cloth that the opening cut loose (a patch whose seams are all open
/// is not sewn to anything: it falls away), keeping the largest connected part.
fn keep_largest_piece(cloth: &mut Cloth) {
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
    let Some(largest) = (0..size.len()).max_by_key(|&r| (size[r], std::cmp::Reverse(r))) else {
        return;
    };
    if size[largest] == cloth.faces.len() {
        return;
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
}
