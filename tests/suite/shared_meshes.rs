//! Where the shared test meshes are and how to read each one (unit and up axis), for the
//! tests and the benchmarks alike.

use coverwright::mesh::io::{LoadOptions, Unit, UpAxis};
use std::path::PathBuf;

/// The folder of meshes shared by the team, if this checkout has it.
pub fn shared_meshes() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "skipping the shared meshes: {} is absent (it is not part of a fresh clone)",
            dir.display()
        );
        None
    }
}

/// The shared meshes with a sensible unit and up axis each.
pub fn shared_mesh_list() -> Vec<(&'static str, LoadOptions)> {
    let opts = |unit, up| LoadOptions {
        unit: Some(unit),
        up,
    };
    vec![
        ("teapot_solid.stl", opts(Unit::Cm, UpAxis::Z)),
        ("spot.obj", opts(Unit::In, UpAxis::Y)),
        ("cesium_milk_truck.glb", LoadOptions::default()),
        ("boombox.glb", opts(Unit::M, UpAxis::Y)),
        ("water_bottle.obj", opts(Unit::M, UpAxis::Y)),
        ("lantern.stl", opts(Unit::M, UpAxis::Y)),
        ("milk_carton_scan.ply", opts(Unit::M, UpAxis::Y)),
    ]
}
