//! Segmentation into patches and seams: partition, disks, seams that match the labels and
//! run without ears or notches, determinism per seed, a box's six sides, and rings reported
//! rather than accepted.

use crate::common::*;
use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::mesh::{TriMesh, sorted_edge};
use coverwright::segment::auto::{AutoOptions, auto_segment};
use coverwright::segment::{PatchId, SegmentError, Segmentation, seams, validate};
use glam::Vec3;
use std::collections::{HashMap, HashSet};

/// A box's wrapping cover and its automatic six-patch segmentation (one patch per side).
fn box_sides() -> (TriMesh, Segmentation) {
    let mesh = cover_of(
        &box_points(Vec3::new(120.0, 60.0, 80.0), 5),
        CoverKind::Wrapping,
    );
    let sides = auto_segment(
        &mesh,
        &AutoOptions {
            patches: 6,
            ..Default::default()
        },
    )
    .unwrap();
    (mesh, sides)
}

/// Checks, without the crate's own test, that the faces `faces` of `mesh` form a disk: connected
/// across edges, V - E + F = 1, and a boundary that is one loop with two boundary edges at
/// each of its vertices.
fn assert_disk(name: &str, mesh: &TriMesh, faces: &[u32]) {
    let mut uses: HashMap<[u32; 2], Vec<u32>> = HashMap::new();
    for &f in faces {
        let [a, b, c] = mesh.faces[f as usize];
        for (u, v) in [(a, b), (b, c), (c, a)] {
            uses.entry(sorted_edge(u, v)).or_default().push(f);
        }
    }
    let vertices: HashSet<u32> = faces.iter().flat_map(|&f| mesh.faces[f as usize]).collect();
    let euler = vertices.len() as i64 - uses.len() as i64 + faces.len() as i64;
    assert_eq!(
        euler,
        1,
        "{name}: a patch of {} faces has V - E + F = {euler}",
        faces.len()
    );
    // Connected across edges: a walk from the first face reaches them all.
    let mut reached = HashSet::from([faces[0]]);
    let mut stack = vec![faces[0]];
    while let Some(f) = stack.pop() {
        let [a, b, c] = mesh.faces[f as usize];
        for (u, v) in [(a, b), (b, c), (c, a)] {
            for &g in &uses[&sorted_edge(u, v)] {
                if reached.insert(g) {
                    stack.push(g);
                }
            }
        }
    }
    assert_eq!(reached.len(), faces.len(), "{name}: a patch in pieces");
    // One boundary loop: every boundary vertex on two boundary edges, and a walk along the
    // boundary from one edge covers every boundary edge.
    let boundary: Vec<[u32; 2]> = uses
        .iter()
        .filter(|(_, f)| f.len() == 1)
        .map(|(e, _)| *e)
        .collect();
    let mut at: HashMap<u32, Vec<u32>> = HashMap::new();
    for &[a, b] in &boundary {
        at.entry(a).or_default().push(b);
        at.entry(b).or_default().push(a);
    }
    assert!(
        at.values().all(|n| n.len() == 2),
        "{name}: a patch's boundary touches itself"
    );
    let start = boundary[0][0];
    let (mut previous, mut current, mut walked) = (start, at[&start][0], 1);
    while current != start {
        let next = at[&current]
            .iter()
            .copied()
            .find(|&n| n != previous)
            .unwrap_or(previous);
        (previous, current) = (current, next);
        walked += 1;
    }
    assert_eq!(
        walked,
        boundary.len(),
        "{name}: a patch with several boundary loops"
    );
}

/// Every face in one patch, every patch a disk, and the seams exactly the edges between
/// patches, each chain joining one pair of patches.
fn check_segmentation(name: &str, mesh: &TriMesh, segmentation: &Segmentation) {
    assert_eq!(
        segmentation.labels.len(),
        mesh.faces.len(),
        "{name}: a label per face"
    );
    let patches = segmentation.patches(mesh);
    let covered: usize = patches.iter().map(|p| p.faces.len()).sum();
    assert_eq!(
        covered,
        mesh.faces.len(),
        "{name}: the patches partition the faces"
    );
    validate(mesh, segmentation).unwrap_or_else(|e| panic!("{name}: {e}"));
    for patch in &patches {
        assert_disk(name, mesh, &patch.faces);
    }
    // Independently: the edges whose two faces have different labels.
    let faces_of = edge_faces(mesh);
    let mut between: HashMap<[u32; 2], [PatchId; 2]> = HashMap::new();
    for (edge, faces) in &faces_of {
        if let [f, g] = faces[..] {
            let (a, b) = (segmentation.labels[f], segmentation.labels[g]);
            if a != b {
                between.insert(*edge, [a.min(b), a.max(b)]);
            }
        }
    }
    let mut seen = 0;
    for seam in seams(mesh, segmentation) {
        for window in seam.edges.windows(2) {
            assert_eq!(
                window[0][1], window[1][0],
                "{name}: seam {:?} is a chain",
                seam.id
            );
        }
        for &[a, b] in &seam.edges {
            assert_eq!(
                between.get(&sorted_edge(a, b)),
                Some(&seam.patches),
                "{name}: seam edge between its patches"
            );
            seen += 1;
        }
        let length: f32 = seam
            .edges
            .iter()
            .map(|&[a, b]| (mesh.positions[a as usize] - mesh.positions[b as usize]).length())
            .sum();
        assert!((length - seam.length_mm).abs() < 1e-3 * length.max(1.0));
    }
    assert_eq!(
        seen,
        between.len(),
        "{name}: every edge between patches is in exactly one seam"
    );
}

#[test]
fn automatic_patches_are_disks_on_every_shape() {
    let shapes: Vec<(&str, Vec<Vec3>)> = vec![
        ("box", box_points(Vec3::new(120.0, 60.0, 80.0), 1)),
        ("cylinder", cylinder_points(40.0, 100.0, 64)),
        ("sphere", sphere_points(50.0, 3000, 2)),
        ("demo camera", coverwright::mesh::demo::camera().positions),
    ];
    for (name, points) in &shapes {
        for (kind, k) in [(CoverKind::Wrapping, 6), (CoverKind::Draping, 5)] {
            let mesh = cover_of(points, kind);
            for seed in 0..3 {
                let segmentation = auto_segment(
                    &mesh,
                    &AutoOptions {
                        patches: k,
                        seed,
                        ..Default::default()
                    },
                )
                .unwrap();
                check_segmentation(
                    &format!("{name} {kind:?} seed {seed}"),
                    &mesh,
                    &segmentation,
                );
                let count = segmentation.patches(&mesh).len();
                assert!(
                    count >= k,
                    "{name} {kind:?}: {count} patches for {k} proxies"
                );
                assert_no_slivers(
                    &format!("{name} {kind:?} seed {seed}"),
                    &mesh,
                    &segmentation,
                );
                let jagged = jagged_faces(&mesh, &segmentation);
                assert_eq!(
                    jagged, 0,
                    "{name} {kind:?} seed {seed}: {jagged} ears or notches along the seams"
                );
            }
        }
    }
}

/// Faces that stick out of their patch into one other: two or three of their neighbours lie
/// in that patch (an ear of this patch, or a notch in the other).
fn jagged_faces(mesh: &TriMesh, segmentation: &Segmentation) -> usize {
    let by_edge = edge_faces(mesh);
    (0..mesh.faces.len())
        .filter(|&f| {
            let face = mesh.faces[f];
            let own = segmentation.labels[f];
            let others: Vec<PatchId> = (0..3)
                .filter_map(|i| {
                    by_edge[&sorted_edge(face[i], face[(i + 1) % 3])]
                        .iter()
                        .find(|&&g| g != f)
                        .map(|&g| segmentation.labels[g])
                })
                .filter(|&l| l != own)
                .collect();
            others.len() >= 2 && others.iter().all(|&o| o == others[0])
        })
        .count()
}

#[test]
fn shared_meshes_segment_into_disks() {
    let Some(dir) = shared_meshes() else { return };
    for (file, opts) in shared_mesh_list() {
        let model = coverwright::mesh::io::load(&dir.join(file), &opts).unwrap();
        for (kind, k) in [(CoverKind::Wrapping, 6), (CoverKind::Draping, 5)] {
            let mesh = cover_of(&model.points, kind);
            let segmentation = auto_segment(
                &mesh,
                &AutoOptions {
                    patches: k,
                    ..Default::default()
                },
            )
            .unwrap();
            check_segmentation(&format!("{file} {kind:?}"), &mesh, &segmentation);
            assert_no_slivers(&format!("{file} {kind:?}"), &mesh, &segmentation);
        }
    }
}

#[test]
fn a_box_splits_into_its_six_sides() {
    let mesh = cover_of(
        &box_points(Vec3::new(120.0, 60.0, 80.0), 5),
        CoverKind::Wrapping,
    );
    for seed in 0..5 {
        let segmentation = auto_segment(
            &mesh,
            &AutoOptions {
                patches: 6,
                seed,
                ..Default::default()
            },
        )
        .unwrap();
        let patches = segmentation.patches(&mesh);
        assert_eq!(patches.len(), 6, "seed {seed}");
        let normals = mesh.face_normals();
        let mut sides = Vec::new();
        for patch in &patches {
            // Every face of a patch faces the same way (C0 rounds the box's edges a little:
            // take the patch's dominant axis and require nearly all its area on it).
            let mean: Vec3 = patch
                .faces
                .iter()
                .map(|&f| normals[f as usize])
                .sum::<Vec3>()
                .normalize();
            let axis = Vec3::from(mean.to_array().map(|c| c.round()));
            assert!(
                (axis.length() - 1.0).abs() < 1e-6,
                "seed {seed}: patch {:?} is not one side: {mean}",
                patch.id
            );
            let aligned = patch
                .faces
                .iter()
                .filter(|&&f| normals[f as usize].dot(axis) > 0.99)
                .count();
            assert!(
                aligned as f32 > 0.9 * patch.faces.len() as f32,
                "seed {seed}: patch {:?} spills over an edge",
                patch.id
            );
            sides.push(axis.to_array().map(|c| c as i32));
        }
        sides.sort_unstable();
        sides.dedup();
        assert_eq!(
            sides.len(),
            6,
            "seed {seed}: the six patches are the six sides"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_patches_another_seed_others() {
    let mesh = cover_of(&sphere_points(50.0, 2000, 3), CoverKind::Wrapping);
    let run = |seed| {
        auto_segment(
            &mesh,
            &AutoOptions {
                seed,
                ..Default::default()
            },
        )
        .unwrap()
    };
    assert_eq!(run(7), run(7));
    let distinct: std::collections::HashSet<Vec<PatchId>> = (0..4).map(|s| run(s).labels).collect();
    assert!(distinct.len() >= 3, "re-rolling gives other segmentations");
}

#[test]
fn rings_and_closed_patches_are_reported() {
    let mesh = cover_of(&cylinder_points(40.0, 100.0, 64), CoverKind::Wrapping);
    // The whole closed cover as one patch is no disk.
    let whole = Segmentation::single(mesh.faces.len());
    assert!(matches!(
        validate(&mesh, &whole),
        Err(SegmentError::NotADisk {
            border_loops: 0,
            ..
        })
    ));
    // The cylinder's side as one patch is a ring with two border loops.
    let normals = mesh.face_normals();
    let ring = Segmentation {
        labels: normals
            .iter()
            .map(|n| {
                PatchId(if n.y > 0.7 {
                    0
                } else if n.y < -0.7 {
                    1
                } else {
                    2
                })
            })
            .collect(),
    };
    assert!(matches!(
        validate(&mesh, &ring),
        Err(SegmentError::NotADisk {
            border_loops: 2,
            ..
        })
    ));
    // Asked for a single proxy, the automatic segmentation still returns disks only.
    let one = auto_segment(
        &mesh,
        &AutoOptions {
            patches: 1,
            ..Default::default()
        },
    )
    .unwrap();
    check_segmentation("one proxy", &mesh, &one);
}

#[test]
fn drawing_across_a_patch_splits_it_and_erasing_merges_it_back() {
    use coverwright::segment::edit::{draw_seam, erase_seam};
    let (mesh, original) = box_sides();
    let top = mesh
        .positions
        .iter()
        .map(|p| p.y)
        .fold(f32::NEG_INFINITY, f32::max);
    // From one side over the top to the opposite side: the top is cut from seam to seam.
    let stroke = [
        Vec3::new(-62.0, top - 10.0, 0.0),
        Vec3::new(0.0, top, 0.0),
        Vec3::new(62.0, top - 10.0, 0.0),
    ];
    let drawn = draw_seam(&mesh, &original, &stroke).unwrap();
    check_segmentation("after drawing", &mesh, &drawn);
    assert_eq!(
        drawn.patches(&mesh).len(),
        7,
        "the stroke cuts the top in two"
    );
    let old_labels: std::collections::HashSet<PatchId> = original.labels.iter().copied().collect();
    let new_patch = drawn
        .labels
        .iter()
        .copied()
        .find(|l| !old_labels.contains(l))
        .unwrap();
    let new_faces: Vec<usize> = (0..mesh.faces.len())
        .filter(|&f| drawn.labels[f] == new_patch)
        .collect();
    let side = |f: usize| (mesh.triangle(f).iter().sum::<Vec3>() / 3.0).z.signum();
    assert!(
        new_faces.iter().all(|&f| side(f) == side(new_faces[0])),
        "the new patch is one half of the top"
    );
    // Erase the new seam: back to the original patches.
    let cut_from = original.labels[new_faces[0]];
    let pair = [cut_from.min(new_patch), cut_from.max(new_patch)];
    let new_seam = seams(&mesh, &drawn)
        .into_iter()
        .find(|s| s.patches == pair)
        .unwrap();
    let erased = erase_seam(&mesh, &drawn, new_seam.id).unwrap();
    assert_eq!(erased, original);
    // A closed loop inside the top would leave the rest of the top a ring: refused.
    let square = [
        (-25.0, -20.0),
        (25.0, -20.0),
        (25.0, 20.0),
        (-25.0, 20.0),
        (-25.0, -20.0),
    ];
    let loop_stroke: Vec<Vec3> = square.iter().map(|&(x, z)| Vec3::new(x, top, z)).collect();
    assert_refused_as_ring(draw_seam(&mesh, &original, &loop_stroke));
}

#[test]
fn edits_that_would_make_a_ring_or_cut_nothing_are_refused() {
    use coverwright::segment::edit::{EditError, draw_seam, erase_seam};
    let mesh = cover_of(&cylinder_points(40.0, 100.0, 64), CoverKind::Wrapping);
    let normals = mesh.face_normals();
    // Top, bottom, and the side in two halves (x > 0 and x < 0): four disks.
    let labels = (0..mesh.faces.len())
        .map(|f| {
            let n = normals[f];
            let c = mesh.triangle(f).iter().sum::<Vec3>() / 3.0;
            PatchId(if n.y > 0.7 {
                0
            } else if n.y < -0.7 {
                1
            } else if c.x > 0.0 {
                2
            } else {
                3
            })
        })
        .collect();
    let halves = Segmentation { labels };
    validate(&mesh, &halves).unwrap();
    // Erasing either seam between the halves would make the side a ring.
    let between: Vec<_> = seams(&mesh, &halves)
        .into_iter()
        .filter(|s| s.patches == [PatchId(2), PatchId(3)])
        .collect();
    assert_eq!(between.len(), 2, "two vertical seams join the halves");
    for seam in between {
        assert_refused_as_ring(erase_seam(&mesh, &halves, seam.id));
    }
    // A stroke that ends inside a patch cuts nothing.
    let stroke = [Vec3::new(41.0, 40.0, 0.0), Vec3::new(41.0, 60.0, 0.0)];
    assert_eq!(draw_seam(&mesh, &halves, &stroke), Err(EditError::NoSplit));
    assert_eq!(
        draw_seam(&mesh, &halves, &stroke[..1]),
        Err(EditError::ShortStroke)
    );
}

/// The edit was refused because it would leave a ring (a patch with two border loops).
fn assert_refused_as_ring(result: Result<Segmentation, coverwright::segment::edit::EditError>) {
    use coverwright::segment::edit::EditError;
    assert!(
        matches!(
            result,
            Err(EditError::Invalid(SegmentError::NotADisk {
                border_loops: 2,
                ..
            }))
        ),
        "{result:?}"
    );
}

/// A body with a hump, symmetric across x = 0 (and z = 0), off-centre along y.
fn symmetric_model() -> cover::CoverGeometry {
    use coverwright::mesh::demo::cuboid;
    let mut points = cuboid(Vec3::new(-50.0, 0.0, -30.0), Vec3::new(50.0, 40.0, 30.0)).positions;
    points.extend(cuboid(Vec3::new(-20.0, 40.0, -10.0), Vec3::new(20.0, 60.0, 10.0)).positions);
    cover::build(&points, &CoverParams::default()).unwrap()
}

/// The share of the area whose mirror image lies in the patch its own patch mirrors onto
/// most: 1 for a perfectly symmetric segmentation. Computed by pairing each face with the
/// face nearest its mirror image.
pub fn mirror_agreement(
    mesh: &TriMesh,
    segmentation: &Segmentation,
    mirror: &coverwright::segment::symmetry::Mirror,
) -> f32 {
    let centroids: Vec<Vec3> = (0..mesh.faces.len())
        .map(|f| mesh.triangle(f).iter().sum::<Vec3>() / 3.0)
        .collect();
    let areas: Vec<f32> = (0..mesh.faces.len())
        .map(|f| coverwright::mesh::triangle_area(mesh.triangle(f)))
        .collect();
    let mut votes: HashMap<(PatchId, PatchId), f32> = HashMap::new();
    for f in 0..mesh.faces.len() {
        let image = mirror.reflect(centroids[f]);
        let g = (0..mesh.faces.len())
            .min_by(|&a, &b| {
                (centroids[a] - image)
                    .length_squared()
                    .total_cmp(&(centroids[b] - image).length_squared())
            })
            .unwrap();
        *votes
            .entry((segmentation.labels[f], segmentation.labels[g]))
            .or_default() += areas[f];
    }
    let mut best: HashMap<PatchId, f32> = HashMap::new();
    for (&(a, _), &area) in &votes {
        let e = best.entry(a).or_default();
        *e = e.max(area);
    }
    best.values().sum::<f32>() / areas.iter().sum::<f32>()
}

#[test]
fn a_mirror_symmetric_model_gets_a_mirror_symmetric_segmentation() {
    use coverwright::segment::symmetry::{find_mirror, symmetrize};
    let geometry = symmetric_model();
    let mirror =
        find_mirror(&geometry.hull.mesh, Some(0)).expect("the model is symmetric across x");
    assert!(mirror.offset.abs() < 1e-3);
    let mesh = &geometry.target;
    for seed in 0..3 {
        let auto = auto_segment(
            mesh,
            &AutoOptions {
                seed,
                ..Default::default()
            },
        )
        .unwrap();
        let symmetric = symmetrize(mesh, &auto, &mirror);
        check_segmentation(&format!("symmetric seed {seed}"), mesh, &symmetric);
        let agreement = mirror_agreement(mesh, &symmetric, &mirror);
        assert!(
            agreement > 0.95,
            "seed {seed}: only {:.1}% of the area mirrors onto one patch",
            100.0 * agreement
        );
    }
    // The demo camera (lens and grip off-centre) has no mirror plane.
    let camera = cover::build(
        &coverwright::mesh::demo::camera().positions,
        &CoverParams::default(),
    )
    .unwrap();
    assert_eq!(find_mirror(&camera.hull.mesh, None), None);
}

#[test]
fn hand_edits_are_mirrored_onto_the_other_side() {
    use coverwright::segment::edit::{draw_seam_mirrored, erase_seam_mirrored};
    use coverwright::segment::symmetry::{find_mirror, symmetrize};
    let geometry = symmetric_model();
    let mirror = find_mirror(&geometry.hull.mesh, Some(0)).unwrap();
    let mesh = &geometry.target;
    let start = symmetrize(
        mesh,
        &auto_segment(mesh, &AutoOptions::default()).unwrap(),
        &mirror,
    );
    let before = start.patches(mesh).len();
    // Over the body's top at x = 35, from the front side to the back side.
    let top = 42.0;
    let stroke = [
        Vec3::new(35.0, top - 12.0, 32.0),
        Vec3::new(35.0, top, 0.0),
        Vec3::new(35.0, top - 12.0, -32.0),
    ];
    let drawn = draw_seam_mirrored(mesh, &start, &stroke, Some(&mirror)).unwrap();
    check_segmentation("mirrored draw", mesh, &drawn);
    assert_eq!(
        drawn.patches(mesh).len(),
        before + 2,
        "the seam and its mirror image each cut a patch"
    );
    assert!(
        mirror_agreement(mesh, &drawn, &mirror) > 0.95,
        "the edit kept the patches symmetric"
    );
    // Erasing the new seam erases its twin too.
    let erased =
        erase_seam_mirrored(mesh, &drawn, Vec3::new(35.0, top, 0.0), Some(&mirror)).unwrap();
    assert_eq!(erased.patches(mesh).len(), before);
    assert!(mirror_agreement(mesh, &erased, &mirror) > 0.95);
}

#[test]
fn a_closed_loop_around_a_corner_splits_the_patches_it_crosses_and_erasing_merges_them() {
    use coverwright::segment::edit::{draw_seam, erase_seam};
    let (mesh, original) = box_sides();
    let max = mesh
        .positions
        .iter()
        .fold(Vec3::splat(f32::NEG_INFINITY), |m, &p| m.max(p));
    // A closed loop 30 mm around the corner at `max`, over the three sides that meet there.
    let arc = |a: Vec3, b: Vec3, fixed: Vec3| -> Vec<Vec3> {
        (0..=8)
            .map(|i| {
                let t = std::f32::consts::FRAC_PI_2 * i as f32 / 8.0;
                fixed + 30.0 * (a * t.cos() + b * t.sin())
            })
            .collect()
    };
    let mut stroke = arc(-Vec3::X, -Vec3::Y, Vec3::new(max.x, max.y, max.z)); // on the +z side
    stroke.extend(
        arc(-Vec3::Y, -Vec3::Z, Vec3::new(max.x, max.y, max.z))
            .into_iter()
            .skip(1),
    ); // +x side
    stroke.extend(
        arc(-Vec3::Z, -Vec3::X, Vec3::new(max.x, max.y, max.z))
            .into_iter()
            .skip(1),
    ); // top
    let drawn = draw_seam(&mesh, &original, &stroke).unwrap();
    check_segmentation("corner loop", &mesh, &drawn);
    let before = original.patches(&mesh).len();
    assert_eq!(
        drawn.patches(&mesh).len(),
        before + 3,
        "each of the three sides loses its corner"
    );
    // Erase the three new seams, each between a corner piece and the side it came from.
    let old: std::collections::HashSet<PatchId> = original.labels.iter().copied().collect();
    let mut merged = drawn.clone();
    for piece in drawn
        .patches(&mesh)
        .iter()
        .map(|p| p.id)
        .filter(|id| !old.contains(id))
    {
        let face = drawn.labels.iter().position(|&l| l == piece).unwrap();
        let parent = original.labels[face];
        let seam = seams(&mesh, &merged)
            .into_iter()
            .find(|s| s.patches == [parent.min(piece), parent.max(piece)])
            .unwrap();
        merged = erase_seam(&mesh, &merged, seam.id).unwrap();
    }
    assert_eq!(
        merged, original,
        "erasing the loop's seams gives the original patches back"
    );
}

/// No patch of an automatic segmentation is under 1% of the cover's area.
fn assert_no_slivers(name: &str, mesh: &TriMesh, segmentation: &Segmentation) {
    let total = mesh.area();
    for patch in segmentation.patches(mesh) {
        let share = patch.area_mm2 / total;
        assert!(
            share >= 0.01,
            "{name}: patch {:?} is a sliver ({:.2}% of the area)",
            patch.id,
            100.0 * share
        );
    }
}

#[test]
fn repairs_merge_slivers_into_their_neighbours() {
    use coverwright::segment::auto::repair_to_disks;
    let (mesh, sides) = box_sides();
    // Cut two adjacent faces out of one side as a sliver patch of their own.
    let mut labels = sides.labels.clone();
    let first = 0usize;
    let neighbour = (1..mesh.faces.len())
        .find(|&g| {
            labels[g] == labels[first]
                && mesh.faces[g]
                    .iter()
                    .filter(|v| mesh.faces[first].contains(v))
                    .count()
                    == 2
        })
        .unwrap();
    labels[first] = PatchId(99);
    labels[neighbour] = PatchId(99);
    let with_sliver = Segmentation { labels };
    validate(&mesh, &with_sliver).unwrap();
    assert_eq!(with_sliver.patches(&mesh).len(), 7);
    let repaired = repair_to_disks(&mesh, with_sliver);
    assert_eq!(
        repaired.patches(&mesh).len(),
        6,
        "the sliver is merged back"
    );
    assert_no_slivers("repaired", &mesh, &repaired);
}

#[test]
fn the_independent_disk_check_refuses_what_is_no_disk() {
    let closed = cover_of(&sphere_points(30.0, 500, 1), CoverKind::Wrapping);
    let all: Vec<u32> = (0..closed.faces.len() as u32).collect();
    // A band of faces around the sphere's middle is a ring; two faces far apart are pieces.
    let band: Vec<u32> = all
        .iter()
        .copied()
        .filter(|&f| {
            let y = closed.triangle(f as usize).iter().map(|p| p.y).sum::<f32>() / 3.0;
            y.abs() < 8.0
        })
        .collect();
    let apart = vec![band[0], *all.last().unwrap()];
    for (what, faces) in [("closed", all.clone()), ("ring", band), ("pieces", apart)] {
        let caught = std::panic::catch_unwind(|| assert_disk(what, &closed, &faces));
        assert!(caught.is_err(), "{what}: passed as a disk");
    }
    assert_disk("one face", &closed, &all[..1]);
}
