//! What the examples share: reading the models named on their command line.

use coverwright::mesh::io::{self, LoadOptions, Unit, UpAxis};
use std::path::PathBuf;

/// The models named by `args` (each `FILE`, `FILE:UNIT` or `FILE:UNIT:UP`, e.g.
/// `teapot.stl:cm:z`), or the demo camera when there are none; a file that cannot be read is
/// reported and skipped.
pub fn models(args: &[String]) -> Vec<(String, Vec<glam::Vec3>)> {
    if args.is_empty() {
        return vec![(
            "demo camera".into(),
            coverwright::mesh::demo::camera().positions,
        )];
    }
    args.iter().filter_map(|arg| load(arg)).collect()
}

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
