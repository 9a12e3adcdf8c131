//! Benchmark of one relaxation tick (the default passes, then the push out of G) on the demo
//! camera's 2000-vertex sewn cover, and a whole uncovering test on it; the baseline is one pass
//! over the cloth's edges that only measures their strain, the least any tick must do.

use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::cloth::relax::{Hull, RelaxParams, relax};
use coverwright::cloth::uncover::{Uncover, UncoverParams};
use coverwright::cloth::{Cloth, SewnPiece};
use coverwright::cover::{self, CoverParams};
use coverwright::flatten::{FlattenOptions, extract_patch, flatten};
use coverwright::mesh::TriMesh;
use coverwright::segment::auto::{AutoOptions, auto_segment};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// The demo camera's sewn cover at `vertices`, its G, and its seams.
fn sewn_cover(vertices: usize) -> (Cloth, TriMesh, Vec<coverwright::segment::Seam>) {
    let camera = coverwright::mesh::demo::camera();
    let params = CoverParams {
        vertices,
        ..Default::default()
    };
    let geometry = cover::build(&camera.positions, &params).expect("cover");
    let segmentation = auto_segment(&geometry.target, &AutoOptions::default()).expect("patches");
    let patches = segmentation.patches(&geometry.target);
    let pieces: Vec<TriMesh> = patches
        .iter()
        .map(|p| extract_patch(&geometry.target, p).0)
        .collect();
    let flats: Vec<_> = pieces
        .iter()
        .map(|m| flatten(m, &FlattenOptions::default()).expect("flatten"))
        .collect();
    let sewn: Vec<SewnPiece> = (0..pieces.len())
        .map(|i| SewnPiece {
            faces: &patches[i].faces,
            local_faces: &pieces[i].faces,
            uv: &flats[i].uv,
        })
        .collect();
    let cloth = Cloth::sewn(&geometry.target, &sewn).expect("sewn");
    let seams = coverwright::segment::seams(&geometry.target, &segmentation);
    (cloth, geometry.guide.mesh, seams)
}

fn bench_tick(c: &mut Criterion) {
    let (cloth, guide, seams) = sewn_cover(2000);
    eprintln!("cloth: {} vertices", cloth.positions.len());
    let hull = Hull::new(&guide).expect("hull");
    let params = RelaxParams::default();
    let mut group = c.benchmark_group("relax_2000");
    group.bench_function("strain_pass_baseline", |b| {
        b.iter(|| black_box(&cloth).max_strain())
    });
    group.bench_function("tick", |b| {
        let (mut moving, mut witness) = (cloth.clone(), Vec::new());
        b.iter(|| {
            relax(&mut moving, &params);
            hull.push_out(&mut moving, &mut witness)
        })
    });
    group.bench_function("relax_only", |b| {
        let mut moving = cloth.clone();
        b.iter(|| relax(&mut moving, &params))
    });
    group.bench_function("collide_only", |b| {
        let (mut moving, mut witness) = (cloth.clone(), Vec::new());
        b.iter(|| hull.push_out(&mut moving, &mut witness))
    });
    // A whole uncovering test: every seam of the first patch open.
    let open: Vec<OpenSeam> = seams
        .iter()
        .filter(|s| s.patches.contains(&seams[0].patches[0]))
        .map(|s| OpenSeam {
            seam: s.id,
            fraction: 1.0,
        })
        .collect();
    let opening = Opening::from_seams(&cloth.positions, &seams, &open).expect("opening");
    let uncover_params = UncoverParams::default();
    group.sample_size(10);
    group.bench_function("uncover_one_patch_open", |b| {
        b.iter(|| {
            let mut moving = cloth.clone();
            let mut test = Uncover::new(&mut moving, &opening, &guide).expect("test");
            test.run(&mut moving, &hull, &uncover_params, &params)
                .expect("verdict")
        })
    });
    group.finish();
}

criterion_group!(benches, bench_tick);
criterion_main!(benches);
