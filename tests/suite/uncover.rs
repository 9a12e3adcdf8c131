//! The uncovering test as the window runs it (the headless ECS): large openings come off,
//! slits and openings too small to pass stay stuck, on generated shapes and the shared meshes;
//! the ECS gives the plain function's result bit for bit and announces it; pause and step.

use crate::common::*;
use crate::openings::{Sewn, Watched, sewn, whole};
use bevy::prelude::*;
use coverwright::cloth::Cloth;
use coverwright::cloth::opening::OpenSeam;
use coverwright::cloth::relax::{Contact, Hull, RelaxParams};
use coverwright::cloth::uncover::{Uncover, UncoverParams, Verdict, one_side, test_cover};
use coverwright::sim::SimPlugin;
use coverwright::sim::cloth::{CoverMesh, HullCollider, SimControl};
use coverwright::sim::uncover::{
    OpenCover, PREVIEW_TICKS, UncoverStuck, UncoverSucceeded, Uncovering, run_headless,
};

impl Sewn {
    /// The test as the window runs it (the headless ECS), to its verdict after `preview`
    /// relaxation ticks.
    fn test(&self, open: &[OpenSeam], preview: usize) -> (Uncover, Cloth) {
        let opening = self.opening(open);
        run_headless(
            self.cloth_for(&opening),
            &self.geometry.guide.mesh,
            opening,
            preview,
            UncoverParams::default(),
            RelaxParams::default(),
        )
        .unwrap()
    }

    /// The plain function, run to its verdict after `preview` relaxation ticks.
    fn plain(&self, open: &[OpenSeam], preview: usize) -> (Uncover, Cloth) {
        let opening = self.opening(open);
        test_cover(
            self.cloth_for(&opening),
            &self.geometry.guide.mesh,
            &opening,
            preview,
            &UncoverParams::default(),
            &RelaxParams::default(),
            |_| true,
        )
        .unwrap()
    }
}

/// What every finished test must show: no NaN, coverage that never rises by more than noise
/// (2% of G's vertices between iterations: rays along the opening's rim graze the cloth's
/// edge and flip with the slightest move), and, when it succeeded, a cloth that never
/// stretched past the limit: no tick moved the opening (seen from the positions, `watch`,
/// from [`Sewn::watched_as_users_get_it`]) while the strain recomputed from the cloth, judged
/// as the test's defaults judge it (all but the last percent of the edges), was past it.
fn check_sound(name: &str, test: &Uncover, cloth: &Cloth, watch: &[Watched]) {
    let noise = test.ray_count() / 50;
    assert!(
        cloth.positions.iter().all(|p| p.is_finite()),
        "{name}: NaN in the cloth"
    );
    for w in test.covered_history.windows(2) {
        assert!(
            w[1] <= w[0] + noise,
            "{name}: coverage rose: {:?}",
            test.covered_history
        );
    }
    if test.verdict == Some(Verdict::Success) {
        let limit = UncoverParams::default().strain_limit(&RelaxParams::default());
        let advances = watch.iter().filter(|w| w.advanced).count();
        assert!(advances > 0, "{name}: came out without the opening moving");
        for (tick, w) in watch.iter().enumerate() {
            assert!(
                !w.advanced || w.strain <= limit,
                "{name}: the opening moved at tick {tick} with the cloth stretched {:.4} \
                 (limit {limit})",
                w.strain
            );
        }
    }
}

/// The test of `open` as users get it, checked sound.
fn sound_verdict(name: &str, s: &Sewn, open: &[OpenSeam]) -> Uncover {
    let (test, cloth, watch) = s.watched_as_users_get_it(&s.opening(open));
    check_sound(name, &test, &cloth, &watch);
    test
}

#[test]
fn large_openings_come_off_and_slits_stay_stuck() {
    let cube = coverwright::mesh::demo::cuboid(Vec3::splat(-50.0), Vec3::splat(50.0)).positions;
    let shapes: [(&str, Vec<Vec3>, bool); 4] = [
        ("cube", cube, true),
        ("box", box_points(Vec3::new(120.0, 60.0, 80.0), 3), true),
        ("cylinder", cylinder_points(40.0, 100.0, 48), true),
        // A sphere's top patch is too small to pass its equator: half the seams instead.
        ("sphere", sphere_points(50.0, 1500, 4), false),
    ];
    for (name, points, top) in shapes {
        let s = sewn(&points);
        let large = if top { s.around_top() } else { s.half() };
        let test = sound_verdict(name, &s, &large);
        assert_eq!(
            test.verdict,
            Some(Verdict::Success),
            "{name}: covered {:?}",
            test.covered_history
        );
        let slit = sound_verdict(name, &s, &s.slit());
        assert!(
            matches!(slit.verdict, Some(Verdict::Stuck(_))),
            "{name}: a {:.0} mm slit let it out: covered {:?}",
            slit.opening_length_mm,
            slit.covered_history
        );
    }
}

#[test]
fn an_opening_too_small_to_pass_is_stuck() {
    // A cut of length L opens into a hole whose rim is 2 L long. Seams around the sphere's top
    // patch whose rim is shorter than the equator of G cannot pass over it without stretching
    // the cloth, so the test must not let the sphere out, however it pulls.
    let s = sewn(&sphere_points(50.0, 1500, 4));
    let equator = s
        .geometry
        .guide
        .mesh
        .positions
        .iter()
        .map(|p| Vec2::new(p.x, p.z).length())
        .fold(0.0f32, f32::max)
        * std::f32::consts::TAU;
    let mut open = Vec::new();
    for seam in s.around_top() {
        let mut more = open.clone();
        more.push(seam);
        if 2.0 * s.opening(&more).length_mm >= 0.9 * equator {
            break;
        }
        open = more;
    }
    assert!(
        !open.is_empty(),
        "one seam of the top patch is already too long"
    );
    let test = sound_verdict("sphere", &s, &open);
    assert!(
        matches!(test.verdict, Some(Verdict::Stuck(_))),
        "a {:.0} mm cut (a {:.0} mm rim) passed a {equator:.0} mm equator: covered {:?}",
        test.opening_length_mm,
        2.0 * test.opening_length_mm,
        test.covered_history
    );
}

/// Every row of the README's uncovering table, as users get the test: the opening has the
/// length the row gives, the verdict, the iterations and ticks, the covered counts and the
/// judged strain (all but the time). The demo camera's rows always; the shared meshes' where
/// this checkout has them.
#[test]
fn every_row_of_the_readme_uncovering_table_holds() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let openings: std::collections::HashMap<&str, crate::openings::PickOpening> =
        crate::openings::TABLE_OPENINGS.into_iter().collect();
    // Rows: | model | opening | length (mm) | verdict | iterations | ...
    let mut rows: Vec<(String, Vec<String>)> = Vec::new();
    for line in readme.lines() {
        let cells: Vec<String> = line.split('|').map(|c| c.trim().to_string()).collect();
        if cells.len() == 11 && openings.contains_key(cells[2].as_str()) {
            match rows.last_mut() {
                Some((model, more)) if *model == cells[1] => more.push(line.to_string()),
                _ => rows.push((cells[1].clone(), vec![line.to_string()])),
            }
        }
    }
    let (mut checked, mut failures) = (0, Vec::new());
    for (model, lines) in &rows {
        let Some(points) = named_model(model) else {
            continue;
        };
        let s = sewn(&points);
        for line in lines {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let name = format!("{model}, {}", cells[2]);
            let opening = s.opening(&openings[cells[2]](&s));
            let test = sound_verdict(&name, &s, &openings[cells[2]](&s));
            let measured = crate::openings::table_cells(&opening, &test);
            if measured[..] != cells[3..9] {
                failures.push(format!(
                    "{name}: {} (the README: {})",
                    measured.join(" | "),
                    cells[3..9].join(" | ")
                ));
            }
            checked += 1;
        }
    }
    assert!(checked >= 4, "only {checked} rows of the table were found");
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn one_side_finds_a_way_out_where_the_mean_does_not() {
    // A cap left over the +x end of a box, with more of its top covered than its bottom: the
    // mean leans up, the bottom's normal is past 90 degrees from it, yet +x clears them all.
    let mut cap = vec![Vec3::X; 10];
    cap.extend([Vec3::Y; 30]);
    cap.extend([Vec3::NEG_Y; 5]);
    cap.extend([Vec3::Z, Vec3::NEG_Z]);
    let mean = cap.iter().sum::<Vec3>().normalize();
    assert!(
        Vec3::NEG_Y.dot(mean) < -0.09,
        "the mean alone would say stuck"
    );
    assert!(one_side(&cap, 0.05));
    // Every direction covered: no way out.
    let all = [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::NEG_Z,
    ];
    assert!(!one_side(&all, 0.09));
    // A band around the equator, however the mean falls: no way out either.
    let band: Vec<Vec3> = (0..36)
        .map(|i| {
            let t = i as f32 * std::f32::consts::TAU / 36.0;
            Vec3::new(t.cos(), 0.0, t.sin())
        })
        .collect();
    assert!(!one_side(&band, 0.09));
    assert!(one_side(&[], 0.0), "nothing covered: it is out");
}

#[test]
fn the_ecs_gives_the_plain_verdict_bit_for_bit() {
    let cube = coverwright::mesh::demo::cuboid(Vec3::splat(-50.0), Vec3::splat(50.0)).positions;
    let s = sewn(&cube);
    // Cut at once, and after the relaxation the window runs first (as the background test
    // runs it).
    for (open, preview) in [
        (s.around_top(), 0),
        (s.slit(), 0),
        (s.around_top(), PREVIEW_TICKS),
    ] {
        let (plain, plain_cloth) = s.plain(&open, preview);
        let (ecs, ecs_cloth) = s.test(&open, preview);
        assert_eq!(ecs.verdict, plain.verdict);
        assert_eq!(ecs.covered_history, plain.covered_history);
        assert_eq!(ecs.strain_history, plain.strain_history);
        assert_eq!(ecs_cloth, plain_cloth);
        // And again: the same input, the same result.
        let (again, again_cloth) = s.test(&open, preview);
        assert_eq!(again.covered_history, plain.covered_history);
        assert_eq!(again_cloth, plain_cloth);
    }
}

/// The verdict messages seen so far.
#[derive(Resource, Default)]
struct Verdicts(Vec<(Entity, Verdict)>);

fn collect(
    mut succeeded: MessageReader<UncoverSucceeded>,
    mut stuck: MessageReader<UncoverStuck>,
    mut seen: ResMut<Verdicts>,
) {
    let ok = succeeded.read().map(|m| (m.entity, Verdict::Success));
    let stuck = stuck.read().map(|m| (m.entity, Verdict::Stuck(m.reason)));
    let all: Vec<_> = ok.chain(stuck).collect();
    seen.0.extend(all);
}

#[test]
fn the_verdict_is_announced_once_and_pause_holds_the_test() {
    let cube = coverwright::mesh::demo::cuboid(Vec3::splat(-50.0), Vec3::splat(50.0)).positions;
    let s = sewn(&cube);
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, SimPlugin))
        .insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1))
        .init_resource::<Verdicts>()
        .add_systems(Last, collect);
    app.world_mut()
        .spawn(HullCollider::new(&s.geometry.guide.mesh).unwrap());
    let cover = app
        .world_mut()
        .spawn((
            CoverMesh::new(s.cloth.clone()),
            OpenCover::now(s.opening(&s.slit())),
        ))
        .id();
    let ticks = |app: &App| app.world().get::<Uncovering>(cover).map(|t| t.0.ticks);
    while ticks(&app).is_none() {
        app.update();
    }
    assert_eq!(
        ticks(&app),
        Some(1),
        "the test starts in the tick the opening arrives"
    );
    // Paused, nothing moves; a single step runs exactly one tick.
    app.world_mut().resource_mut::<SimControl>().paused = true;
    let before = app.world().get::<CoverMesh>(cover).unwrap().cloth.clone();
    for _ in 0..5 {
        app.update();
    }
    assert_eq!(ticks(&app), Some(1));
    assert_eq!(app.world().get::<CoverMesh>(cover).unwrap().cloth, before);
    app.world_mut().resource_mut::<SimControl>().steps = 1;
    app.update();
    app.update();
    assert_eq!(ticks(&app), Some(2));
    app.world_mut().resource_mut::<SimControl>().paused = false;
    for _ in 0..2000 {
        app.update();
        if !app.world().resource::<Verdicts>().0.is_empty() {
            break;
        }
    }
    for _ in 0..10 {
        app.update();
    }
    let seen = &app.world().resource::<Verdicts>().0;
    assert_eq!(seen.len(), 1, "one message per verdict: {seen:?}");
    assert_eq!(seen[0].0, cover);
    assert!(matches!(seen[0].1, Verdict::Stuck(_)));
    let test = &app.world().get::<Uncovering>(cover).unwrap().0;
    assert_eq!(Some(seen[0].1), test.verdict);
}

#[test]
fn a_background_test_stops_when_told() {
    let cube = coverwright::mesh::demo::cuboid(Vec3::splat(-50.0), Vec3::splat(50.0)).positions;
    let s = sewn(&cube);
    let (test, _) = test_cover(
        s.cloth.clone(),
        &s.geometry.guide.mesh,
        &s.opening(&s.slit()),
        PREVIEW_TICKS,
        &UncoverParams::default(),
        &RelaxParams::default(),
        |test| test.ticks < 5,
    )
    .unwrap();
    assert_eq!(test.verdict, None, "stopped before its verdict");
    assert_eq!(test.ticks, 5);
}

#[test]
fn every_test_preset_agrees_on_the_clear_cases() {
    use coverwright::cloth::uncover::TEST_PRESETS;
    assert_eq!(UncoverParams::default(), UncoverParams::STANDARD);
    let cube = coverwright::mesh::demo::cuboid(Vec3::splat(-50.0), Vec3::splat(50.0)).positions;
    let s = sewn(&cube);
    for (name, params) in TEST_PRESETS {
        let verdict = |open: &[OpenSeam]| {
            let guide = &s.geometry.guide.mesh;
            let relax = RelaxParams::default();
            let run = test_cover(
                s.cloth.clone(),
                guide,
                &s.opening(open),
                PREVIEW_TICKS,
                &params,
                &relax,
                |_| true,
            );
            run.unwrap().0.verdict
        };
        assert_eq!(verdict(&s.around_top()), Some(Verdict::Success), "{name}");
        assert!(
            matches!(verdict(&s.slit()), Some(Verdict::Stuck(_))),
            "{name}"
        );
    }
}

/// A headless app with the cube's hull and its cloth, `open` cut at once and the uncovering
/// test started on it (none: the preview), and the cloth vertex lowest on the cover grabbed
/// and pulled `pull` mm straight down, the cloth within `reach` mm of it following.
fn pulled_by_hand(s: &Sewn, open: Option<&[OpenSeam]>, pull: f32, reach: f32) -> (App, Entity) {
    use coverwright::cloth::pull::Grab;
    use coverwright::sim::cloth::Grabbed;
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, SimPlugin))
        .insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1));
    app.world_mut()
        .spawn(HullCollider::new(&s.geometry.guide.mesh).unwrap());
    let cover = app.world_mut().spawn(CoverMesh::new(s.cloth.clone())).id();
    if let Some(open) = open {
        let cut = OpenCover::now(s.opening(open));
        app.world_mut().entity_mut(cover).insert(cut);
    }
    app.update();
    app.update(); // the cut, if any
    let cloth = &app.world().get::<CoverMesh>(cover).unwrap().cloth;
    let lowest = (0..cloth.positions.len() as u32)
        .min_by(|&a, &b| {
            cloth.positions[a as usize]
                .y
                .total_cmp(&cloth.positions[b as usize].y)
        })
        .unwrap();
    let mut grab = Grab::new(cloth, lowest, reach);
    grab.target -= Vec3::Y * pull;
    app.world_mut().entity_mut(cover).insert(Grabbed(grab));
    (app, cover)
}

#[test]
fn a_grabbed_cloth_follows_the_hand_and_resists_it() {
    let cube = coverwright::mesh::demo::cuboid(Vec3::splat(-50.0), Vec3::splat(50.0)).positions;
    let s = sewn(&cube);
    let (mut app, cover) = pulled_by_hand(&s, None, 60.0, 40.0);
    let grabbed = |app: &App| {
        let world = app.world();
        let vertex = world
            .get::<coverwright::sim::cloth::Grabbed>(cover)
            .unwrap()
            .0
            .vertex;
        world.get::<CoverMesh>(cover).unwrap().cloth.positions[vertex as usize]
    };
    let start = grabbed(&app);
    for _ in 0..120 {
        app.update();
    }
    let moved = start.y - grabbed(&app).y;
    let cloth = &app.world().get::<CoverMesh>(cover).unwrap().cloth;
    let limit = UncoverParams::default().strain_limit(&RelaxParams::default());
    assert!(moved > 3.0, "the cloth follows: moved {moved:.1} mm");
    assert!(
        moved < 40.0,
        "the sewn cover holds it back: moved {moved:.1} mm of 60"
    );
    assert!(
        cloth.max_strain() <= limit + 0.02,
        "torn: {}",
        cloth.max_strain()
    );
}

#[test]
fn a_hand_pulling_during_the_test_leaves_its_verdicts() {
    let cube = coverwright::mesh::demo::cuboid(Vec3::splat(-50.0), Vec3::splat(50.0)).positions;
    let s = sewn(&cube);
    for (open, comes_out) in [(s.around_top(), true), (s.slit(), false)] {
        let (mut app, cover) = pulled_by_hand(&s, Some(&open), 200.0, 60.0);
        let mut verdict = None;
        for _ in 0..3000 {
            app.update();
            verdict = app
                .world()
                .get::<Uncovering>(cover)
                .and_then(|t| t.0.verdict);
            if verdict.is_some() {
                break;
            }
        }
        assert_eq!(verdict == Some(Verdict::Success), comes_out, "{verdict:?}");
        assert!(verdict.is_some(), "no verdict while pulled");
    }
}

/// A tablet 250 x 175 x 8 mm: thinner than the cover's edges (about 10 mm at 1000 vertices).
fn tablet() -> Sewn {
    sewn(&box_points(Vec3::new(250.0, 8.0, 175.0), 11))
}

#[test]
fn a_vertex_pushed_through_a_thin_object_comes_back_on_its_own_side() {
    use coverwright::cloth::relax::{Contact, Hull};
    let s = tablet();
    let g = &s.geometry.guide.mesh;
    let hull = Hull::new(g).unwrap();
    let mut cloth = s.cloth.clone();
    let mut contact = Contact::default();
    hull.push_out(&mut cloth, &mut contact);
    // The cloth vertex over the middle of the top face, moved 6 mm down: through the top
    // face and past the middle of the 8 mm slab, nearer the bottom face than the top.
    let top = over_the_middle_of_the_top(&cloth.positions);
    let start = cloth.positions[top];
    // Down and 3 mm sideways: it enters the top a quarter of the way along, then slides.
    let through = start + Vec3::new(3.0, -8.0, 0.0);
    cloth.positions[top] = through;
    hull.push_out(&mut cloth, &mut contact);
    let back = cloth.positions[top];
    assert!(
        back.y > 3.9,
        "a vertex that went in through the top came out at y = {:.2} (from {start}, pushed to {through})",
        back.y
    );
    assert!(
        back.x - start.x > 2.5,
        "it slides over the top by what is left of its move: {start} -> {back}"
    );
}

#[test]
fn no_cloth_vertex_crosses_a_thin_object_during_a_test() {
    use coverwright::cloth::relax::{Contact, Hull};
    let s = tablet();
    let g = &s.geometry.guide.mesh;
    let normals = g.face_normals();
    let hull = Hull::new(g).unwrap();
    let (relax, params) = (RelaxParams::default(), UncoverParams::default());
    let mut cloth = s.cloth.clone();
    let mut contact = Contact::default();
    for _ in 0..PREVIEW_TICKS {
        coverwright::cloth::relax::relax_outside(&mut cloth, &relax, &hull, &mut contact);
    }
    for (what, open) in [("a slit", s.slit()), ("the top patch", s.around_top())] {
        let mut cloth = cloth.clone();
        let mut contact = contact.clone();
        let mut test = Uncover::new(
            &mut cloth,
            &s.opening(&open),
            g,
            UncoverParams::default().strain_limit(&RelaxParams::default()),
        )
        .unwrap();
        contact.follow_cut(&test.origin);
        let mut before = cloth.positions.clone();
        // Every tick, recomputed from the positions: no vertex inside G, and no vertex's way
        // from the last tick passes deep through it (1.5 mm: a slide over a corner cuts it by
        // well under that; a hop through the 8 mm slab goes 4 mm deep).
        loop {
            let verdict = test
                .step(&mut cloth, &hull, &mut contact, &params, &relax)
                .unwrap();
            // Both ends outside: a way shorter than 2.9 mm can reach no deeper than half it.
            let all = vec![true; cloth.positions.len()];
            let at = format!("{what}, tick {}", test.ticks);
            let ways = (&before[..], &cloth.positions[..]);
            assert_kept_out(g, &normals, ways, &all, 2.9, &at);
            before.clone_from(&cloth.positions);
            if verdict.is_some() {
                break;
            }
        }
        if what == "a slit" {
            assert!(
                matches!(test.verdict, Some(Verdict::Stuck(_))),
                "a slit let the tablet out: {:?} after {} iterations, covered {:?}, {} mm",
                test.verdict,
                test.iterations(),
                test.covered_history,
                test.opening_length_mm
            );
        }
    }
}

#[test]
fn a_cloth_gone_non_finite_fails_the_test_instead_of_passing_it() {
    use coverwright::cloth::uncover::UncoverError;
    let cube = coverwright::mesh::demo::cuboid(Vec3::splat(-50.0), Vec3::splat(50.0)).positions;
    let s = sewn(&cube);
    // A cloth whose every vertex is NaN covers nothing and stretches by nothing a comparison
    // can see: judged as it came, it would "come out".
    let mut broken = s.cloth.clone();
    broken.positions.iter_mut().for_each(|p| *p = Vec3::NAN);
    let plain = test_cover(
        broken.clone(),
        &s.geometry.guide.mesh,
        &s.opening(&s.around_top()),
        0,
        &UncoverParams::default(),
        &RelaxParams::default(),
        |_| true,
    );
    assert!(
        matches!(plain, Err(UncoverError::NonFinite { .. })),
        "{:?}",
        plain.map(|(t, _)| t.verdict)
    );
    // Gone non-finite after the cut, checked every tick.
    {
        use coverwright::cloth::relax::{Contact, Hull};
        let (relax, params) = (RelaxParams::default(), UncoverParams::default());
        let hull = Hull::new(&s.geometry.guide.mesh).unwrap();
        let (mut cloth, mut contact) = (s.cloth.clone(), Contact::default());
        let opening = s.opening(&s.slit());
        let limit = params.strain_limit(&relax);
        let mut test = Uncover::new(&mut cloth, &opening, &s.geometry.guide.mesh, limit).unwrap();
        for _ in 0..3 {
            test.step(&mut cloth, &hull, &mut contact, &params, &relax)
                .unwrap();
        }
        cloth.positions[7] = Vec3::NAN;
        let blown = test.step(&mut cloth, &hull, &mut contact, &params, &relax);
        assert!(
            matches!(blown, Err(UncoverError::NonFinite { tick: 4, .. })),
            "{blown:?}"
        );
    }
    // Blown up in the relaxation before the cut (a stiffness no cloth has), or judged
    // against a NaN limit, in the ECS as the window and the CLI run it: an error too.
    for relax in [
        RelaxParams {
            stiffness: 1e30,
            ..RelaxParams::default()
        },
        RelaxParams {
            max_stretch: f32::NAN,
            ..RelaxParams::default()
        },
    ] {
        let ecs = run_headless(
            s.cloth.clone(),
            &s.geometry.guide.mesh,
            s.opening(&s.around_top()),
            PREVIEW_TICKS,
            UncoverParams::default(),
            relax,
        );
        match ecs {
            Err(e) => assert!(e.contains("non-finite"), "{e}"),
            Ok((test, _)) => panic!("{relax:?} gave a verdict: {:?}", test.verdict),
        }
    }
}

#[test]
fn sphere_box_and_cylinder_come_out_of_a_slit_only_past_the_critical_length() {
    // A loop passes a convex body only if it is as long as the body's smallest girth; a slit
    // of length L opens a loop of 2 L, stretchable by the test's limit. The verdict must not
    // let the body out below critical / (1 + limit), and must at 1.25 x critical and above,
    // as users get the test (60 ticks before the cut), with the slit the calibration cuts.
    use coverwright::cover::girth::smallest_girth;
    let limit = UncoverParams::default().strain_limit(&RelaxParams::default());
    for (name, points) in [
        ("sphere", sphere_points(50.0, 1500, 4)),
        ("box", box_points(Vec3::new(120.0, 60.0, 80.0), 3)),
        ("cylinder", cylinder_points(40.0, 100.0, 48)),
    ] {
        let s = sewn(&points);
        let g = &s.geometry.guide.mesh.positions;
        let girth = smallest_girth(g).unwrap();
        let critical = 0.5 * girth.perimeter_mm;
        for ratio in [0.8, 1.3, 1.6] {
            let opening = crate::openings::slit_across_end(
                &s.geometry.target,
                g,
                girth.direction,
                ratio * critical,
            );
            let real = opening.length_mm / critical;
            let test = s.test_as_users_get_it(&opening);
            let out = test.verdict == Some(Verdict::Success);
            let (short, long) = (real < 1.0 / (1.0 + limit), real >= 1.25);
            assert!(
                short || long,
                "{name}: a slit of {real:.2} x critical tests nothing"
            );
            if short {
                assert!(!out, "{name}: a slit of {real:.2} x critical let it out");
            }
            if long {
                assert!(
                    out,
                    "{name}: a slit of {real:.2} x critical kept it in: {:?}",
                    test.verdict
                );
            }
        }
    }
}

#[test]
fn zippers_of_whole_seams_well_past_the_girth_come_out() {
    // Three zippers of the calibration's random sweep (seed 1) whose loop is at least 1.25
    // times the smallest girth, each a path of four seams: with the stretch judged by the one
    // most stretched edge and the drag reaching 0.3 of the cover, the sweep called all three
    // stuck (and this test is red so).
    use coverwright::cover::girth::smallest_girth;
    let path = |seams: &[u32]| -> Vec<OpenSeam> {
        let id = |&seam: &u32| OpenSeam::whole(coverwright::segment::SeamId(seam));
        seams.iter().map(id).collect()
    };
    for (name, points, seams) in [
        (
            "box",
            box_points(Vec3::new(120.0, 60.0, 80.0), 3),
            [4, 0, 7, 3],
        ),
        (
            "tall cylinder",
            cylinder_points(40.0, 100.0, 48),
            [7, 8, 5, 9],
        ),
        (
            "flat cylinder",
            cylinder_points(60.0, 40.0, 64),
            [3, 1, 6, 2],
        ),
    ] {
        let s = sewn(&points);
        let girth = smallest_girth(&s.geometry.guide.mesh.positions).unwrap();
        let open = path(&seams);
        let opening = s.opening(&open);
        let loop_mm: f32 = opening
            .edges
            .iter()
            .map(|&[a, b]| {
                let p = &s.geometry.target.positions;
                2.0 * p[a as usize].distance(p[b as usize])
            })
            .sum();
        assert!(
            loop_mm >= 1.25 * girth.perimeter_mm,
            "{name}: seams {seams:?} open a loop of only {:.2} girths",
            loop_mm / girth.perimeter_mm
        );
        let test = sound_verdict(name, &s, &open);
        assert_eq!(
            test.verdict,
            Some(Verdict::Success),
            "{name}: seams {seams:?}, a loop of {:.2} girths: covered {:?}",
            loop_mm / girth.perimeter_mm,
            test.covered_history
        );
    }
}

#[test]
fn a_cloth_just_cut_still_pushes_its_vertices_back_their_own_way() {
    use coverwright::cloth::relax::{Contact, Hull, relax_outside};
    let s = tablet();
    let g = &s.geometry.guide.mesh;
    let hull = Hull::new(g).unwrap();
    let (mut cloth, mut contact) = (s.cloth.clone(), Contact::default());
    for _ in 0..PREVIEW_TICKS {
        relax_outside(&mut cloth, &RelaxParams::default(), &hull, &mut contact);
    }
    let sewn_vertices = cloth.positions.len();
    // A slit 100 mm long across the middle of the top face.
    let slit = crate::openings::slit(&s.geometry.target, Vec3::ZERO, Vec3::Y, Vec3::X, 100.0);
    let test = Uncover::new(
        &mut cloth,
        &slit,
        g,
        UncoverParams::default().strain_limit(&RelaxParams::default()),
    )
    .unwrap();
    contact.follow_cut(&test.origin);
    // Every copy the cut made on the top or bottom face, moved through the slab to 2 mm past
    // its middle (as a first drag after the cut could), must come back on its own side.
    let copies: Vec<usize> = (sewn_vertices..cloth.positions.len())
        .filter(|&v| {
            let p = cloth.positions[v];
            p.y.abs() > 3.5 && p.x.abs() < 115.0 && p.z.abs() < 78.0
        })
        .collect();
    assert!(
        !copies.is_empty(),
        "the cut made copies on the slab's faces"
    );
    let sides: Vec<f32> = copies
        .iter()
        .map(|&v| cloth.positions[v].y.signum())
        .collect();
    for (&v, &side) in copies.iter().zip(&sides) {
        cloth.positions[v].y = -2.0 * side;
    }
    hull.push_out(&mut cloth, &mut contact);
    for (&v, &side) in copies.iter().zip(&sides) {
        assert!(
            cloth.positions[v].y * side > 3.9,
            "copy {v} of cover vertex {} came out at {} on the far side",
            test.origin[v],
            cloth.positions[v]
        );
    }
}

#[test]
fn a_patch_whose_seams_are_all_open_falls_away() {
    let s = sewn(&box_points(Vec3::new(120.0, 60.0, 80.0), 3));
    let opening = s.opening(&s.around_top());
    // Recomputed from the sewn cloth: the pieces whose every edge to another piece is open.
    let mut across = std::collections::HashMap::<[u32; 2], Vec<u32>>::new();
    for (face, &piece) in s.cloth.faces.iter().zip(&s.cloth.piece) {
        for k in 0..3 {
            let edge = coverwright::mesh::sorted_edge(face[k], face[(k + 1) % 3]);
            across.entry(edge).or_default().push(piece);
        }
    }
    let mut sewn_shut = std::collections::HashSet::new();
    for (edge, pieces) in &across {
        if pieces.len() == 2 && pieces[0] != pieces[1] && !opening.edges.contains(edge) {
            sewn_shut.extend(pieces.iter().copied());
        }
    }
    let loose: Vec<u32> = (0..s.cloth.piece.iter().max().unwrap() + 1)
        .filter(|p| !sewn_shut.contains(p))
        .collect();
    assert_eq!(
        loose.len(),
        1,
        "opening every seam of the top patch frees it"
    );
    let mut cloth = s.cloth.clone();
    let limit = UncoverParams::default().strain_limit(&RelaxParams::default());
    let test = Uncover::new(&mut cloth, &opening, &s.geometry.guide.mesh, limit).unwrap();
    let loose_faces = s.cloth.piece.iter().filter(|p| loose.contains(p)).count();
    assert_eq!(cloth.faces.len(), s.cloth.faces.len() - loose_faces);
    assert!(cloth.piece.iter().all(|p| !loose.contains(p)));
    for (k, &f) in test.face_origin.iter().enumerate() {
        assert_eq!(cloth.piece[k], s.cloth.piece[f as usize]);
    }
}

#[test]
fn no_zipper_shorter_than_the_girth_lets_a_thin_plate_out() {
    // A loop passes a convex body only if it is at least the body's smallest girth. On a
    // plate 12 mm thick the cloth's edges can cut the rim's corners (it is kept out of G at
    // its vertices only), so the cloth alone once let the plate out of a rim seam whose loop,
    // stretched by the fabric's 5%, was 2% short of the girth.
    use coverwright::cover::girth::smallest_girth;
    let s = sewn(&box_points(Vec3::new(150.0, 12.0, 100.0), 9));
    let girth = smallest_girth(&s.geometry.guide.mesh.positions).unwrap();
    let stretch = 1.0 + RelaxParams::default().max_stretch;
    let mut tried = 0;
    for seam in &s.seams {
        let opening = s.opening(&[whole(seam)]);
        if 2.0 * opening.length_mm * stretch >= girth.perimeter_mm {
            continue;
        }
        tried += 1;
        let test = s.test_as_users_get_it(&opening);
        assert_ne!(
            test.verdict,
            Some(Verdict::Success),
            "seam {} ({:.0} mm, girth {:.0} mm) let the plate out",
            seam.id.0,
            opening.length_mm,
            girth.perimeter_mm
        );
    }
    assert!(tried >= 4, "only {tried} seams are short enough to test");
}

/// The demo's top patch as a flap (hinged on its first seam), cut open for a test with the
/// defaults: the cover, the cut cloth, the test, G's hull and the hull's memory of the cloth.
fn demo_flap() -> (Sewn, Cloth, Uncover, Hull, Contact) {
    let s = sewn(&coverwright::mesh::demo::camera().positions);
    let g = &s.geometry.guide.mesh;
    let flap = s.opening(&s.around_top()[1..]);
    let mut cloth = s.cloth_for(&flap);
    let limit = UncoverParams::default().strain_limit(&RelaxParams::default());
    let test = Uncover::new(&mut cloth, &flap, g, limit).unwrap();
    let hull = Hull::new(g).unwrap();
    (s, cloth, test, hull, Contact::default())
}

/// The coverage rays' surface of the cloth is refitted tick by tick rather than built again:
/// what it finds covered is what a surface built afresh from the moved cloth finds, at every
/// tick of a test in which the cloth moves far (the top patch as a flap, hinged on one seam).
#[test]
fn a_refitted_cloth_covers_what_a_fresh_one_does() {
    use coverwright::cloth::uncover::Coverage;
    let (s, mut cloth, mut test, hull, mut contact) = demo_flap();
    let g = &s.geometry.guide.mesh;
    let (params, relaxation) = (UncoverParams::default(), RelaxParams::default());
    let mean_edge = cloth.mean_rest_edge();
    let mut kept = Coverage::new(g, mean_edge).unwrap();
    let start = cloth.positions.clone();
    let mut ticks = 0;
    for tick in 1..=40 {
        let verdict = test.step(&mut cloth, &hull, &mut contact, &params, &relaxation);
        ticks = tick;
        let fresh = Coverage::new(g, mean_edge)
            .unwrap()
            .covered(&cloth)
            .unwrap();
        let refitted = kept.covered(&cloth).unwrap();
        assert!(
            refitted == fresh,
            "tick {ticks}: {} vertices covered, {} by a surface built afresh",
            refitted.len(),
            fresh.len()
        );
        if verdict.unwrap().is_some() {
            break;
        }
    }
    let moved = start
        .iter()
        .zip(&cloth.positions)
        .map(|(a, b)| a.distance(*b));
    let farthest = moved.fold(0.0, f32::max);
    assert!(
        farthest > 2.0 * mean_edge,
        "the cloth moved {farthest:.1} mm in {ticks} ticks: too little to test a refit"
    );
}

/// The drag carries the opening's moves into the cloth smoothly, fading with the distance: on
/// the demo's flap (the patch around the top hinged on one seam, whose corners a
/// nearest-vertex rule tore: neighbours there followed opening vertices moving different
/// ways), the first advance's field changes little across any edge three edges or more from
/// the opening, moves the cloth next to the opening along with it by most of what the opening
/// moved, and the cloth a reach from it (in a straight line) by little.
#[test]
fn the_drag_moves_the_cloth_smoothly_fading_with_the_distance() {
    use coverwright::cloth::relax::relax_outside;
    let (_, mut cloth, mut test, hull, mut contact) = demo_flap();
    let (params, relaxation) = (UncoverParams::default(), RelaxParams::default());
    // The first tick that moves the opening (the cloth just cut may wait to give first).
    let (before, advanced) = loop {
        let before = cloth.positions.clone();
        test.advance_opening(&mut cloth, &hull, &params);
        if cloth.positions != before {
            break (before, cloth.positions.clone());
        }
        relax_outside(&mut cloth, &relaxation, &hull, &mut contact);
        assert!(test.ticks < 30, "the opening never moved");
        test.detect(&cloth, &params, &relaxation).unwrap();
    };
    test.drag(&mut cloth, &params);
    let on_opening: Vec<bool> = (0..cloth.positions.len() as u32)
        .map(|v| test.opening_vertices.contains(&v))
        .collect();
    let moved = |v: usize| cloth.positions[v] - before[v];
    let step = test
        .opening_vertices
        .iter()
        .map(|&v| (advanced[v as usize] - before[v as usize]).length())
        .fold(0.0, f32::max);
    assert!(
        step > 0.1 * cloth.mean_rest_edge(),
        "the opening did not move ({step} mm)"
    );
    // Per cloth vertex, how far it lies from the opening, in mean edges.
    let edge = cloth.mean_rest_edge();
    let from_opening: Vec<f32> = before
        .iter()
        .map(|&p| {
            let d = test
                .opening_vertices
                .iter()
                .map(|&o| before[o as usize].distance(p));
            d.fold(f32::INFINITY, f32::min) / edge
        })
        .collect();
    // The largest jump across an edge three edges or more from the opening; and how much of
    // the move of an opening vertex its free neighbours follow, along it (so a field turned
    // or flipped does not pass), over all such pairs.
    let (mut jump, mut far_edges) = (0.0f32, 0);
    let (mut followed, mut led) = (0.0f32, 0.0f32);
    for e in &cloth.edges {
        let [a, b] = e.vertices.map(|v| v as usize);
        match (on_opening[a], on_opening[b]) {
            (false, false) if from_opening[a].min(from_opening[b]) >= 3.0 => {
                jump = jump.max((moved(a) - moved(b)).length());
                far_edges += 1;
            }
            (true, false) | (false, true) => {
                let free = if on_opening[a] { b } else { a };
                let fixed = a + b - free;
                followed += moved(free).dot(moved(fixed));
                led += moved(fixed).length_squared();
            }
            _ => {}
        }
    }
    assert!(
        far_edges > 1000,
        "{far_edges} edges three edges from the opening"
    );
    assert!(led > 0.0, "the opening's vertices did not move");
    let next_to = followed / led;
    let reach = params.drag_radius * test_size(&before);
    let far: Vec<f32> = (0..cloth.positions.len())
        .filter(|&v| from_opening[v] * edge > reach)
        .map(|v| moved(v).length())
        .collect();
    assert!(
        far.len() > 100,
        "{} vertices a reach from the opening",
        far.len()
    );
    let far = far.into_iter().fold(0.0, f32::max);
    // Measured: 0.16 of the step with the field, 0.31 with the nearest-vertex rule (its moves
    // smoothed over ten passes, before commit 3599746); 0.78 next to the opening; 0.35 a
    // reach away.
    assert!(
        jump <= 0.2 * step,
        "three edges or more from the opening, the drag moves two neighbours {jump:.2} mm apart, \
         against the opening's step of {step:.2} mm"
    );
    assert!(
        next_to >= 0.7,
        "cloth next to the opening moves {next_to:.2} of what its neighbour on it does"
    );
    assert!(
        far <= 0.5 * step,
        "cloth a reach ({reach:.0} mm) from the opening moves {far:.2} mm, against its {step:.2} mm"
    );
}

/// The diagonal of the points' bounding box.
fn test_size(points: &[Vec3]) -> f32 {
    coverwright::mesh::Aabb::of(points).map_or(0.0, |b| b.diagonal())
}
