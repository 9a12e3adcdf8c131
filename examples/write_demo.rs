//! Writes the built-in demo camera to `assets/camera.obj`, so the CLI can be tried on it.

fn main() -> std::io::Result<()> {
    coverwright::mesh::io::write_obj(
        std::path::Path::new("assets/camera.obj"),
        &coverwright::mesh::demo::camera(),
    )
}
