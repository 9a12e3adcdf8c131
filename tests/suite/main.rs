//! Coverwright's integration tests, one binary (each test binary links the whole crate).

mod advisor;
#[path = "../../examples/common/bench_patches.rs"]
mod bench_patches;
mod cli;
mod cloth;
mod common;
mod cover;
mod document;
mod flatten;
mod fuzz_inputs;
mod layout;
mod loading;
mod openings;
mod pattern;
mod pipeline;
mod pull_out;
mod saving;
mod segment;
mod shapes;
mod shared_meshes;
mod sim;
mod uncover;
mod video;
