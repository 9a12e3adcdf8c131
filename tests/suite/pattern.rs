//! The printable pattern: true scale, pieces that do not overlap, seam numbers on exactly the
//! two pieces that meet at the seam, matching notches, hems on the opening and the open
//! bottom, and an SVG that parses and measures what the patterns measure.

use crate::common::*;
use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::cover::{self, CoverKind, CoverParams};
use coverwright::flatten::{FlattenOptions, Patterns, flatten_patches};
use coverwright::mesh::TriMesh;
use coverwright::pattern::grain::GrainRule;
use coverwright::pattern::svg::to_svg;
use coverwright::pattern::{
    self, CALIBRATION_MM, EdgeKind, Pattern, PatternError, PatternOptions, Title, boundary_loop,
};
use coverwright::segment::auto::{AutoOptions, auto_segment};
use coverwright::segment::{self, Seam, SeamId};
use geo::{Area, BooleanOps, Contains};
use glam::{DVec2, DVec3, Vec3};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// The default options without outline smoothing.
pub const UNSMOOTHED: PatternOptions = PatternOptions {
    seam_allowance_mm: 10.0,
    sheet_width_mm: 1400.0,
    gap_mm: 5.0,
    notch_spacing_mm: 60.0,
    smoothing: 0,
    placements: Vec::new(),
    outline_edits: Vec::new(),
    grain: GrainRule::Woven,
    grains: Vec::new(),
    // The nesting stops at its budget of work; a time limit far off keeps slow debug
    // builds under a loaded test run from cutting it short (and the layout from changing).
    nest_seconds: 60.0,
    nest_seed: 1,
    title: Title {
        name: String::new(),
        kind: String::new(),
    },
    fold_pairs: None,
};

pub struct Design {
    pub cover: TriMesh,
    pub patterns: Patterns,
    pub seams: Vec<Seam>,
}

pub fn design(points: &[Vec3], kind: CoverKind) -> Design {
    design_in(
        points,
        kind,
        if kind == CoverKind::Wrapping { 6 } else { 5 },
    )
}

/// [`design`] cut into `patches` patches.
pub fn design_in(points: &[Vec3], kind: CoverKind, patches: usize) -> Design {
    let params = CoverParams {
        kind,
        ..Default::default()
    };
    let geometry = cover::build(points, &params).unwrap();
    let auto = AutoOptions {
        patches,
        ..Default::default()
    };
    let segmentation = auto_segment(&geometry.target, &auto).unwrap();
    let patterns =
        flatten_patches(&geometry.target, &segmentation, &FlattenOptions::default()).unwrap();
    Design {
        seams: segment::seams(&geometry.target, &segmentation),
        cover: geometry.target,
        patterns,
    }
}

/// `piece`'s longest run of a kind `wanted` takes, its middle stitch point, its two ends,
/// and the unit chord between them.
fn middle_of_longest(
    piece: &pattern::Piece,
    wanted: impl Fn(EdgeKind) -> bool,
) -> (pattern::Run, usize, [usize; 2], DVec2) {
    let run = *piece
        .runs
        .iter()
        .filter(|r| wanted(r.kind))
        .max_by(|a, b| a.length_mm.total_cmp(&b.length_mm))
        .unwrap();
    let n = piece.stitch.len();
    let at = (run.from + (run.to - run.from) / 2) % n;
    let ends = [run.from % n, run.to % n];
    let chord = (piece.stitch[ends[1]] - piece.stitch[ends[0]]).normalize();
    (run, at, ends, chord)
}

/// The demo camera's wrapping cover, as `design` makes it.
pub fn demo_design() -> Design {
    design(
        &coverwright::mesh::demo::camera().positions,
        CoverKind::Wrapping,
    )
}

impl Design {
    pub fn pattern(&self, opening: &BTreeSet<[u32; 2]>, options: &PatternOptions) -> Pattern {
        pattern::build(&self.cover, &self.patterns, &self.seams, opening, options).unwrap()
    }
}

/// The distance from `q` to the closed outline `points`.
fn distance_to_outline(q: DVec2, points: &[DVec2]) -> f64 {
    (0..points.len())
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % points.len()]);
            let t = ((q - a).dot(b - a) / (b - a).length_squared().max(1e-300)).clamp(0.0, 1.0);
            q.distance(a + t * (b - a))
        })
        .fold(f64::INFINITY, f64::min)
}

fn perimeter(points: &[DVec2]) -> f64 {
    (0..points.len())
        .map(|i| points[i].distance(points[(i + 1) % points.len()]))
        .sum()
}

/// Checks what every laid-out pattern must show (unsmoothed: the stitch line is then exactly
/// the flattened boundary).
fn check(name: &str, d: &Design, p: &Pattern, options: &PatternOptions) {
    assert_eq!(
        options.smoothing, 0,
        "the checks compare with the flattened boundary"
    );
    assert_eq!(
        p.pieces.len(),
        d.patterns.patches.len(),
        "{name}: a piece per patch"
    );
    for (piece, (mesh, flat)) in p
        .pieces
        .iter()
        .zip(d.patterns.meshes.iter().zip(&d.patterns.flats))
    {
        // True scale: the stitch line is the flattened boundary, moved rigidly.
        let boundary: Vec<DVec2> = boundary_loop(mesh)
            .unwrap()
            .iter()
            .map(|&v| flat.uv[v as usize])
            .collect();
        let (a, b) = (perimeter(&piece.stitch), perimeter(&boundary));
        assert!(
            (a - b).abs() <= 1e-6 * b,
            "{name}: piece {} perimeter {a} against {b}",
            piece.patch.0
        );
        assert!(
            pattern::signed_area(&piece.stitch) > 0.0,
            "{name}: counter-clockwise, right side up"
        );
        // The cut line stands the allowance outside the stitch line, all round: it encloses
        // every stitch point, and each of its points (its corners, and the middle of each of
        // its straight pieces, where a rounded corner's chord sags most) lies at the allowance
        // from the stitch line.
        let allowance = options.seam_allowance_mm;
        let cut = pattern::to_geo(&piece.cut);
        for q in &piece.stitch {
            assert!(
                cut.contains(&geo::Point::new(q.x, q.y)),
                "{name}: piece {} has a stitch point outside its cut line",
                piece.patch.0
            );
        }
        for (i, &a) in piece.cut.iter().enumerate() {
            let b = piece.cut[(i + 1) % piece.cut.len()];
            for (q, low) in [(a, 0.99), (0.5 * (a + b), 0.97)] {
                let d = distance_to_outline(q, &piece.stitch);
                assert!(
                    (low * allowance..=1.01 * allowance).contains(&d),
                    "{name}: piece {}: a cut point {d:.3} mm from the stitch line, not {allowance}",
                    piece.patch.0
                );
            }
        }
        // On the sheet.
        for q in &piece.cut {
            assert!(
                q.x >= -1e-9
                    && q.x <= p.sheet_mm.x + 1e-9
                    && q.y >= -1e-9
                    && q.y <= p.sheet_mm.y + 1e-9
            );
        }
    }
    no_overlaps(name, p);
    // The share of the fabric used, recomputed: the cut pieces' area over the sheet, whose
    // width is the fabric's and whose length ends a gap past the farthest piece.
    let area: f64 = p
        .pieces
        .iter()
        .map(|q| pattern::to_geo(&q.cut).unsigned_area())
        .sum();
    let farthest = p.pieces.iter().flat_map(|q| &q.cut).map(|q| q.y);
    let farthest = farthest.fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (p.sheet_mm.y - (farthest + options.gap_mm)).abs() < 1e-6,
        "{name}: the sheet is {} mm long, the pieces end at {farthest}",
        p.sheet_mm.y
    );
    assert!(
        (p.utilisation - area / (p.sheet_mm.x * p.sheet_mm.y)).abs() < 1e-9,
        "{name}: utilisation {} against {} recomputed",
        p.utilisation,
        area / (p.sheet_mm.x * p.sheet_mm.y)
    );
    // Each seam on exactly the two pieces that meet there, numbered and notched alike.
    for seam in &d.seams {
        let kind = EdgeKind::Seam(seam.id);
        let on: Vec<_> = p
            .pieces
            .iter()
            .filter(|q| q.runs.iter().any(|r| r.kind == kind))
            .collect();
        if on.is_empty() {
            continue; // an opened seam is a hem on both sides
        }
        let patches: Vec<u32> = on.iter().map(|q| q.patch.0).collect();
        assert_eq!(
            patches,
            seam.patches.map(|x| x.0).to_vec(),
            "{name}: seam {}",
            seam.id.0
        );
        let labels: Vec<usize> = on
            .iter()
            .map(|q| q.labels.iter().filter(|l| l.seam == Some(seam.id)).count())
            .collect();
        let notches: Vec<usize> = on
            .iter()
            .map(|q| q.notches.iter().filter(|n| n.seam == seam.id).count())
            .collect();
        assert!(
            labels.iter().all(|&n| n >= 1),
            "{name}: seam {} unnumbered",
            seam.id.0
        );
        assert_eq!(labels[0], labels[1]);
        assert_eq!(notches[0], notches[1], "{name}: seam {} notches", seam.id.0);
        assert!(notches[0] >= 1);
        // A seam that needs easing says so on its longer side, and only there.
        let m = p.seams.iter().find(|m| m.id == seam.id).unwrap();
        let eased: Vec<u32> = on
            .iter()
            .filter(|q| {
                q.labels
                    .iter()
                    .any(|l| l.seam == Some(seam.id) && l.text.ends_with("EASE"))
            })
            .map(|q| q.patch.0)
            .collect();
        let longer = if m.length_a_mm >= m.length_b_mm {
            patches[0]
        } else {
            patches[1]
        };
        assert_eq!(
            eased,
            if m.easing { vec![longer] } else { vec![] },
            "{name}: seam {}",
            seam.id.0
        );
    }
    assert!(p.utilisation > 0.0 && p.utilisation <= 1.0);
}

#[test]
fn pieces_keep_their_size_do_not_overlap_and_number_their_seams() {
    let options = UNSMOOTHED;
    for (name, points, kind) in [
        (
            "camera",
            coverwright::mesh::demo::camera().positions,
            CoverKind::Wrapping,
        ),
        (
            "camera draping",
            coverwright::mesh::demo::camera().positions,
            CoverKind::Draping,
        ),
        ("sphere", sphere_points(50.0, 1500, 4), CoverKind::Wrapping),
        (
            "box",
            box_points(Vec3::new(120.0, 60.0, 80.0), 3),
            CoverKind::Wrapping,
        ),
    ] {
        let d = design(&points, kind);
        let p = d.pattern(&BTreeSet::new(), &options);
        check(name, &d, &p, &options);
        let hems = p
            .pieces
            .iter()
            .flat_map(|q| &q.runs)
            .filter(|r| r.kind == EdgeKind::Hem)
            .count();
        match kind {
            CoverKind::Wrapping => assert_eq!(hems, 0, "{name}: a closed cover has no hem"),
            CoverKind::Draping => assert!(hems > 0, "{name}: the open bottom is hemmed"),
        }
    }
}

#[test]
fn the_opening_is_hemmed_and_a_narrow_sheet_lengthens_the_layout() {
    let d = demo_design();
    let open = [OpenSeam::whole(SeamId(0))];
    let opening = Opening::from_seams(&d.cover.positions, &d.seams, &open).unwrap();
    let wide = UNSMOOTHED;
    let p = d.pattern(&opening.edges, &wide);
    check("opened", &d, &p, &wide);
    let hemmed: Vec<u32> = p
        .pieces
        .iter()
        .filter(|q| q.runs.iter().any(|r| r.kind == EdgeKind::Hem))
        .map(|q| q.patch.0)
        .collect();
    assert_eq!(
        hemmed,
        d.seams[0].patches.map(|x| x.0).to_vec(),
        "both sides of the opening are hems"
    );
    let narrow = PatternOptions {
        sheet_width_mm: 300.0,
        ..wide.clone()
    };
    let tall = d.pattern(&opening.edges, &narrow);
    check("narrow", &d, &tall, &narrow);
    assert!(
        tall.sheet_mm.y > p.sheet_mm.y,
        "a narrower sheet needs more length"
    );
    let too_narrow = PatternOptions {
        sheet_width_mm: 60.0,
        ..wide
    };
    let error =
        pattern::build(&d.cover, &d.patterns, &d.seams, &opening.edges, &too_narrow).unwrap_err();
    assert!(error.to_string().contains("does not fit"), "{error}");
    // The sheet the error names takes every piece.
    let PatternError::TooWide { needed, .. } = error else {
        panic!("{error}")
    };
    let fitted = PatternOptions {
        sheet_width_mm: needed,
        ..too_narrow
    };
    let laid = d.pattern(&opening.edges, &fitted);
    check("fitted", &d, &laid, &fitted);
}

/// Length of an SVG path of straight segments (`M x y L x y ...`).
fn path_length(d: &str) -> f64 {
    let numbers: Vec<f64> = d
        .split(|c: char| c == 'M' || c == 'L' || c == 'Z' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap())
        .collect();
    let points: Vec<DVec2> = numbers.chunks(2).map(|c| DVec2::new(c[0], c[1])).collect();
    points.windows(2).map(|w| w[0].distance(w[1])).sum()
}

#[test]
fn the_svg_is_true_scale_and_names_each_seam_on_two_pieces() {
    let d = demo_design();
    let p = d.pattern(&BTreeSet::new(), &PatternOptions::default());
    let text = to_svg(&p);
    let doc = roxmltree::Document::parse(&text).expect("the SVG parses");
    let root = doc.root_element();
    let mm = |v: &str| {
        v.strip_suffix("mm")
            .expect("sizes in mm")
            .parse::<f64>()
            .unwrap()
    };
    let (width, height) = (
        mm(root.attribute("width").unwrap()),
        mm(root.attribute("height").unwrap()),
    );
    let view: Vec<f64> = root
        .attribute("viewBox")
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(
        view,
        vec![0.0, 0.0, width, height],
        "one user unit is one millimetre"
    );
    assert!((width - p.sheet_mm.x).abs() < 1e-3);
    // Each piece's stitch paths add up to its stitch line.
    let pieces: Vec<_> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("piece"))
        .collect();
    assert_eq!(pieces.len(), p.pieces.len());
    let mut seam_pieces: HashMap<String, BTreeSet<String>> = HashMap::new();
    for (node, piece) in pieces.iter().zip(&p.pieces) {
        let stitched: f64 = node
            .descendants()
            .filter(|n| n.attribute("class") == Some("stitch"))
            .map(|n| path_length(n.attribute("d").unwrap()))
            .sum();
        let expected = perimeter(&piece.stitch);
        assert!(
            (stitched - expected).abs() < 1e-2,
            "stitch line {stitched} mm against {expected} mm"
        );
        for label in node
            .descendants()
            .filter(|n| n.attribute("class") == Some("seam-number"))
        {
            seam_pieces
                .entry(label.attribute("data-seam").unwrap().to_string())
                .or_default()
                .insert(node.attribute("data-patch").unwrap().to_string());
        }
    }
    assert_eq!(seam_pieces.len(), d.seams.len(), "every seam is numbered");
    for (seam, on) in &seam_pieces {
        assert_eq!(on.len(), 2, "seam {seam} is numbered on {on:?}");
    }
    let square = doc
        .descendants()
        .find(|n| n.attribute("class") == Some("calibration"))
        .expect("a calibration square");
    assert_eq!(CALIBRATION_MM, 50.0);
    let side = path_length(square.attribute("d").unwrap()) / 3.0; // three sides, then Z
    assert!(
        (side - 50.0).abs() < 1e-3,
        "the calibration square's side is {side} mm"
    );
}

#[test]
fn the_pdf_tiles_onto_pages_at_true_scale() {
    use coverwright::pattern::pdf::{MARGIN_MM, OVERLAP_MM, Paper, tiles, to_pdf};
    let d = demo_design();
    let options = PatternOptions {
        sheet_width_mm: 500.0,
        ..PatternOptions::default()
    };
    let p = d.pattern(&BTreeSet::new(), &options);
    let drawing = p.drawing_size();
    for (paper, page) in [
        (Paper::A4, DVec2::new(210.0, 297.0)),
        (Paper::Letter, DVec2::new(215.9, 279.4)),
    ] {
        // Pages across and down: the drawing over the printable window, less the overlap.
        let window = page - DVec2::splat(2.0 * MARGIN_MM);
        let need = |extent: f64, w: f64| ((extent - OVERLAP_MM) / (w - OVERLAP_MM)).ceil() as usize;
        let (across, down) = (need(drawing.x, window.x), need(drawing.y, window.y));
        assert_eq!(tiles(drawing, paper), (across, down));
        // Every part of the drawing lands on some page's window.
        assert!(across as f64 * (window.x - OVERLAP_MM) + OVERLAP_MM >= drawing.x);
        assert!(down as f64 * (window.y - OVERLAP_MM) + OVERLAP_MM >= drawing.y);
        let pages = page_sizes_mm(&to_pdf(&p, paper));
        assert_eq!(pages.len(), across * down, "{paper:?}");
        for mm in pages {
            assert!(
                (mm - page).abs().max_element() < 0.01,
                "{paper:?} page is {mm} mm"
            );
        }
    }
    // Unpaged: one page the size of the drawing.
    assert_eq!(page_sizes_mm(&to_pdf(&p, Paper::None)).len(), 1);
}

/// The size of each page of the PDF `bytes` in millimetres, from its media box.
pub fn page_sizes_mm(bytes: &[u8]) -> Vec<DVec2> {
    let doc = lopdf::Document::load_mem(bytes).expect("the PDF parses");
    let number = |v: &lopdf::Object| {
        v.as_float()
            .map(f64::from)
            .or_else(|_| v.as_i64().map(|i| i as f64))
            .unwrap()
    };
    doc.get_pages()
        .values()
        .map(|&id| {
            let page = doc.get_object(id).unwrap().as_dict().unwrap();
            let media = page.get(b"MediaBox").unwrap().as_array().unwrap();
            let size: Vec<f64> = media.iter().map(number).collect();
            DVec2::new(size[2] - size[0], size[3] - size[1]) * 25.4 / 72.0
        })
        .collect()
}

/// No two cut outlines overlap.
pub fn no_overlaps(name: &str, p: &Pattern) {
    for (i, a) in p.pieces.iter().enumerate() {
        for b in &p.pieces[i + 1..] {
            let overlap = pattern::to_geo(&a.cut)
                .intersection(&pattern::to_geo(&b.cut))
                .unsigned_area();
            assert!(
                overlap < 1e-6,
                "{name}: pieces {} and {} overlap by {overlap} mm2",
                a.patch.0,
                b.patch.0
            );
        }
    }
}

/// Where the flattening `(mesh, uv)` puts the pattern's point `p` on the cover: by its weights
/// in the flattened triangle that holds it (or that it lies nearest inside, past the border).
fn on_cover_at((mesh, uv): (&coverwright::mesh::TriMesh, &Vec<DVec2>), p: DVec2) -> DVec3 {
    let weights = |f: &[u32; 3]| {
        let [a, b, c] = f.map(|v| uv[v as usize]);
        let area = (b - a).perp_dot(c - a);
        let wb = (p - a).perp_dot(c - a) / area;
        let wc = (b - a).perp_dot(p - a) / area;
        [1.0 - wb - wc, wb, wc]
    };
    let face = mesh
        .faces
        .iter()
        .max_by(|f, g| {
            let least = |f: &[u32; 3]| weights(f).into_iter().fold(f64::INFINITY, f64::min);
            least(f).total_cmp(&least(g))
        })
        .expect("a patch has faces");
    let w = weights(face);
    (0..3)
        .map(|k| mesh.positions[face[k] as usize].as_dvec3() * w[k])
        .sum()
}

/// Where the flattening `(mesh, uv)` puts the pattern's point `p` on the cover, if it lies in
/// one of its triangles.
fn inside_on_cover(
    (mesh, uv): (&coverwright::mesh::TriMesh, &Vec<DVec2>),
    p: DVec2,
) -> Option<DVec3> {
    mesh.faces.iter().find_map(|f| {
        let [a, b, c] = f.map(|v| uv[v as usize]);
        let area = (b - a).perp_dot(c - a);
        let wb = (p - a).perp_dot(c - a) / area;
        let wc = (b - a).perp_dot(p - a) / area;
        let w = [1.0 - wb - wc, wb, wc];
        w.iter().all(|&x| x >= -1e-9).then(|| {
            (0..3)
                .map(|k| mesh.positions[f[k] as usize].as_dvec3() * w[k])
                .sum()
        })
    })
}

/// Sum of the turning angles along a polyline: how much it zigzags.
fn turning(points: &[DVec2]) -> f64 {
    points
        .windows(3)
        .map(|w| (w[1] - w[0]).angle_to(w[2] - w[1]).abs())
        .sum()
}

#[test]
fn smoothing_straightens_outlines_along_one_line_per_seam() {
    let d = demo_design();
    let raw = d.pattern(&BTreeSet::new(), &UNSMOOTHED);
    let smooth = d.pattern(
        &BTreeSet::new(),
        &PatternOptions {
            smoothing: 8,
            ..UNSMOOTHED
        },
    );
    let (mut before, mut after) = (0.0, 0.0);
    for (a, b) in raw.pieces.iter().zip(&smooth.pieces) {
        for (ra, rb) in a.runs.iter().zip(&b.runs) {
            let pa: Vec<DVec2> = pattern::run_points(&a.stitch, ra).collect();
            let pb: Vec<DVec2> = pattern::run_points(&b.stitch, rb).collect();
            // Corners stay where they were (on the piece: the layout may place it anew).
            let chord = |p: &[DVec2]| p[0].distance(p[p.len() - 1]);
            assert!(
                (chord(&pa) - chord(&pb)).abs() < 1e-6,
                "piece {}: a corner moved",
                a.patch.0
            );
            before += turning(&pa);
            after += turning(&pb);
        }
    }
    assert!(
        after < 0.5 * before,
        "turning {before:.1} rad before, {after:.1} after"
    );
    // Both sides of every seam follow one line on the cover, on the demo and on a sphere in
    // two patches (one seam all round each).
    for (name, d) in [
        ("demo", &d),
        (
            "sphere in two",
            &design_in(
                &crate::shapes::sphere_points(50.0, 400, 1),
                CoverKind::Wrapping,
                2,
            ),
        ),
    ] {
        on_one_line(name, d);
    }
}

/// Checks that both sides of every seam of `d` follow one line on the cover: the seam's
/// points smoothed in 3D and put back onto the cover, as each side's run gives them. Each
/// side's stitch points that lie inside its own flattened patch, carried back onto the cover
/// through it, are on the line the other side's run gives.
fn on_one_line(name: &str, d: &Design) {
    let none = BTreeSet::new();
    let smoothed = PatternOptions {
        smoothing: 8,
        ..UNSMOOTHED
    };
    let pieces = pattern::outlines(&d.cover, &d.patterns, &d.seams, &none, &smoothed).unwrap();
    let surface = coverwright::mesh::parry_bridge::Surface::new(&d.cover).unwrap();
    // Per seam, per side: the line its run gives, and its points found inside its patch.
    let mut sides: BTreeMap<u32, Vec<(Vec<DVec3>, Vec<DVec3>)>> = BTreeMap::new();
    let mut points = 0;
    for (index, piece) in pieces.iter().enumerate() {
        let (mesh, uv) = (&d.patterns.meshes[index], &d.patterns.flats[index].uv);
        let (_, global) = coverwright::flatten::extract_patch(&d.cover, &d.patterns.patches[index]);
        let local = |g: u32| global.iter().position(|&v| v == g).unwrap();
        // The piece is its flattening mirrored where its first point's x is negated.
        let first = uv[local(piece.vertices[0])];
        let mirrored = (piece.stitch[0].x + first.x).abs() < 1e-9 && first.x.abs() > 1e-6;
        let n = piece.vertices.len();
        for run in &piece.runs {
            let pattern::EdgeKind::Seam(seam) = run.kind else {
                continue;
            };
            let mut line: Vec<DVec3> = (run.from..=run.to)
                .map(|i| d.cover.positions[piece.vertices[i % n] as usize].as_dvec3())
                .collect();
            pattern::smooth::smooth_points(&mut line, 8);
            let last = line.len() - 1;
            for p in &mut line[1..last] {
                *p = surface.closest_point(p.as_vec3()).0.as_dvec3();
            }
            let inside: Vec<DVec3> = pattern::run_points(&piece.stitch, run)
                .filter_map(|p| {
                    points += 1;
                    let p = if mirrored { DVec2::new(-p.x, p.y) } else { p };
                    inside_on_cover((mesh, uv), p)
                })
                .collect();
            sides.entry(seam.0).or_default().push((line, inside));
        }
    }
    let off = |q: DVec3, line: &[DVec3]| {
        line.windows(2)
            .map(|w| {
                let t = ((q - w[0]).dot(w[1] - w[0]) / w[0].distance_squared(w[1]).max(1e-30))
                    .clamp(0.0, 1.0);
                q.distance(w[0].lerp(w[1], t))
            })
            .fold(f64::INFINITY, f64::min)
    };
    let mut found = 0;
    for (seam, two) in &sides {
        let [(line_a, inside_a), (line_b, inside_b)] = &two[..] else {
            continue;
        };
        for (inside, line) in [(inside_a, line_b), (inside_b, line_a)] {
            for &q in inside {
                let apart = off(q, line);
                assert!(
                    apart < 1e-6 * (1.0 + q.length()),
                    "{name}: seam {seam}: a stitch point lies {apart:.4} mm off the other side's line"
                );
                found += 1;
            }
        }
    }
    // About half of a seam's points lie on either side of it.
    assert!(
        3 * found > points,
        "{name}: {found} of {points} stitch points found inside their patches"
    );
}

#[test]
fn pieces_placed_by_hand_stay_and_the_rest_fit_around_them() {
    let d = demo_design();
    let placement = pattern::Placement {
        patch: d.patterns.patches[2].id,
        centre: DVec2::new(300.0, 120.0),
        angle: 0.5,
    };
    let options = PatternOptions {
        sheet_width_mm: 600.0,
        placements: vec![placement],
        ..UNSMOOTHED
    };
    let p = d.pattern(&BTreeSet::new(), &options);
    check("placed", &d, &p, &options);
    let piece = p
        .pieces
        .iter()
        .find(|q| q.patch == placement.patch)
        .unwrap();
    let (min, size) = pattern::layout::extent(&piece.cut);
    assert!(
        (min + 0.5 * size).distance(placement.centre) < 1e-6,
        "the piece stays where it was put"
    );
    // Laid out again with nothing else changed: the same place, and the others unchanged.
    let again = d.pattern(&BTreeSet::new(), &options);
    assert_eq!(again, p);
    // A piece pinned where the layout put it (its turn kept) stays exactly there.
    let other = &p.pieces[4];
    let (min, size) = pattern::layout::extent(&other.cut);
    let pinned = PatternOptions {
        placements: vec![
            placement,
            pattern::Placement {
                patch: other.patch,
                centre: min + 0.5 * size,
                angle: other.turn,
            },
        ],
        ..options.clone()
    };
    let same = d.pattern(&BTreeSet::new(), &pinned);
    let moved = same.pieces[4].stitch.iter().zip(&other.stitch);
    assert!(moved.map(|(a, b)| a.distance(*b)).fold(0.0, f64::max) < 1e-9);
    // A placement off the sheet is brought back onto it.
    let off = PatternOptions {
        placements: vec![pattern::Placement {
            centre: DVec2::new(-500.0, -500.0),
            ..placement
        }],
        ..options.clone()
    };
    let p = d.pattern(&BTreeSet::new(), &off);
    check("off the sheet", &d, &p, &off);
}

/// A piece's stitch line in its own frame, relative to its first point (undoing the layout's
/// turn and shift).
fn local(piece: &pattern::Piece) -> Vec<DVec2> {
    let back = DVec2::from_angle(-piece.turn);
    piece
        .stitch
        .iter()
        .map(|&q| back.rotate(q - piece.stitch[0]))
        .collect()
}

#[test]
fn outline_points_moved_or_smoothed_by_hand_keep_every_seam_matched() {
    let d = demo_design();
    let smoothed = PatternOptions {
        smoothing: 8,
        ..UNSMOOTHED
    };
    let before = d.pattern(&BTreeSet::new(), &smoothed);
    // The middle point of the longest seam run of piece 0, pulled 15 mm out of the piece.
    let piece = &before.pieces[0];
    let (run, at, ends, chord) = middle_of_longest(piece, |kind| matches!(kind, EdgeKind::Seam(_)));
    let n = piece.stitch.len();
    let out = DVec2::from_angle(-piece.turn).rotate(DVec2::new(chord.y, -chord.x));
    let by = out * 15.0;
    let edit = |change| pattern::edit::OutlineEdit {
        patch: piece.patch,
        vertex: piece.vertices[at],
        change,
    };
    let moved_options = PatternOptions {
        outline_edits: vec![edit(pattern::edit::OutlineChange::Move(by))],
        ..smoothed.clone()
    };
    let moved = d.pattern(&BTreeSet::new(), &moved_options);
    let (old, new) = (local(piece), local(&moved.pieces[0]));
    assert!(
        (new[at] - old[at] - by).length() < 1e-9,
        "the point moved by {:?}, not {by:?}",
        new[at] - old[at]
    );
    for end in ends {
        assert!((new[end] - old[end]).length() < 1e-9, "a corner moved");
    }
    // The other side of the seam bends alike: by about as much, and not everywhere.
    let EdgeKind::Seam(id) = run.kind else {
        unreachable!()
    };
    let other = before
        .pieces
        .iter()
        .position(|q| q.patch != piece.patch && q.runs.iter().any(|r| r.kind == run.kind))
        .unwrap();
    let (old, new) = (local(&before.pieces[other]), local(&moved.pieces[other]));
    let shifts: Vec<f64> = old.iter().zip(&new).map(|(a, b)| a.distance(*b)).collect();
    let most = shifts.iter().copied().fold(0.0, f64::max);
    assert!(
        (7.0..30.0).contains(&most),
        "seam {}: its other side moved at most {most:.2} mm",
        id.0
    );
    assert!(shifts.iter().filter(|&&s| s < 1e-9).count() > n / 4);
    // Outward there too: both pieces gain the length the seam gains.
    let piece_b = &before.pieces[other];
    let run_b = piece_b.runs.iter().find(|r| r.kind == run.kind).unwrap();
    let nb = piece_b.stitch.len();
    let chord_b = (old[run_b.to % nb] - old[run_b.from % nb]).normalize();
    let out_b = DVec2::new(chord_b.y, -chord_b.x);
    let k = (0..old.len())
        .max_by(|&a, &b| shifts[a].total_cmp(&shifts[b]))
        .unwrap();
    assert!(
        (new[k] - old[k]).dot(out_b) > 0.5 * most,
        "seam {}: its other side moved {:?}, not out of its piece ({out_b:?})",
        id.0,
        new[k] - old[k]
    );
    // Both sides keep the share of their length they had: every seam's mismatch stays.
    let smooth_options = PatternOptions {
        outline_edits: vec![edit(pattern::edit::OutlineChange::Smooth(20))],
        ..UNSMOOTHED
    };
    let raw = d.pattern(&BTreeSet::new(), &UNSMOOTHED);
    let smoothed_by_hand = d.pattern(&BTreeSet::new(), &smooth_options);
    // Both sides of the seam moved by hand, the other inward near one end.
    let near_end = (run_b.from + (run_b.to - run_b.from) / 4) % nb;
    let mut both_options = moved_options.clone();
    both_options.outline_edits.push(pattern::edit::OutlineEdit {
        patch: piece_b.patch,
        vertex: piece_b.vertices[near_end],
        change: pattern::edit::OutlineChange::Move(-out_b * 4.0),
    });
    let both = d.pattern(&BTreeSet::new(), &both_options);
    for (reference, edited, what) in [
        (&before, &moved, "moved"),
        (&before, &both, "moved on both sides"),
        (&raw, &smoothed_by_hand, "smoothed"),
    ] {
        no_overlaps(what, edited);
        for (a, b) in reference.seams.iter().zip(&edited.seams) {
            assert!(
                (a.mismatch - b.mismatch).abs() < 1e-6,
                "{what}: seam {} mismatch {} before, {} after",
                a.id.0,
                a.mismatch,
                b.mismatch
            );
        }
    }
    let length = |p: &Pattern| {
        p.seams
            .iter()
            .find(|m| m.id == id)
            .map(|m| m.length_a_mm + m.length_b_mm)
            .unwrap()
    };
    assert!(
        length(&moved) > length(&before),
        "pulled out: the seam lengthens"
    );
    assert!(
        length(&smoothed_by_hand) < length(&raw),
        "smoothed: the zigzag shortens"
    );
    // Saved with the design and read back alike.
    let json = serde_json::to_string(&moved_options).unwrap();
    let back: PatternOptions = serde_json::from_str(&json).unwrap();
    assert_eq!(back, moved_options);
}

#[test]
fn the_dxf_reads_back_in_millimetres_a_cut_outline_per_piece() {
    let d = demo_design();
    let p = d.pattern(&BTreeSet::new(), &PatternOptions::default());
    let bytes = pattern::dxf::to_dxf(&p).unwrap();
    let drawing = dxf::Drawing::load(&mut bytes.as_slice()).expect("the DXF reads back");
    assert_eq!(
        drawing.header.default_drawing_units,
        dxf::enums::Units::Millimeters
    );
    let layers: Vec<&str> = drawing.layers().map(|l| l.name.as_str()).collect();
    for (_, name, _) in pattern::dxf::LAYERS {
        assert!(
            layers.contains(&name),
            "layer {name} missing from {layers:?}"
        );
    }
    let outline = |e: &dxf::entities::Entity| match &e.specific {
        dxf::entities::EntityType::LwPolyline(line) => Some((
            e.common.layer.clone(),
            line.is_closed(),
            line.vertices
                .iter()
                .map(|v| DVec2::new(v.x, v.y))
                .collect::<Vec<_>>(),
        )),
        _ => None,
    };
    let lines: Vec<_> = drawing.entities().filter_map(outline).collect();
    // One closed cut outline per piece (and the calibration square), each the piece's cut
    // line to the micrometre.
    let cuts: Vec<&Vec<DVec2>> = lines
        .iter()
        .filter(|(layer, closed, _)| layer == "CUT" && *closed)
        .map(|(_, _, points)| points)
        .collect();
    assert_eq!(cuts.len(), p.pieces.len() + 1);
    for (piece, cut) in p.pieces.iter().zip(&cuts) {
        let (a, b) = (
            pattern::polygon_area(cut),
            pattern::polygon_area(&piece.cut),
        );
        assert!(
            (a - b).abs() < 1e-3 * b,
            "piece {}: {a} mm2 against {b}",
            piece.patch.0
        );
    }
    let square = pattern::polygon_area(cuts[p.pieces.len()]);
    assert!((square - CALIBRATION_MM * CALIBRATION_MM).abs() < 1e-6);
    for layer in ["STITCH", "NOTCH", "TEXT"] {
        assert!(
            lines.iter().any(|(l, _, _)| l == layer),
            "nothing on {layer}"
        );
    }
}

#[test]
fn a_seam_split_by_a_partial_opening_still_bends_on_both_sides() {
    let d = demo_design();
    // The longest seam, its middle 30% open: on each of its pieces, two seam runs and a hem.
    let seam = d
        .seams
        .iter()
        .max_by(|a, b| a.length_mm.total_cmp(&b.length_mm))
        .unwrap();
    let open = [OpenSeam::middle(seam.id, 0.3)];
    let opening: BTreeSet<[u32; 2]> = Opening::from_seams(&d.cover.positions, &d.seams, &open)
        .unwrap()
        .edges
        .into_iter()
        .collect();
    let before = d.pattern(&opening, &UNSMOOTHED);
    let kind = EdgeKind::Seam(seam.id);
    let holders: Vec<usize> = (0..before.pieces.len())
        .filter(|&i| before.pieces[i].runs.iter().any(|r| r.kind == kind))
        .collect();
    assert_eq!(holders.len(), 2, "the seam is on two pieces");
    let piece = &before.pieces[holders[0]];
    let runs: Vec<_> = piece.runs.iter().filter(|r| r.kind == kind).collect();
    assert_eq!(runs.len(), 2, "the opening splits the seam in two runs");
    // The middle of the longer run, pulled 10 mm out of the piece.
    let run = *runs
        .iter()
        .max_by(|a, b| a.length_mm.total_cmp(&b.length_mm))
        .unwrap();
    let n = piece.stitch.len();
    let at = (run.from + (run.to - run.from) / 2) % n;
    let chord = (piece.stitch[run.to % n] - piece.stitch[run.from % n]).normalize();
    let out = DVec2::from_angle(-piece.turn).rotate(DVec2::new(chord.y, -chord.x));
    let options = PatternOptions {
        outline_edits: vec![pattern::edit::OutlineEdit {
            patch: piece.patch,
            vertex: piece.vertices[at],
            change: pattern::edit::OutlineChange::Move(out * 10.0),
        }],
        ..UNSMOOTHED
    };
    let moved = d.pattern(&opening, &options);
    let other = holders[1];
    let (old, new) = (local(&before.pieces[other]), local(&moved.pieces[other]));
    let most = old
        .iter()
        .zip(&new)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0, f64::max);
    assert!(
        (4.0..20.0).contains(&most),
        "the other side of the split seam moved at most {most:.2} mm"
    );
    no_overlaps("split seam bent", &moved);
    // Each run is sewn to the run facing it (the hem parts them): each pair keeps the share
    // of its length it had; every other seam is untouched.
    let ends = |p: &pattern::Piece, r: &pattern::Run| {
        let n = p.stitch.len();
        BTreeSet::from([p.vertices[r.from % n], p.vertices[r.to % n]])
    };
    let pairs = |p: &Pattern| -> Vec<f64> {
        let (a, b) = (&p.pieces[holders[0]], &p.pieces[holders[1]]);
        let mut ratios: Vec<f64> = a
            .runs
            .iter()
            .filter(|r| r.kind == kind)
            .map(|ra| {
                let rb = b
                    .runs
                    .iter()
                    .find(|rb| rb.kind == kind && ends(b, rb) == ends(a, ra));
                ra.length_mm / rb.expect("the run facing it").length_mm
            })
            .collect();
        ratios.sort_by(f64::total_cmp);
        ratios
    };
    for (r0, r1) in pairs(&before).iter().zip(pairs(&moved)) {
        assert!(
            (r0 - r1).abs() < 1e-6,
            "a run pair's length ratio went {r0} -> {r1}"
        );
    }
    for (a, b) in before.seams.iter().zip(&moved.seams) {
        assert!(
            a.id == seam.id || (a.mismatch - b.mismatch).abs() < 1e-6,
            "seam {} mismatch {} before, {} after",
            a.id.0,
            a.mismatch,
            b.mismatch
        );
    }
}

/// The border edges of `cloth` (one face) as `[low, high]` cover vertices, with their rest
/// lengths.
fn border_rests(cloth: &coverwright::cloth::Cloth) -> HashMap<[u32; 2], f32> {
    cloth
        .edges
        .iter()
        .filter(|e| e.opposite[1] == u32::MAX || e.seam)
        .map(|e| (e.vertices, e.rest))
        .collect()
}

#[test]
fn the_test_sews_the_pieces_as_printed_and_says_where_they_fall_below_the_floor() {
    use coverwright::cloth::Cloth;
    use coverwright::pattern::edit::{OutlineChange, OutlineEdit};
    use coverwright::pattern::printed::printed;
    let d = demo_design();
    let floor = FlattenOptions::default().min_ratio;
    let none = BTreeSet::new();
    // As users get it: the pattern's defaults (8 passes of smoothing).
    let defaults = PatternOptions::default();
    let made = printed(&d.cover, &d.patterns, &d.seams, &none, &defaults, floor).unwrap();
    let cloth = Cloth::from_patterns(&d.cover, &made.patterns).unwrap();
    // Every seam and hem edge of the sewn cloth rests at the printed stitch line's length
    // (a seam at the shorter of its two sides), recomputed from the pieces `export` draws.
    let pieces = pattern::outlines(&d.cover, &d.patterns, &d.seams, &none, &defaults).unwrap();
    let mut printed_lengths: HashMap<[u32; 2], f64> = HashMap::new();
    for piece in &pieces {
        let n = piece.stitch.len();
        for i in 0..n {
            let key =
                coverwright::mesh::sorted_edge(piece.vertices[i], piece.vertices[(i + 1) % n]);
            let length = piece.stitch[i].distance(piece.stitch[(i + 1) % n]);
            let shortest = printed_lengths.entry(key).or_insert(f64::INFINITY);
            *shortest = shortest.min(length);
        }
    }
    let rests = border_rests(&cloth);
    assert_eq!(
        rests.len(),
        printed_lengths.len(),
        "every stitch segment is a cloth edge"
    );
    for (edge, rest) in &rests {
        let printed = printed_lengths[edge];
        assert!(
            (*rest as f64 - printed).abs() < 1e-3 * printed.max(1.0),
            "edge {edge:?} rests at {rest} mm; its printed stitch line is {printed} mm"
        );
    }
    // Carried onto the printed outlines, no triangle turns over: each keeps the orientation
    // it had in the flattened pattern (a mirrored outline would turn them all).
    let twice_area = |uv: &[DVec2], f: &[u32; 3]| {
        let [a, b, c] = f.map(|v| uv[v as usize]);
        (b - a).perp_dot(c - a)
    };
    for ((_, mesh, flat), printed) in d.patterns.each().zip(&made.patterns.flats) {
        for f in &mesh.faces {
            let (before, after) = (twice_area(&flat.uv, f), twice_area(&printed.uv, f));
            assert!(before * after > 0.0, "a printed triangle turned over");
        }
    }
    // The same where a flattening came out mirrored (the pattern prints it turned over, so
    // that the piece shows its outside).
    let mut mirrored = d.patterns.clone();
    mirrored.flats[0].uv.iter_mut().for_each(|p| p.x = -p.x);
    let again = printed(&d.cover, &mirrored, &d.seams, &none, &defaults, floor).unwrap();
    for f in &mirrored.meshes[0].faces {
        let (before, after) = (
            twice_area(&mirrored.flats[0].uv, f),
            twice_area(&again.patterns.flats[0].uv, f),
        );
        assert!(
            before * after > 0.0,
            "a mirrored piece's triangle turned over"
        );
    }
    // The flattened pieces themselves (no smoothing, no edits) meet the floor everywhere.
    let plain = printed(&d.cover, &d.patterns, &d.seams, &none, &UNSMOOTHED, floor).unwrap();
    assert!(plain.check.holds(), "unsmoothed: {:?}", plain.check.lines());
    // The default smoothing straightens zigzag seams on the cover, so no printed edge or run
    // falls below the floor (the cover is smoothed alike for the comparison).
    assert!(made.check.holds(), "{:?}", made.check.lines());
    // A stitch-line point of piece 0 pulled 12 mm into the piece (unsmoothed): the check names
    // the piece, and each named edge is short, recomputed from the printed pattern and the
    // cover (the outline's points on the cover where they were, the inner ones where the
    // flattening puts them).
    let piece = &pieces[0];
    let (_, at, _, chord) = middle_of_longest(piece, |_| true);
    let inward = DVec2::new(-chord.y, chord.x);
    let pulled = PatternOptions {
        outline_edits: vec![OutlineEdit {
            patch: piece.patch,
            vertex: piece.vertices[at],
            change: OutlineChange::Move(inward * 12.0),
        }],
        ..UNSMOOTHED
    };
    let edited = printed(&d.cover, &d.patterns, &d.seams, &none, &pulled, floor).unwrap();
    let check = &edited.check;
    assert!(
        !check.short_edges.is_empty(),
        "the pulled-in outline is not named"
    );
    assert!(check.short_edges.iter().any(|e| e.patch == piece.patch));
    let named = format!("piece {} (patch {}):", piece.patch.0 + 1, piece.patch.0);
    assert!(
        check.lines().iter().any(|l| l.starts_with(&named)),
        "{:?}",
        check.lines()
    );
    for short in &check.short_edges {
        let index = d
            .patterns
            .patches
            .iter()
            .position(|p| p.id == short.patch)
            .unwrap();
        let (_, global) = coverwright::flatten::extract_patch(&d.cover, &d.patterns.patches[index]);
        let local = |g: u32| global.iter().position(|&v| v == g).unwrap();
        let [a, b] = short.vertices.map(local);
        let uv = &edited.patterns.flats[index].uv;
        let flattened = (&d.patterns.meshes[index], &d.patterns.flats[index].uv);
        let outline = &pieces[index].vertices;
        let [pa, pb] = [a, b].map(|v| {
            if outline.contains(&global[v]) {
                d.cover.positions[global[v] as usize].as_dvec3()
            } else {
                on_cover_at(flattened, uv[v])
            }
        });
        let ratio = uv[a].distance(uv[b]) / pa.distance(pb);
        assert!(
            ratio < floor,
            "edge {:?} is named short at {ratio}",
            short.vertices
        );
    }
    // A piece cut 10% too small all round: every run of it is named, at 0.9 of what it was.
    let mut shrunk =
        pattern::outlines(&d.cover, &d.patterns, &d.seams, &none, &UNSMOOTHED).unwrap();
    let centre = shrunk[1].stitch.iter().sum::<DVec2>() / shrunk[1].stitch.len() as f64;
    shrunk[1]
        .stitch
        .iter_mut()
        .for_each(|p| *p = centre + (*p - centre) * 0.9);
    let moved = pattern::printed::as_printed(&d.cover, &d.patterns, &shrunk).unwrap();
    let surface = coverwright::mesh::parry_bridge::Surface::new(&d.cover).unwrap();
    let check =
        pattern::printed::check_floor(&d.cover, &surface, &d.patterns, &moved, &shrunk, floor, 0)
            .unwrap();
    let piece = &shrunk[1];
    for run in &piece.runs {
        let n = piece.vertices.len();
        let on_cover: f64 = (run.from..run.to)
            .map(|i| {
                let [a, b] = [piece.vertices[i % n], piece.vertices[(i + 1) % n]];
                d.cover.positions[a as usize].distance(d.cover.positions[b as usize]) as f64
            })
            .sum();
        let printed: f64 = (run.from..run.to)
            .map(|i| piece.stitch[i % n].distance(piece.stitch[(i + 1) % n]))
            .sum();
        let named = check
            .short_runs
            .iter()
            .find(|r| r.patch == piece.patch && r.kind == run.kind)
            .unwrap_or_else(|| panic!("run {:?} of the shrunk piece is not named", run.kind));
        assert!(
            (named.ratio - printed / on_cover).abs() < 1e-5,
            "{} against {}",
            named.ratio,
            printed / on_cover
        );
        assert!(printed / on_cover < floor);
    }
    assert!(
        check.short_runs.iter().all(|r| r.patch == piece.patch),
        "only the shrunk piece"
    );
}
