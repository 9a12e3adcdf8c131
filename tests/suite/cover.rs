//! The cover geometry (hull, G, C0) on generated shapes, the demo model and the shared
//! meshes: enclosure, the draping cover's open bottom, and the quality of the remeshing.

use crate::common::*;
use coverwright::cover::{self, CoverGeometry, CoverKind, CoverParams, HullError, metrics};
use coverwright::mesh::io;
use coverwright::mesh::parry_bridge::Surface;
use coverwright::mesh::{Aabb, TriMesh, corner_angle};
use glam::Vec3;

/// A failed check: the model, the cover kind, which check, and what was measured.
struct Failure {
    model: String,
    kind: CoverKind,
    check: &'static str,
    detail: String,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "{} {:?} [{}]: {}",
            self.model, self.kind, self.check, self.detail
        )
    }
}

/// What a cover must satisfy; each failed check is one entry.
fn check_cover(name: &str, points: &[Vec3], kind: CoverKind) -> Vec<Failure> {
    check_cover_at(name, points, kind, CoverParams::default().vertices, true)
}

/// The checks of [`check_cover`] for a cover of `vertices` vertices; how closely G follows
/// the model (its points within 0.5% of G, and the remeshing quality) only when `quality` is
/// set: those thresholds are the for the default count.
fn check_cover_at(
    name: &str,
    points: &[Vec3],
    kind: CoverKind,
    vertices: usize,
    quality: bool,
) -> Vec<Failure> {
    let params = CoverParams {
        kind,
        vertices,
        ..Default::default()
    };
    let geometry = match cover::build(points, &params) {
        Ok(g) => g,
        Err(e) => {
            return vec![Failure {
                model: name.into(),
                kind,
                check: "builds",
                detail: e.to_string(),
            }];
        }
    };
    let mut failures = Vec::new();
    let mut fail = |check: &'static str, detail: String| {
        failures.push(Failure {
            model: name.into(),
            kind,
            check,
            detail,
        })
    };
    let diagonal = Aabb::of(points).unwrap().diagonal();
    let ground = points.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let g = &geometry.guide.mesh;
    let c0 = &geometry.target;
    let close = |m: &TriMesh| match kind {
        CoverKind::Wrapping => m.clone(),
        CoverKind::Draping => closed_with_cap(m, ground - 1e-3 * diagonal),
    };
    let (g_closed, c0_closed) = (close(g), close(c0));
    // 1500 model points, and every vertex of the hull: the model points furthest out.
    let mut sample = subsample(points, 1500);
    sample.extend_from_slice(&geometry.hull.mesh.positions);

    // A cover is never smaller than its object.
    let outside_c0 = sample
        .iter()
        .filter(|&&p| winding_number(&c0_closed, p) < 0.5)
        .count();
    if outside_c0 > 0 {
        fail(
            "encloses",
            format!(
                "{outside_c0} of {} model points lie outside C0",
                sample.len()
            ),
        );
    }
    // C0 encloses G.
    let g_outside = g
        .positions
        .iter()
        .filter(|&&p| winding_number(&c0_closed, p) < 0.5)
        .count();
    if g_outside > 0 {
        fail(
            "encloses",
            format!("{g_outside} vertices of G lie outside C0"),
        );
    }
    if kind == CoverKind::Draping {
        check_open_bottom(&mut fail, g, ground, diagonal, "G");
        check_open_bottom(&mut fail, c0, ground, diagonal, "C0");
    }
    // No face of G lies flat (its corners on one line): it has no normal to offset along.
    let flat = (0..g.faces.len())
        .filter(|&f| (0..3).any(|i| corner_angle(g.triangle(f), i).to_degrees() > 179.0))
        .count();
    if flat > 0 {
        fail("no flat faces", format!("{flat} faces of G have no area"));
    }
    if quality {
        // G hugs the object: points outside G are within 0.5% of the diagonal of it.
        let worst_outside_g = sample
            .iter()
            .filter(|&&p| winding_number(&g_closed, p) < 0.5)
            .map(|&p| distance_to_mesh(g, p))
            .fold(0.0f32, f32::max);
        if worst_outside_g > 0.005 * diagonal {
            fail(
                "hugs",
                format!(
                    "a model point lies {:.3}% of the diagonal outside G",
                    100.0 * worst_outside_g / diagonal
                ),
            );
        }
        check_quality(&mut fail, &geometry, diagonal);
    }
    failures
}

/// The draping cover's border lies on the ground plane, and no face does.
fn check_open_bottom(
    fail: &mut impl FnMut(&'static str, String),
    mesh: &TriMesh,
    ground: f32,
    diagonal: f32,
    which: &str,
) {
    let eps = 1e-4 * diagonal;
    let border = mesh.boundary_edges();
    if border.is_empty() {
        fail("open bottom", format!("{which} has no open border"));
    }
    let off = border
        .iter()
        .flatten()
        .filter(|&&v| (mesh.positions[v as usize].y - ground).abs() > eps)
        .count();
    if off > 0 {
        fail(
            "open bottom",
            format!("{off} border vertices of {which} are off the ground plane"),
        );
    }
    let on_ground = mesh
        .faces
        .iter()
        .filter(|f| {
            f.iter()
                .all(|&v| (mesh.positions[v as usize].y - ground).abs() <= eps)
        })
        .count();
    if on_ground > 0 {
        fail(
            "open bottom",
            format!("{on_ground} faces of {which} lie on the ground plane"),
        );
    }
}

/// Near-equilateral, uniform triangles that stay on the hull, sharp edges kept.
fn check_quality(
    fail: &mut impl FnMut(&'static str, String),
    geometry: &CoverGeometry,
    diagonal: f32,
) {
    let g = &geometry.guide.mesh;
    let hull = &geometry.hull.mesh;
    let on_hull_vertex = |p: Vec3| {
        hull.positions
            .iter()
            .any(|&h| (h - p).length() <= 1e-5 * diagonal)
    };
    // An angle under 15 degrees is excused only on a triangle with an edge shorter than half
    // G's mean edge whose two ends sit on hull vertices: two hull corners that close, which G
    // keeps, leave every triangle on that edge a needle or a cap.
    let half_edge = 0.5 * g.mean_edge_length();
    let slivers = (0..g.faces.len())
        .filter(|&f| (0..3).any(|i| corner_angle(g.triangle(f), i).to_degrees() < 15.0))
        .filter(|&f| {
            let face = g.faces[f];
            !(0..3).any(|i| {
                let [a, b] = [face[i], face[(i + 1) % 3]].map(|v| g.positions[v as usize]);
                a.distance(b) < half_edge && on_hull_vertex(a) && on_hull_vertex(b)
            })
        })
        .count();
    if slivers > 0 {
        fail(
            "min angle",
            format!(
                "{slivers} triangles have an angle under 15 degrees without two hull corners \
                 closer than half an edge"
            ),
        );
    }
    let q = metrics::quality(g);
    if q.share_all_angles_30 < 0.95 {
        fail(
            "30 degrees",
            format!(
                "only {:.1}% of triangles have all angles of at least 30 degrees",
                100.0 * q.share_all_angles_30
            ),
        );
    }
    if q.edge_length_cv > 0.25 {
        fail(
            "edge CV",
            format!("edge length CV {:.3} exceeds 0.25", q.edge_length_cv),
        );
    }
    // G within 0.5% of the hull both ways: sagging chords of G, and hull points standing out.
    // Both surfaces are sampled on a barycentric grid a quarter edge apart; parry answers the
    // distance queries.
    let spacing = metrics::quality(g).mean_edge_mm / 4.0;
    let (hull_surface, g_surface) = (Surface::new(hull).unwrap(), Surface::new(g).unwrap());
    let sag = grid_samples(g, spacing)
        .into_iter()
        .map(|p| hull_surface.distance(p))
        .fold(0.0f32, f32::max);
    let stand_out = grid_samples(hull, spacing)
        .into_iter()
        .map(|p| g_surface.distance(p))
        .fold(0.0f32, f32::max);
    let worst = sag.max(stand_out);
    if worst > 0.005 * diagonal {
        fail(
            "hull distance",
            format!(
                "G strays {:.3}% of the diagonal from the hull",
                100.0 * worst / diagonal
            ),
        );
    }
}

/// Points on every face of `mesh` on a barycentric grid about `spacing` apart.
fn grid_samples(mesh: &TriMesh, spacing: f32) -> Vec<Vec3> {
    let mut samples = Vec::new();
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.triangle(f);
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        let n = ((longest / spacing).ceil() as usize).clamp(1, 64);
        for i in 0..=n {
            for j in 0..=n - i {
                samples.push(a + (b - a) * (i as f32 / n as f32) + (c - a) * (j as f32 / n as f32));
            }
        }
    }
    samples
}

/// Fails listing every failed check.
fn assert_all(failures: Vec<Failure>) {
    let lines: Vec<String> = failures.iter().map(|f| f.to_string()).collect();
    assert!(failures.is_empty(), "\n{}", lines.join("\n"));
}

/// The generated test shapes: box, cylinder, sphere, two random clouds and the demo camera.
fn generated_shapes() -> Vec<(&'static str, Vec<Vec3>)> {
    vec![
        ("box", box_points(Vec3::new(120.0, 60.0, 80.0), 1)),
        ("cylinder", cylinder_points(40.0, 100.0, 64)),
        ("sphere", sphere_points(50.0, 3000, 2)),
        ("uniform cloud", random_cloud(5000, false, 3)),
        ("gaussian cloud", random_cloud(5000, true, 4)),
        ("demo camera", coverwright::mesh::demo::camera().positions),
    ]
}

#[test]
fn generated_shapes_get_valid_covers() {
    let mut failures = Vec::new();
    for (name, points) in &generated_shapes() {
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            failures.extend(check_cover(name, points, kind));
        }
    }
    assert_all(failures);
}

/// A box whose top back edge is rounded off by a narrow band of facets, each folded too little
/// to count as a crease on its own.
fn box_with_a_rounded_edge(radius: f32, facets: usize) -> Vec<Vec3> {
    let (x, y, z) = (120.0, 60.0, 80.0);
    let mut points = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(x, 0.0, 0.0),
        Vec3::new(0.0, y, 0.0),
        Vec3::new(x, y, 0.0),
        Vec3::new(0.0, 0.0, z),
        Vec3::new(x, 0.0, z),
    ];
    for i in 0..=facets {
        let t = std::f32::consts::FRAC_PI_2 * i as f32 / facets as f32;
        let (dy, dz) = (radius * (t.cos() - 1.0), radius * (t.sin() - 1.0));
        points.push(Vec3::new(0.0, y + dy, z + dz));
        points.push(Vec3::new(x, y + dy, z + dz));
    }
    points
}

#[test]
fn a_narrow_rounded_edge_is_kept_like_a_sharp_one() {
    // Eight facets of 11.25 degrees over a band 1.5 mm wide, a fifth of the ~7 mm edge length:
    // triangles spanning the band would cut the edge off by the better part of a millimetre.
    let points = box_with_a_rounded_edge(1.0, 8);
    let diagonal = Aabb::of(&points).unwrap().diagonal();
    let geometry = cover::build(&points, &CoverParams::default()).unwrap();
    let distance = coverwright::project::hull_distance(&geometry);
    assert!(
        distance <= 0.005 * diagonal,
        "G strays {:.3}% of the diagonal from the hull",
        100.0 * distance / diagonal
    );
    let q = metrics::quality(&geometry.guide.mesh);
    assert!(
        q.share_all_angles_30 >= 0.95,
        "{:.1}% well-shaped triangles",
        100.0 * q.share_all_angles_30
    );
    assert!(q.edge_length_cv <= 0.25, "edge CV {}", q.edge_length_cv);
}

#[test]
fn shared_meshes_get_valid_covers() {
    let Some(dir) = shared_meshes() else { return };
    let mut failures = Vec::new();
    for (file, opts) in shared_mesh_list() {
        let model = io::load(&dir.join(file), &opts).unwrap_or_else(|e| panic!("{e}"));
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            failures.extend(check_cover(file, &model.points, kind));
        }
    }
    assert_all(failures);
}

#[test]
fn where_the_play_is_small_against_the_edges_c0_is_the_papers() {
    // The usual case keeps the paper's C0, mesh for mesh: the demo camera, a 500 mm box and
    // every shared mesh in its unit, wrapping and draping, at the defaults. A 5 mm box at the
    // same play does not: its cover is the rounded hull.
    let mut models = vec![
        (
            "demo camera".to_string(),
            coverwright::mesh::demo::camera().positions,
        ),
        (
            "box 500 mm".to_string(),
            box_points(Vec3::new(500.0, 300.0, 400.0), 1),
        ),
    ];
    if let Some(dir) = shared_meshes() {
        for (file, opts) in shared_mesh_list() {
            let model = io::load(&dir.join(file), &opts).unwrap_or_else(|e| panic!("{e}"));
            models.push((file.to_string(), model.points));
        }
    }
    let papers = |points: &[Vec3], kind| {
        let params = CoverParams {
            kind,
            ..Default::default()
        };
        let built = cover::build(points, &params).unwrap();
        let (paper, _) = cover::along_normals::along_normals(
            &built.guide.mesh,
            &built.hull.mesh,
            params.play_mm + built.hull.slack,
        )
        .unwrap();
        built.target == paper
    };
    for (name, points) in &models {
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            assert!(
                papers(points, kind),
                "{name} {kind:?}: C0 is not the paper's"
            );
        }
    }
    let small = box_points(Vec3::new(5.0, 3.0, 4.0), 1);
    assert!(
        !papers(&small, CoverKind::Wrapping),
        "a 5 mm box kept the paper's C0"
    );
}

/// Vertex counts besides the default at which the hard checks must hold too (the closeness
/// and quality thresholds are the for the default count): the low end of the range,
/// and the counts at which crease vertices used to slide onto a neighbouring crease and lay
/// faces flat along it. (At 5000 they hold as well, but that alone takes over a minute here.)
const OTHER_VERTEX_COUNTS: [usize; 4] = [200, 500, 700, 1100];

#[test]
fn covers_enclose_and_stay_sound_at_other_vertex_counts() {
    let mut models: Vec<(String, Vec<Vec3>)> = generated_shapes()
        .into_iter()
        .map(|(name, points)| (name.to_string(), points))
        .collect();
    if let Some(dir) = shared_meshes() {
        for (file, opts) in shared_mesh_list() {
            let model = io::load(&dir.join(file), &opts).unwrap_or_else(|e| panic!("{e}"));
            models.push((file.to_string(), model.points));
        }
    }
    let mut failures = Vec::new();
    for vertices in OTHER_VERTEX_COUNTS {
        for (name, points) in &models {
            for kind in [CoverKind::Wrapping, CoverKind::Draping] {
                let name = format!("{name} at {vertices} vertices");
                failures.extend(check_cover_at(&name, points, kind, vertices, false));
            }
        }
    }
    assert_all(failures);
}

#[test]
fn vertex_count_follows_the_request() {
    let points = sphere_points(50.0, 2000, 7);
    for vertices in [200, 1000, 5000] {
        let geometry = cover::build(
            &points,
            &CoverParams {
                vertices,
                ..Default::default()
            },
        )
        .unwrap();
        let got = geometry.guide.mesh.positions.len() as f32;
        assert!(
            (got / vertices as f32 - 1.0).abs() < 0.1,
            "asked for {vertices} vertices, got {got}"
        );
    }
}

#[test]
fn play_moves_the_cover_out_by_that_distance() {
    // On a sphere of radius 50 G sags well under 1 mm below the hull, so C0 stands off G by
    // the play plus at most that.
    let points = sphere_points(50.0, 2000, 8);
    let geometry = cover::build(
        &points,
        &CoverParams {
            play_mm: 3.0,
            ..Default::default()
        },
    )
    .unwrap();
    for (g, c) in geometry
        .guide
        .mesh
        .positions
        .iter()
        .zip(&geometry.target.positions)
    {
        let moved = (*c - *g).length();
        assert!(
            (3.0 - 1e-4..3.6).contains(&moved),
            "moved {moved} mm for a 3 mm play"
        );
        assert!(c.length() > g.length(), "C0 must stand outside G");
    }
}

#[test]
fn a_play_large_against_the_object_rounds_the_cover_without_spikes() {
    // A 5 mm cube with 2 and 5 mm of play: G's edges are a fraction of a millimetre, and
    // moved out along the normals its faces tilt around each corner, leaving the cube 83% to
    // 86% of the play. C0 is the cube rounded by the play instead: every point of the cube
    // has the play around it, and no vertex shoots out (one once made a 7 m pattern piece for
    // this cube).
    let cube = box_points(Vec3::splat(5.0), 10);
    for play in [2.0f32, 5.0] {
        let geometry = cover::build(
            &cube,
            &CoverParams {
                play_mm: play,
                ..Default::default()
            },
        )
        .unwrap();
        let hull = Surface::new(&geometry.hull.mesh).unwrap();
        let largest = geometry
            .target
            .positions
            .iter()
            .map(|&c| hull.distance(c))
            .fold(0.0f32, f32::max);
        assert!(
            largest <= 1.5 * play,
            "a vertex stands {largest:.2} mm off the cube for a {play} mm play"
        );
        let c0 = &geometry.target;
        for &p in &cube {
            assert!(winding_number(c0, p) > 0.5, "{p} lies outside C0");
            let room = distance_to_mesh(c0, p);
            assert!(
                room >= 0.95 * play,
                "{p} lies {room:.2} mm inside C0 for a {play} mm play"
            );
        }
    }
}

#[test]
fn the_same_input_gives_the_same_cover() {
    let points = random_cloud(3000, true, 9);
    let a = cover::build(&points, &CoverParams::default()).unwrap();
    let b = cover::build(&points, &CoverParams::default()).unwrap();
    assert_eq!(a.target, b.target);
}

#[test]
fn flat_and_degenerate_inputs_are_refused() {
    let square: Vec<Vec3> = (0..100)
        .map(|i| Vec3::new((i % 10) as f32, 0.0, (i / 10) as f32))
        .collect();
    assert!(matches!(
        cover::hull(&square, CoverKind::Wrapping),
        Err(HullError::Coplanar { .. })
    ));
    assert!(matches!(
        cover::hull(&square, CoverKind::Draping),
        Err(HullError::Coplanar { .. })
    ));
    let standing: Vec<Vec3> = (0..100)
        .map(|i| Vec3::new((i % 10) as f32, (i / 10) as f32, 0.0))
        .collect();
    assert!(matches!(
        cover::hull(&standing, CoverKind::Wrapping),
        Err(HullError::Coplanar { .. })
    ));
    let line: Vec<Vec3> = (0..10).map(|i| Vec3::splat(i as f32)).collect();
    assert_eq!(
        cover::hull(&line, CoverKind::Wrapping).unwrap_err(),
        HullError::Collinear
    );
    let few = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::X];
    assert_eq!(
        cover::hull(&few, CoverKind::Wrapping).unwrap_err(),
        HullError::TooFewPoints { count: 3 }
    );
    assert!(
        cover::build(
            &box_points(Vec3::ONE * 10.0, 1),
            &CoverParams {
                vertices: 50,
                ..Default::default()
            }
        )
        .is_err()
    );
    assert!(
        cover::build(
            &box_points(Vec3::ONE * 10.0, 1),
            &CoverParams {
                play_mm: f32::NAN,
                ..Default::default()
            }
        )
        .is_err()
    );
}

#[test]
fn big_clouds_keep_every_point_within_the_hull_slack() {
    // A scan-like cloud (points on and just under a sphere), big enough for the pre-filter
    // that drops points standing out of a sample's hull by less than the hull's slack. Every
    // point must still lie inside the hull or within that slack of it, the slack must be tiny,
    // and the hull must reach as far out as the cloud does.
    let mut r = rng(11);
    let points: Vec<Vec3> = sphere_points(50.0, 60_000, 12)
        .into_iter()
        .map(|p| p * (1.0 - 0.05 * rand::Rng::random_range(&mut r, 0.0f32..1.0)))
        .collect();
    let hull = cover::hull(&points, CoverKind::Wrapping).unwrap();
    let diagonal = Aabb::of(&points).unwrap().diagonal();
    assert!(
        hull.slack > 0.0 && hull.slack <= 1e-3 * diagonal,
        "slack {}",
        hull.slack
    );
    let worst_outside = subsample(&points, 3000)
        .iter()
        .filter(|&&p| winding_number(&hull.mesh, p) < 0.5)
        .map(|&p| distance_to_mesh(&hull.mesh, p))
        .fold(0.0f32, f32::max);
    assert!(
        worst_outside <= hull.slack * 1.01,
        "a point lies {worst_outside} mm outside, slack {}",
        hull.slack
    );
    let reach = |ps: &[Vec3]| ps.iter().map(|p| p.length()).fold(0.0f32, f32::max);
    assert!(reach(&points) - reach(&hull.mesh.positions) <= hull.slack);
    // And the cover built on it encloses every point.
    let geometry = cover::build(
        &points,
        &CoverParams {
            play_mm: 0.0,
            ..Default::default()
        },
    )
    .unwrap();
    let outside_c0 = subsample(&points, 3000)
        .iter()
        .filter(|&&p| winding_number(&geometry.target, p) < 0.5)
        .count();
    assert_eq!(outside_c0, 0, "points outside C0 with no play");
}

#[test]
fn tiny_and_nearly_flat_clouds_give_a_cover_or_an_error_never_a_panic() {
    let mut r = rng(21);
    let (mut solid, mut built) = (0, 0);
    for case in 0..120 {
        let count = 4 + case % 12;
        let flatness = [1.0, 1e-2, 1e-4, 1e-6, 0.0][case % 5];
        let points: Vec<Vec3> = (0..count)
            .map(|_| {
                let mut p = || rand::Rng::random_range(&mut r, -10.0f32..10.0);
                Vec3::new(p(), p() * flatness, p())
            })
            .collect();
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            let params = CoverParams {
                kind,
                vertices: 200,
                ..Default::default()
            };
            let result = cover::build(&points, &params);
            let result_ok = result.is_ok();
            match result {
                Ok(geometry) => {
                    let finite = geometry.target.positions.iter().all(|p| p.is_finite());
                    assert!(finite, "case {case} {kind:?}: non-finite cover vertex");
                    assert!(
                        !geometry.target.faces.is_empty(),
                        "case {case} {kind:?}: empty cover"
                    );
                    assert!(
                        flatness > 0.0,
                        "case {case} {kind:?}: a flat cloud got a cover"
                    );
                }
                // A solid cloud gets a cover, sharp 20 mm tetrahedra at 2 mm of play too.
                Err(e) => assert!(
                    flatness < 1.0,
                    "case {case} {kind:?}: a solid cloud got no cover: {e}"
                ),
            }
            if flatness == 1.0 {
                solid += 1;
                built += usize::from(result_ok);
            }
        }
    }
    // A loop that errs on every case would pass the checks above.
    assert_eq!(
        built, solid,
        "only {built} of {solid} solid clouds got a cover"
    );
}

#[test]
fn the_same_points_give_the_same_cover_bit_for_bit() {
    let mut shapes = vec![
        box_points(Vec3::new(120.0, 60.0, 80.0), 4),
        cylinder_points(40.0, 100.0, 48),
        random_cloud(3000, false, 9),
    ];
    if let Some(dir) = shared_meshes() {
        let opts = io::LoadOptions {
            unit: Some(io::Unit::M),
            up: io::UpAxis::Y,
        };
        shapes.push(
            io::load(&dir.join("water_bottle.obj"), &opts)
                .unwrap()
                .points,
        );
    }
    for (i, points) in shapes.iter().enumerate() {
        for kind in [CoverKind::Wrapping, CoverKind::Draping] {
            let params = CoverParams {
                kind,
                ..Default::default()
            };
            let bits = |g: &CoverGeometry| {
                let p: Vec<[u32; 3]> = g
                    .target
                    .positions
                    .iter()
                    .map(|p| p.to_array().map(f32::to_bits))
                    .collect();
                (p, g.target.faces.clone())
            };
            let first = bits(&cover::build(points, &params).unwrap());
            for _ in 0..3 {
                assert!(
                    first == bits(&cover::build(points, &params).unwrap()),
                    "shape {i} {kind:?}"
                );
            }
        }
    }
}

/// A tetrahedron around `centre`, `size` across, outward-facing.
fn tetrahedron(centre: Vec3, size: f32) -> TriMesh {
    TriMesh {
        positions: [
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, -1.0, -1.0),
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(-1.0, -1.0, 1.0),
        ]
        .map(|p| centre + p * size / 2.0)
        .to_vec(),
        faces: vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
    }
}

#[test]
fn a_surface_through_itself_is_found() {
    let one = tetrahedron(Vec3::ZERO, 10.0);
    assert!(cover::metrics::crossing_faces(&one).is_empty());
    // Two tetrahedra overlapping by half: their faces cross.
    let mut two = one.clone();
    let other = tetrahedron(Vec3::new(4.0, 0.5, 0.0), 10.0);
    two.faces
        .extend(other.faces.iter().map(|f| f.map(|v| v + 4)));
    two.positions.extend(other.positions);
    assert!(!cover::metrics::crossing_faces(&two).is_empty());
    // One inside the other, in the same grid cells, with no corner shared: no face crosses.
    let mut nested = one.clone();
    let inner = tetrahedron(Vec3::new(0.3, -0.2, 0.1), 3.0);
    nested
        .faces
        .extend(inner.faces.iter().map(|f| f.map(|v| v + 4)));
    nested.positions.extend(inner.positions);
    assert!(cover::metrics::crossing_faces(&nested).is_empty());
    // Far apart, they do not.
    let mut apart = one.clone();
    let far = tetrahedron(Vec3::new(40.0, 0.0, 0.0), 10.0);
    apart
        .faces
        .extend(far.faces.iter().map(|f| f.map(|v| v + 4)));
    apart.positions.extend(far.positions);
    assert!(cover::metrics::crossing_faces(&apart).is_empty());
}

/// Whether any two faces of `mesh` without a shared corner cross, tested pair by pair (no
/// grid; only pairs whose extents along x overlap): a second opinion on `crossing_faces`.
fn crosses_itself_pair_by_pair(mesh: &TriMesh) -> bool {
    let segment_crosses = |p: Vec3, q: Vec3, [a, b, c]: [Vec3; 3]| {
        let n = (b - a).cross(c - a);
        let (dp, dq) = (n.dot(p - a), n.dot(q - a));
        if dp * dq >= 0.0 {
            return false;
        }
        let x = p + (q - p) * (dp / (dp - dq));
        [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(x - u).dot(n) >= 0.0)
    };
    let extent = |f: usize| {
        let t = mesh.triangle(f);
        let xs = t.map(|p| p.x);
        (xs[0].min(xs[1]).min(xs[2]), xs[0].max(xs[1]).max(xs[2]))
    };
    let mut order: Vec<usize> = (0..mesh.faces.len()).collect();
    order.sort_by(|&f, &g| extent(f).0.total_cmp(&extent(g).0));
    (0..order.len()).any(|i| {
        let f = order[i];
        let reach = extent(f).1;
        order[i + 1..]
            .iter()
            .take_while(|&&g| extent(g).0 <= reach)
            .any(|&g| {
                let (ff, fg) = (mesh.faces[f], mesh.faces[g]);
                if ff.iter().any(|v| fg.contains(v)) {
                    return false;
                }
                let (tf, tg) = (mesh.triangle(f), mesh.triangle(g));
                (0..3).any(|i| segment_crosses(tf[i], tf[(i + 1) % 3], tg))
                    || (0..3).any(|i| segment_crosses(tg[i], tg[(i + 1) % 3], tf))
            })
    })
}

/// The sharpest inward fold between two faces of `mesh` on one edge, in degrees: over 90 the
/// surface turns back over itself.
fn sharpest_inward_fold(mesh: &TriMesh) -> f32 {
    let faces = edge_faces(mesh);
    let normals = mesh.face_normals();
    let mut sharpest = 0.0f32;
    for (&[a, _], on_edge) in &faces {
        let &[f, g] = &on_edge[..] else { continue };
        let beyond = mesh.faces[g]
            .iter()
            .find(|v| !mesh.faces[f].contains(v))
            .expect("two faces on an edge differ in a corner");
        let d = mesh.positions[*beyond as usize] - mesh.positions[a as usize];
        if normals[f].dot(d) > 0.0 {
            let angle = normals[f].dot(normals[g]).clamp(-1.0, 1.0).acos();
            sharpest = sharpest.max(angle.to_degrees());
        }
    }
    sharpest
}

#[test]
fn small_objects_and_large_plays_get_covers_that_do_not_fold() {
    // Boxes, spheres and clouds from 5 mm to 5 m across at 0.5, 2 and 10 mm of play, with the
    // user's default vertex count: the paper's offset along the normals folds back, crosses
    // itself or leaves the object short of room when the play is large against G's edges.
    // Every C0 must hold the model points (1500 of them, and every hull vertex) 95% of the
    // play inside, fold inward nowhere past a
    // right angle, not pass through itself, stand no further off than 1.5 plays (plus 0.5% of
    // the diagonal, for G's own sag on a big object), keep well-shaped triangles (90% with
    // every angle of at least 30 degrees, none under 5) and flatten into pieces that can be
    // sewn.
    let shapes = [
        ("box", box_points(Vec3::new(1.0, 0.6, 0.8), 1)),
        ("sphere", sphere_points(1.0, 3000, 2)),
        ("cloud", random_cloud(3000, true, 3)),
    ];
    let mut failures = Vec::new();
    for (name, unit) in &shapes {
        let diagonal = Aabb::of(unit).unwrap().diagonal();
        for size in [5.0f32, 50.0, 500.0, 5000.0] {
            let points: Vec<Vec3> = unit.iter().map(|p| *p * size / diagonal).collect();
            for play in [0.5f32, 2.0, 10.0] {
                for (kind, patches) in [(CoverKind::Wrapping, 6), (CoverKind::Draping, 5)] {
                    let label = format!("{name} {size} mm, {play} mm play, {kind:?}");
                    let params = CoverParams {
                        kind,
                        play_mm: play,
                        ..Default::default()
                    };
                    let geometry = match cover::build(&points, &params) {
                        Ok(g) => g,
                        Err(e) => {
                            failures.push(format!("{label}: {e}"));
                            continue;
                        }
                    };
                    failures.extend(
                        check_unfolded(&geometry, &points, kind, play, patches)
                            .into_iter()
                            .map(|f| format!("{label}: {f}")),
                    );
                }
            }
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// What [`small_objects_and_large_plays_get_covers_that_do_not_fold`] asks of one cover.
fn check_unfolded(
    geometry: &CoverGeometry,
    points: &[Vec3],
    kind: CoverKind,
    play: f32,
    patches: usize,
) -> Vec<String> {
    use coverwright::flatten::{FlattenOptions, extract_patch, flatten};
    use coverwright::segment::auto::{AutoOptions, auto_segment};
    let mut failures = Vec::new();
    let c0 = &geometry.target;
    let diagonal = Aabb::of(points).unwrap().diagonal();
    let ground = points.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let closed = match kind {
        CoverKind::Wrapping => c0.clone(),
        CoverKind::Draping => closed_with_cap(c0, ground - 1e-3 * diagonal),
    };
    let mut sample = subsample(points, 1500);
    sample.extend_from_slice(&geometry.hull.mesh.positions);
    // Measured to the cover itself: a draping cover's open bottom is no wall.
    let least_room = sample
        .iter()
        .map(|&p| {
            let room = distance_to_mesh(c0, p);
            if winding_number(&closed, p) > 0.5 {
                room
            } else {
                -room
            }
        })
        .fold(f32::INFINITY, f32::min);
    if least_room < 0.95 * play {
        failures.push(format!("a model point has {least_room:.3} mm of room"));
    }
    let fold = sharpest_inward_fold(c0);
    if fold > 90.0 {
        failures.push(format!("C0 folds back by {fold:.0} degrees"));
    }
    if crosses_itself_pair_by_pair(c0) {
        failures.push("C0 passes through itself".into());
    }
    let hull = Surface::new(&geometry.hull.mesh).unwrap();
    let furthest = c0
        .positions
        .iter()
        .map(|&p| hull.distance(p))
        .fold(0.0f32, f32::max);
    if furthest > 1.5 * play + 0.005 * diagonal {
        failures.push(format!("C0 stands {furthest:.2} mm off the hull"));
    }
    let angles = |f: usize| (0..3).map(move |i| corner_angle(c0.triangle(f), i).to_degrees());
    let thin = (0..c0.faces.len())
        .filter(|&f| angles(f).any(|a| a < 5.0))
        .count();
    let good = (0..c0.faces.len())
        .filter(|&f| angles(f).all(|a| a >= 30.0))
        .count();
    if thin > 0 || (good as f32) < 0.9 * c0.faces.len() as f32 {
        failures.push(format!(
            "{thin} triangles with an angle under 5 degrees, {good} of {} with all of 30",
            c0.faces.len()
        ));
    }
    let auto = AutoOptions {
        patches,
        ..Default::default()
    };
    let segmentation = match auto_segment(c0, &auto) {
        Ok(s) => s,
        Err(e) => return [failures, vec![format!("no patches: {e}")]].concat(),
    };
    for patch in segmentation.patches(c0) {
        let (piece, _) = extract_patch(c0, &patch);
        match flatten(&piece, &FlattenOptions::default()) {
            Ok(flat) => {
                let m = crate::flatten::measure(&piece, &flat.uv);
                if m.flipped > 0 || m.crossings > 0 {
                    failures.push(format!(
                        "patch {:?}: {} triangles turned over, {} crossings",
                        patch.id, m.flipped, m.crossings
                    ));
                }
            }
            Err(e) => failures.push(format!("patch {:?}: {e}", patch.id)),
        }
    }
    failures
}
