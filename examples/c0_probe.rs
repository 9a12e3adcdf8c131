use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::mesh::TriMesh;
use glam::Vec3;
#[path = "../tests/suite/shapes.rs"]
mod shapes;

fn convexity(c0: &TriMesh) -> f32 {
    let mut worst = f32::NEG_INFINITY;
    for (f, n) in c0.faces.iter().zip(c0.face_normals()) {
        let c = c0.positions[f[0] as usize];
        for &v in &c0.positions {
            worst = worst.max(n.dot(v - c));
        }
    }
    worst
}
fn room(c0: &TriMesh, pts: &[Vec3]) -> f32 {
    let mut least = f32::INFINITY;
    for (f, n) in c0.faces.iter().zip(c0.face_normals()) {
        let c = c0.positions[f[0] as usize];
        for &p in pts {
            least = least.min(n.dot(c - p));
        }
    }
    least
}
fn main() {
    if std::env::args().nth(1).as_deref() == Some("dbg") {
        let pts: Vec<Vec3> = shapes::box_points(Vec3::new(1.0, 0.6, 0.4), 3)
            .iter()
            .map(|p| *p * 5000.0)
            .collect();
        let g = cover::build(
            &pts,
            &CoverParams {
                play_mm: 0.5,
                ..Default::default()
            },
        )
        .unwrap();
        println!(
            "model {:?}\nhull {:?}\nG {:?}\nC0 {:?}",
            coverwright::mesh::Aabb::of(&pts),
            coverwright::mesh::Aabb::of(&g.hull.mesh.positions),
            coverwright::mesh::Aabb::of(&g.guide.mesh.positions),
            coverwright::mesh::Aabb::of(&g.target.positions)
        );
        let c0 = &g.target;
        let centre = c0.positions.iter().copied().sum::<Vec3>() / c0.positions.len() as f32;
        for (f, n) in c0.faces.iter().zip(c0.face_normals()) {
            let c = c0.positions[f[0] as usize];
            if n.dot(c - centre) < 100.0 {
                println!(
                    "face {f:?} n {n} at {c} area {}",
                    coverwright::mesh::triangle_area(f.map(|v| c0.positions[v as usize]))
                );
            }
        }
        return;
    }
    for (name, base) in [
        ("box", shapes::box_points(Vec3::new(1.0, 0.6, 0.4), 3)),
        ("sphere", shapes::sphere_points(0.5, 2000, 4)),
        ("cloud", shapes::random_cloud(2000, true, 5)),
    ] {
        let d0 = coverwright::mesh::Aabb::of(&base).unwrap().diagonal();
        for size in [5.0f32, 25.0, 200.0, 5000.0] {
            let pts: Vec<Vec3> = base.iter().map(|p| *p * size / d0).collect();
            for play in [0.5f32, 2.0, 10.0] {
                for kind in [CoverKind::Wrapping, CoverKind::Draping] {
                    let t = std::time::Instant::now();
                    let g = match cover::build(
                        &pts,
                        &CoverParams {
                            play_mm: play,
                            kind,
                            ..Default::default()
                        },
                    ) {
                        Ok(g) => g,
                        Err(e) => {
                            println!("{name} {size} {play} ERR {e}");
                            continue;
                        }
                    };
                    let ms = t.elapsed().as_secs_f64() * 1000.0;
                    let q = cover::metrics::quality(&g.target);
                    let diag = coverwright::mesh::Aabb::of(&g.target.positions)
                        .unwrap()
                        .diagonal();
                    let far = g
                        .guide
                        .mesh
                        .positions
                        .iter()
                        .zip(&g.target.positions)
                        .map(|(a, b)| (*a - *b).length())
                        .fold(0.0f32, f32::max);
                    println!("   moved at most {far}");
                    println!(
                        "   G: convex {:.2e} room {:.3}",
                        convexity(&g.guide.mesh) / diag,
                        room(&g.guide.mesh, &pts)
                    );
                    println!(
                        "{name:6} {kind:?} {size:6} play {play:4}: room/play {:.3} convex {:.2e}·diag minang {:.1} share30 {:.3} cv {:.3} V {} offset {:.0} ms total {:.0} ms",
                        room(&g.target, &pts) / play,
                        convexity(&g.target) / diag,
                        q.min_angle_deg,
                        q.share_all_angles_30,
                        q.edge_length_cv,
                        g.target.positions.len(),
                        g.timings.offset,
                        ms
                    );
                }
            }
        }
    }
}
