//! A pre-pass for big point clouds: build the hull P of a subsample, then drop every point
//! that lies inside P or stands out of it by less than a small slack. What is left (the
//! subsample's hull vertices and the points standing out further) spans a hull that every
//! input point lies inside of, or within the slack of; the cover adds the slack to its play.
//! Repeated on what is left while that halves it, a million-point scan comes down to a few
//! percent, and its hull loses the sub-slack bumps that would make the hull algorithm slow.
//!
//! Finding the face of P above a point is the costly part. A cube map of directions from P's
//! centre lists, per cell, the faces whose radial projection touches the cell or its
//! neighbours; a point is dropped only when it lies below every plane on its cell's list.

use glam::Vec3;

/// Below this many points the filter costs more than it saves.
const MIN_POINTS: usize = 20_000;
/// Points in the subsample whose hull is P.
const SUBSAMPLE: usize = 20_000;
/// Cells along each side of each cube-map face.
const CELLS: usize = 48;

/// True when `extreme_candidates` filters a cloud of this size (and so its slack applies).
pub fn filters(count: usize) -> bool {
    count >= MIN_POINTS
}

/// A subset of `points` whose convex hull every point of `points` lies inside of, or within
/// `slack` of. Clouds smaller than [`MIN_POINTS`] come back whole.
pub fn extreme_candidates(points: &[Vec3], slack: f32) -> Vec<Vec3> {
    let mut candidates = filter_once(points, slack);
    // Each pass's subsample comes from fewer, more extreme points: repeat while it pays.
    while candidates.len() >= MIN_POINTS {
        let next = filter_once(&candidates, slack);
        if next.len() * 2 > candidates.len() {
            return next;
        }
        candidates = next;
    }
    candidates
}

/// One pass: the subsample's hull vertices and the points standing out of its hull by more
/// than `slack`.
fn filter_once(points: &[Vec3], slack: f32) -> Vec<Vec3> {
    if points.len() < MIN_POINTS {
        return points.to_vec();
    }
    let step = points.len().div_ceil(SUBSAMPLE);
    let mut sample: Vec<Vec3> = points.iter().step_by(step).copied().collect();
    sample.extend(axis_extremes(points));
    let converted: Vec<parry3d::math::Vector> = sample
        .iter()
        .map(|p| parry3d::math::Vector::new(p.x, p.y, p.z))
        .collect();
    let Ok((vertices, faces)) = parry3d::transformation::try_convex_hull(&converted) else {
        return points.to_vec();
    };
    let vertices: Vec<Vec3> = vertices.iter().map(|v| Vec3::new(v.x, v.y, v.z)).collect();
    let Some(map) = CubeMap::new(&vertices, &faces) else {
        return points.to_vec();
    };
    let mut kept = vertices.clone();
    kept.extend(points.iter().copied().filter(|&p| !map.within(p, slack)));
    kept
}

/// The extreme points along ±x, ±y, ±z and the eight diagonals (one pass over the points),
/// so P spans the whole cloud.
fn axis_extremes(points: &[Vec3]) -> Vec<Vec3> {
    let mut directions = vec![Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z];
    for x in [-1.0, 1.0] {
        for y in [-1.0, 1.0] {
            for z in [-1.0, 1.0] {
                directions.push(Vec3::new(x, y, z));
            }
        }
    }
    let mut best = vec![(f32::NEG_INFINITY, Vec3::ZERO); directions.len()];
    for &p in points {
        for (d, slot) in directions.iter().zip(best.iter_mut()) {
            let s = p.dot(*d);
            if s > slot.0 {
                *slot = (s, p);
            }
        }
    }
    best.into_iter().map(|(_, p)| p).collect()
}

/// The faces of a convex polytope, bucketed by the direction they are seen in from its centre.
struct CubeMap {
    centre: Vec3,
    /// Outward plane of each face: normal and offset (n·x = d on the plane).
    planes: Vec<(Vec3, f32)>,
    /// Per cell, the faces to test.
    cells: Vec<Vec<u32>>,
    /// Slack on the plane test, relative to the polytope's size.
    margin: f32,
}

impl CubeMap {
    fn new(vertices: &[Vec3], faces: &[[u32; 3]]) -> Option<CubeMap> {
        let centre = vertices.iter().copied().sum::<Vec3>() / vertices.len().max(1) as f32;
        let scale = vertices
            .iter()
            .map(|v| (*v - centre).length())
            .fold(0.0, f32::max);
        if scale.is_nan() || scale <= 0.0 {
            return None;
        }
        let mut planes = Vec::with_capacity(faces.len());
        let mut cells = vec![Vec::new(); 6 * CELLS * CELLS];
        for (f, face) in faces.iter().enumerate() {
            let [a, b, c] = face.map(|i| vertices[i as usize]);
            let mut n = (b - a).cross(c - a).normalize_or_zero();
            if n.dot(a - centre) < 0.0 {
                n = -n;
            }
            planes.push((n, n.dot(a)));
            // Mark the cells under a fine sampling of the face, then their neighbours.
            let longest = (b - a).length().max((c - b).length()).max((a - c).length());
            let nearest = [a, b, c]
                .iter()
                .map(|v| (*v - centre).length())
                .fold(f32::INFINITY, f32::min);
            let angular = longest / nearest.max(f32::MIN_POSITIVE);
            let k = ((angular * CELLS as f32 * 2.0).ceil() as usize).clamp(1, 64);
            let mut touched = Vec::new();
            for i in 0..=k {
                for j in 0..=k - i {
                    let q = a + (b - a) * (i as f32 / k as f32) + (c - a) * (j as f32 / k as f32);
                    touched.push(cell_of(q - centre));
                }
            }
            touched.sort_unstable();
            touched.dedup();
            for cell in touched {
                for neighbour in neighbours(cell) {
                    let list: &mut Vec<u32> = &mut cells[neighbour];
                    if list.last() != Some(&(f as u32)) {
                        list.push(f as u32);
                    }
                }
            }
        }
        Some(CubeMap {
            centre,
            planes,
            cells,
            margin: 1e-5 * scale,
        })
    }

    /// True when `p` lies below every face plane listed for its direction raised by `slack`:
    /// then it is inside the polytope or within `slack` of it.
    fn within(&self, p: Vec3, slack: f32) -> bool {
        let list = &self.cells[cell_of(p - self.centre)];
        !list.is_empty()
            && list.iter().all(|&f| {
                let (n, d) = self.planes[f as usize];
                n.dot(p) < d + slack - self.margin
            })
    }
}

/// The cube-map cell of direction `d`: face (0..6) by dominant axis and sign, then a cell.
fn cell_of(d: Vec3) -> usize {
    let a = d.abs();
    let (face, u, v, m) = if a.x >= a.y && a.x >= a.z {
        (if d.x > 0.0 { 0 } else { 1 }, d.y, d.z, a.x)
    } else if a.y >= a.z {
        (if d.y > 0.0 { 2 } else { 3 }, d.x, d.z, a.y)
    } else {
        (if d.z > 0.0 { 4 } else { 5 }, d.x, d.y, a.z)
    };
    let m = m.max(f32::MIN_POSITIVE);
    let to_cell = |t: f32| (((t / m + 1.0) * 0.5 * CELLS as f32) as usize).min(CELLS - 1);
    face * CELLS * CELLS + to_cell(u) * CELLS + to_cell(v)
}

/// A cell and the cells around it on the same cube face; at a face's edge, the cells across
/// it are reached by mapping the cell's corner directions.
fn neighbours(cell: usize) -> Vec<usize> {
    let face = cell / (CELLS * CELLS);
    let (i, j) = ((cell / CELLS) % CELLS, cell % CELLS);
    let mut out = Vec::with_capacity(9);
    for di in -1i64..=1 {
        for dj in -1i64..=1 {
            let (ni, nj) = (i as i64 + di, j as i64 + dj);
            if (0..CELLS as i64).contains(&ni) && (0..CELLS as i64).contains(&nj) {
                out.push(face * CELLS * CELLS + ni as usize * CELLS + nj as usize);
            } else {
                out.push(cell_of(direction_of(
                    face,
                    ni as f32 + 0.5,
                    nj as f32 + 0.5,
                )));
            }
        }
    }
    out
}

/// The direction through cube face `face` at cell coordinates (u, v) (may lie past the edge).
fn direction_of(face: usize, u: f32, v: f32) -> Vec3 {
    let (u, v) = (u / CELLS as f32 * 2.0 - 1.0, v / CELLS as f32 * 2.0 - 1.0);
    let (s, a, b) = (if face.is_multiple_of(2) { 1.0 } else { -1.0 }, u, v);
    match face / 2 {
        0 => Vec3::new(s, a, b),
        1 => Vec3::new(a, s, b),
        _ => Vec3::new(a, b, s),
    }
}
