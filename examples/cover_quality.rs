//! Prints the quality of the wrapping and draping covers of the given model files (or of the
//! demo camera) as a Markdown table: vertex count, angles, edge-length spread and distance
//! to the hull. Each argument is `FILE` or `FILE:UNIT` or `FILE:UNIT:UP`, e.g. `teapot.stl:cm:z`.

use coverwright::cover::{self, CoverKind, CoverParams, VertexKind, metrics};
use coverwright::mesh::io::{self, LoadOptions, Unit, UpAxis};
use coverwright::mesh::{Aabb, corner_angle};
use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let models: Vec<(String, Vec<glam::Vec3>)> = if args.is_empty() {
        vec![(
            "demo camera".into(),
            coverwright::mesh::demo::camera().positions,
        )]
    } else {
        args.iter().filter_map(|arg| load(arg)).collect()
    };
    println!(
        "| model | cover | vertices | min angle | >=30 deg | <15 deg (not at a corner) | edge CV | hull distance / diagonal |"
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
            let free_slivers = slivers
                .iter()
                .filter(|&&f| {
                    g.faces[f]
                        .iter()
                        .all(|&v| geometry.guide.kinds[v as usize] != VertexKind::Corner)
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

/// Loads `FILE[:UNIT[:UP]]`, printing the error and skipping the file when it cannot be read.
fn load(arg: &str) -> Option<(String, Vec<glam::Vec3>)> {
    let mut parts = arg.split(':');
    let path = PathBuf::from(parts.next().unwrap_or_default());
    let unit = parts
        .next()
        .and_then(|u| <Unit as clap::ValueEnum>::from_str(u, true).ok());
    let up = parts
        .next()
        .and_then(|a| <UpAxis as clap::ValueEnum>::from_str(a, true).ok())
        .unwrap_or_default();
    let name = path
        .file_name()
        .map_or(arg.to_string(), |n| n.to_string_lossy().into_owned());
    match io::load(&path, &LoadOptions { unit, up }) {
        Ok(model) => Some((name, model.points)),
        Err(e) => {
            eprintln!("{e}");
            None
        }
    }
}
