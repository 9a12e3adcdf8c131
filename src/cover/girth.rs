//! The smallest girth of a convex body: the least perimeter of its orthogonal projections.
//!
//! A closed flexible loop of length l lets a convex body through it if and only if l is at
//! least the body's smallest projection perimeter (the loop passes the body along the
//! direction it is projected on). So an opening whose rim, stretched to the fabric's limit, is
//! shorter than this girth cannot let the object out, however it is pulled: the uncovering
//! test's calibration measures against it, and it is the least zipper any design could have.

use glam::{Vec2, Vec3};

/// The smallest girth found and the direction the body passes a loop of that length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Girth {
    /// The least projection perimeter (mm).
    pub perimeter_mm: f32,
    /// The unit direction projected along: the body goes through the loop this way.
    pub direction: Vec3,
}

/// Directions sampled over the half sphere before the local search.
const SAMPLES: usize = 600;

/// The smallest girth of the convex hull of `points` (the same as of the points), or `None`
/// for fewer than three points. Directions are sampled over the half sphere (a projection
/// along `u` is the projection along `-u`), and the best few are refined by a pattern search;
/// the perimeter is a smooth function of the direction almost everywhere, so this finds the
/// minimum to well under a percent.
///
/// The last few answers are kept with the points they were found for ([`RECENT`]): every
/// uncovering test, pull by hand and advisor's search on a design measures the same G again,
/// some 70 ms for a G of 2000 vertices, where a whole test on it can take 20 ms. Keyed by the
/// points' values (a NaN point never matches), so no answer is given for other points.
pub fn smallest_girth(points: &[Vec3]) -> Option<Girth> {
    let recent = || {
        RECENT
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    };
    if let Some((_, girth)) = recent().iter().find(|(seen, _)| seen[..] == *points) {
        return *girth;
    }
    let girth = measure(points);
    let mut recent = recent();
    if recent.len() == KEPT {
        recent.remove(0);
    }
    recent.push((points.to_vec(), girth));
    girth
}

/// The girths [`smallest_girth`] found last, oldest first, each with its points.
static RECENT: std::sync::Mutex<Vec<(Vec<Vec3>, Option<Girth>)>> =
    std::sync::Mutex::new(Vec::new());

/// How many girths [`RECENT`] keeps: a design's G, and a few more for the tests and tools
/// that run on several.
const KEPT: usize = 4;

/// [`smallest_girth`] measured afresh.
fn measure(points: &[Vec3]) -> Option<Girth> {
    if points.len() < 3 {
        return None;
    }
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let mut sampled: Vec<(f32, Vec3)> = (0..SAMPLES)
        .map(|i| {
            let z = 1.0 - (i as f32 + 0.5) / SAMPLES as f32;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let t = golden * i as f32;
            let u = Vec3::new(r * t.cos(), r * t.sin(), z);
            (projected_perimeter(points, u), u)
        })
        .collect();
    sampled.sort_by(|a, b| a.0.total_cmp(&b.0));
    let spacing = (4.0 * std::f32::consts::PI / (2 * SAMPLES) as f32).sqrt();
    let best = sampled
        .iter()
        .take(4)
        .map(|&(p, u)| refine(points, p, u, spacing))
        .min_by(|a, b| a.0.total_cmp(&b.0))?;
    Some(Girth {
        perimeter_mm: best.0,
        direction: best.1,
    })
}

/// Pattern search around `u`: try moving the direction by `step` radians either way along
/// two tangent axes, keep any improvement, halve the step when none helps.
fn refine(points: &[Vec3], mut value: f32, mut u: Vec3, mut step: f32) -> (f32, Vec3) {
    while step > 1e-4 {
        let (a, b) = u.any_orthonormal_pair();
        let better = [a, -a, b, -b]
            .into_iter()
            .map(|t| (u + t * step).normalize())
            .map(|w| (projected_perimeter(points, w), w))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .filter(|&(p, _)| p < value);
        match better {
            Some((p, w)) => (value, u) = (p, w),
            None => step *= 0.5,
        }
    }
    (value, u)
}

/// The perimeter of the convex hull of `points` projected on the plane normal to `u`.
pub fn projected_perimeter(points: &[Vec3], u: Vec3) -> f32 {
    perimeter(&convex_hull_2d(outer(projected(points, u))))
}

/// `points` on the plane normal to `u`, in a frame of it.
fn projected(points: &[Vec3], u: Vec3) -> Vec<Vec2> {
    let (a, b) = u.normalize().any_orthonormal_pair();
    points
        .iter()
        .map(|p| Vec2::new(p.dot(a), p.dot(b)))
        .collect()
}

/// The length round the closed polygon `corners`.
fn perimeter(corners: &[Vec2]) -> f32 {
    (0..corners.len())
        .map(|i| corners[i].distance(corners[(i + 1) % corners.len()]))
        .sum()
}

/// `points` less those plainly inside the octagon of the extreme points along eight directions
/// 45 degrees apart (Akl and Toussaint's filter): none of them can be a corner of the hull,
/// and most of the points go before the sort the hull needs. A point near the octagon's
/// border stays, so the hull's corners are those of all the points (up to the rounding that
/// decides whether a corner almost in line with its neighbours counts), and so is its
/// perimeter, to a few units in the last place.
fn outer(points: Vec<Vec2>) -> Vec<Vec2> {
    const DIRECTIONS: [Vec2; 8] = {
        let d = std::f32::consts::FRAC_1_SQRT_2;
        [
            Vec2::new(1.0, 0.0),
            Vec2::new(d, d),
            Vec2::new(0.0, 1.0),
            Vec2::new(-d, d),
            Vec2::new(-1.0, 0.0),
            Vec2::new(-d, -d),
            Vec2::new(0.0, -1.0),
            Vec2::new(d, -d),
        ]
    };
    let Some(&first) = points.first() else {
        return points;
    };
    let mut octagon = [first; 8];
    for &p in &points {
        for (corner, d) in octagon.iter_mut().zip(DIRECTIONS) {
            if p.dot(d) > corner.dot(d) {
                *corner = p;
            }
        }
    }
    let span = (octagon[0].x - octagon[4].x).max(octagon[2].y - octagon[6].y);
    // A margin far above the rounding of these cross products, far below any mesh's detail.
    let margin = 1e-4 * span * span;
    let sides: Vec<(Vec2, Vec2)> = (0..8)
        .map(|k| (octagon[k], octagon[(k + 1) % 8] - octagon[k]))
        .filter(|(_, along)| *along != Vec2::ZERO)
        .collect();
    if sides.len() < 3 || !(margin > 0.0) {
        return points;
    }
    let inside = |p: Vec2| {
        sides
            .iter()
            .all(|&(from, along)| along.perp_dot(p - from) > margin)
    };
    points.into_iter().filter(|&p| !inside(p)).collect()
}

/// Andrew's monotone chain: the convex hull's corners, counter-clockwise.
fn convex_hull_2d(mut points: Vec<Vec2>) -> Vec<Vec2> {
    points.sort_unstable_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let turn = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<Vec2> = Vec::with_capacity(points.len() + 1);
    for pass in 0..2 {
        let start = hull.len();
        let ordered: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for &p in ordered {
            while hull.len() >= start + 2
                && turn(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_passes_end_first() {
        // A 40 x 60 x 200 box: its smallest projection is its 40 x 60 end, perimeter 200.
        let mut corners = Vec::new();
        for i in 0..8 {
            let pick = |bit: u32, s: f32| if i & bit != 0 { s / 2.0 } else { -s / 2.0 };
            corners.push(Vec3::new(pick(1, 40.0), pick(2, 60.0), pick(4, 200.0)));
        }
        let girth = smallest_girth(&corners).unwrap();
        assert!((girth.perimeter_mm - 200.0).abs() < 0.5, "{girth:?}");
        assert!(girth.direction.z.abs() > 0.999, "{girth:?}");
    }

    #[test]
    fn a_circle_of_points_has_its_circumference() {
        let ring: Vec<Vec3> = (0..360)
            .flat_map(|d| {
                let t = (d as f32).to_radians();
                [
                    Vec3::new(30.0 * t.cos(), 0.0, 30.0 * t.sin()),
                    Vec3::new(30.0 * t.cos(), 100.0, 30.0 * t.sin()),
                ]
            })
            .collect();
        let girth = smallest_girth(&ring).unwrap();
        let circle = std::f32::consts::TAU * 30.0;
        assert!(
            (girth.perimeter_mm - circle).abs() < 0.01 * circle,
            "{girth:?}"
        );
    }

    #[test]
    fn a_kept_girth_is_given_only_for_the_same_points() {
        // Boxes 40 x 60 by `long`: each passes end first, 200 mm round, until its end grows.
        let corners = |end: f32, long: f32| -> Vec<Vec3> {
            (0..8)
                .map(|i| {
                    let pick = |bit: u32, s: f32| if i & bit != 0 { s / 2.0 } else { -s / 2.0 };
                    Vec3::new(pick(1, 40.0 * end), pick(2, 60.0 * end), pick(4, long))
                })
                .collect()
        };
        let girth = |points: &[Vec3]| smallest_girth(points).unwrap().perimeter_mm;
        let first = girth(&corners(1.0, 200.0));
        // Kept (the other tests here add two girths at most meanwhile: four are kept).
        let kept = |points: &[Vec3]| {
            let recent = RECENT
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner());
            recent.iter().any(|(seen, _)| seen[..] == *points)
        };
        assert!(kept(&corners(1.0, 200.0)), "a girth found is kept");
        // More boxes than are kept, each as many points as the first.
        for k in 1..=2 * KEPT {
            let end = 1.0 + k as f32 / 10.0;
            assert!((girth(&corners(end, 400.0)) - 200.0 * end).abs() < 0.5);
        }
        let mut nudged = corners(1.0, 200.0);
        nudged[7].x += 20.0;
        assert!(
            girth(&nudged) > first + 5.0,
            "a moved corner gets its own girth"
        );
    }

    #[test]
    fn the_filter_leaves_the_perimeter_as_it_was() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut unit = || Vec3::new(rng.random(), rng.random(), rng.random()) * 2.0 - 1.0;
        // On a sphere, and on a box's faces (many points on one line seen edge on).
        let sphere: Vec<Vec3> = (0..2000).map(|_| unit().normalize() * 80.0).collect();
        let slab: Vec<Vec3> = (0..2000)
            .map(|k| {
                let p = unit() * Vec3::new(100.0, 60.0, 5.0);
                let axis = k % 3;
                let mut q = p.to_array();
                q[axis] = [100.0, 60.0, 5.0][axis] * q[axis].signum();
                Vec3::from_array(q)
            })
            .collect();
        for cloud in [sphere, slab] {
            for _ in 0..100 {
                let u = unit().normalize();
                let flat = projected(&cloud, u);
                let kept = outer(flat.clone()).len();
                assert!(
                    5 * kept < 4 * flat.len(),
                    "the filter keeps {kept} of {}",
                    flat.len()
                );
                let every = perimeter(&convex_hull_2d(flat));
                let filtered = projected_perimeter(&cloud, u);
                assert!(
                    (filtered - every).abs() <= 1e-6 * every,
                    "{u}: {filtered} {every}"
                );
            }
        }
    }
}
