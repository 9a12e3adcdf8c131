//! Covers sewn as `design` sews them, and the openings the uncovering tests and examples cut:
//! whole seams around the highest patches, half the seams, part of one seam, and straight
//! slits across the cover along a plane, of any length and not tied to the seams. No
//! crate-internal paths, so an example can include this file too.

use coverwright::cloth::Cloth;
use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::cloth::relax::{Contact, Hull, RelaxParams, relax_outside};
use coverwright::cloth::uncover::{Uncover, UncoverParams, Verdict, test_cover};
use coverwright::cover::{self, CoverGeometry, CoverParams};
use coverwright::flatten::{FlattenOptions, Patterns, flatten_patches};
use coverwright::mesh::{TriMesh, sorted_edge};
use coverwright::pattern::PatternOptions;
use coverwright::pattern::tested::PrintedCover;
use coverwright::segment::auto::{AutoOptions, auto_segment};
use coverwright::segment::{self, PatchId, Seam};
use coverwright::sim::uncover::PREVIEW_TICKS;
use glam::Vec3;
use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap};

/// A wrapping cover sewn from its patterns as `design` sews it with its defaults, with its
/// seams and its patches highest first.
pub struct Sewn {
    /// The cover (C0) and G.
    pub geometry: CoverGeometry,
    /// The seams between the automatic patches.
    pub seams: Vec<Seam>,
    /// The cloth sewn from the flattened patches (before smoothing: see [`Sewn::cloth_for`]).
    pub cloth: Cloth,
    /// The flattened patches.
    pub patterns: Patterns,
    /// The patches by the mean height of their faces, highest first.
    pub by_height: Vec<PatchId>,
}

/// The cover of `points`, segmented, flattened and sewn with the CLI's defaults.
pub fn sewn(points: &[Vec3]) -> Sewn {
    let geometry = cover::build(points, &CoverParams::default()).expect("cover");
    let segmentation = auto_segment(&geometry.target, &AutoOptions::default()).expect("patches");
    let patterns = flatten_patches(&geometry.target, &segmentation, &FlattenOptions::default())
        .expect("flatten");
    let cloth = Cloth::from_patterns(&geometry.target, &patterns).expect("sewn");
    let height = |faces: &[u32]| {
        let sum: f32 = faces
            .iter()
            .map(|&f| geometry.target.triangle(f as usize)[0].y)
            .sum();
        sum / faces.len() as f32
    };
    let mut by_height: Vec<_> = patterns.patches.iter().collect();
    by_height.sort_by(|a, b| height(&b.faces).total_cmp(&height(&a.faces)));
    let by_height = by_height.into_iter().map(|p| p.id).collect();
    Sewn {
        seams: segment::seams(&geometry.target, &segmentation),
        geometry,
        cloth,
        patterns,
        by_height,
    }
}

/// The whole of `seam`, open.
pub fn whole(seam: &Seam) -> OpenSeam {
    OpenSeam::whole(seam.id)
}

/// An opening of a sewn cover, picked among its seams.
pub type PickOpening = fn(&Sewn) -> Vec<OpenSeam>;

/// The openings of the README's uncovering table, by the names it gives them.
pub const TABLE_OPENINGS: [(&str, PickOpening); 4] = [
    ("around the top patch", Sewn::around_top),
    ("around the two highest patches", |s| s.around_highest(2)),
    ("half the seams", Sewn::half),
    ("a tenth of one seam", Sewn::slit),
];

impl Sewn {
    /// Every seam around the `n` highest patches.
    pub fn around_highest(&self, n: usize) -> Vec<OpenSeam> {
        let highest = &self.by_height[..n];
        let around = self
            .seams
            .iter()
            .filter(|s| s.patches.iter().any(|p| highest.contains(p)));
        around.map(whole).collect()
    }

    /// Every seam around the top patch.
    pub fn around_top(&self) -> Vec<OpenSeam> {
        self.around_highest(1)
    }

    /// The first half of the seams.
    pub fn half(&self) -> Vec<OpenSeam> {
        let half = &self.seams[..self.seams.len() / 2];
        half.iter().map(whole).collect()
    }

    /// The middle tenth of the top patch's first seam.
    pub fn slit(&self) -> Vec<OpenSeam> {
        vec![OpenSeam {
            fraction: 0.1,
            ..self.around_top()[0]
        }]
    }

    /// The cloth users' tests sew for `opening`: the pieces as the pattern's defaults print
    /// them (smoothed), the opening as hems.
    pub fn cloth_for(&self, opening: &Opening) -> Cloth {
        self.bench()
            .sew(opening)
            .expect("the printed pattern sews")
            .0
    }

    /// The cover ready to test any opening as users' tests do: printed with the pattern's
    /// defaults, relaxed and pulled off with the CLI's.
    pub fn bench(&self) -> PrintedCover {
        PrintedCover {
            cover: self.geometry.target.clone(),
            guide: self.geometry.guide.mesh.clone(),
            patterns: self.patterns.clone(),
            seams: self.seams.clone(),
            options: PatternOptions::default(),
            floor: FlattenOptions::default().min_ratio,
            uncover: UncoverParams::default(),
            relax: RelaxParams::default(),
        }
    }

    /// The opening made of `open`.
    pub fn opening(&self, open: &[OpenSeam]) -> Opening {
        Opening::from_seams(&self.geometry.target.positions, &self.seams, open).expect("opening")
    }

    /// The plain test of `opening` with the defaults and the preview users get (the CLI's
    /// and the window's), to a verdict.
    pub fn test_as_users_get_it(&self, opening: &Opening) -> Uncover {
        self.test_with(opening, &UncoverParams::default())
    }

    /// The same with the test's parameters `params` (the relaxation's defaults).
    pub fn test_with(&self, opening: &Opening, params: &UncoverParams) -> Uncover {
        let guide = &self.geometry.guide.mesh;
        let relaxation = RelaxParams::default();
        let run = test_cover(
            self.cloth_for(opening),
            guide,
            opening,
            PREVIEW_TICKS,
            params,
            &relaxation,
            |_| true,
        );
        run.expect("the test runs").0
    }

    /// The same test, watched: run step by step as [`Uncover::step`] runs it, and before each
    /// step the cloth's strain as the test's defaults judge it, recomputed from its positions
    /// and the rest triangles of its faces ([`judged_strain`]), and whether the step's advance moved the opening, seen from the
    /// positions. Returns the test, the cut cloth and that record, one entry per tick; the
    /// verdict is checked to be the plain test's.
    pub fn watched_as_users_get_it(&self, opening: &Opening) -> (Uncover, Cloth, Vec<Watched>) {
        let (params, relaxation) = (UncoverParams::default(), RelaxParams::default());
        let guide = &self.geometry.guide.mesh;
        let hull = Hull::new(guide).expect("G");
        let (mut cloth, mut contact) = (self.cloth_for(opening), Contact::default());
        for _ in 0..PREVIEW_TICKS {
            relax_outside(&mut cloth, &relaxation, &hull, &mut contact);
        }
        let limit = params.strain_limit(&relaxation);
        let mut test = Uncover::new(&mut cloth, opening, guide, limit).expect("the test starts");
        contact.follow_cut(&test.origin);
        let mut record = Vec::new();
        while test.verdict.is_none() {
            let before = cloth.positions.clone();
            let strain = judged_strain(&cloth, params.strain_quantile);
            test.advance_opening(&mut cloth, &hull, &params);
            let advanced = cloth.positions != before;
            record.push(Watched { strain, advanced });
            test.drag(&mut cloth, &params);
            relax_outside(&mut cloth, &relaxation, &hull, &mut contact);
            test.detect(&cloth, &params, &relaxation)
                .expect("a verdict");
        }
        let plain = self.test_as_users_get_it(opening);
        assert_eq!(test.verdict, plain.verdict, "the steps are the test's");
        (test, cloth, record)
    }
}

/// The README uncovering table's cells for `test` of `opening`, after the model and the
/// opening's name: length (mm), verdict, iterations, ticks, covered before → after, and the
/// largest judged strain.
pub fn table_cells(opening: &Opening, test: &Uncover) -> [String; 6] {
    let covered = &test.covered_history;
    let strain = test.strain_history.iter().fold(0.0f32, |a, &b| a.max(b));
    let verdict = match test.verdict {
        Some(Verdict::Success) => "success".to_string(),
        Some(Verdict::Stuck(reason)) => format!("stuck: {reason}"),
        None => "none".to_string(),
    };
    [
        format!("{:.0}", opening.length_mm),
        verdict,
        test.iterations().to_string(),
        test.ticks.to_string(),
        format!(
            "{} → {} of {}",
            covered[0],
            covered[covered.len() - 1],
            test.ray_count()
        ),
        format!("{:+.1}%", 100.0 * strain),
    ]
}

/// One tick of a watched test: the judged strain before it, and whether it moved the opening.
pub struct Watched {
    /// The cloth's strain before the tick, judged as the test judges it (the quantile of the
    /// edges' strains its parameters name), recomputed from the positions.
    pub strain: f32,
    /// Whether the tick's advance moved any vertex.
    pub advanced: bool,
}

/// The `q` quantile (the `round(q (n - 1))`-th smallest) of the strains of `cloth`'s `n`
/// edges: each edge's length over its length in its faces' rest triangles, less one (an edge
/// on a seam takes the larger strain of its two faces: the shorter piece stretches first).
pub fn judged_strain(cloth: &Cloth, q: f32) -> f32 {
    let mut strains: std::collections::HashMap<[u32; 2], f32> = Default::default();
    for (face, rest) in cloth.faces.iter().zip(&cloth.rest) {
        for k in 0..3 {
            let (a, b) = (face[k], face[(k + 1) % 3]);
            let [pa, pb] = [a, b].map(|v| cloth.positions[v as usize]);
            let strain = pa.distance(pb) / rest[k].distance(rest[(k + 1) % 3]) - 1.0;
            let slot = strains
                .entry(sorted_edge(a, b))
                .or_insert(f32::NEG_INFINITY);
            *slot = slot.max(strain);
        }
    }
    let mut strains: Vec<f32> = strains.into_values().collect();
    strains.sort_by(f32::total_cmp);
    strains[((strains.len() - 1) as f32 * q).round() as usize]
}

/// A slit about `length_mm` long, centred where `axis` (a unit direction from `centre`) leaves
/// the cover and running both ways from there along the plane spanned by `axis` and `across`:
/// a chain of cover edges, each half found as the path through the cover's edges that keeps
/// closest to that plane. The opening's length is the chain's own (a little more than asked
/// where the edges zigzag about the plane).
pub fn slit(cover: &TriMesh, centre: Vec3, axis: Vec3, across: Vec3, length_mm: f32) -> Opening {
    let normal = axis.cross(across).normalize();
    let height = |v: u32| (cover.positions[v as usize] - centre).dot(normal).abs();
    let mean_edge = cover.mean_edge_length();
    let start = (0..cover.positions.len() as u32)
        .filter(|&v| height(v) < mean_edge)
        .max_by(|&a, &b| {
            let up = |v: u32| (cover.positions[v as usize] - centre).dot(axis) - height(v);
            up(a).total_cmp(&up(b))
        })
        .expect("the plane meets the cover");
    let (distance, previous) = near_plane_paths(cover, start, &height, mean_edge);
    let side = |v: u32| (cover.positions[v as usize] - centre).dot(across.normalize());
    let half = 0.5 * length_mm;
    let mut edges = BTreeSet::new();
    for sign in [1.0f32, -1.0] {
        let end = (0..cover.positions.len() as u32)
            .filter(|&v| height(v) < 0.5 * mean_edge && side(v) * sign > 0.0)
            .filter(|&v| distance[v as usize].is_finite())
            .min_by(|&a, &b| {
                let miss = |v: u32| (distance[v as usize] - half).abs();
                miss(a).total_cmp(&miss(b))
            })
            .expect("the plane's section reaches both sides");
        let mut v = end;
        while v != start {
            let p = previous[v as usize];
            edges.insert(sorted_edge(p, v));
            v = p;
        }
    }
    let length_mm = edges
        .iter()
        .map(|&[a, b]| cover.positions[a as usize].distance(cover.positions[b as usize]))
        .sum();
    Opening { edges, length_mm }
}

/// The slit the calibration cuts: `length_mm` long where `axis` leaves G (`guide`, the
/// vertices of G) from its centre, across the widest extent of that end (the direction, in 5
/// degree steps, along which G is widest), so the slit opens into the largest loop.
pub fn slit_across_end(cover: &TriMesh, guide: &[Vec3], axis: Vec3, length_mm: f32) -> Opening {
    let centre = guide.iter().sum::<Vec3>() / guide.len() as f32;
    let extent = |u: Vec3| {
        let (lo, hi) = guide.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
            (lo.min(p.dot(u)), hi.max(p.dot(u)))
        });
        hi - lo
    };
    let (a, b) = axis.any_orthonormal_pair();
    let across = (0..36)
        .map(|k| {
            let t = (k as f32 * 5.0).to_radians();
            a * t.cos() + b * t.sin()
        })
        .max_by(|u, v| extent(*u).total_cmp(&extent(*v)))
        .unwrap_or(a);
    slit(cover, centre, axis, across, length_mm)
}

/// Dijkstra from `start` over the cover's edges, each edge costing its length times a penalty
/// that grows with its ends' distance from the plane (`height`): paths that follow the plane.
/// Returns per vertex the path's length along the cover (not its cost) and its previous vertex.
fn near_plane_paths(
    cover: &TriMesh,
    start: u32,
    height: &dyn Fn(u32) -> f32,
    mean_edge: f32,
) -> (Vec<f32>, Vec<u32>) {
    let n = cover.positions.len();
    let mut neighbours = vec![Vec::new(); n];
    for [a, b] in cover.edges() {
        neighbours[a as usize].push(b);
        neighbours[b as usize].push(a);
    }
    let mut cost = vec![f32::INFINITY; n];
    let mut length = vec![f32::INFINITY; n];
    let mut previous = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    cost[start as usize] = 0.0;
    length[start as usize] = 0.0;
    // Costs are never negative, so their bits sort as they do (as segment::edit's paths).
    heap.push(Reverse((0f32.to_bits(), start)));
    while let Some(Reverse((bits, v))) = heap.pop() {
        let c = f32::from_bits(bits);
        if c > cost[v as usize] {
            continue;
        }
        for &w in &neighbours[v as usize] {
            let l = cover.positions[v as usize].distance(cover.positions[w as usize]);
            let penalty = 1.0 + 8.0 * (height(v) + height(w)) / mean_edge;
            if c + l * penalty < cost[w as usize] {
                cost[w as usize] = c + l * penalty;
                length[w as usize] = length[v as usize] + l;
                previous[w as usize] = v;
                heap.push(Reverse((cost[w as usize].to_bits(), w)));
            }
        }
    }
    (length, previous)
}
