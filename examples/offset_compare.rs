//! Compares C0 built by `cover::offset` (the rounded hull where the play is large) with the paper's offset along
//! the normals (`cover::along_normals`, the baseline) on generated boxes, spheres and clouds
//! from 5 mm to 5 m across at 0.5, 2 and 10 mm of play, and on any model files given
//! (`FILE[:UNIT[:UP]]`): how far any vertex stands in front of a face's plane (0 for a convex
//! C0), the least room around the model's points, the furthest C0 stands off the hull, the
//! triangles' shape and the time. `cargo run --release --example offset_compare [FILES...]`.

use coverwright::cover::{self, CoverKind, RemeshOptions, metrics};
use coverwright::mesh::parry_bridge::Surface;
use coverwright::mesh::{Aabb, TriMesh};
use glam::{DVec3, Vec3};
use std::time::Instant;

mod common;
#[allow(dead_code)]
#[path = "../tests/suite/shapes.rs"]
mod shapes;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut models: Vec<(String, Vec<Vec3>, Vec<f32>)> = Vec::new();
    if args.is_empty() {
        let generated = [
            ("box", shapes::box_points(Vec3::new(1.0, 0.6, 0.8), 1)),
            ("sphere", shapes::sphere_points(1.0, 3000, 2)),
            ("cloud", shapes::random_cloud(3000, true, 3)),
        ];
        for (name, points) in generated {
            let diagonal = Aabb::of(&points).unwrap().diagonal();
            for size in [5.0f32, 50.0, 500.0, 5000.0] {
                let scaled = points.iter().map(|p| *p * size / diagonal).collect();
                models.push((format!("{name} {size} mm"), scaled, vec![0.5, 2.0, 10.0]));
            }
        }
    } else {
        for (name, points) in common::models(&args) {
            models.push((name, points, vec![2.0]));
        }
    }
    println!(
        "| model | cover | play | method | in front of a face / diagonal | largest inward fold | crossing pairs | least room / play | furthest off the hull / play | min angle | >=30 deg | ms |"
    );
    println!("|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (name, points, plays) in &models {
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            let Ok(hull) = cover::hull(points, kind) else {
                println!("| {name} | {kind:?} | no hull |");
                continue;
            };
            let Ok(guide) = cover::remesh(&hull.mesh, &RemeshOptions::default()) else {
                println!("| {name} | {kind:?} | no remesh |");
                continue;
            };
            for &play in plays {
                let radius = play + hull.slack;
                let t = Instant::now();
                let new = cover::offset(&guide.mesh, &hull.mesh, kind, radius, 1000);
                let new_ms = t.elapsed().as_secs_f64() * 1e3;
                let t = Instant::now();
                let old = cover::along_normals::along_normals(&guide.mesh, &hull.mesh, radius);
                let old_ms = t.elapsed().as_secs_f64() * 1e3;
                for (method, c0, ms) in [
                    ("offset", new.ok().map(|(c, _)| c), new_ms),
                    ("along normals (baseline)", old.ok().map(|(c, _)| c), old_ms),
                ] {
                    let Some(c0) = c0 else {
                        println!("| {name} | {kind:?} | {play} | {method} | failed |");
                        continue;
                    };
                    let row = measure(&c0, &hull.mesh, points, play);
                    println!(
                        "| {name} | {kind:?} | {play} | {method} | {:.1e} | {:.1} | {} | {:.3} | {:.2} | {:.1} | {:.1}% | {ms:.0} |",
                        row.in_front,
                        row.fold,
                        row.crossing,
                        row.room,
                        row.furthest,
                        row.min_angle,
                        row.share_30
                    );
                }
            }
        }
    }
}

/// What is printed of one C0.
struct Row {
    in_front: f64,
    fold: f64,
    crossing: usize,
    room: f32,
    furthest: f32,
    min_angle: f32,
    share_30: f32,
}

fn measure(c0: &TriMesh, hull: &TriMesh, points: &[Vec3], play: f32) -> Row {
    let diagonal = Aabb::of(points).unwrap().diagonal() as f64;
    let pos: Vec<DVec3> = c0.positions.iter().map(|p| p.as_dvec3()).collect();
    let mut in_front = f64::NEG_INFINITY;
    for face in &c0.faces {
        let [a, b, c] = face.map(|v| pos[v as usize]);
        let n = (b - a).cross(c - a).normalize_or_zero();
        for p in &pos {
            in_front = in_front.max(n.dot(*p - a));
        }
    }
    let crossing = metrics::crossing_faces(c0).len();
    let surface = Surface::new(c0).unwrap();
    let normals = c0.face_normals();
    let mut probes = points.to_vec();
    probes.extend_from_slice(&hull.positions);
    // Measured to the cover itself: a draping cover's open bottom is no wall.
    let room = probes
        .iter()
        .map(|&p| {
            let (q, f) = surface.closest_point(p);
            let d = (q - p).length();
            if (q - p).dot(normals[f as usize]) >= 0.0 {
                d
            } else {
                -d
            }
        })
        .fold(f32::INFINITY, f32::min);
    let hull_surface = Surface::new(hull).unwrap();
    let furthest = c0
        .positions
        .iter()
        .map(|&p| hull_surface.distance(p))
        .fold(0.0f32, f32::max);
    let q = metrics::quality(c0);
    Row {
        in_front: in_front / diagonal,
        fold: metrics::sharpest_fold_deg(c0),
        crossing,
        room: room / play,
        furthest: furthest / play,
        min_angle: q.min_angle_deg,
        share_30: 100.0 * q.share_all_angles_30,
    }
}
