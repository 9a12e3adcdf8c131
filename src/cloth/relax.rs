//! Relaxation, after Igarashi and Hughes 2002 as the paper uses it: a few position-based
//! passes per tick that pull stretched edges back (softly, then hard past `max_stretch`), let
//! edges shorten freely by up to `max_shrink` (the cloth wrinkles instead) and push back past it
//! (the paper's relaxation resists excessive shrinkage as it does elongation: bunched cloth
//! would otherwise collapse to triangles of no area), keep each triangle close to its rest
//! shape, and flatten folds between neighbouring triangles except along seams. [`Hull::push_out`]
//! then pushes every vertex that entered the hull back onto its surface ([`relax_outside`]
//! does so after every pass).

use super::Cloth;
use crate::mesh::TriMesh;
use crate::mesh::parry_bridge::{Surface, SurfaceError};
use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// The relaxation's parameters; the simulation reads them every tick, so they can change while
/// it runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RelaxParams {
    /// Passes per tick.
    pub iterations: usize,
    /// How much of an edge's stretch one pass takes back, 0 to 1.
    pub stiffness: f32,
    /// The most an edge may stretch (0.05: 5% past its rest length); enforced hard.
    pub max_stretch: f32,
    /// How far an edge may shorten freely (0.7: to 30% of its rest length, as cloth bunches
    /// into wrinkles finer than the mesh); past it the edge pushes back softly, and a
    /// triangle's rest shape shrinks no further than that.
    pub max_shrink: f32,
    /// Pull of each triangle toward its rest shape, 0 to 1.
    pub shape: f32,
    /// Pull of neighbouring triangles toward a flat fold, 0 to 1 (none along seams).
    pub bending: f32,
}

impl RelaxParams {
    /// A woven cotton: gives 5%, holds its shape a little (the default).
    pub const WOVEN: RelaxParams = RelaxParams {
        iterations: 4,
        stiffness: 0.5,
        max_stretch: 0.05,
        max_shrink: MAX_SHRINK,
        shape: 0.2,
        bending: 0.1,
    };
    /// A stretch knit (jersey, lycra): gives 15%, soft and limp.
    pub const KNIT: RelaxParams = RelaxParams {
        iterations: 4,
        stiffness: 0.3,
        max_stretch: 0.15,
        max_shrink: MAX_SHRINK,
        shape: 0.1,
        bending: 0.05,
    };
    /// A canvas or waxed cotton: gives 1%, stiff against folding.
    pub const CANVAS: RelaxParams = RelaxParams {
        iterations: 6,
        stiffness: 0.7,
        max_stretch: 0.01,
        max_shrink: MAX_SHRINK,
        shape: 0.3,
        bending: 0.3,
    };
}

/// How far every preset lets an edge shorten before it resists: to under 30% of its length
/// the cloth of a mesh this coarse is no longer wrinkling but collapsing. Chosen on the
/// generated shapes of `examples/uncover_calibration` (with the test's nearest-vertex drag
/// and plain sweeps of the stretch limit of then): resisting from 70% or 50% of the length on
/// made the slits there flip later (1.10, 1.11, 1.19 and 1.00, 1.11, 1.19 times the
/// critical length, against 1.00, 1.04, 1.08 from 30% or with shrinking free).
const MAX_SHRINK: f32 = 0.7;

impl RelaxParams {
    /// The share of its rest length an edge shortens to freely: `1 - max_shrink`, kept in
    /// 0 to 1 (a negative or non-finite `max_shrink` from a hand-edited design would push
    /// every edge past its rest length, against the stretch limit).
    pub fn least_length(&self) -> f32 {
        (1.0 - self.max_shrink).max(0.0).min(1.0)
    }
}

/// The fabrics the designer offers as presets, from stretchy to stiff.
pub const FABRICS: [(&str, RelaxParams); 3] = [
    ("stretch knit", RelaxParams::KNIT),
    ("woven cotton", RelaxParams::WOVEN),
    ("canvas", RelaxParams::CANVAS),
];

impl Default for RelaxParams {
    fn default() -> Self {
        RelaxParams::WOVEN
    }
}

/// Runs `params.iterations` relaxation passes on `cloth`. Within a pass every term adds its
/// weighted correction to its vertices, and each vertex moves by the mean of what it got
/// (Jacobi style, so the order of the terms does not matter).
pub fn relax(cloth: &mut Cloth, params: &RelaxParams) {
    let n = cloth.positions.len();
    let mut delta = vec![Vec3::ZERO; n];
    let mut count = vec![0.0f32; n];
    for _ in 0..params.iterations {
        delta.iter_mut().for_each(|d| *d = Vec3::ZERO);
        count.iter_mut().for_each(|c| *c = 0.0);
        pull_stretched_edges(cloth, params.stiffness, &mut delta, &mut count);
        push_shrunk_edges(cloth, params, &mut delta, &mut count);
        pull_toward_rest_shapes(cloth, params, &mut delta, &mut count);
        flatten_folds(cloth, params.bending, &mut delta, &mut count);
        for ((p, d), c) in cloth.positions.iter_mut().zip(&delta).zip(&count) {
            if *c > 0.0 {
                *p += *d / *c;
            }
        }
        for _ in 0..LIMIT_SWEEPS {
            if !limit_stretch(cloth, params.max_stretch) {
                break; // every edge within the limit: the sweeps left would change nothing
            }
        }
    }
}

/// [`relax`] against the hull: every pass ends with the cloth pushed out of G, as a cloth
/// cannot pass through the object between passes. Returns how many vertices the last pass
/// pushed out.
pub fn relax_outside(
    cloth: &mut Cloth,
    params: &RelaxParams,
    hull: &Hull,
    contact: &mut Contact,
) -> usize {
    relax_held(cloth, params, hull, contact, &[])
}

/// A cloth vertex held in place, as a hand holds a bag, and where it is held (mm).
pub type Pin = (u32, Vec3);

/// [`relax_outside`] with some vertices held: after every step of every pass each pinned
/// vertex is put back where it is held, so the rest of the cloth gives around it. A pin inside
/// G is the caller's to refuse (the object cannot pass through the hand).
pub fn relax_held(
    cloth: &mut Cloth,
    params: &RelaxParams,
    hull: &Hull,
    contact: &mut Contact,
    pins: &[Pin],
) -> usize {
    let one_pass = RelaxParams {
        iterations: 1,
        ..*params
    };
    let hold = |cloth: &mut Cloth| {
        for &(v, at) in pins {
            cloth.positions[v as usize] = at;
        }
    };
    let mut pushed = 0;
    for _ in 0..params.iterations {
        relax(cloth, &one_pass);
        hold(cloth);
        pushed = hull.push_out(cloth, contact);
        // The stretch limit and G meet where the cloth is tight over the object: a sweep of
        // the one then a push out of the other, a few times, settles them far sooner than
        // the pass's own sweeps before a single push out.
        for _ in 0..CONTACT_SWEEPS {
            let moved = limit_stretch(cloth, params.max_stretch);
            if !moved && pushed == 0 {
                // Nothing pushed out last time and nothing moved since: every vertex is where
                // a push out found it outside, and would be found so again with the same
                // memory, so the rounds left would change nothing.
                break;
            }
            hold(cloth);
            pushed = hull.push_out(cloth, contact);
        }
    }
    pushed
}

/// The steepest a smoothed normal is followed out of a face, as the cosine of its angle to
/// the face's own normal (60 degrees): past it the point goes out at that slant.
const SMOOTHED_TILT_COS: f32 = 0.5;

/// Rounds of one hard-limit sweep and one push out of G that end each pass against G.
const CONTACT_SWEEPS: usize = 16;

/// A squared length under this share of the squared limit is within the limit whatever the
/// rounding (far above it, far below any stretch that matters), so [`limit_stretch`] takes
/// no square root for it and decides every edge as it would with one (for a positive limit
/// whose square is a normal float: 1e-19 to 1e19 mm).
const PLAINLY_WITHIN: f32 = 1.0 - 1e-5;

/// How far past the limit a sweep takes an edge back, as a multiple of its excess: a
/// Gauss-Seidel sweep that takes back just the excess passes stretch on an edge a sweep, and
/// over-relaxing it (successive over-relaxation, projected: only edges past the limit move)
/// carries it across the cloth far sooner. The cloth shortens freely down to the fabric's
/// least length (30% of the rest length for every preset, far under the half of the limit an
/// edge is ever taken back to), so an edge taken back a little too far is no harm. Chosen on
/// the demo's flap (the cloth bench's `uncover_flap`), with the nearest-vertex drag of
/// before: it came off in 269 ticks at 1 (plain Gauss-Seidel), 197 at 1.3, 141 at 1.6 and 102
/// at 1.9 (88 with the drag's field).
const OVER_RELAXATION: f32 = 1.9;

/// Gauss-Seidel sweeps of the hard stretch limit per pass.
const LIMIT_SWEEPS: usize = 4;

/// Soft: each edge longer than its rest length gives back `stiffness` of the excess.
fn pull_stretched_edges(cloth: &Cloth, stiffness: f32, delta: &mut [Vec3], count: &mut [f32]) {
    for e in &cloth.edges {
        let [a, b] = e.vertices.map(|v| v as usize);
        let d = cloth.positions[b] - cloth.positions[a];
        let length = d.length();
        if length > e.rest {
            let pull = d * (0.5 * stiffness * (length - e.rest) / length);
            delta[a] += pull;
            delta[b] -= pull;
            count[a] += 1.0;
            count[b] += 1.0;
        }
    }
}

/// Soft: each edge shorter than `1 - max_shrink` times its rest length gives back
/// `stiffness` of the shortfall (an edge of no length has no direction to grow in: the rest
/// shapes open it).
fn push_shrunk_edges(cloth: &Cloth, params: &RelaxParams, delta: &mut [Vec3], count: &mut [f32]) {
    for e in &cloth.edges {
        let [a, b] = e.vertices.map(|v| v as usize);
        let d = cloth.positions[b] - cloth.positions[a];
        let length = d.length();
        let least = e.rest * params.least_length();
        if length < least && length > f32::MIN_POSITIVE {
            let push = d * (0.5 * params.stiffness * (length - least) / length);
            delta[a] += push;
            delta[b] -= push;
            count[a] += 1.0;
            count[b] += 1.0;
        }
    }
}

/// Each triangle's rest shape, fitted rigidly onto it (and shrunk toward its size when it is
/// smaller, but to no less than `1 - max_shrink` of the rest shape's), pulls its corners by
/// the shape weight.
fn pull_toward_rest_shapes(
    cloth: &Cloth,
    params: &RelaxParams,
    delta: &mut [Vec3],
    count: &mut [f32],
) {
    if params.shape <= 0.0 {
        return;
    }
    let least = params.least_length();
    for (face, rest) in cloth.faces.iter().zip(&cloth.rest) {
        let p = face.map(|v| cloth.positions[v as usize]);
        let Some(targets) = fit_rest_shape(p, rest, least) else {
            continue;
        };
        for k in 0..3 {
            let v = face[k] as usize;
            delta[v] += params.shape * (targets[k] - p[k]);
            count[v] += 1.0;
        }
    }
}

/// Where the rest triangle's corners land when it is laid rigidly onto `p` (centroids matched,
/// best in-plane rotation), scaled down to `p`'s area if `p` is smaller, but to no less than
/// `least` of its size.
pub fn fit_rest_shape(p: [Vec3; 3], rest: &[Vec2; 3], least: f32) -> Option<[Vec3; 3]> {
    let centre = (p[0] + p[1] + p[2]) / 3.0;
    let normal = (p[1] - p[0]).cross(p[2] - p[0]);
    let twice_area = normal.length();
    let area = 0.5 * twice_area;
    let e1 = (p[1] - p[0]).try_normalize()?;
    if twice_area <= f32::MIN_POSITIVE {
        return None;
    }
    let e2 = (normal / twice_area).cross(e1);
    let rest_centre = (rest[0] + rest[1] + rest[2]) / 3.0;
    let rest_area = 0.5 * (rest[1] - rest[0]).perp_dot(rest[2] - rest[0]).abs();
    let scale = if rest_area > area && rest_area > 0.0 {
        (area / rest_area).sqrt().max(least)
    } else {
        1.0
    };
    let (mut dot, mut cross) = (0.0, 0.0);
    let local: [Vec2; 3] = p.map(|q| Vec2::new((q - centre).dot(e1), (q - centre).dot(e2)));
    let centred: [Vec2; 3] = rest.map(|r| (r - rest_centre) * scale);
    for k in 0..3 {
        dot += centred[k].dot(local[k]);
        cross += centred[k].perp_dot(local[k]);
    }
    let rotation = Vec2::new(dot, cross).try_normalize()?;
    Some(centred.map(|r| {
        let q = rotation.rotate(r);
        centre + e1 * q.x + e2 * q.y
    }))
}

/// Across each edge inside a patch, moves the two opposite corners toward the plane of the
/// edge and their mean normal (and the edge's ends the other way), by `weight`.
fn flatten_folds(cloth: &Cloth, weight: f32, delta: &mut [Vec3], count: &mut [f32]) {
    if weight <= 0.0 {
        return;
    }
    for e in cloth
        .edges
        .iter()
        .filter(|e| !e.seam && e.opposite[1] != u32::MAX)
    {
        let [a, b] = e.vertices.map(|v| v as usize);
        let [c, d] = e.opposite.map(|v| v as usize);
        let (pa, pb, pc, pd) = (
            cloth.positions[a],
            cloth.positions[b],
            cloth.positions[c],
            cloth.positions[d],
        );
        // The mean of the two faces' normals, weighted by their areas.
        let n1 = (pb - pa).cross(pc - pa);
        let n2 = (pd - pa).cross(pb - pa);
        let Some(normal) = (n1 + n2).try_normalize() else {
            continue;
        };
        let hc = (pc - pa).dot(normal);
        let hd = (pd - pa).dot(normal);
        delta[c] -= weight * hc * normal;
        delta[d] -= weight * hd * normal;
        let ends = weight * 0.5 * (hc + hd) * normal;
        delta[a] += ends;
        delta[b] += ends;
        for v in [a, b, c, d] {
            count[v] += 1.0;
        }
    }
}

/// Hard: no edge longer than `1 + max_stretch` times its rest length (one Gauss-Seidel sweep;
/// [`relax`] runs [`LIMIT_SWEEPS`]). Returns whether it moved anything.
fn limit_stretch(cloth: &mut Cloth, max_stretch: f32) -> bool {
    let mut moved = false;
    for e in &cloth.edges {
        let [a, b] = e.vertices.map(|v| v as usize);
        let d = cloth.positions[b] - cloth.positions[a];
        let limit = e.rest * (1.0 + max_stretch);
        let squared = d.length_squared();
        if limit > 0.0 && squared <= limit * limit * PLAINLY_WITHIN {
            continue; // within the limit without a square root (most edges, most sweeps)
        }
        let length = squared.sqrt();
        if length > limit {
            // Over-relaxed (projected SOR): back below the limit by the excess times
            // OVER_RELAXATION - 1, never to under half the limit (a limit of zero or less, from
            // a hand-edited fabric, is taken as it was: the excess alone).
            let excess = length - limit;
            let shortening = if limit > 0.0 {
                (OVER_RELAXATION * excess).min(length - 0.5 * limit)
            } else {
                excess
            };
            let fix = d * (0.5 * shortening / length);
            cloth.positions[a] += fix;
            cloth.positions[b] -= fix;
            moved = true;
        }
    }
    moved
}

/// G as the cloth's obstacle: closest points, and per face a corner and the outward normal.
pub struct Hull {
    surface: Surface,
    normals: Vec<Vec3>,
    corners: Vec<Vec3>,
    /// Per face, its corners' positions and vertex normals, for the normal of G smoothed over
    /// its edges (see [`Hull::smoothed_normal`]).
    triangles: Vec<([Vec3; 3], [Vec3; 3])>,
    /// A length far below G's edges (a thousandth of the mean), for backing up a ray.
    tolerance: f32,
}

impl Hull {
    /// The obstacle for the convex hull mesh `guide`.
    pub fn new(guide: &TriMesh) -> Result<Hull, SurfaceError> {
        Ok(Hull {
            surface: Surface::new(guide)?,
            normals: guide.face_normals(),
            corners: guide
                .faces
                .iter()
                .map(|f| guide.positions[f[0] as usize])
                .collect(),
            triangles: {
                let normals = guide.vertex_normals();
                let face = |f: &[u32; 3]| {
                    (
                        f.map(|v| guide.positions[v as usize]),
                        f.map(|v| normals[v as usize]),
                    )
                };
                guide.faces.iter().map(face).collect()
            },
            tolerance: 1e-3 * guide.mean_edge_length(),
        })
    }

    /// The nearest point of G's surface to `p`, the outward normal of its face, and whether
    /// `p` lies inside G.
    pub fn nearest(&self, p: Vec3) -> (Vec3, Vec3, bool) {
        let (q, face) = self.surface.closest_point(p);
        let normal = self.normals[face as usize];
        (q, normal, (p - q).dot(normal) < 0.0)
    }

    /// Pushes every cloth vertex that lies inside G back out; returns how many.
    ///
    /// A vertex is not sent to the nearest point of G, which for a vertex deeper than half
    /// the object's thickness lies on the far side (the cloth would hop through a thin
    /// object): it goes back along its way from where it last was outside G (`contact`) to
    /// where it entered, and slides from there over the face it met by what is left of its
    /// move. A vertex with no such past (a cloth just sewn or cut) goes to the nearest point.
    /// A vertex gone non-finite (a simulation that blew up) is left alone: the uncovering test
    /// and a pull stop on it with an error, and a closest point to it is no point and slow.
    pub fn push_out(&self, cloth: &mut Cloth, contact: &mut Contact) -> usize {
        contact.fit(cloth.positions.len());
        let mut pushed = 0;
        let Contact {
            witness,
            outside,
            off_edges,
        } = contact;
        for ((p, w), last) in cloth
            .positions
            .iter_mut()
            .zip(witness.iter_mut())
            .zip(outside)
        {
            if !p.is_finite() {
                continue; // blown up: no point of G is nearest, and the test says so
            }
            let f = *w as usize;
            if *w != u32::MAX && (*p - self.corners[f]).dot(self.normals[f]) > 0.0 {
                *last = *p;
                continue;
            }
            let (q, face) = self.surface.closest_point(*p);
            if (*p - q).dot(self.normals[face as usize]) >= 0.0 {
                (*w, *last) = (face, *p);
                continue;
            }
            let near = *off_edges && (q - *p).dot(*p - *last) <= 0.0;
            let (to, face) = if near {
                (self.out_smoothly(*p, q, face), face)
            } else if last.is_finite() {
                self.swept(*last, *p).unwrap_or((q, face))
            } else {
                (q, face)
            };
            (*p, *last, *w) = (to, to, face);
            pushed += 1;
        }
        pushed
    }

    /// G's normal at `q` on `face`, its corners' vertex normals blended by where `q` lies: near
    /// an edge of G it leans toward the faces across it, as over a rounded edge.
    fn smoothed_normal(&self, q: Vec3, face: u32) -> Vec3 {
        let ([a, b, c], corner_normals) = self.triangles[face as usize];
        let flat = self.normals[face as usize];
        let area = |u: Vec3, v: Vec3, w: Vec3| (v - u).cross(w - u).dot(flat);
        let whole = area(a, b, c);
        if whole <= f32::MIN_POSITIVE {
            return flat;
        }
        let weights = [area(q, b, c), area(a, q, c), area(a, b, q)].map(|w| w.max(0.0) / whole);
        let blended: Vec3 = (0..3).map(|k| corner_normals[k] * weights[k]).sum();
        blended.try_normalize().unwrap_or(flat)
    }

    /// Where `p`, inside G with `q` on `face` the nearest point, goes out: back to the face's
    /// plane along G's smoothed normal there, so cloth pushed into G near an edge slides
    /// toward the edge and over it, as cloth does over a rim, instead of sitting on the face
    /// and riding along with it.
    fn out_smoothly(&self, p: Vec3, q: Vec3, face: u32) -> Vec3 {
        let flat = self.normals[face as usize];
        let mut out = self.smoothed_normal(q, face);
        let tilt = out.dot(flat);
        if tilt < SMOOTHED_TILT_COS {
            // Leaning too far: out at the steepest slant allowed, the same way round.
            let across = (out - flat * tilt).normalize_or_zero();
            let sin = (1.0 - SMOOTHED_TILT_COS * SMOOTHED_TILT_COS).sqrt();
            out = flat * SMOOTHED_TILT_COS + across * sin;
        }
        let depth = (q - p).dot(flat).max(0.0);
        p + out * (depth / out.dot(flat))
    }

    /// Where a point moving from `from` (outside G) to `to` (inside) ends when it slides over
    /// G instead of entering: at the point it entered, moved by the rest of its move less the
    /// part into the face there. `None` when the way does not meet G (it started inside).
    fn swept(&self, from: Vec3, to: Vec3) -> Option<(Vec3, u32)> {
        let way = to - from;
        let length = way.length();
        let direction = way.try_normalize()?;
        // Start a hair behind `from`, which may lie exactly on G after an earlier push.
        let back = self.tolerance;
        let (time, normal) =
            self.surface
                .ray_hit_normal(from - direction * back, direction, length + back)?;
        let entry = from + direction * (time - back).max(0.0);
        let rest = to - entry;
        let slid = entry + rest - normal * rest.dot(normal).min(0.0);
        // Past an edge of the face it slid on, the slide may end just inside a neighbour:
        // the nearest point is then close by, on the same side.
        let (q, face) = self.surface.closest_point(slid);
        if (slid - q).dot(self.normals[face as usize]) < 0.0 {
            Some((q, face))
        } else {
            Some((slid, face))
        }
    }
}

/// What the hull remembers of each cloth vertex between pushes out of it: a face whose plane
/// the vertex was outside of (for a convex G one such plane proves a point outside, so a
/// vertex that stays out costs one dot product), and where the vertex last was outside G,
/// from which its way is traced when it next ends up inside.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Contact {
    witness: Vec<u32>,
    outside: Vec<Vec3>,
    /// Whether a vertex may go to the nearest point of G when reaching it does not carry on
    /// along the vertex's way (see [`Contact::slide_off_edges`]).
    off_edges: bool,
}

impl Contact {
    /// From now on the cloth slides off G's edges: a vertex pushed in near an edge goes to
    /// the nearest point of G, over the edge, unless getting there carries on along the
    /// vertex's way from where it last was outside (as it would through a thin object, to its
    /// far side). Traced back the way it came, a vertex lying over an edge that the object
    /// pushes into it stays on the face it met and is carried along; a pulled object needs
    /// its cloth to slip over its rims. The uncovering test traces every way (its verdicts are
    /// calibrated so).
    pub fn slide_off_edges(&mut self) {
        self.off_edges = true;
    }

    /// The memory of a cloth just cut open: each vertex of the cut cloth remembers what the
    /// vertex it was copied from did (`origin`, as [`super::opening::cut`] returns it), so the
    /// first push after the cut still traces every vertex's way instead of sending it to the
    /// nearest face.
    pub fn follow_cut(&mut self, origin: &[u32]) {
        if self.witness.is_empty() {
            return;
        }
        let witness = origin.iter().map(|&o| self.witness.get(o as usize));
        let outside = origin.iter().map(|&o| self.outside.get(o as usize));
        self.witness = witness.map(|w| w.copied().unwrap_or(u32::MAX)).collect();
        self.outside = outside.map(|p| p.copied().unwrap_or(Vec3::NAN)).collect();
    }

    /// Fits the cache to a cloth of `vertices` vertices; a cloth of another size (one just
    /// cut) starts afresh, with no faces and no past positions known.
    fn fit(&mut self, vertices: usize) {
        if self.witness.len() != vertices {
            self.witness = vec![u32::MAX; vertices];
            self.outside = vec![Vec3::NAN; vertices];
        }
    }
}
