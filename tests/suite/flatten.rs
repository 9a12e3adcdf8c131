//! Flattening: every patch of every cover is shrink-free to the floor asked for, without
//! flipped triangles or a boundary crossing itself, the same bit for bit on every run; the
//! LSCM baseline shortens edges that the shrink-free method keeps; non-disks are refused.
//! Edge ratios, orientation and crossings are measured here, not taken from the report.

use crate::common::*;
use coverwright::cover::CoverKind;
use coverwright::flatten::split::split_curved;
use coverwright::flatten::{
    DEFAULT_STRETCH_LIMIT, Disk, FlattenError, FlattenOptions, Method, PAPER_MIN_RATIO,
    extract_patch, flatten,
};
use coverwright::mesh::io::load;
use coverwright::mesh::{TriMesh, sorted_edge};
use coverwright::segment::auto::{AutoOptions, auto_segment};
use coverwright::segment::{Patch, PatchId, Segmentation, validate};
use glam::{DVec2, Vec3};
use rand::Rng;
use std::collections::{HashMap, HashSet};

/// What the test measures of a pattern.
pub struct Measured {
    /// Smallest 2D/3D edge length ratio.
    pub min_ratio: f64,
    /// Largest 2D/3D edge length ratio: how far the pattern stretches the cloth.
    pub max_ratio: f64,
    /// Triangles turned over or with no area.
    pub flipped: usize,
    /// Pairs of outline edges that cross.
    pub crossings: usize,
    /// The pattern's area (mm²).
    pub area_2d: f64,
    /// The patch's area on the cover (mm²).
    pub area_3d: f64,
}

/// Measures the pattern `uv` of the patch `mesh` from the coordinates alone.
pub fn measure(mesh: &TriMesh, uv: &[DVec2]) -> Measured {
    assert_eq!(uv.len(), mesh.positions.len());
    let (mut min_ratio, mut max_ratio) = (f64::INFINITY, 0.0f64);
    for [a, b] in mesh.edges() {
        let l3 =
            (mesh.positions[a as usize].as_dvec3()).distance(mesh.positions[b as usize].as_dvec3());
        let l2 = uv[a as usize].distance(uv[b as usize]);
        min_ratio = min_ratio.min(l2 / l3);
        max_ratio = max_ratio.max(l2 / l3);
    }
    let flipped = mesh
        .faces
        .iter()
        .filter(|f| {
            let [a, b, c] = f.map(|v| uv[v as usize]);
            (b - a).perp_dot(c - a) <= 0.0
        })
        .count();
    let (mut area_3d, mut area_2d) = (0.0, 0.0);
    for face in &mesh.faces {
        let [a, b, c] = face.map(|v| mesh.positions[v as usize].as_dvec3());
        area_3d += 0.5 * (b - a).cross(c - a).length();
        let [a, b, c] = face.map(|v| uv[v as usize]);
        area_2d += 0.5 * (b - a).perp_dot(c - a);
    }
    Measured {
        min_ratio,
        max_ratio,
        flipped,
        crossings: boundary_crossings(mesh, uv),
        area_2d,
        area_3d,
    }
}

/// Pairs of boundary edges without a shared vertex that intersect in the pattern.
fn boundary_crossings(mesh: &TriMesh, uv: &[DVec2]) -> usize {
    let border = mesh.boundary_edges();
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let mut count = 0;
    for (i, &[a, b]) in border.iter().enumerate() {
        for &[c, d] in &border[i + 1..] {
            if a == c || a == d || b == c || b == d {
                continue;
            }
            let [pa, pb, pc, pd] = [a, b, c, d].map(|v| uv[v as usize]);
            if side(pa, pb, pc) * side(pa, pb, pd) <= 0.0
                && side(pc, pd, pa) * side(pc, pd, pb) <= 0.0
            {
                count += 1;
            }
        }
    }
    count
}

/// The most cloth a floor may cost, as pattern area over surface area: per patch, and for all
/// of a cover's patches together.
#[derive(Clone, Copy)]
struct Cost {
    patch_area: f64,
    cover_area: f64,
}

/// The most the paper's floor (0.94) and 1.0 may cost on the shared meshes, per patch and per
/// cover (the pooled figures the README gives are asserted by [`Pool::check`]).
const SHARED_COSTS: [Cost; 2] = [
    Cost {
        patch_area: 1.05,
        cover_area: 1.012,
    },
    Cost {
        patch_area: 1.10,
        cover_area: 1.07,
    },
];

/// The same on generated shapes: at 1.0 a sphere cut in six is the dearest (1.11 of its area).
const GENERATED_COSTS: [Cost; 2] = [
    SHARED_COSTS[0],
    Cost {
        patch_area: 1.12,
        cover_area: 1.11,
    },
];

/// The uniform scale that finishes a pattern stays this small: the refinement does the work.
const MAX_FINAL_SCALE: f64 = 1.01;

/// What many patterns cost together: their area over their patches' area (pooled, and the
/// mean of the patches' ratios) and the most stretched edge, all measured from the patterns.
#[derive(Default)]
struct Pool {
    area_2d: f64,
    area_3d: f64,
    ratio_sum: f64,
    patches: usize,
    worst_stretch: f64,
}

impl Pool {
    fn add(&mut self, m: &Measured) {
        self.area_2d += m.area_2d;
        self.area_3d += m.area_3d;
        self.ratio_sum += m.area_2d / m.area_3d;
        self.patches += 1;
        self.worst_stretch = self.worst_stretch.max(m.max_ratio);
    }

    /// Asserts the targets for hull patches: at a floor of 1.0 the patterns are at most 2%
    /// larger than the surface (pooled and as a mean) and no edge stretches past 1.3x; at the
    /// paper's 0.94 at most 0.3% larger, and no edge stretched past 1.22x.
    fn check(&self, what: &str, floor: f64) {
        let most = if floor >= 1.0 { 1.02 } else { 1.003 };
        let (pooled, mean) = (
            self.area_2d / self.area_3d,
            self.ratio_sum / self.patches as f64,
        );
        eprintln!(
            "{what}, floor {floor}: {} patches, area {pooled:.4} pooled, {mean:.4} mean, most stretched edge {:.3}",
            self.patches, self.worst_stretch
        );
        assert!(
            pooled <= most && mean <= most,
            "{what}, floor {floor}: the patterns are {pooled:.4} (pooled) and {mean:.4} (mean) x the surface (at most {most})"
        );
        let stretch = if floor >= 1.0 { 1.3 } else { 1.22 };
        assert!(
            self.worst_stretch <= stretch,
            "{what}, floor {floor}: an edge stretches {:.3} x (at most {stretch})",
            self.worst_stretch
        );
    }
}

/// Flattens every automatic patch of `mesh` with `options` and checks the floor, flips,
/// crossings and what the floor cost (`cost`); adds every pattern to `pool`; returns how many
/// patches were checked.
fn check_all_patches(
    name: &str,
    mesh: &TriMesh,
    auto: &AutoOptions,
    options: &FlattenOptions,
    cost: Cost,
    pool: &mut Pool,
) -> usize {
    let segmentation = auto_segment(mesh, auto).unwrap();
    let patches = segmentation.patches(mesh);
    let mut pooled = [0.0; 2];
    for patch in &patches {
        let (piece, _) = extract_patch(mesh, patch);
        let flat =
            flatten(&piece, options).unwrap_or_else(|e| panic!("{name} patch {:?}: {e}", patch.id));
        let m = measure(&piece, &flat.uv);
        let label = format!(
            "{name} seed {} patch {:?} floor {}",
            auto.seed, patch.id, options.min_ratio
        );
        assert!(
            m.min_ratio >= options.min_ratio,
            "{label}: min ratio {}",
            m.min_ratio
        );
        assert_eq!(m.flipped, 0, "{label}: flipped triangles");
        assert_eq!(m.crossings, 0, "{label}: the boundary crosses itself");
        assert_eq!(flat.report.shortened_edges, 0, "{label}: report disagrees");
        // What the floor costs: the cloth it adds, and the uniform scale that finishes it.
        let (area, scale) = (m.area_2d / m.area_3d, flat.report.final_scale);
        assert!(
            area <= cost.patch_area,
            "{label}: the pattern is {area:.4} x the patch's area (at most {})",
            cost.patch_area
        );
        assert!(
            (1.0..=MAX_FINAL_SCALE).contains(&scale),
            "{label}: finished by a uniform scale of {scale:.4}"
        );
        pooled[0] += m.area_2d;
        pooled[1] += m.area_3d;
        pool.add(&m);
    }
    let area = pooled[0] / pooled[1];
    assert!(
        area <= cost.cover_area,
        "{name} seed {} floor {}: the patterns are {area:.4} x the cover's area (at most {})",
        auto.seed,
        options.min_ratio,
        cost.cover_area
    );
    patches.len()
}

fn floors() -> [FlattenOptions; 2] {
    [PAPER_MIN_RATIO, 1.0].map(|min_ratio| FlattenOptions {
        min_ratio,
        ..Default::default()
    })
}

/// Generated shapes and the demo camera: what the flattening's constants are chosen on.
fn generated_shapes() -> Vec<(&'static str, Vec<Vec3>)> {
    vec![
        ("box", box_points(Vec3::new(120.0, 60.0, 80.0), 1)),
        ("cylinder", cylinder_points(40.0, 100.0, 48)),
        ("sphere", sphere_points(50.0, 1500, 2)),
        ("cloud", random_cloud(3000, true, 4)),
        ("cone", cone_points(40.0, 120.0, 48)),
        ("tetrahedron", tetrahedron_points(120.0)),
        ("demo camera", coverwright::mesh::demo::camera().positions),
    ]
}

#[test]
fn generated_covers_flatten_shrink_free() {
    let mut pools = [Pool::default(), Pool::default()];
    for (name, points) in generated_shapes() {
        for (kind, patches) in [(CoverKind::Wrapping, 6), (CoverKind::Draping, 5)] {
            let mesh = cover_of(&points, kind);
            for ((options, cost), pool) in floors().into_iter().zip(GENERATED_COSTS).zip(&mut pools)
            {
                let auto = AutoOptions {
                    patches,
                    ..Default::default()
                };
                let label = format!("{name} {kind:?}");
                check_all_patches(&label, &mesh, &auto, &options, cost, pool);
            }
        }
    }
    for (pool, options) in pools.iter().zip(floors()) {
        pool.check("generated shapes", options.min_ratio);
    }
}

#[test]
fn shared_mesh_patches_flatten_shrink_free() {
    let Some(dir) = shared_meshes() else { return };
    let mut pools = [Pool::default(), Pool::default()];
    for (file, opts) in shared_mesh_list() {
        let model = load(&dir.join(file), &opts).unwrap();
        for (kind, patches) in [(CoverKind::Wrapping, 6), (CoverKind::Draping, 5)] {
            let mesh = cover_of(&model.points, kind);
            for seed in [0, 1, 2] {
                for ((options, cost), pool) in
                    floors().into_iter().zip(SHARED_COSTS).zip(&mut pools)
                {
                    let auto = AutoOptions {
                        patches,
                        seed,
                        ..Default::default()
                    };
                    let label = format!("{file} {kind:?}");
                    check_all_patches(&label, &mesh, &auto, &options, cost, pool);
                }
            }
        }
    }
    for (pool, options) in pools.iter().zip(floors()) {
        pool.check("the shared meshes", options.min_ratio);
    }
}

/// A random connected set of faces grown from a random face, kept if it is a disk.
fn random_disk(mesh: &TriMesh, rng: &mut impl Rng) -> Option<TriMesh> {
    let edge_faces = edge_faces(mesh);
    let target = rng.random_range(20..mesh.faces.len() / 2);
    let mut chosen: Vec<usize> = vec![rng.random_range(0..mesh.faces.len())];
    let mut inside: HashSet<usize> = chosen.iter().copied().collect();
    while chosen.len() < target {
        let f = chosen[rng.random_range(0..chosen.len())];
        let face = mesh.faces[f];
        let i = rng.random_range(0..3);
        for &g in &edge_faces[&sorted_edge(face[i], face[(i + 1) % 3])] {
            if inside.insert(g) {
                chosen.push(g);
            }
        }
    }
    let faces: Vec<u32> = chosen.iter().map(|&f| f as u32).collect();
    let piece = piece_of(mesh, faces);
    let v = piece.positions.len() as i64;
    let e = piece.edges().len() as i64;
    let loops = boundary_loop_count(&piece);
    (v - e + piece.faces.len() as i64 == 1 && loops == 1).then_some(piece)
}

/// Boundary loops, counted by walking boundary vertices (a pinched vertex fails the walk).
fn boundary_loop_count(mesh: &TriMesh) -> usize {
    let border = mesh.boundary_edges();
    let mut degree: HashMap<u32, usize> = HashMap::new();
    for &[a, b] in &border {
        *degree.entry(a).or_default() += 1;
        *degree.entry(b).or_default() += 1;
    }
    if degree.values().any(|&d| d != 2) {
        return usize::MAX;
    }
    let mut parent: HashMap<u32, u32> = degree.keys().map(|&v| (v, v)).collect();
    fn root(parent: &mut HashMap<u32, u32>, v: u32) -> u32 {
        let p = parent[&v];
        if p == v {
            v
        } else {
            let r = root(parent, p);
            parent.insert(v, r);
            r
        }
    }
    for &[a, b] in &border {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        parent.insert(ra, rb);
    }
    let keys: Vec<u32> = parent.keys().copied().collect();
    keys.into_iter()
        .filter(|&v| root(&mut parent, v) == v)
        .count()
}

#[test]
fn random_disk_patches_flatten_shrink_free_and_deterministically() {
    let mut rng = rng(11);
    let meshes = [
        cover_of(&sphere_points(60.0, 1200, 5), CoverKind::Wrapping),
        cover_of(&random_cloud(2000, false, 6), CoverKind::Draping),
    ];
    let mut checked = 0;
    while checked < 24 {
        let mesh = &meshes[checked % 2];
        let Some(piece) = random_disk(mesh, &mut rng) else {
            continue;
        };
        let min_ratio = rng.random_range(0.9..=1.0);
        let options = FlattenOptions {
            min_ratio,
            ..Default::default()
        };
        let flat = flatten(&piece, &options).unwrap();
        let m = measure(&piece, &flat.uv);
        assert!(
            m.min_ratio >= min_ratio,
            "disk {checked}: {} < {min_ratio}",
            m.min_ratio
        );
        assert_eq!(m.flipped, 0, "disk {checked}");
        assert_eq!(m.crossings, 0, "disk {checked}");
        let again = flatten(&piece, &options).unwrap();
        let bits = |uv: &[DVec2]| {
            uv.iter()
                .flat_map(|p| [p.x.to_bits(), p.y.to_bits()])
                .collect::<Vec<_>>()
        };
        assert_eq!(
            bits(&flat.uv),
            bits(&again.uv),
            "disk {checked}: not deterministic"
        );
        checked += 1;
    }
}

#[test]
fn lscm_shortens_edges_that_shrink_free_keeps() {
    // A cap of a sphere: doubly curved, so an area-preserving map must shorten some edges.
    let mesh = cover_of(&sphere_points(50.0, 1500, 8), CoverKind::Wrapping);
    let faces: Vec<u32> = (0..mesh.faces.len() as u32)
        .filter(|&f| mesh.triangle(f as usize).iter().all(|p| p.y > 20.0))
        .collect();
    let cap = piece_of(&mesh, faces);
    let lscm = flatten(
        &cap,
        &FlattenOptions {
            method: Method::Lscm,
            ..Default::default()
        },
    )
    .unwrap();
    let shrink_free = flatten(&cap, &FlattenOptions::default()).unwrap();
    let (l, s) = (measure(&cap, &lscm.uv), measure(&cap, &shrink_free.uv));
    assert!(
        l.min_ratio < PAPER_MIN_RATIO,
        "LSCM min ratio {}",
        l.min_ratio
    );
    assert!(lscm.report.shortened_edges > 0);
    assert!(s.min_ratio >= PAPER_MIN_RATIO);
    // Recomputed from the pattern, and as the report gives it.
    let area = l.area_2d / l.area_3d;
    assert!(
        (area - 1.0).abs() < 1e-6,
        "LSCM is scaled to the area: {area}"
    );
    assert!((lscm.report.area_ratio - area).abs() < 1e-9);
    // The history starts with the shortened edges of the ARAP start and ends at none.
    assert_eq!(shrink_free.report.history.last(), Some(&0));
}

#[test]
fn a_flat_patch_flattens_to_itself() {
    // A jittered triangulated grid in a tilted plane.
    let mut rng = rng(9);
    let (u, v) = (
        Vec3::new(1.0, 0.5, 0.2).normalize(),
        Vec3::new(-0.3, 1.0, 0.4),
    );
    let v = (v - u * u.dot(v)).normalize();
    let n = 12;
    let positions = (0..=n)
        .flat_map(|i| (0..=n).map(move |j| (i, j)))
        .map(|(i, j)| {
            let (x, y) = (
                i as f32 * 8.0 + rng.random_range(-2.0..2.0),
                j as f32 * 8.0 + rng.random_range(-2.0..2.0),
            );
            u * x + v * y
        })
        .collect();
    let at = |i: u32, j: u32| i * (n + 1) + j;
    let faces = (0..n)
        .flat_map(|i| {
            (0..n).flat_map(move |j| {
                [
                    [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                    [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
                ]
            })
        })
        .collect();
    let grid = TriMesh { positions, faces };
    for method in [Method::ShrinkFree, Method::Lscm] {
        let flat = flatten(
            &grid,
            &FlattenOptions {
                method,
                ..Default::default()
            },
        )
        .unwrap();
        for [a, b] in grid.edges() {
            let l3 = grid.positions[a as usize]
                .as_dvec3()
                .distance(grid.positions[b as usize].as_dvec3());
            let l2 = flat.uv[a as usize].distance(flat.uv[b as usize]);
            assert!(
                (l2 / l3 - 1.0).abs() < 1e-5,
                "{method:?}: ratio {}",
                l2 / l3
            );
        }
    }
}

#[test]
fn non_disks_are_refused_with_a_reason() {
    // A closed cover, an open tube and two separate triangles.
    let closed = cover_of(&sphere_points(30.0, 500, 1), CoverKind::Wrapping);
    let (around, rows) = (24u32, 5u32);
    let tube = TriMesh {
        positions: (0..rows)
            .flat_map(|r| {
                (0..around).map(move |a| {
                    let t = std::f32::consts::TAU * a as f32 / around as f32;
                    Vec3::new(40.0 * t.cos(), 10.0 * r as f32, 40.0 * t.sin())
                })
            })
            .collect(),
        faces: (0..rows - 1)
            .flat_map(|r| {
                (0..around).flat_map(move |a| {
                    let at = |r: u32, a: u32| r * around + a % around;
                    [
                        [at(r, a), at(r + 1, a), at(r + 1, a + 1)],
                        [at(r, a), at(r + 1, a + 1), at(r, a + 1)],
                    ]
                })
            })
            .collect(),
    };
    let apart = TriMesh {
        positions: vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
            Vec3::new(5.0, 1.0, 0.0),
        ],
        faces: vec![[0, 1, 2], [3, 4, 5]],
    };
    for (name, mesh) in [("closed", closed), ("tube", tube), ("apart", apart)] {
        let Err(err) = flatten(&mesh, &FlattenOptions::default()) else {
            panic!("{name}: flattened");
        };
        assert!(
            matches!(err, FlattenError::NotADisk { .. }),
            "{name}: {err}"
        );
        assert!(err.to_string().contains("not a disk"), "{name}: {err}");
    }
    let flat = TriMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)],
        faces: vec![[0, 1, 2]],
    };
    assert!(matches!(
        flatten(&flat, &FlattenOptions::default()),
        Err(FlattenError::Degenerate(_))
    ));
    let options = FlattenOptions {
        min_ratio: 1.2,
        ..Default::default()
    };
    assert!(matches!(
        flatten(&TriMesh::default(), &options),
        Err(FlattenError::Options(_))
    ));
}

/// A ramp winding one and a half times around an axis (a strip of a helicoid rising 3 mm a
/// turn): a disk, but laid flat it winds around one and a half times too, over itself.
pub fn spiral_ramp() -> TriMesh {
    let (steps, across) = (180u32, 3u32);
    let positions = (0..=steps)
        .flat_map(|i| {
            let t = 3.0 * std::f32::consts::PI * i as f32 / steps as f32;
            (0..across).map(move |j| {
                let r = 40.0 + 10.0 * j as f32;
                Vec3::new(r * t.cos(), 3.0 * t / std::f32::consts::TAU, r * t.sin())
            })
        })
        .collect();
    let at = |i: u32, j: u32| i * across + j;
    let faces = (0..steps)
        .flat_map(|i| {
            (0..across - 1).flat_map(move |j| {
                [
                    [at(i, j), at(i, j + 1), at(i + 1, j + 1)],
                    [at(i, j), at(i + 1, j + 1), at(i + 1, j)],
                ]
            })
        })
        .collect();
    TriMesh { positions, faces }
}

#[test]
fn a_pattern_that_would_overlap_itself_is_refused() {
    let ramp = spiral_ramp();
    for method in [Method::ShrinkFree, Method::Lscm] {
        let options = FlattenOptions {
            method,
            ..Default::default()
        };
        match flatten(&ramp, &options) {
            Err(FlattenError::Unsewable { crossings, .. }) => {
                assert!(crossings > 0, "{method:?}: refused with no crossing")
            }
            Err(e) => panic!("{method:?}: refused for another reason: {e}"),
            Ok(flat) => panic!(
                "{method:?}: a ramp of one and a half turns flattened, with {} crossings",
                measure(&ramp, &flat.uv).crossings
            ),
        }
    }
    // Half a turn of the same ramp (60 of its 180 steps, 4 faces each) lies flat without
    // overlapping: it is not refused.
    let half = piece_of(&ramp, (0..240).collect());
    let flat = flatten(&half, &FlattenOptions::default()).expect("half a turn flattens");
    let m = measure(&half, &flat.uv);
    assert_eq!((m.flipped, m.crossings), (0, 0));
}

/// The faces `faces` of `mesh` as their own mesh.
fn piece_of(mesh: &TriMesh, faces: Vec<u32>) -> TriMesh {
    let patch = Patch {
        id: PatchId(0),
        vertices: 0,
        faces,
        area_mm2: 0.0,
    };
    extract_patch(mesh, &patch).0
}

/// Flattens every patch of `segmentation` with the CLI's defaults and checks, from the
/// patterns, that the report's verdict is what the most stretched edge says; returns the most
/// stretched edge of each patch (infinite for a pattern refused as folding over itself, where
/// `folds_allowed`).
fn stretches_judged(
    name: &str,
    mesh: &TriMesh,
    segmentation: &Segmentation,
    folds_allowed: bool,
) -> Vec<f64> {
    let options = FlattenOptions::default();
    segmentation
        .patches(mesh)
        .iter()
        .map(|patch| {
            let (piece, _) = extract_patch(mesh, patch);
            let flat = match flatten(&piece, &options) {
                Ok(flat) => flat,
                Err(FlattenError::Unsewable { .. }) if folds_allowed => return f64::INFINITY,
                Err(e) => panic!("{name} patch {:?}: {e}", patch.id),
            };
            let m = measure(&piece, &flat.uv);
            let label = format!("{name} patch {:?}", patch.id);
            assert!(m.min_ratio >= options.min_ratio, "{label}: {}", m.min_ratio);
            assert_eq!(
                (m.flipped, m.crossings),
                (0, 0),
                "{label}: flips, crossings"
            );
            assert_eq!(
                flat.report.too_curved(),
                m.max_ratio > DEFAULT_STRETCH_LIMIT,
                "{label}: judged {:?} with an edge stretched {:.3}x",
                flat.report.flattenability,
                m.max_ratio
            );
            m.max_ratio
        })
        .collect()
}

#[test]
fn too_curved_patches_are_cut_until_they_flatten_well() {
    // Too few patches for the shape: each is a cap that cannot lie flat without stretching.
    let cases = [
        (
            "sphere",
            sphere_points(50.0, 1500, 2),
            CoverKind::Draping,
            1,
        ),
        (
            "sphere",
            sphere_points(50.0, 1500, 2),
            CoverKind::Wrapping,
            2,
        ),
        ("cone", cone_points(40.0, 120.0, 48), CoverKind::Draping, 1),
        (
            "box",
            box_points(Vec3::new(120.0, 60.0, 80.0), 1),
            CoverKind::Draping,
            1,
        ),
        (
            "demo camera",
            coverwright::mesh::demo::camera().positions,
            CoverKind::Draping,
            2,
        ),
    ];
    let mut curved_before = 0;
    for (name, points, kind, patches) in cases {
        let name = format!("{name} {kind:?} in {patches}");
        let mesh = cover_of(&points, kind);
        let auto = AutoOptions {
            patches,
            ..Default::default()
        };
        let segmentation = auto_segment(&mesh, &auto).unwrap();
        let before = stretches_judged(&name, &mesh, &segmentation, true);
        curved_before += before
            .iter()
            .filter(|&&s| s > DEFAULT_STRETCH_LIMIT)
            .count();
        let split = split_curved(&mesh, &segmentation, &FlattenOptions::default()).unwrap();
        validate(&mesh, &split.segmentation)
            .unwrap_or_else(|e| panic!("{name}: a piece is not a disk: {e}"));
        let after = stretches_judged(&name, &mesh, &split.segmentation, false);
        let worst = after.iter().copied().fold(0.0, f64::max);
        eprintln!(
            "{name}: most stretched edge {:.3} in {} patches, {worst:.3} in {} after {} cuts",
            before.iter().copied().fold(0.0, f64::max),
            before.len(),
            after.len(),
            split.cuts.len()
        );
        assert!(
            worst <= DEFAULT_STRETCH_LIMIT,
            "{name}: after cutting, an edge still stretches {worst:.3}x"
        );
        assert!(
            split.still_curved.is_empty(),
            "{name}: {:?}",
            split.still_curved
        );
    }
    assert!(
        curved_before >= 4,
        "the cases should start too curved ({curved_before})"
    );
}

#[test]
fn shared_mesh_patches_need_no_cut_or_get_one() {
    let Some(dir) = shared_meshes() else { return };
    for (file, opts) in shared_mesh_list() {
        let model = load(&dir.join(file), &opts).unwrap();
        for (kind, patches) in [(CoverKind::Wrapping, 6), (CoverKind::Draping, 5)] {
            let mesh = cover_of(&model.points, kind);
            let auto = AutoOptions {
                patches,
                ..Default::default()
            };
            let segmentation = auto_segment(&mesh, &auto).unwrap();
            let split = split_curved(&mesh, &segmentation, &FlattenOptions::default()).unwrap();
            let name = format!("{file} {kind:?}");
            // As the README says: at 1000 vertices none of them needs a cut.
            assert!(split.cuts.is_empty(), "{name}: cut {:?}", split.cuts);
            validate(&mesh, &split.segmentation).unwrap();
            let worst = stretches_judged(&name, &mesh, &split.segmentation, false)
                .into_iter()
                .fold(0.0, f64::max);
            assert!(worst <= DEFAULT_STRETCH_LIMIT, "{name}: {worst:.3}x");
        }
    }
}

/// The README's account of the benches' patches: the Anderson-mixed ARAP settles in fewer
/// iterations than plain ARAP from the same start, at a lower energy, and the refinement to a
/// floor of 1.0 factors the matrix only a few times, where it used to refactor at every
/// reweighting (once per iteration).
#[test]
fn mixing_and_lazy_refactoring_save_iterations_and_factorisations_on_the_bench_patches() {
    use coverwright::flatten::arap::Arap;
    use coverwright::flatten::shrink_free::{self, arap_only};
    for (name, patch) in crate::bench_patches::bench_patches() {
        let disk = Disk::new(&patch).unwrap();
        let (mut mixed, mut plain) = (
            arap_only(&disk, true).unwrap(),
            arap_only(&disk, false).unwrap(),
        );
        // The energies recomputed from the positions (the pins play no part in them).
        let ones = vec![1.0; disk.edges.len()];
        let arap = Arap::new(&disk, [0, 1]).unwrap();
        for run in [&mut mixed, &mut plain] {
            run.energy = arap.fit(&run.uv, &ones, &ones).1;
        }
        let options = FlattenOptions {
            min_ratio: 1.0,
            ..Default::default()
        };
        let flat = shrink_free::flatten(&disk, &options).unwrap();
        assert_eq!(
            flat.arap_iterations, mixed.iterations,
            "patch {name}: the flattening's ARAP is the mixed one"
        );
        let refinement = flat.history.len() - 1;
        eprintln!(
            "patch {name}: ARAP mixed {} iterations to {:.5}, plain {} to {:.5}; at 1.0 {} factorisations in {refinement} refinement iterations",
            mixed.iterations, mixed.energy, plain.iterations, plain.energy, flat.factorisations
        );
        assert!(
            mixed.energy < plain.energy && 2 * mixed.iterations <= plain.iterations + 1,
            "patch {name}: mixed {} iterations to {}, plain {} to {}",
            mixed.iterations,
            mixed.energy,
            plain.iterations,
            plain.energy
        );
        assert!(
            flat.factorisations <= 3 && flat.factorisations < refinement,
            "patch {name}: {} factorisations in {refinement} iterations",
            flat.factorisations
        );
    }
}
