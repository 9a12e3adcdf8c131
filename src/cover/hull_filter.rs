//! A cheap pre-pass for big point clouds (Akl–Toussaint): points strictly inside the polytope
//! spanned by the extreme points in 26 directions cannot be hull vertices, so the hull
//! algorithm never sees them. On a million-point scan this removes most of the input.

use glam::Vec3;

/// Below this many points the filter costs more than it saves.
const MIN_POINTS: usize = 20_000;

/// The points that may be vertices of the convex hull of `points` (a superset of them).
pub fn extreme_candidates(points: &[Vec3]) -> Vec<Vec3> {
    if points.len() < MIN_POINTS {
        return points.to_vec();
    }
    let mut directions = Vec::with_capacity(26);
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) != (0, 0, 0) {
                    directions.push(Vec3::new(x as f32, y as f32, z as f32).normalize());
                }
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
    let extremes: Vec<parry3d::math::Vector> = best
        .iter()
        .map(|(_, p)| parry3d::math::Vector::new(p.x, p.y, p.z))
        .collect();
    let Ok((vertices, faces)) = parry3d::transformation::try_convex_hull(&extremes) else {
        return points.to_vec();
    };
    let centre = vertices
        .iter()
        .fold(Vec3::ZERO, |s, v| s + Vec3::new(v.x, v.y, v.z))
        / vertices.len() as f32;
    let scale = best
        .iter()
        .map(|(_, p)| (*p - centre).length())
        .fold(0.0, f32::max);
    let margin = 1e-4 * scale;
    // Inward planes (n, d): a point is strictly inside when n·p < d - margin for every plane.
    let planes: Vec<(Vec3, f32)> = faces
        .iter()
        .filter_map(|f| {
            let [a, b, c] = f.map(|i| {
                let v = vertices[i as usize];
                Vec3::new(v.x, v.y, v.z)
            });
            let mut n = (b - a).cross(c - a).normalize_or_zero();
            if n == Vec3::ZERO {
                return None;
            }
            if n.dot(centre - a) > 0.0 {
                n = -n;
            }
            Some((n, n.dot(a)))
        })
        .collect();
    if planes.len() < 4 {
        return points.to_vec();
    }
    points
        .iter()
        .copied()
        .filter(|p| planes.iter().any(|(n, d)| n.dot(*p) >= d - margin))
        .collect()
}
