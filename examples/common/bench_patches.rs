//! The patches the flattening benches and `examples/flatten_peer` time: automatic patches of
//! the demo camera's cover, picked by vertex count. No crate-internal paths, so a bench can
//! include this file too.

use coverwright::cover::{self, CoverParams};
use coverwright::flatten::extract_patch;
use coverwright::mesh::TriMesh;
use coverwright::segment::auto::{AutoOptions, auto_segment};

/// The automatic patch of the demo camera's cover whose vertex count is nearest `size`.
pub fn patch_near(size: usize, cover_vertices: usize, patches: usize) -> TriMesh {
    let camera = coverwright::mesh::demo::camera();
    let params = CoverParams {
        vertices: cover_vertices,
        ..Default::default()
    };
    let cover = cover::build(&camera.positions, &params)
        .expect("cover")
        .target;
    let auto = AutoOptions {
        patches,
        ..Default::default()
    };
    let segmentation = auto_segment(&cover, &auto).expect("segmentation");
    segmentation
        .patches(&cover)
        .iter()
        .map(|p| extract_patch(&cover, p).0)
        .min_by_key(|m| m.positions.len().abs_diff(size))
        .expect("a patch")
}

/// The benches' two patches by name: about 300 vertices (the paper's sizes) and about 5000.
pub fn bench_patches() -> [(&'static str, TriMesh); 2] {
    [
        ("300", patch_near(300, 1800, 6)),
        ("5000", patch_near(5000, 20000, 4)),
    ]
}
