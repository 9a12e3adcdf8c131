//! Benchmarks of the sewn cover on the demo camera's 2000-vertex cover: one relaxation tick
//! (the default passes, each pushed out of G, as the ECS ticks), one tick of the uncovering
//! test, and whole tests (a large opening that comes off, a slit that is stuck, a flap that
//! comes off slowly, and the large opening run through the headless ECS), and the object
//! pulled out by hand through the large opening. The baseline is one pass over the cloth's edges that only measures their strain,
//! the least any tick must do.

use coverwright::cloth::Cloth;
use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::cloth::pull_out::{Holds, PullOut, PullParams};
use coverwright::cloth::relax::{Contact, Hull, RelaxParams, relax, relax_outside};
use coverwright::cloth::uncover::{Uncover, UncoverParams, Verdict, test_cover};
use coverwright::cover::{self, CoverParams};
use coverwright::flatten::{FlattenOptions, flatten_patches};
use coverwright::mesh::TriMesh;
use coverwright::segment::Seam;
use coverwright::segment::auto::{AutoOptions, auto_segment};
use coverwright::sim::uncover::{PREVIEW_TICKS, run_headless};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// The demo camera's sewn cover at `vertices`, its G, and its seams.
fn sewn_cover(vertices: usize) -> (Cloth, TriMesh, Vec<Seam>) {
    let camera = coverwright::mesh::demo::camera();
    let params = CoverParams {
        vertices,
        ..Default::default()
    };
    let geometry = cover::build(&camera.positions, &params).expect("cover");
    let segmentation = auto_segment(&geometry.target, &AutoOptions::default()).expect("patches");
    let patterns = flatten_patches(&geometry.target, &segmentation, &FlattenOptions::default())
        .expect("flatten");
    let cloth = Cloth::from_patterns(&geometry.target, &patterns).expect("sewn");
    let seams = coverwright::segment::seams(&geometry.target, &segmentation);
    (cloth, geometry.guide.mesh, seams)
}

fn bench_tick(c: &mut Criterion) {
    let (cloth, guide, seams) = sewn_cover(2000);
    eprintln!("cloth: {} vertices", cloth.positions.len());
    let hull = Hull::new(&guide).expect("hull");
    let params = RelaxParams::default();
    let uncover_params = UncoverParams::default();
    // Every seam of the first patch open (it comes off), and a tenth of one (stuck).
    let around: Vec<OpenSeam> = seams
        .iter()
        .filter(|s| s.patches.contains(&seams[0].patches[0]))
        .map(|s| OpenSeam::whole(s.id))
        .collect();
    let slit = [OpenSeam {
        fraction: 0.1,
        ..around[0]
    }];
    let opening =
        |open: &[OpenSeam]| Opening::from_seams(&cloth.positions, &seams, open).expect("opening");
    let (large, small) = (opening(&around), opening(&slit));
    let mut group = c.benchmark_group("relax_2000");
    group.bench_function("strain_pass_baseline", |b| {
        b.iter(|| black_box(&cloth).max_strain())
    });
    group.bench_function("tick", |b| {
        let (mut moving, mut witness) = (cloth.clone(), Contact::default());
        b.iter(|| relax_outside(&mut moving, &params, &hull, &mut witness))
    });
    group.bench_function("relax_only", |b| {
        let mut moving = cloth.clone();
        b.iter(|| relax(&mut moving, &params))
    });
    group.bench_function("collide_only", |b| {
        let (mut moving, mut witness) = (cloth.clone(), Contact::default());
        b.iter(|| hull.push_out(&mut moving, &mut witness))
    });
    group.bench_function("uncover_tick", |b| {
        let mut moving = cloth.clone();
        let limit = uncover_params.strain_limit(&params);
        let mut test = Uncover::new(&mut moving, &large, &guide, limit).expect("test");
        let mut witness = Contact::default();
        // Each tick advances a little further; keep the test from ending mid-measurement.
        let endless = UncoverParams {
            max_iterations: usize::MAX,
            stuck_window: usize::MAX,
            ..uncover_params
        };
        b.iter(|| {
            test.verdict = None;
            test.step(&mut moving, &hull, &mut witness, &endless, &params)
        })
    });
    group.sample_size(10);
    let whole = |opening: &Opening| {
        let mut moving = cloth.clone();
        let limit = uncover_params.strain_limit(&params);
        let mut test = Uncover::new(&mut moving, opening, &guide, limit).expect("test");
        test.run(
            &mut moving,
            &hull,
            &mut Contact::default(),
            &uncover_params,
            &params,
        )
        .expect("verdict")
    };
    group.bench_function("uncover_one_patch_open", |b| b.iter(|| whole(&large)));
    group.bench_function("uncover_slit", |b| b.iter(|| whole(&small)));
    // The same patch as a flap, hinged on its first seam: it comes off after some 50
    // iterations, most of the ticks spent waiting for the cloth to give.
    let flap = opening(&around[1..]);
    assert_eq!(whole(&flap), Verdict::Success, "the flap comes off");
    group.bench_function("uncover_flap", |b| b.iter(|| whole(&flap)));
    // What the window runs in the background whenever the opening changes.
    group.bench_function("background_test_one_patch_open", |b| {
        b.iter(|| {
            let test = test_cover(
                cloth.clone(),
                &guide,
                &large,
                PREVIEW_TICKS,
                &uncover_params,
                &params,
                |_| true,
            );
            test.expect("verdict").0.verdict
        })
    });
    // Pulled by hand out through the large opening, straight toward it, held farthest from it.
    let rim = large
        .edges
        .iter()
        .map(|&[a, _]| cloth.positions[a as usize]);
    let rim = rim.sum::<glam::Vec3>() / large.edges.len() as f32;
    let middle = guide.positions.iter().sum::<glam::Vec3>() / guide.positions.len() as f32;
    let target = (rim - middle).normalize() * 400.0;
    group.bench_function("pull_one_patch_open", |b| {
        b.iter(|| {
            let (mut moving, mut witness) = (cloth.clone(), Contact::default());
            let pull_params = PullParams::default();
            let mut pull = PullOut::new(
                &mut moving,
                &mut witness,
                &large,
                &guide,
                &Holds::Auto,
                &pull_params,
            )
            .expect("pull");
            pull.run_straight(
                &mut moving,
                &hull,
                &mut witness,
                target,
                &pull_params,
                &uncover_params,
                &params,
                |_, _| {},
            )
            .expect("pulled");
            pull.out_at_mm.expect("out")
        })
    });
    group.bench_function("uncover_one_patch_open_ecs", |b| {
        b.iter(|| {
            run_headless(
                cloth.clone(),
                &guide,
                large.clone(),
                0,
                uncover_params,
                params,
            )
            .expect("verdict")
        })
    });
    group.finish();
}

criterion_group!(benches, bench_tick);
criterion_main!(benches);
