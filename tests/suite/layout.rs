//! The pattern on the cutting table: true-shape nesting (no two cut lines closer than the gap,
//! every piece on the sheet, shorter than the rectangles' skyline, the same layout for the
//! same seed), grain lines along the selvage (nap pieces never turned, the grain the cover's
//! up axis), and the labels and title block in the SVG, the PDF and the DXF.

use crate::common::*;
use crate::pattern::{Design, UNSMOOTHED, design, no_overlaps};
use coverwright::cover::CoverKind;
use coverwright::pattern::grain::GrainRule;
use coverwright::pattern::{self, Pattern, PatternOptions, Title, boundary_loop};
use geo::Distance;
use glam::{DVec2, Vec3};
use std::collections::BTreeSet;

/// The demo camera's pattern on a fabric `width` mm wide, the other options a user's (no
/// smoothing, so each stitch line is its flattened boundary moved rigidly).
fn demo_on(width: f64, grain: GrainRule) -> (Design, Pattern, PatternOptions) {
    let d = design(
        &coverwright::mesh::demo::camera().positions,
        CoverKind::Wrapping,
    );
    let options = PatternOptions {
        sheet_width_mm: width,
        grain,
        ..UNSMOOTHED
    };
    let p = d.pattern(&BTreeSet::new(), &options);
    (d, p, options)
}

/// Every piece on the sheet a gap in from its edges, and every two cut lines at least a gap
/// apart (measured with geo, not by the nesting).
fn check_spacing(name: &str, p: &Pattern, options: &PatternOptions) {
    no_overlaps(name, p);
    let gap = options.gap_mm;
    let slack = 0.01;
    for piece in &p.pieces {
        for q in &piece.cut {
            assert!(
                q.x >= gap - slack
                    && q.x <= p.sheet_mm.x - gap + slack
                    && q.y >= gap - slack
                    && q.y <= p.sheet_mm.y - gap + slack,
                "{name}: piece {} reaches {q} on a {} sheet",
                piece.patch.0,
                p.sheet_mm
            );
        }
    }
    for (i, a) in p.pieces.iter().enumerate() {
        for b in &p.pieces[i + 1..] {
            let apart = geo::Euclidean.distance(&pattern::to_geo(&a.cut), &pattern::to_geo(&b.cut));
            assert!(
                apart >= gap - slack,
                "{name}: pieces {} and {} are {apart:.3} mm apart, under the {gap} mm gap",
                a.patch.0,
                b.patch.0
            );
        }
    }
}

#[test]
fn nested_pieces_keep_the_gap_stay_on_the_sheet_and_need_less_fabric_than_rectangles() {
    // Curved pieces nest into each other's hollows; a box's are nearly rectangles already.
    for (name, points, kind, width, gain) in [
        (
            "demo camera, 350 mm",
            coverwright::mesh::demo::camera().positions,
            CoverKind::Wrapping,
            350.0,
            0.9,
        ),
        (
            "sphere, 300 mm",
            sphere_points(60.0, 1500, 3),
            CoverKind::Wrapping,
            300.0,
            1.0,
        ),
        (
            "draping box, 300 mm",
            box_points(Vec3::new(160.0, 90.0, 120.0), 2),
            CoverKind::Draping,
            300.0,
            1.0,
        ),
    ] {
        let d = design(&points, kind);
        let options = PatternOptions {
            sheet_width_mm: width,
            ..UNSMOOTHED
        };
        let nested = d.pattern(&BTreeSet::new(), &options);
        check_spacing(name, &nested, &options);
        let skyline = d.pattern(
            &BTreeSet::new(),
            &PatternOptions {
                nest_seconds: 0.0,
                ..options.clone()
            },
        );
        check_spacing(&format!("{name}, skyline"), &skyline, &options);
        // The fabric each needs, from the cut lines: a gap past the farthest piece.
        let length = |p: &Pattern| {
            p.pieces
                .iter()
                .flat_map(|q| q.cut.iter().map(|c| c.y))
                .fold(0.0, f64::max)
                + options.gap_mm
        };
        assert!(
            length(&nested) <= gain * length(&skyline),
            "{name}: nested {:.0} mm against the rectangles' {:.0} mm",
            length(&nested),
            length(&skyline)
        );
    }
    // A fabric without grain turns the pieces by eighths too (each turn a rotation of the
    // one item the nesting makes of a piece): the gap holds there as well.
    let (_, free, options) = demo_on(350.0, GrainRule::Free);
    check_spacing("demo camera, 350 mm, free", &free, &options);
}

#[test]
fn the_same_seed_gives_the_same_layout() {
    let (d, first, options) = demo_on(350.0, GrainRule::Woven);
    let again = d.pattern(&BTreeSet::new(), &options);
    let placed =
        |p: &Pattern| -> Vec<(f64, DVec2)> { p.pieces.iter().map(|q| (q.turn, q.shift)).collect() };
    assert_eq!(placed(&first), placed(&again));
    assert_eq!(first.sheet_mm, again.sheet_mm);
}

/// The cover's up axis carried onto the flattened patch, worked out here on its own: the
/// area-weighted gradient of height (y) over the flattening, in the flattening's frame.
fn uphill(mesh: &coverwright::mesh::TriMesh, uv: &[DVec2]) -> DVec2 {
    let mut sum = DVec2::ZERO;
    for &[a, b, c] in &mesh.faces {
        let (p, q) = (
            uv[b as usize] - uv[a as usize],
            uv[c as usize] - uv[a as usize],
        );
        let height = |v: u32| mesh.positions[v as usize].y as f64;
        let (dp, dq) = (height(b) - height(a), height(c) - height(a));
        let det = p.perp_dot(q);
        if det.abs() < 1e-12 {
            continue;
        }
        // g . p = dp, g . q = dq.
        let g = DVec2::new(dp * q.y - dq * p.y, dq * p.x - dp * q.x) / det;
        sum += g * (0.5 * det.abs());
    }
    sum
}

/// How the layout moved a piece: the rotation taking its flattened boundary (mirrored first
/// if the flattening mirrored it) to its stitch line (the same points, from some other
/// start), fitted from the points at the start that fits best.
fn placement(boundary: &[DVec2], stitch: &[DVec2]) -> (bool, f64) {
    let mirrored = pattern::signed_area(boundary) < 0.0;
    let from: Vec<DVec2> = boundary
        .iter()
        .map(|p| if mirrored { DVec2::new(-p.x, p.y) } else { *p })
        .collect();
    let centre = |ps: &[DVec2]| ps.iter().sum::<DVec2>() / ps.len() as f64;
    let (a, b) = (centre(&from), centre(stitch));
    let n = from.len();
    let fit = |start: usize| {
        let (mut dot, mut cross) = (0.0, 0.0);
        for (i, q) in stitch.iter().enumerate() {
            let (p, q) = (from[(start + i) % n] - a, *q - b);
            dot += p.dot(q);
            cross += p.perp_dot(q);
        }
        let turn: f64 = cross.atan2(dot);
        let misfit: f64 = stitch
            .iter()
            .enumerate()
            .map(|(i, q)| {
                (DVec2::from_angle(turn).rotate(from[(start + i) % n] - a) - (*q - b)).length()
            })
            .sum();
        (misfit, turn)
    };
    let best = (0..n).map(fit).min_by(|x, y| x.0.total_cmp(&y.0)).unwrap();
    (mirrored, best.1)
}

#[test]
fn grain_lines_run_along_the_selvage_and_nap_pieces_are_never_turned() {
    for rule in [GrainRule::Woven, GrainRule::Nap] {
        let (d, p, _) = demo_on(350.0, rule);
        let svg = pattern::svg::to_svg(&p);
        let doc = roxmltree::Document::parse(&svg).expect("the SVG parses");
        let grains: Vec<roxmltree::Node> = doc
            .descendants()
            .filter(|n| n.attribute("class") == Some("grain"))
            .collect();
        assert_eq!(
            grains.len(),
            p.pieces.len(),
            "{rule:?}: a grain line a piece"
        );
        for (piece, (group, (mesh, flat))) in p.pieces.iter().zip(
            grains
                .iter()
                .zip(d.patterns.meshes.iter().zip(&d.patterns.flats)),
        ) {
            // The line as drawn: its first path, from end to end.
            let line = group
                .children()
                .find(|c| c.has_tag_name("path"))
                .and_then(|c| c.attribute("d"))
                .unwrap();
            let numbers: Vec<f64> = line
                .split(|c: char| c == 'M' || c == 'L' || c.is_whitespace())
                .filter_map(|t| t.parse().ok())
                .collect();
            let along = DVec2::new(numbers[2] - numbers[0], numbers[3] - numbers[1]);
            let off = along.x.atan2(along.y.abs()).to_degrees().abs();
            assert!(
                off <= 0.5 && along.length() > 10.0,
                "{rule:?}: piece {}: its grain line is {off:.2} degrees off the selvage",
                piece.patch.0
            );
            // The grain is the cover's up axis, carried onto the piece: worked out from the
            // flattening and the piece's own placement on the sheet.
            let up = uphill(mesh, &flat.uv);
            let boundary: Vec<DVec2> = boundary_loop(mesh)
                .unwrap()
                .iter()
                .map(|&v| flat.uv[v as usize])
                .collect();
            let area = pattern::polygon_area(&boundary);
            if up.length() < 0.5 * area {
                continue; // a patch lying flat (the top, the bottom) carries another axis
            }
            let (mirrored, turn) = placement(&boundary, &piece.stitch);
            let up = if mirrored {
                DVec2::new(-up.x, up.y)
            } else {
                up
            };
            let on_sheet = DVec2::from_angle(turn).rotate(up.normalize());
            match rule {
                // Up the cover is up the fabric on every piece: none turned round.
                GrainRule::Nap => assert!(
                    on_sheet.y >= 10f64.to_radians().cos(),
                    "nap: piece {}: the cover's up runs {on_sheet} on the sheet",
                    piece.patch.0
                ),
                _ => assert!(
                    on_sheet.y.abs() >= 10f64.to_radians().cos(),
                    "woven: piece {}: the cover's up runs {on_sheet} on the sheet",
                    piece.patch.0
                ),
            }
        }
    }
}

/// The fabric to buy for `mm`, worked out here: metres up to the next 10 cm, yards up to the
/// next eighth, in lowest terms.
fn to_buy(mm: f64) -> String {
    let metres = (mm / 100.0).ceil() / 10.0;
    let eighths = (mm / 914.4 * 8.0).ceil() as u32;
    let (whole, mut part, mut of) = (eighths / 8, eighths % 8, 8);
    while part > 0 && part % 2 == 0 {
        part /= 2;
        of /= 2;
    }
    let yards = match (whole, part) {
        (0, _) => format!("{part}/{of}"),
        (w, 0) => w.to_string(),
        (w, _) => format!("{w} {part}/{of}"),
    };
    format!("LENGTH {metres:.1} M OR {yards} YD")
}

#[test]
fn labels_and_the_title_block_are_in_the_svg_the_pdf_and_the_dxf() {
    let d = design(
        &coverwright::mesh::demo::camera().positions,
        CoverKind::Wrapping,
    );
    let options = PatternOptions {
        sheet_width_mm: 350.0,
        title: Title::of(
            Some(std::path::Path::new("dir/tea_pot.stl")),
            CoverKind::Wrapping,
        ),
        ..UNSMOOTHED
    };
    let p = d.pattern(&BTreeSet::new(), &options);
    let lines = [
        "TEA POT".to_string(),
        "WRAPPING COVER".to_string(),
        "FABRIC 350 MM WIDE".to_string(),
        to_buy(p.sheet_mm.y),
        "SEAM ALLOWANCE 10 MM".to_string(),
        format!("{} PIECES CUT 1 EACH", p.pieces.len()),
    ];
    // With an opening, the zipper to buy for it: its length recomputed from the cover.
    let open = &d.seams[0].edges;
    let opening: BTreeSet<[u32; 2]> = open.iter().map(|&[a, b]| [a.min(b), a.max(b)]).collect();
    let open_mm: f32 = opening
        .iter()
        .map(|&[a, b]| d.cover.positions[a as usize].distance(d.cover.positions[b as usize]))
        .sum();
    let zipped = d.pattern(&opening, &options);
    let zipper = format!(
        "ZIPPER {} CM FOR {open_mm:.0} MM OPEN",
        coverwright::cloth::advisor::zipper_to_buy_cm(open_mm)
    );
    assert_eq!(zipped.title_block[5], zipper);
    assert_eq!(zipped.title_block.len(), lines.len() + 1);
    // SVG: every piece its number, the name and the cut count; the title block's lines.
    let svg = pattern::svg::to_svg(&p);
    let doc = roxmltree::Document::parse(&svg).expect("the SVG parses");
    let texts = |class: &str| -> Vec<String> {
        doc.descendants()
            .filter(|n| n.attribute("class") == Some(class))
            .filter_map(|n| n.attribute("data-text").map(str::to_string))
            .collect()
    };
    assert_eq!(texts("title"), lines);
    for piece in doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("piece"))
    {
        let on: Vec<&str> = piece
            .descendants()
            .filter_map(|n| n.attribute("data-text"))
            .collect();
        for label in ["TEA POT", "CUT 1"] {
            assert!(on.contains(&label), "a piece without {label}: {on:?}");
        }
    }
    assert_eq!(texts("piece-number").len(), p.pieces.len());
    seam_numbers_fit(&p);
    // Spot in ten patches has seams a few millimetres long, whose numbers the rule shrinks.
    let Some(spot) = named_model("spot.obj") else {
        eprintln!("skipped the seam numbers on spot's short seams: no ../shared/meshes");
        return;
    };
    let geometry =
        coverwright::cover::build(&spot, &coverwright::cover::CoverParams::default()).unwrap();
    let auto = coverwright::segment::auto::AutoOptions {
        patches: 10,
        ..Default::default()
    };
    let segmentation = coverwright::segment::auto::auto_segment(&geometry.target, &auto).unwrap();
    let patterns = coverwright::flatten::flatten_patches(
        &geometry.target,
        &segmentation,
        &coverwright::flatten::FlattenOptions::default(),
    )
    .unwrap();
    let seams = coverwright::segment::seams(&geometry.target, &segmentation);
    let many = pattern::build(
        &geometry.target,
        &patterns,
        &seams,
        &BTreeSet::new(),
        &PatternOptions {
            nest_seconds: 0.0,
            ..PatternOptions::default()
        },
    )
    .unwrap();
    seam_numbers_fit(&many);
    // The title block's first stroke, and each piece's grain line, as the PDF draws them.
    let pdf =
        String::from_utf8_lossy(&pattern::pdf::to_pdf(&p, pattern::pdf::Paper::A4)).into_owned();
    let drawn = |a: DVec2, b: DVec2| format!("{:.3} {:.3} m {:.3} {:.3} l S", a.x, a.y, b.x, b.y);
    for (line, at, height) in p.title_lettering() {
        let first = &pattern::font::strokes(line, at, height)[0];
        assert!(
            pdf.contains(&format!("{:.3} {:.3} m", first[0].x, first[0].y)),
            "the PDF has no '{line}'"
        );
    }
    for piece in &p.pieces {
        let [a, b] = piece.grain_line;
        assert!(
            pdf.contains(&drawn(a, b)),
            "piece {}: no grain line in the PDF",
            piece.patch.0
        );
    }
    // On the first A4 page: the title block is at the drawing's top left, within one page's
    // printable window.
    let window = DVec2::new(210.0, 297.0) - DVec2::splat(2.0 * pattern::pdf::MARGIN_MM);
    let top = p.drawing_size().y;
    for (line, at, height) in p.title_lettering() {
        let end = at + DVec2::new(0.5 * pattern::font::width(line, height), 0.0);
        assert!(
            end.x <= window.x && at.y >= top - window.y,
            "'{line}' is off the first page"
        );
    }
    // DXF: a grain line and its two heads a piece, on GRAIN.
    let bytes = pattern::dxf::to_dxf(&p).unwrap();
    let drawing = dxf::Drawing::load(&mut bytes.as_slice()).expect("the DXF reads back");
    let on_grain = drawing
        .entities()
        .filter(|e| e.common.layer == "GRAIN")
        .count();
    assert_eq!(on_grain, 3 * p.pieces.len());
    let on_text = drawing
        .entities()
        .filter(|e| e.common.layer == "TEXT")
        .count();
    let title_strokes: usize = p
        .title_lettering()
        .iter()
        .map(|(line, at, height)| pattern::font::strokes(line, *at, *height).len())
        .sum();
    assert!(
        on_text > title_strokes,
        "the title block's lettering is on TEXT"
    );
}

/// Every seam's number is no longer than most of its run, so it stays by its seam (its length
/// measured with the stroke font).
fn seam_numbers_fit(p: &Pattern) {
    for piece in &p.pieces {
        for label in piece.labels.iter().filter(|l| l.seam.is_some()) {
            let run: f64 = piece
                .runs
                .iter()
                .filter(|r| r.kind == pattern::EdgeKind::Seam(label.seam.unwrap()))
                .map(|r| r.length_mm)
                .fold(0.0, f64::max);
            let number = label.text.trim_end_matches(" EASE");
            let long = pattern::font::width(number, label.height);
            assert!(
                long <= 0.8 * run + 1e-9,
                "piece {}: {number:?} is {long:.1} mm long on a {run:.1} mm run",
                piece.patch.0
            );
        }
    }
}

/// The README's table of the fabric each pattern needs, as `examples/nest_table` printed it.
fn readme_fabric_rows() -> Vec<Vec<String>> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    readme
        .lines()
        .skip_while(|l| !l.starts_with("| model | patches | width (mm) | skyline, any turn"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

#[test]
fn the_readmes_fabric_table_is_what_the_layouts_need() {
    use coverwright::cover::{self, CoverParams};
    use coverwright::flatten::{FlattenOptions, flatten_patches};
    use coverwright::segment::auto::{AutoOptions, auto_segment};
    let rows = readme_fabric_rows();
    assert!(rows.len() >= 20, "the table has {} rows", rows.len());
    let shared = shared_meshes();
    let mut models: Vec<(String, Vec<Vec3>)> = vec![(
        "demo camera".into(),
        coverwright::mesh::demo::camera().positions,
    )];
    if let Some(dir) = &shared {
        for (file, opts) in shared_mesh_list() {
            let model = coverwright::mesh::io::load(&dir.join(file), &opts).unwrap();
            models.push((file.to_string(), model.points));
        }
    }
    for (name, points) in models {
        let geometry = cover::build(&points, &CoverParams::default()).unwrap();
        let c0 = &geometry.target;
        let segmentation = auto_segment(c0, &AutoOptions::default()).unwrap();
        let seams = coverwright::segment::seams(c0, &segmentation);
        let patterns = flatten_patches(c0, &segmentation, &FlattenOptions::default()).unwrap();
        let none = BTreeSet::new();
        let mut checked = 0;
        for row in rows.iter().filter(|r| r[0] == name) {
            let width: f64 = row[2].parse().unwrap();
            // Rows of a sheet widened to the widest piece are left out: the example asked for
            // a narrower one, and the rules may widen it differently.
            if ![1400.0, 500.0, 300.0].contains(&width) {
                continue;
            }
            assert_eq!(
                row[1],
                patterns.patches.len().to_string(),
                "{name}: patches"
            );
            // The time limit far off, so a loaded test run cannot cut the search short.
            let length = |grain, nest_seconds| {
                let options = PatternOptions {
                    sheet_width_mm: width,
                    grain,
                    nest_seconds,
                    ..PatternOptions::default()
                };
                let p = pattern::build(c0, &patterns, &seams, &none, &options).unwrap();
                format!("{:.0}", p.sheet_mm.y)
            };
            let got: [String; 4] = [
                length(GrainRule::Free, 0.0),
                length(GrainRule::Free, 60.0),
                length(GrainRule::Woven, 0.0),
                length(GrainRule::Woven, 60.0),
            ];
            // The skylines to the millimetre; the nests within 5%: a search is repeatable
            // for a given build, but a debug build's rounding takes it elsewhere than the
            // release build that printed the table.
            let mm = |s: &str| s.parse::<f64>().unwrap();
            // The README's claim: under either rule the nest never needs more than the skyline
            // under that rule.
            for (skyline, nested) in [(&row[3], &row[4]), (&row[5], &row[6])] {
                assert!(
                    mm(nested) <= mm(skyline),
                    "{name} at {width} mm: the README's nest {nested} against a {skyline} skyline"
                );
            }
            for (k, (got, want)) in got.iter().zip(&row[3..7]).enumerate() {
                let close = if k % 2 == 0 {
                    got == want
                } else {
                    (mm(got) - mm(want)).abs() <= 0.05 * mm(want)
                };
                assert!(
                    close,
                    "{name} at {width} mm: {got:?} against the README's {:?}",
                    &row[3..7]
                );
            }
            checked += 1;
        }
        assert!(
            checked > 0 || name == "cesium_milk_truck.glb" || name == "lantern.stl",
            "{name}: no row checked"
        );
    }
}

#[test]
fn a_long_name_shrinks_the_title_block_to_the_sheet() {
    let d = design(
        &coverwright::mesh::demo::camera().positions,
        CoverKind::Wrapping,
    );
    let name =
        "a cover for the camera my grandmother left me in the attic of the old house by the sea";
    let options = PatternOptions {
        sheet_width_mm: 300.0,
        title: Title {
            name: name.into(),
            kind: "wrapping".into(),
        },
        ..UNSMOOTHED
    };
    let p = d.pattern(&BTreeSet::new(), &options);
    let lettering = p.title_lettering();
    assert_eq!(lettering[0].0, name.to_uppercase());
    for (line, at, height) in lettering {
        // Every stroke of every line on the sheet, inside its 10 mm margin.
        for stroke in pattern::font::strokes(line, at, height) {
            for q in stroke {
                assert!(
                    q.x >= 10.0 - 1e-9 && q.x <= p.sheet_mm.x - 10.0 + 1e-9,
                    "'{line}' reaches {q} on a {} mm sheet",
                    p.sheet_mm.x
                );
            }
        }
    }
}

#[test]
fn without_a_gap_nested_pieces_touch_at_most() {
    let d = design(
        &coverwright::mesh::demo::camera().positions,
        CoverKind::Wrapping,
    );
    let options = PatternOptions {
        sheet_width_mm: 350.0,
        gap_mm: 0.0,
        ..UNSMOOTHED
    };
    let p = d.pattern(&BTreeSet::new(), &options);
    let skyline = d.pattern(
        &BTreeSet::new(),
        &PatternOptions {
            nest_seconds: 0.0,
            ..options.clone()
        },
    );
    assert!(
        p.sheet_mm.y < skyline.sheet_mm.y - 1.0,
        "the nest was kept: {} against {} mm",
        p.sheet_mm.y,
        skyline.sheet_mm.y
    );
    check_spacing("no gap", &p, &options);
}

/// A box made mirror-symmetric, its pattern with the mirror pairs folded (the other options a
/// user's): each pair is one piece, "CUT 2 MIRRORED", whose twin is the patch its mirror image
/// lands on (found here from the patches' centroids and areas, not by the pattern's pairing);
/// each of its seams shows the twin's seam number too (that seam's middle the mirror image of
/// this one's); the layout is half the fabric wide, keeps the gap, and the title block says
/// how to fold and what to cut.
#[test]
fn mirror_pairs_are_cut_once_on_folded_fabric_with_both_seam_numbers() {
    use coverwright::cover::{self, CoverParams};
    use coverwright::flatten::{FlattenOptions, flatten_patches};
    use coverwright::segment::auto::{AutoOptions, auto_segment};
    use coverwright::segment::symmetry::{find_mirror, symmetrize};
    let points = crate::shapes::box_points(Vec3::new(160.0, 90.0, 60.0), 3);
    let geometry = cover::build(&points, &CoverParams::default()).unwrap();
    let c0 = &geometry.target;
    let mirror = find_mirror(&geometry.hull.mesh, None).expect("a box is symmetric");
    let auto = auto_segment(c0, &AutoOptions::default()).unwrap();
    let segmentation = symmetrize(c0, &auto, &mirror);
    let seams = coverwright::segment::seams(c0, &segmentation);
    let patterns = flatten_patches(c0, &segmentation, &FlattenOptions::default()).unwrap();
    let single = PatternOptions {
        sheet_width_mm: 600.0,
        nest_seconds: 60.0,
        ..PatternOptions::default()
    };
    let folded = PatternOptions {
        fold_pairs: Some(mirror),
        ..single.clone()
    };
    let none = BTreeSet::new();
    let one = pattern::build(c0, &patterns, &seams, &none, &single).unwrap();
    let two = pattern::build(c0, &patterns, &seams, &none, &folded).unwrap();
    let says = |piece: &pattern::Piece, text: &str| piece.labels.iter().any(|l| l.text == text);
    assert!(one.pieces.iter().all(|p| says(p, "CUT 1")));
    let pairs: Vec<&pattern::Piece> = two
        .pieces
        .iter()
        .filter(|p| says(p, "CUT 2 MIRRORED"))
        .collect();
    assert!(!pairs.is_empty(), "the box's mirror pair is not folded");
    assert_eq!(two.pieces.len() + pairs.len(), one.pieces.len());
    // Each pair's twin: the left-out patch nearest the mirror image of the piece's patch.
    let diagonal = {
        let (lo, hi) = c0.positions.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        (hi - lo).length()
    };
    let centroid = |id: coverwright::segment::PatchId| {
        let patch = patterns.patches.iter().find(|p| p.id == id).unwrap();
        let sum: Vec3 = patch
            .faces
            .iter()
            .map(|&f| c0.triangle(f as usize).iter().sum::<Vec3>() / 3.0)
            .sum();
        (sum / patch.faces.len() as f32, patch.area_mm2)
    };
    let printed: Vec<_> = two.pieces.iter().map(|p| p.patch).collect();
    let mut left_out: Vec<_> = patterns
        .patches
        .iter()
        .map(|p| p.id)
        .filter(|id| !printed.contains(id))
        .collect();
    let middle = |id: u32| {
        let seam = &seams[id as usize - 1];
        let sum: Vec3 = seam
            .edges
            .iter()
            .map(|&[a, _]| c0.positions[a as usize])
            .sum();
        sum / seam.edges.len() as f32
    };
    for piece in &pairs {
        let (at, area) = centroid(piece.patch);
        let image = mirror.reflect(at);
        let k = (0..left_out.len())
            .min_by(|&a, &b| {
                let d = |k: usize| centroid(left_out[k]).0.distance(image);
                d(a).total_cmp(&d(b))
            })
            .expect("a twin for every pair");
        let twin = left_out.remove(k);
        let (twin_at, twin_area) = centroid(twin);
        assert!(
            twin_at.distance(image) < 0.02 * diagonal && (twin_area - area).abs() < 0.03 * area,
            "patch {} and its twin {} are not mirror images",
            piece.patch.0,
            twin.0
        );
        assert!(
            says(piece, &format!("{}/{}", piece.patch.0 + 1, twin.0 + 1)),
            "piece {} is not numbered for its twin {} too",
            piece.patch.0,
            twin.0
        );
        // Every seam that is not its own mirror image shows its twin's number, and that seam
        // is the mirror image of this one.
        for label in piece.labels.iter().filter(|l| l.seam.is_some()) {
            let id = label.seam.unwrap().0 + 1;
            let number = label.text.split(' ').next().unwrap();
            match number.split_once('/') {
                Some((a, b)) => {
                    let (a, b): (u32, u32) = (a.parse().unwrap(), b.parse().unwrap());
                    assert_eq!(a, id, "{:?} on seam {id}", label.text);
                    assert!(
                        mirror.reflect(middle(a)).distance(middle(b)) < 0.02 * diagonal
                            && seams[b as usize - 1].patches.contains(&twin),
                        "seam {a}'s twin is not seam {b}"
                    );
                }
                None => assert!(
                    mirror.reflect(middle(id)).distance(middle(id)) < 0.02 * diagonal,
                    "seam {id} of piece {} shows no twin, but is not its own mirror image",
                    piece.patch.0
                ),
            }
        }
    }
    assert!(
        left_out.is_empty(),
        "patches neither printed nor paired: {left_out:?}"
    );
    for piece in two.pieces.iter().filter(|p| !says(p, "CUT 2 MIRRORED")) {
        assert!(
            says(piece, "CUT 1"),
            "piece {} says no cut count",
            piece.patch.0
        );
    }
    assert_eq!(
        two.sheet_mm.x, 300.0,
        "the layout is half the fabric's width"
    );
    check_spacing("folded box", &two, &folded);
    // The fabric used is both layers, and a pair's piece is cut twice.
    let cut: f64 = two
        .pieces
        .iter()
        .map(|p| {
            let copies = if says(p, "CUT 2 MIRRORED") { 2.0 } else { 1.0 };
            copies * pattern::polygon_area(&p.cut)
        })
        .sum();
    let used = cut / (2.0 * two.sheet_mm.x * two.sheet_mm.y);
    assert!(
        (two.utilisation - used).abs() < 1e-9,
        "{} used, reported {}",
        used,
        two.utilisation
    );
    seam_numbers_fit(&two);
    let cut_once = two.pieces.len() - pairs.len();
    for line in [
        "FABRIC 600 MM WIDE".to_string(),
        "FOLDED IN HALF TO 300 MM WITH THE FOLD AT LEFT".to_string(),
        format!(
            "{} PIECES - {cut_once} CUT 1 FROM ONE LAYER AND {} CUT 2 MIRRORED",
            two.pieces.len(),
            pairs.len()
        ),
    ] {
        assert!(
            two.title_block.contains(&line),
            "{line:?} not in {:?}",
            two.title_block
        );
    }
    // The SVG names the cut count of every pair as drawn.
    let svg = pattern::svg::to_svg(&two);
    assert_eq!(
        svg.matches("data-text=\"CUT 2 MIRRORED\"").count(),
        pairs.len()
    );
    assert!(two.folded && !one.folded);
    // Folding asked across a plane no patch is mirrored in (far off the box): nothing to
    // fold, so the fabric stays single and whole, and the pattern says so.
    let beside = PatternOptions {
        fold_pairs: Some(coverwright::segment::symmetry::Mirror {
            axis: mirror.axis,
            offset: mirror.offset + 1000.0,
        }),
        ..single.clone()
    };
    let unpaired = pattern::build(c0, &patterns, &seams, &none, &beside).unwrap();
    assert!(!unpaired.folded, "folded with no pair to fold");
    assert_eq!(unpaired.sheet_mm.x, 600.0);
    assert_eq!(unpaired.pieces.len(), one.pieces.len());
    assert!(
        unpaired
            .title_block
            .contains(&"FABRIC 600 MM WIDE".to_string())
    );
    assert!(!unpaired.title_block.iter().any(|l| l.contains("FOLDED")));
}
