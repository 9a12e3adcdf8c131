//! Prints the quality of the wrapping and draping covers of the given model files (or of the
//! demo camera) as a Markdown table: vertex count, angles, edge-length spread and distance
//! to the hull. Each argument is `FILE` or `FILE:UNIT` or `FILE:UNIT:UP`, e.g. `teapot.stl:cm:z`.

use coverwright::cover::{self, CoverKind, CoverParams, VertexKind, metrics};
use coverwright::mesh::{Aabb, corner_angle};

mod common;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let models = common::models(&args);
    println!(
        "| model | cover | vertices | min angle | >=30 deg | <15 deg (not beside two close corners) | edge CV | hull distance / diagonal |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    for (name, points) in models {
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            let params = CoverParams {
                kind,
                ..Default::default()
            };
            let geometry = match cover::build(&points, &params) {
                Ok(g) => g,
                Err(e) => {
                    println!("| {name} | {kind:?} | error: {e} |");
                    continue;
                }
            };
            let g = &geometry.guide.mesh;
            let q = metrics::quality(g);
            let slivers: Vec<usize> = (0..g.faces.len())
                .filter(|&f| (0..3).any(|i| corner_angle(g.triangle(f), i).to_degrees() < 15.0))
                .collect();
            // Excused: a triangle with two corners G keeps fixed closer than half an edge.
            let corner = |v: u32| geometry.guide.kinds[v as usize] == VertexKind::Corner;
            let half_edge = 0.5 * g.mean_edge_length();
            let free_slivers = slivers
                .iter()
                .filter(|&&f| {
                    let face = g.faces[f];
                    !(0..3).any(|i| {
                        let (a, b) = (face[i], face[(i + 1) % 3]);
                        let close = g.positions[a as usize].distance(g.positions[b as usize]);
                        close < half_edge && corner(a) && corner(b)
                    })
                })
                .count();
            let diagonal = Aabb::of(&points).map_or(1.0, |b| b.diagonal());
            let distance = coverwright::project::hull_distance(&geometry);
            println!(
                "| {name} | {kind:?} | {} | {:.1} | {:.1}% | {} ({free_slivers}) | {:.3} | {:.3}% |",
                g.positions.len(),
                q.min_angle_deg,
                100.0 * q.share_all_angles_30,
                slivers.len(),
                q.edge_length_cv,
                100.0 * distance / diagonal
            );
        }
    }
}
