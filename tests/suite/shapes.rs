//! Generated shapes the tests, benches and examples share: boxes, cylinders, spheres and
//! random clouds, each from a seed (the same call, the same points). No crate-internal paths,
//! so an example can include this file too.

use glam::Vec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded random generator: the same test, the same numbers.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Points on the surface and inside of a box.
pub fn box_points(size: Vec3, seed: u64) -> Vec<Vec3> {
    let mut r = rng(seed);
    let mut points = Vec::new();
    for i in 0..8 {
        let corner = |bit: u32, s: f32| if i & bit != 0 { s / 2.0 } else { -s / 2.0 };
        points.push(Vec3::new(
            corner(1, size.x),
            corner(2, size.y),
            corner(4, size.z),
        ));
    }
    for _ in 0..400 {
        points.push(Vec3::new(
            r.random_range(-0.5..0.5) * size.x,
            r.random_range(-0.5..0.5) * size.y,
            r.random_range(-0.5..0.5) * size.z,
        ));
    }
    points
}

/// Points on a cylinder (axis y, base on y = 0) with its rims finely sampled.
pub fn cylinder_points(radius: f32, height: f32, segments: usize) -> Vec<Vec3> {
    let mut points = Vec::new();
    for s in 0..segments {
        let t = std::f32::consts::TAU * s as f32 / segments as f32;
        for y in [0.0, height * 0.5, height] {
            points.push(Vec3::new(radius * t.cos(), y, radius * t.sin()));
        }
    }
    points
}

/// Random points on a sphere.
pub fn sphere_points(radius: f32, count: usize, seed: u64) -> Vec<Vec3> {
    let mut r = rng(seed);
    (0..count)
        .map(|_| {
            loop {
                let p = Vec3::new(
                    r.random_range(-1.0..1.0),
                    r.random_range(-1.0..1.0),
                    r.random_range(-1.0..1.0),
                );
                if p.length_squared() > 0.01 && p.length_squared() <= 1.0 {
                    break p.normalize() * radius;
                }
            }
        })
        .collect()
}

/// A random cloud: uniform in a box, or Gaussian (a blob with no sharp features).
pub fn random_cloud(count: usize, gaussian: bool, seed: u64) -> Vec<Vec3> {
    let mut r = rng(seed);
    (0..count)
        .map(|_| {
            if gaussian {
                let g = |r: &mut ChaCha8Rng| -> f32 {
                    (0..6).map(|_| r.random_range(-1.0f32..1.0)).sum::<f32>() * 20.0
                };
                Vec3::new(g(&mut r), g(&mut r) * 0.7, g(&mut r) * 1.3)
            } else {
                Vec3::new(
                    r.random_range(0.0..120.0),
                    r.random_range(0.0..60.0),
                    r.random_range(0.0..80.0),
                )
            }
        })
        .collect()
}

/// Points on a cone standing on y = 0, its tip at `height`: a pointed shape, whose hull
/// patches around the tip are strongly curved.
pub fn cone_points(radius: f32, height: f32, segments: usize) -> Vec<Vec3> {
    let mut points = vec![Vec3::new(0.0, height, 0.0)];
    for s in 0..segments {
        let t = std::f32::consts::TAU * s as f32 / segments as f32;
        points.push(Vec3::new(radius * t.cos(), 0.0, radius * t.sin()));
    }
    points
}

/// The four corners of a regular tetrahedron with edges `edge` long: the most pointed convex
/// shape, each corner a solid angle of a twentieth of the sphere.
pub fn tetrahedron_points(edge: f32) -> Vec<Vec3> {
    let s = edge / (2.0 * std::f32::consts::SQRT_2);
    vec![
        Vec3::new(s, s, s),
        Vec3::new(s, -s, -s),
        Vec3::new(-s, s, -s),
        Vec3::new(-s, -s, s),
    ]
}

/// The shapes the README's tables name: `sphere`, `box` and `cylinder`, as the uncovering
/// tests make them.
pub fn named(name: &str) -> Option<Vec<Vec3>> {
    match name {
        "sphere" => Some(sphere_points(50.0, 1500, 4)),
        "box" => Some(box_points(Vec3::new(120.0, 60.0, 80.0), 3)),
        "cylinder" => Some(cylinder_points(40.0, 100.0, 48)),
        _ => None,
    }
}
