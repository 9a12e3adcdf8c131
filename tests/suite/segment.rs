//! Segmentation into patches and seams: partition, disks, seams that match the labels,
//! determinism per seed, a box's six sides, and rings reported rather than accepted.

use crate::common::*;
use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::mesh::{TriMesh, sorted_edge};
use coverwright::segment::auto::{AutoOptions, auto_segment};
use coverwright::segment::{PatchId, SegmentError, Segmentation, seams, validate};
use glam::Vec3;
use std::collections::HashMap;

fn cover_of(points: &[Vec3], kind: CoverKind) -> TriMesh {
    cover::build(
        points,
        &CoverParams {
            kind,
            ..Default::default()
        },
    )
    .unwrap()
    .target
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
    // Independently: the edges whose two faces have different labels.
    let mut faces_of: HashMap<[u32; 2], Vec<usize>> = HashMap::new();
    for (f, face) in mesh.faces.iter().enumerate() {
        for i in 0..3 {
            faces_of
                .entry(sorted_edge(face[i], face[(i + 1) % 3]))
                .or_default()
                .push(f);
        }
    }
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
            }
        }
    }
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
