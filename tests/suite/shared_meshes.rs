//! Where the shared test meshes are and how to read each one (unit and up axis), for the
//! tests and the benchmarks alike.

use coverwright::mesh::io::{LoadOptions, Unit, UpAxis};
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Set (to anything) where the shared meshes must be there, as in CI: a test that would skip
/// them fails instead.
pub const REQUIRE: &str = "COVERWRIGHT_REQUIRE_SHARED_MESHES";

/// Tests (or benchmarks) that skipped the shared meshes so far in this run.
static SKIPPED: AtomicUsize = AtomicUsize::new(0);

/// The folder of meshes shared by the team, if this checkout has it. Where it is absent, says
/// so with the count of skips so far, on the terminal itself (a passing test's own output is
/// captured and never shown); panics instead where [`REQUIRE`] is set.
pub fn shared_meshes() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes");
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var_os(REQUIRE).is_none(),
        "{} is absent, and {REQUIRE} says the shared meshes must be tested here",
        dir.display()
    );
    let skipped = SKIPPED.fetch_add(1, Ordering::Relaxed) + 1;
    let _ = writeln!(
        std::io::stderr(),
        "skipping the shared meshes ({skipped} so far): {} is absent (it is not part of a fresh clone)",
        dir.display()
    );
    None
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
