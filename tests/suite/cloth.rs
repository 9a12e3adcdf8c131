//! The sewn cover as cloth: sewing the pattern pieces back over C0, and relaxing it outside
//! the hull: nothing inside G, no edge stretched past the limit, no NaN, the same every run;
//! openings read from seams and cut into the cloth.

use crate::common::*;
use coverwright::cloth::opening::{OpenSeam, Opening, Part, cut};
use coverwright::cloth::relax::{Contact, Hull, RelaxParams, relax};
use coverwright::cloth::{Cloth, SewError, SewnPiece};
use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::flatten::{FlattenOptions, Patterns, flatten_patches};
use coverwright::mesh::TriMesh;
use coverwright::mesh::sorted_edge;
use coverwright::segment::SeamId;
use coverwright::segment::auto::{AutoOptions, auto_segment};
use glam::Vec3;

/// A cover's G and C0 and its patches' patterns.
struct Sewing {
    guide: TriMesh,
    target: TriMesh,
    patterns: Patterns,
}

fn sewing(points: &[Vec3], kind: CoverKind) -> Sewing {
    let geometry = cover::build(
        points,
        &CoverParams {
            kind,
            ..Default::default()
        },
    )
    .unwrap();
    let segmentation = auto_segment(&geometry.target, &AutoOptions::default()).unwrap();
    let patterns =
        flatten_patches(&geometry.target, &segmentation, &FlattenOptions::default()).unwrap();
    Sewing {
        guide: geometry.guide.mesh,
        target: geometry.target,
        patterns,
    }
}

impl Sewing {
    fn cloth(&self) -> Result<Cloth, SewError> {
        Cloth::from_patterns(&self.target, &self.patterns)
    }
}

#[test]
fn the_sewn_cover_relaxes_outside_the_hull_within_its_stretch() {
    for (name, points) in [
        ("box", box_points(Vec3::new(120.0, 60.0, 80.0), 3)),
        ("sphere", sphere_points(50.0, 1500, 4)),
        ("cylinder", cylinder_points(40.0, 100.0, 48)),
    ] {
        let s = sewing(&points, CoverKind::Wrapping);
        let mut cloth = s.cloth().unwrap();
        // Sewn from shrink-free pieces, C0 itself stretches no edge past the floor's slack.
        assert!(
            cloth.max_strain() <= 1.0 / 0.94 - 1.0 + 1e-4,
            "{name}: {}",
            cloth.max_strain()
        );
        assert!(
            cloth.edges.iter().any(|e| e.seam),
            "{name}: seams are marked"
        );
        let hull = Hull::new(&s.guide).unwrap();
        let mut witness = Contact::default();
        let params = RelaxParams::default();
        let start = cloth.positions.clone();
        for _ in 0..60 {
            relax(&mut cloth, &params);
            hull.push_out(&mut cloth, &mut witness);
        }
        assert!(cloth.positions.iter().all(|p| p.is_finite()), "{name}: NaN");
        let inside = cloth
            .positions
            .iter()
            .filter(|p| {
                winding_number(&s.guide, **p) > 0.5 && distance_to_mesh(&s.guide, **p) > 1e-3
            })
            .count();
        assert_eq!(inside, 0, "{name}: vertices inside G");
        let strain = cloth.max_strain();
        assert!(
            strain <= params.max_stretch + 0.01,
            "{name}: strain {strain}"
        );
        // The preview stays the cover's shape: no vertex wanders far from C0.
        let moved = start
            .iter()
            .zip(&cloth.positions)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0, f32::max);
        assert!(moved < 10.0, "{name}: a vertex moved {moved} mm");
        // Deterministic.
        let (mut again, mut again_witness) = (s.cloth().unwrap(), Contact::default());
        for _ in 0..60 {
            relax(&mut again, &params);
            hull.push_out(&mut again, &mut again_witness);
        }
        assert!(again == cloth, "{name}: not the same twice");
    }
}

#[test]
fn pieces_must_cover_every_face_once() {
    let s = sewing(
        &box_points(Vec3::new(80.0, 80.0, 80.0), 1),
        CoverKind::Wrapping,
    );
    let p = &s.patterns;
    let pieces: Vec<SewnPiece> = (1..p.patches.len())
        .map(|i| SewnPiece {
            faces: &p.patches[i].faces,
            local_faces: &p.meshes[i].faces,
            uv: &p.flats[i].uv,
        })
        .collect();
    assert!(matches!(
        Cloth::sewn(&s.target, &pieces),
        Err(SewError::Coverage(_, 0))
    ));
}

#[test]
fn openings_are_read_as_seams_or_their_parts() {
    let seam = |text: &str| text.parse::<OpenSeam>();
    assert_eq!(seam("3").unwrap(), OpenSeam::whole(SeamId(3)));
    assert_eq!(seam("3:0.25").unwrap(), OpenSeam::middle(SeamId(3), 0.25));
    assert_eq!(
        seam("3:0.25@end").unwrap(),
        OpenSeam {
            part: Part::End,
            ..OpenSeam::middle(SeamId(3), 0.25)
        }
    );
    for text in ["3", "3:0.25", "3:0.5@start", "3:0.125@end"] {
        assert_eq!(seam(text).unwrap().to_string(), text, "printed as read");
    }
    for bad in ["x", "3:0", "3:1.5", "3:half", "-1", "3:0.5@middle", "3@end"] {
        assert!(seam(bad).is_err(), "{bad}");
    }
    let s = sewing(
        &box_points(Vec3::new(120.0, 60.0, 80.0), 3),
        CoverKind::Wrapping,
    );
    let segmentation = auto_segment(&s.target, &AutoOptions::default()).unwrap();
    let seams = coverwright::segment::seams(&s.target, &segmentation);
    let longest = seams
        .iter()
        .max_by(|a, b| a.length_mm.total_cmp(&b.length_mm))
        .unwrap();
    let whole =
        Opening::from_seams(&s.target.positions, &seams, &[OpenSeam::whole(longest.id)]).unwrap();
    assert_eq!(whole.edges.len(), longest.edges.len());
    assert!((whole.length_mm - longest.length_mm).abs() < 1e-3);
    let quarter = Opening::from_seams(
        &s.target.positions,
        &seams,
        &[OpenSeam::middle(longest.id, 0.25)],
    )
    .unwrap();
    let edge = longest.length_mm / longest.edges.len() as f32;
    assert!(
        (quarter.length_mm - 0.25 * longest.length_mm).abs() <= 2.0 * edge,
        "{} of {}",
        quarter.length_mm,
        longest.length_mm
    );
    assert!(quarter.edges.is_subset(&whole.edges));
    // A part from an end starts at that end's vertex and runs the fraction along the seam;
    // the two halves from either end make the whole seam between them.
    let part = |part: Part, fraction: f32| {
        let open = OpenSeam {
            part,
            ..OpenSeam::middle(longest.id, fraction)
        };
        Opening::from_seams(&s.target.positions, &seams, &[open]).unwrap()
    };
    let (first, last) = (longest.edges[0], longest.edges[longest.edges.len() - 1]);
    let start = part(Part::Start, 0.5);
    let end = part(Part::End, 0.5);
    assert!(start.edges.contains(&sorted_edge(first[0], first[1])));
    assert!(!start.edges.contains(&sorted_edge(last[0], last[1])));
    assert!(end.edges.contains(&sorted_edge(last[0], last[1])));
    assert!(!end.edges.contains(&sorted_edge(first[0], first[1])));
    assert!((start.length_mm - 0.5 * longest.length_mm).abs() <= 2.0 * edge);
    let both: std::collections::BTreeSet<[u32; 2]> =
        start.edges.union(&end.edges).copied().collect();
    assert_eq!(both, whole.edges);
    let tiny = Opening::from_seams(
        &s.target.positions,
        &seams,
        &[OpenSeam::middle(longest.id, 0.001)],
    )
    .unwrap();
    assert_eq!(tiny.edges.len(), 1, "the smallest opening is one edge");
    let missing = OpenSeam::whole(SeamId(999));
    assert!(
        Opening::from_seams(&s.target.positions, &seams, &[missing])
            .unwrap_err()
            .contains("no seam 999")
    );
}

#[test]
fn cutting_an_opening_parts_the_cloth_there_only() {
    let s = sewing(
        &box_points(Vec3::new(120.0, 60.0, 80.0), 3),
        CoverKind::Wrapping,
    );
    let segmentation = auto_segment(&s.target, &AutoOptions::default()).unwrap();
    let seams = coverwright::segment::seams(&s.target, &segmentation);
    let seam = &seams[0];
    let opening = Opening::from_seams(
        &s.target.positions,
        &seams,
        &[OpenSeam::middle(seam.id, 0.5)],
    )
    .unwrap();
    let mut cloth = s.cloth().unwrap();
    let before = cloth.positions.len();
    assert!(
        cloth.mesh().boundary_edges().is_empty(),
        "a wrapping cover is closed"
    );
    let origin = cut(&mut cloth, &opening);
    // An open stretch of k edges inside a seam: its k - 1 inner vertices get a copy, its ends
    // stay joined, and each open edge becomes two border edges.
    assert_eq!(cloth.positions.len() - before, opening.edges.len() - 1);
    let border = cloth.mesh().boundary_edges();
    assert_eq!(border.len(), 2 * opening.edges.len());
    for [a, b] in border {
        let edge = sorted_edge(origin[a as usize], origin[b as usize]);
        assert!(opening.edges.contains(&edge), "only open edges part");
    }
    for (v, &o) in origin.iter().enumerate() {
        assert_eq!(
            cloth.positions[v], cloth.positions[o as usize],
            "a copy starts where its vertex is"
        );
    }
}

#[test]
fn every_fabric_preset_keeps_the_cloth_within_its_stretch() {
    use coverwright::cloth::relax::{FABRICS, relax_outside};
    assert_eq!(RelaxParams::default(), RelaxParams::WOVEN);
    let s = sewing(
        &box_points(Vec3::new(120.0, 60.0, 80.0), 3),
        CoverKind::Wrapping,
    );
    let hull = Hull::new(&s.guide).unwrap();
    let mut limits = Vec::new();
    for (name, params) in FABRICS {
        let (mut cloth, mut witness) = (s.cloth().unwrap(), Contact::default());
        for _ in 0..60 {
            relax_outside(&mut cloth, &params, &hull, &mut witness);
        }
        let strain = cloth.max_strain();
        assert!(
            strain <= params.max_stretch + 0.01,
            "{name}: strain {strain} past its {} limit",
            params.max_stretch
        );
        limits.push(params.max_stretch);
    }
    assert!(limits.is_sorted_by(|a, b| a > b), "from stretchy to stiff");
}

/// The shortest edge's length over its rest length, and the smallest face's area over its
/// rest triangle's, recomputed from the positions.
fn most_shrunk(cloth: &Cloth) -> (f32, f32) {
    let edge = cloth.edge_strains().fold(f32::INFINITY, f32::min) + 1.0;
    let area = cloth
        .faces
        .iter()
        .zip(&cloth.rest)
        .map(|(f, r)| {
            let [a, b, c] = f.map(|v| cloth.positions[v as usize]);
            let now = 0.5 * (b - a).cross(c - a).length();
            now / (0.5 * (r[1] - r[0]).perp_dot(r[2] - r[0]).abs())
        })
        .fold(f32::INFINITY, f32::min);
    (edge, area)
}

#[test]
fn bunched_cloth_pushes_back_instead_of_collapsing() {
    // The paper's relaxation resists excessive shrinkage: cloth crushed to a tenth of its
    // size (faces at under 1% of their area, a bunch no real cloth could be squeezed into)
    // pushes back with the default fabric, where nothing else moves it. A closed cover
    // crushed whole cannot simply grow back (its pushes along the surface mostly cancel), but
    // its faces open up; with shrinking free, as before, they stay crushed.
    let s = sewing(&sphere_points(50.0, 1500, 4), CoverKind::Wrapping);
    let crushed = || {
        let mut cloth = s.cloth().unwrap();
        let centre = cloth.positions.iter().sum::<Vec3>() / cloth.positions.len() as f32;
        cloth
            .positions
            .iter_mut()
            .for_each(|p| *p = centre + (*p - centre) * 0.1);
        cloth
    };
    let relaxed = |params: &RelaxParams| {
        let mut cloth = crushed();
        for _ in 0..300 {
            relax(&mut cloth, params);
        }
        most_shrunk(&cloth)
    };
    let (edge, area) = most_shrunk(&crushed());
    assert!(edge < 0.1 && area < 0.01, "crushed: {edge}, {area}");
    let (edge, area) = relaxed(&RelaxParams::default());
    assert!(
        edge >= 0.15,
        "the shortest edge is {edge} of its rest length"
    );
    assert!(area >= 0.03, "a face is down to {area} of its rest area");
    let free = RelaxParams {
        max_shrink: 1.0,
        ..RelaxParams::default()
    };
    let (_, area) = relaxed(&free);
    assert!(
        area < 0.015,
        "with shrinking free a face stays at {area} of its area"
    );
}
