//! The ECS side without a window: an `App` with `MinimalPlugins`, stepped by hand. Flattening
//! runs in background tasks, every patch gets its pattern and one `FlattenFinished`, the frame
//! loop never waits, and a patch that is not a disk gets its reason instead of a pattern.

use crate::common::*;
use bevy::prelude::*;
use coverwright::cloth::relax::RelaxParams;
use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::flatten::{FlattenOptions, flatten};
use coverwright::mesh::TriMesh;
use coverwright::segment::PatchId;
use coverwright::segment::auto::{AutoOptions, auto_segment};
use coverwright::sim::SimPlugin;
use coverwright::sim::cloth::{ClothStats, CoverMesh, HullCollider, RelaxSettings};
use coverwright::sim::flattening::{
    FlattenFailed, FlattenFinished, FlattenRequest, FlattenTask, Flattened, PatchPiece,
    sew_printed, spawn_patches,
};

/// The messages seen so far.
#[derive(Resource, Default)]
struct Seen(Vec<FlattenFinished>);

fn collect(mut reader: MessageReader<FlattenFinished>, mut seen: ResMut<Seen>) {
    seen.0.extend(reader.read().cloned());
}

fn app() -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, SimPlugin))
        .init_resource::<Seen>()
        .add_systems(Last, collect);
    app
}

/// Steps `app` until `count` messages arrived (or a generous cap of frames passed).
fn run_until(app: &mut App, count: usize) {
    for _ in 0..20_000 {
        app.update();
        if app.world().resource::<Seen>().0.len() >= count {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    panic!(
        "only {} of {count} flattenings finished",
        app.world().resource::<Seen>().0.len()
    );
}

#[test]
fn patches_flatten_in_background_tasks_and_announce_it() {
    // Patches of about 1000 vertices: each takes milliseconds, far longer than a frame here.
    let params = CoverParams {
        vertices: 3000,
        ..Default::default()
    };
    let cover = cover::build(&box_points(Vec3::new(120.0, 60.0, 80.0), 2), &params)
        .unwrap()
        .target;
    let auto = AutoOptions {
        patches: 3,
        ..Default::default()
    };
    let segmentation = auto_segment(&cover, &auto).unwrap();
    let options = FlattenOptions::default();
    let mut app = app();
    let entities = {
        let world = app.world_mut();
        let mut commands = world.commands();
        let entities = spawn_patches(&mut commands, &cover, &segmentation, options);
        world.flush();
        entities
    };
    app.update();
    let pending = entities
        .iter()
        .filter(|&&e| app.world().entity(e).contains::<FlattenTask>())
        .count();
    assert!(pending > 0, "the first frame waited for the flattening");
    run_until(&mut app, entities.len());
    let seen = &app.world().resource::<Seen>().0;
    assert_eq!(seen.len(), entities.len());
    for &entity in &entities {
        assert_eq!(seen.iter().filter(|m| m.entity == entity).count(), 1);
        let e = app.world().entity(entity);
        let piece = e.get::<PatchPiece>().unwrap();
        let flat = &e.get::<Flattened>().expect("a pattern").0;
        // The same as flattening directly, bit for bit.
        let direct = flatten(&piece.mesh, &options).unwrap();
        assert_eq!(flat.uv, direct.uv);
        assert!(flat.report.min_ratio >= options.min_ratio);
        assert!(e.get::<FlattenRequest>().is_none());
    }
}

#[test]
fn a_patch_that_is_not_a_disk_gets_its_reason() {
    let closed = cover_of(&sphere_points(30.0, 400, 3), CoverKind::Wrapping);
    let mut app = app();
    let entity = app
        .world_mut()
        .spawn((
            PatchPiece::new(PatchId(7), Vec::new(), closed, Vec::new()),
            FlattenRequest(FlattenOptions::default()),
        ))
        .id();
    let empty = app
        .world_mut()
        .spawn((
            PatchPiece::new(PatchId(8), Vec::new(), TriMesh::default(), Vec::new()),
            FlattenRequest(FlattenOptions::default()),
        ))
        .id();
    run_until(&mut app, 2);
    let seen = &app.world().resource::<Seen>().0;
    for (entity, patch, reason) in [
        (entity, PatchId(7), "not a disk"),
        (empty, PatchId(8), "no triangles"),
    ] {
        let message = seen.iter().find(|m| m.entity == entity).unwrap();
        assert_eq!(message.patch, patch);
        assert!(message.error.as_deref().unwrap().contains(reason));
        let e = app.world().entity(entity);
        assert!(e.get::<Flattened>().is_none());
        let failed = e.get::<FlattenFailed>().unwrap();
        assert!(failed.reason.contains(reason));
        assert!(
            !failed.folded,
            "{reason} is not a pattern folding over itself"
        );
    }
}

#[test]
fn a_pattern_that_would_fold_is_refused_as_folded_so_the_window_offers_split() {
    // A cone draped in one patch: its shrink-free pattern would turn triangles over.
    let cover = cover_of(&cone_points(40.0, 120.0, 48), CoverKind::Draping);
    let auto = AutoOptions {
        patches: 1,
        ..Default::default()
    };
    let segmentation = auto_segment(&cover, &auto).unwrap();
    let mut app = app();
    let entities = {
        let world = app.world_mut();
        let mut commands = world.commands();
        let entities = spawn_patches(
            &mut commands,
            &cover,
            &segmentation,
            FlattenOptions::default(),
        );
        world.flush();
        entities
    };
    run_until(&mut app, entities.len());
    let failed = app
        .world()
        .entity(entities[0])
        .get::<FlattenFailed>()
        .expect("refused");
    assert!(failed.folded, "{}", failed.reason);
    assert!(failed.reason.contains("turned over"), "{}", failed.reason);
}

/// An app whose every update runs exactly one `FixedUpdate` tick.
fn ticking_app() -> App {
    let mut app = app();
    app.insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1));
    app
}

#[test]
fn the_sewn_cover_relaxes_tick_by_tick_with_settings_changed_live() {
    let geometry = cover::build(&sphere_points(50.0, 1500, 6), &CoverParams::default()).unwrap();
    let segmentation = auto_segment(&geometry.target, &AutoOptions::default()).unwrap();
    let mut app = ticking_app();
    {
        let world = app.world_mut();
        let mut commands = world.commands();
        spawn_patches(
            &mut commands,
            &geometry.target,
            &segmentation,
            FlattenOptions::default(),
        );
        world.flush();
    }
    let patches = segmentation.patches(&geometry.target).len();
    run_until(&mut app, patches);
    let mut query = app.world_mut().query::<(&PatchPiece, Option<&Flattened>)>();
    // Sewn as the window's preview sews it: the pieces as printed, before any opening.
    let (cloth, _) = sew_printed(
        &geometry.target,
        &segmentation.patches(&geometry.target),
        query.iter(app.world()),
        &coverwright::segment::seams(&geometry.target, &segmentation),
        &Default::default(),
        &coverwright::pattern::PatternOptions::default(),
        FlattenOptions::default().min_ratio,
    )
    .expect("every piece flattened")
    .expect("sewn");
    let start = cloth.positions.clone();
    let entity = app.world_mut().spawn(CoverMesh::new(cloth)).id();
    app.world_mut()
        .spawn(HullCollider::new(&geometry.guide.mesh).unwrap());
    // No passes: the cloth stays put, but the ticks count.
    app.insert_resource(RelaxSettings(RelaxParams {
        iterations: 0,
        ..Default::default()
    }));
    let ticks_before = app.world().resource::<ClothStats>().ticks;
    for _ in 0..5 {
        app.update();
    }
    let stats = *app.world().resource::<ClothStats>();
    assert_eq!(stats.ticks - ticks_before, 5, "one tick per update");
    assert_eq!(
        app.world()
            .get::<CoverMesh>(entity)
            .unwrap()
            .cloth
            .positions,
        start
    );
    // The default passes, switched on while it runs: the cloth moves, stays out of G and within
    // its stretch.
    app.insert_resource(RelaxSettings::default());
    for _ in 0..30 {
        app.update();
    }
    let cloth = &app.world().get::<CoverMesh>(entity).unwrap().cloth;
    assert_ne!(cloth.positions, start);
    assert!(cloth.positions.iter().all(|p| p.is_finite()));
    let stats = *app.world().resource::<ClothStats>();
    assert!(
        stats.max_strain <= RelaxParams::default().max_stretch + 0.01,
        "{}",
        stats.max_strain
    );
    let inside = cloth
        .positions
        .iter()
        .filter(|p| {
            winding_number(&geometry.guide.mesh, **p) > 0.5
                && distance_to_mesh(&geometry.guide.mesh, **p) > 1e-3
        })
        .count();
    assert_eq!(inside, 0);
}
