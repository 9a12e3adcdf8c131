//! Our flattening beside libigl's ARAP on the same patches: writes the flattening benches'
//! two patches as OBJ files into DIR and prints, per patch, the median time of our LSCM
//! baseline and of the shrink-free flattening at 0.94 and 1.0.
//!
//! `cargo run --release --example flatten_peer -- DIR [RUNS]`, then
//! `python3 benches/peers/libigl_arap.py DIR [RUNS]` times libigl on the same files (run both
//! back to back, so the machine is in the same state).

use coverwright::flatten::{FlattenOptions, Method, flatten};
use coverwright::mesh::io::write_obj;
use std::path::PathBuf;
use std::time::Instant;

#[path = "common/bench_patches.rs"]
mod bench_patches;

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().expect("usage: flatten_peer DIR [RUNS]"));
    let runs: usize = args.next().map_or(20, |r| r.parse().expect("RUNS"));
    assert!(runs > 0, "RUNS must be at least 1");
    std::fs::create_dir_all(&dir).expect("DIR");
    for (name, patch) in bench_patches::bench_patches() {
        let path = dir.join(format!("patch_{name}.obj"));
        write_obj(&path, &patch).expect("write");
        let mut line = format!("{} {} vertices:", path.display(), patch.positions.len());
        for (label, method, min_ratio) in [
            ("LSCM", Method::Lscm, 0.94),
            ("shrink-free 0.94", Method::ShrinkFree, 0.94),
            ("shrink-free 1.0", Method::ShrinkFree, 1.0),
        ] {
            let options = FlattenOptions {
                method,
                min_ratio,
                ..Default::default()
            };
            let mut times: Vec<f64> = (0..runs)
                .map(|_| {
                    let began = Instant::now();
                    flatten(&patch, &options).expect("flatten");
                    began.elapsed().as_secs_f64() * 1000.0
                })
                .collect();
            times.sort_by(f64::total_cmp);
            line += &format!(" {label} {:.2} ms", times[runs / 2]);
        }
        println!("{line}");
    }
}
