//! The `coverwright` command as a user meets it: the bad-input corpus (one clear line, exit 2,
//! never a panic), `info`, and `design` with the files it writes.

use crate::common::temp_dir;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn coverwright(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_coverwright"))
        .args(args)
        .output()
        .expect("run coverwright")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn demo_model() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/camera.obj")
}

/// Runs `design` on the demo model with `options` into `out`; returns `out`.
fn design_demo(out: &Path, options: &[&str]) -> PathBuf {
    let run = design(&demo_model(), options, out);
    assert!(run.status.success(), "{}", stderr(&run));
    out.to_path_buf()
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Runs `coverwright` with `args` and checks it fails as bad input must: exit code 2 and a
/// message that says `expected`.
fn fails_with(args: &[&str], expected: &str) {
    let out = coverwright(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    assert!(
        stderr(&out).contains(expected),
        "{args:?}: {}",
        stderr(&out)
    );
}

/// A binary STL header announcing `count` triangles.
fn stl_header(count: u32) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend(count.to_le_bytes());
    b
}

fn stl_triangles(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut b = stl_header(triangles.len() as u32);
    for t in triangles {
        b.extend([0u8; 12]);
        for p in t {
            for c in p {
                b.extend(c.to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

#[test]
fn bad_input_gets_one_clear_line_and_exit_code_2() {
    let dir = temp_dir("bad-input");
    let mut truncated = stl_header(10);
    truncated.extend(vec![0u8; 50 * 3]);
    let glb_no_mesh = crate::loading::glb(
        r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[]}]}"#,
        &[],
    );
    let corpus: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty.obj", vec![], "empty"),
        ("truncated.stl", truncated, "truncated"),
        ("nan.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv NaN 0 1\nf 1 2 3\n".to_vec(), "non-finite"),
        ("infinite.xyz", b"0 0 0\n1 0 0\n0 1 0\ninf 0 1\n".to_vec(), "non-finite"),
        ("three_points.xyz", b"0 0 0\n1 0 0\n0 1 0\n".to_vec(), "at least 4"),
        ("flat.xyz", b"0 0 0\n1 0 0\n0 0 1\n1 0 1\n0.5 0 0.3\n".to_vec(), "one plane"),
        ("line.xyz", b"0 0 0\n1 1 1\n2 2 2\n3 3 3\n".to_vec(), "one line"),
        ("bad_index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 9\n".to_vec(), "vertex 8"),
        ("bad_index.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n".to_vec(), "vertex 7"),
        ("mystery.bin", vec![0x13, 0x37, 0x00, 0xff, 0x42], "unknown format"),
        ("no_mesh.glb", glb_no_mesh, "no mesh"),
        ("garbage.obj", b"v 1 2 three\n".to_vec(), "line 1"),
        ("flat_triangles.stl", stl_triangles(&[[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 0.0, 1.0]]]), "one plane"),
    ];
    for (name, bytes, expected) in corpus {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = coverwright(&[
            "design",
            path.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ]);
        let message = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {message}");
        assert!(!message.contains("panicked"), "{name} panicked: {message}");
        assert_eq!(
            message.trim_end().lines().count(),
            1,
            "{name}: one line expected, got {message}"
        );
        assert!(
            message.contains(name),
            "{name}: the message must name the file: {message}"
        );
        assert!(
            message.to_lowercase().contains(expected),
            "{name}: expected '{expected}' in: {message}"
        );
    }
    let out = coverwright(&["info", dir.join("does_not_exist.obj").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("does_not_exist.obj"));
    let out = coverwright(&[
        "design",
        demo_model().to_str().unwrap(),
        "--vertices",
        "50",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "a vertex count out of range is refused"
    );
}

#[test]
fn info_describes_the_demo_model() {
    let out = coverwright(&["info", demo_model().to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("format:    OBJ"), "{text}");
    assert!(text.contains("130.000 x 95.000 x 109.000 mm"), "{text}");
}

#[test]
fn design_writes_meshes_document_and_report() {
    let dir = temp_dir("design");
    for cover in ["wrapping", "draping"] {
        let out_dir = dir.join(cover);
        let out = coverwright(&[
            "design",
            demo_model().to_str().unwrap(),
            "--cover",
            cover,
            "--vertices",
            "600",
            "--play",
            "3",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        for file in [
            "hull.obj",
            "cover.obj",
            "design.json",
            "report.json",
            "pattern.svg",
        ] {
            assert!(out_dir.join(file).is_file(), "{cover}: {file} missing");
        }
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out_dir.join("report.json")).unwrap())
                .unwrap();
        for key in ["path", "format", "points", "triangles", "unit", "bbox_mm"] {
            assert!(report["model"].get(key).is_some(), "model.{key} missing");
        }
        for key in [
            "kind",
            "vertices",
            "triangles",
            "min_angle_deg",
            "mean_edge_mm",
            "edge_length_cv",
            "max_hull_distance_mm",
            "play_mm",
        ] {
            assert!(report["cover"].get(key).is_some(), "cover.{key} missing");
        }
        for key in [
            "sheet_mm",
            "pieces",
            "utilisation",
            "fabric_length_mm",
            "seams",
        ] {
            assert!(
                report["pattern"].get(key).is_some(),
                "pattern.{key} missing"
            );
        }
        for seam in report["pattern"]["seams"].as_array().unwrap() {
            for key in ["id", "length_a_mm", "length_b_mm", "mismatch"] {
                assert!(seam.get(key).is_some(), "pattern.seams[].{key} missing");
            }
        }
        let expected_patches = if cover == "wrapping" { 6 } else { 5 };
        let patches = report["patches"].as_array().unwrap();
        assert!(
            patches.len() >= expected_patches,
            "{cover}: {} patches",
            patches.len()
        );
        let faces: u64 = patches.iter().map(|p| p["faces"].as_u64().unwrap()).sum();
        assert_eq!(
            faces,
            report["cover"]["triangles"].as_u64().unwrap(),
            "the patches cover every face"
        );
        for seam in report["seams"].as_array().unwrap() {
            assert!(
                seam["length_mm"].as_f64().unwrap() > 0.0 && seam["edges"].as_u64().unwrap() > 0
            );
            assert_eq!(seam["patches"].as_array().unwrap().len(), 2);
        }
        for patch in patches {
            let flatten = &patch["flatten"];
            for key in [
                "method",
                "iterations",
                "ms",
                "min_ratio",
                "p05_ratio",
                "mean_ratio",
                "max_ratio",
                "shortened_edges",
                "area_ratio",
                "l2_stretch",
                "linf_stretch",
                "flipped",
                "overlaps",
                "history",
            ] {
                assert!(flatten.get(key).is_some(), "flatten.{key} missing");
            }
            assert!(flatten["min_ratio"].as_f64().unwrap() >= 0.94);
            assert_eq!(flatten["flipped"], 0);
            let id = patch["id"].as_u64().unwrap();
            let piece = out_dir.join(format!("patches/patch-{id}.obj"));
            let flat = out_dir.join(format!("patches/patch-{id}.flat.obj"));
            assert!(piece.is_file() && flat.is_file(), "patch {id}'s meshes");
        }
        for key in ["load", "hull", "remesh", "offset", "segment", "flatten"] {
            assert!(
                report["timings_ms"][key].as_f64().is_some(),
                "timings_ms.{key} missing"
            );
        }
        assert_eq!(report["cover"]["kind"], cover);
        assert_eq!(report["cover"]["play_mm"], 3.0);
        let vertices = report["cover"]["vertices"].as_u64().unwrap();
        assert!(
            (540..=660).contains(&vertices),
            "{vertices} vertices for 600 asked"
        );
        // The written cover reads back with the reported size.
        let cover_mesh =
            coverwright::mesh::io::load(&out_dir.join("cover.obj"), &Default::default()).unwrap();
        assert_eq!(cover_mesh.points.len() as u64, vertices);
        let design = coverwright::project::Design::open(&out_dir.join("design.json")).unwrap();
        assert_eq!(design.cover.vertices, 600);
        let saved = design.segmentation.expect("the design keeps its patches");
        assert_eq!(
            saved.labels.len() as u64,
            report["cover"]["triangles"].as_u64().unwrap()
        );
        assert_eq!(
            design.model.as_deref(),
            Some(Path::new(demo_model().to_str().unwrap()))
        );
    }
}

#[test]
fn design_documents_from_older_versions_still_open() {
    let dir = temp_dir("old-design");
    let path = dir.join("old.json");
    std::fs::write(&path, r#"{"version": 1, "cover": {"kind": "draping"}}"#).unwrap();
    let design = coverwright::project::Design::open(&path).unwrap();
    assert_eq!(design.cover.kind, coverwright::cover::CoverKind::Draping);
    assert_eq!(
        design.cover.vertices, 1000,
        "missing fields take their defaults"
    );
    std::fs::write(&path, r#"{"version": 99}"#).unwrap();
    assert!(
        coverwright::project::Design::open(&path).is_err(),
        "a newer version is refused, not misread"
    );
}

#[test]
fn design_makes_symmetric_patches_or_says_why_not() {
    let dir = temp_dir("symmetric");
    // The corners of a body and a hump, symmetric across x = 0 and z = 0.
    let cloud = "-50 0 -30\n50 0 -30\n-50 40 -30\n50 40 -30\n-50 0 30\n50 0 30\n-50 40 30\n50 40 30\n\
                 -20 60 -10\n20 60 -10\n-20 60 10\n20 60 10\n";
    let model = dir.join("symmetric.xyz");
    std::fs::write(&model, cloud).unwrap();
    let out_dir = dir.join("out");
    let out = coverwright(&[
        "design",
        model.to_str().unwrap(),
        "--mirror",
        "x",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let design = coverwright::project::Design::open(&out_dir.join("design.json")).unwrap();
    let saved = design.segmentation.unwrap();
    let mirror = saved.mirror.expect("the mirror plane is saved");
    assert_eq!((mirror.axis, mirror.offset), (0, 0.0));
    // And the patches written are mirror images: the cover it wrote, with the saved labels.
    let options = coverwright::mesh::io::LoadOptions {
        unit: Some(coverwright::mesh::io::Unit::Mm),
        up: coverwright::mesh::io::UpAxis::Y,
    };
    let cover = coverwright::mesh::io::load(&out_dir.join("cover.obj"), &options).unwrap();
    let cover = coverwright::mesh::TriMesh {
        positions: cover.points,
        faces: cover.triangles,
    };
    assert_eq!(saved.labels.len(), cover.faces.len());
    let segmentation = coverwright::segment::Segmentation {
        labels: saved.labels,
    };
    let agreement = crate::segment::mirror_agreement(&cover, &segmentation, &mirror);
    assert!(
        agreement > 0.95,
        "only {:.1}% of the area mirrors onto one patch",
        100.0 * agreement
    );
    // The demo camera has no mirror plane: a clear error, exit 2.
    let out = coverwright(&[
        "design",
        demo_model().to_str().unwrap(),
        "--symmetric",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no mirror plane"), "{}", stderr(&out));
}

#[test]
fn flatten_keeps_the_patch_order_and_reports() {
    let dir = temp_dir("flatten");
    let design_dir = design_demo(&dir.join("design"), &[]);
    let patch = design_dir.join("patches/patch-0.obj");
    for (method, floor) in [("shrink-free", "1.0"), ("lscm", "1.0")] {
        let flat = dir.join(format!("{method}.obj"));
        let report = dir.join(format!("{method}.json"));
        let out = coverwright(&[
            "flatten",
            patch.to_str().unwrap(),
            "--method",
            method,
            "--min-ratio",
            floor,
            "--out",
            flat.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{method}: {}", stderr(&out));
        let input = coverwright::mesh::io::load_obj_exact(&patch).unwrap();
        let output = coverwright::mesh::io::load_obj_exact(&flat).unwrap();
        assert_eq!(
            input.faces, output.faces,
            "{method}: same faces, same order"
        );
        assert_eq!(input.positions.len(), output.positions.len());
        assert!(output.positions.iter().all(|p| p.z == 0.0));
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        assert_eq!(report["method"], method);
        // The 3D edges measured here against the written 2D pattern, read at full precision.
        let uv: Vec<(f64, f64)> = std::fs::read_to_string(&flat)
            .unwrap()
            .lines()
            .filter_map(|l| l.strip_prefix("v "))
            .map(|l| {
                let mut c = l.split_whitespace().map(|x| x.parse::<f64>().unwrap());
                (c.next().unwrap(), c.next().unwrap())
            })
            .collect();
        let ratios: Vec<f64> = input
            .edges()
            .iter()
            .map(|&[a, b]| {
                let (a, b) = (a as usize, b as usize);
                let l2 = (uv[a].0 - uv[b].0).hypot(uv[a].1 - uv[b].1);
                l2 / input.positions[a]
                    .as_dvec3()
                    .distance(input.positions[b].as_dvec3())
            })
            .collect();
        let worst = ratios.iter().copied().fold(f64::INFINITY, f64::min);
        // The report tells the truth about the pattern written, whichever the method.
        let floor: f64 = floor.parse().unwrap();
        let below = |slack: f64| ratios.iter().filter(|&&r| r < floor + slack).count();
        let shortened = report["shortened_edges"].as_u64().unwrap() as usize;
        assert!(
            (below(-1e-6)..=below(1e-6)).contains(&shortened),
            "{method}: {shortened} edges reported under {floor}, {} measured",
            below(0.0)
        );
        let reported = report["min_ratio"].as_f64().unwrap();
        assert!(
            (reported - worst).abs() < 1e-4,
            "{method}: {reported} against {worst}"
        );
        if method == "shrink-free" {
            assert!(worst >= 1.0, "{worst}");
            assert_eq!(shortened, 0);
        } else {
            // LSCM is conformal and scaled to the area: on a curved patch it must shorten some
            // edges.
            assert!(worst < 1.0, "LSCM's worst ratio {worst}");
            assert!(shortened > 0);
        }
    }
    // Two triangles that share an edge only by position: a seam split, as exporters write it.
    let split = dir.join("split.obj");
    std::fs::write(
        &split,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 4 5 6\n",
    )
    .unwrap();
    let out = coverwright(&[
        "flatten",
        split.to_str().unwrap(),
        "--out",
        dir.join("y.obj").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("weld them"), "{}", stderr(&out));
    let closed = design_dir.join("cover.obj");
    let out = coverwright(&[
        "flatten",
        closed.to_str().unwrap(),
        "--out",
        dir.join("x.obj").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("not a disk"), "{}", stderr(&out));
    assert!(
        !dir.join("x.obj").exists(),
        "nothing written for a bad input"
    );
}

#[test]
fn a_play_large_against_the_model_is_warned_about() {
    let dir = temp_dir("play-warning");
    // A 0.1 mm cube (a model read in the wrong unit, say) with the default 2 mm play gets a
    // warning, and the design is still written; the 130 mm demo camera gets none.
    let cube = dir.join("tiny.obj");
    std::fs::write(
        &cube,
        "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nv 0.1 0.1 0\nv 0.1 0 0.1\nv 0 0.1 0.1\nv 0.1 0.1 0.1\n",
    )
    .unwrap();
    let out = coverwright(&[
        "design",
        cube.to_str().unwrap(),
        "--vertices",
        "200",
        "--out",
        dir.join("tiny").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("is its unit right?"),
        "{}",
        stderr(&out)
    );
    let out = coverwright(&[
        "design",
        demo_model().to_str().unwrap(),
        "--vertices",
        "200",
        "--out",
        dir.join("camera").to_str().unwrap(),
    ]);
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
}

#[test]
fn design_lays_a_large_objects_pieces_out_on_a_wider_sheet() {
    let dir = temp_dir("wide-pieces");
    // A 3 m x 1.5 m x 1 m box (a piano, say): its pieces are wider than a 1400 mm roll.
    let model = dir.join("piano.obj");
    let mut obj = String::new();
    for i in 0..8 {
        let [x, y, z] = [i & 1, (i >> 1) & 1, (i >> 2) & 1].map(|b| b as f32);
        obj += &format!("v {} {} {}\n", 3000.0 * x, 1500.0 * y, 1000.0 * z);
    }
    std::fs::write(&model, obj).unwrap();
    let out = dir.join("default");
    let run = coverwright(&[
        "design",
        model.to_str().unwrap(),
        "--vertices",
        "200",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(stderr(&run).contains("laid out on a"), "{}", stderr(&run));
    let sheet = read_json(&out.join("design.json"))["pattern"]["sheet_width_mm"]
        .as_f64()
        .unwrap();
    assert!(sheet > 1400.0, "the sheet stayed {sheet} mm wide");
    assert!(out.join("pattern.svg").exists());
    // A sheet asked for is kept: too narrow is an error naming the piece and the sheet the
    // pieces need, which is the one the default run widened to.
    let asked = dir.join("asked");
    let args = [
        "design",
        model.to_str().unwrap(),
        "--vertices",
        "200",
        "--sheet-width",
        "1400",
        "--out",
        asked.to_str().unwrap(),
    ];
    fails_with(&args, "does not fit a 1400 mm wide sheet");
    let message = stderr(&coverwright(&args));
    assert!(
        message.contains(&format!("the pieces need one of {sheet:.0} mm")),
        "{message}"
    );
}

#[test]
fn uncover_tells_a_large_opening_from_a_slit() {
    let dir = temp_dir("uncover");
    let design_dir = design_demo(&dir.join("camera"), &[]);
    let design = design_dir.to_str().unwrap();
    // Every seam around patch 0, from the report, against a tenth of one of them.
    let report = read_json(&design_dir.join("report.json"));
    let around: Vec<String> = report["seams"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["patches"].as_array().unwrap().contains(&0.into()))
        .map(|s| s["id"].to_string())
        .collect();
    assert!(around.len() >= 3, "patch 0 has {} seams", around.len());
    let run = |open: &[String], report: &Path| {
        let mut args = vec!["uncover", design];
        for seam in open {
            args.extend(["--open", seam]);
        }
        args.extend(["--report", report.to_str().unwrap()]);
        coverwright(&args)
    };
    let large = dir.join("large.json");
    let out_large = run(&around, &large);
    assert!(out_large.status.success(), "{}", stderr(&out_large));
    let large = read_json(&large);
    assert_eq!(large["verdict"], "success", "{large}");
    let slit = dir.join("slit.json");
    let out = run(&[format!("{}:0.1", around[0])], &slit);
    assert!(
        out.status.success(),
        "a stuck verdict still exits 0: {}",
        stderr(&out)
    );
    let slit = read_json(&slit);
    assert_eq!(slit["verdict"], "stuck", "{slit}");
    for r in [&large, &slit] {
        for key in ["iterations", "covered_history", "ms", "opening_length_mm"] {
            assert!(r.get(key).is_some(), "{key} missing from {r}");
        }
        let history = r["covered_history"].as_array().unwrap();
        assert_eq!(history.len() as u64, r["iterations"].as_u64().unwrap() + 1);
        // The report gives the limit (woven cotton's 5% and a fifth of it), the largest
        // judged strain and the largest of any edge, which the judged one leaves out.
        let number = |key: &str| r[key].as_f64().unwrap_or_else(|| panic!("{key} in {r}"));
        assert!((number("strain_limit") - 0.06).abs() < 1e-6, "{r}");
        assert!(number("largest_strain") >= number("judged_strain"), "{r}");
        assert!(number("judged_strain") > 0.0, "{r}");
    }
    assert!(
        large["opening_length_mm"].as_f64() > slit["opening_length_mm"].as_f64(),
        "the seams around a patch are longer than a tenth of one"
    );
    // The design keeps the last opening tested.
    let saved = coverwright::project::Design::open(&design_dir.join("design.json")).unwrap();
    assert_eq!(saved.opening.len(), 1);
    assert_eq!(saved.opening[0].fraction, 0.1);
    // The test sews the pieces as printed. The default smoothing keeps them at the floor, and
    // nothing is said; an outline point of a seam moved 15 mm by hand (its other side
    // follows) takes edges below it, and the report lists them and the CLI warns, naming
    // each such piece.
    let short = |report: &serde_json::Value| -> BTreeSet<u64> {
        assert_eq!(report["floor_check"]["floor"], 0.94, "{report}");
        ["short_edges", "short_runs"]
            .iter()
            .flat_map(|k| report["floor_check"][k].as_array().unwrap().clone())
            .map(|e| e["patch"].as_u64().unwrap())
            .collect()
    };
    assert!(short(&large).is_empty(), "{large}");
    assert!(
        !stderr(&out_large).contains("printed piece"),
        "{}",
        stderr(&out_large)
    );
    let design_path = design_dir.join("design.json");
    let mut edited = coverwright::project::Design::open(&design_path).unwrap();
    let labels = &edited.segmentation.as_ref().unwrap().labels;
    let cover = std::fs::read_to_string(design_dir.join("cover.obj")).unwrap();
    let faces = cover.lines().filter_map(|l| l.strip_prefix("f ")).map(|l| {
        l.split_whitespace()
            .map(|v| v.split('/').next().unwrap().parse::<u32>().unwrap() - 1)
            .collect::<Vec<u32>>()
    });
    let mut patches_of: BTreeMap<u32, BTreeSet<u32>> = BTreeMap::new();
    for (face, &label) in faces.zip(labels) {
        for v in face {
            patches_of.entry(v).or_default().insert(label.0);
        }
    }
    // A point on the seam between patches 2 and 3 (neither opened above), not a corner.
    let between: Vec<u32> = patches_of
        .iter()
        .filter(|(_, p)| p.len() == 2 && p.contains(&2) && p.contains(&3))
        .map(|(&v, _)| v)
        .collect();
    assert!(!between.is_empty(), "patches 2 and 3 share no seam");
    edited.pattern.outline_edits = vec![coverwright::pattern::edit::OutlineEdit {
        patch: coverwright::segment::PatchId(2),
        vertex: between[between.len() / 2],
        change: coverwright::pattern::edit::OutlineChange::Move(glam::DVec2::new(15.0, 0.0)),
    }];
    edited.save(&design_path).unwrap();
    let pulled = dir.join("pulled.json");
    let out = run(&around, &pulled);
    assert!(out.status.success(), "{}", stderr(&out));
    let named = short(&read_json(&pulled));
    assert!(
        !named.is_empty(),
        "a point pulled 15 mm leaves no edge short"
    );
    let warned: BTreeSet<u64> = stderr(&out)
        .lines()
        .filter_map(|l| l.split_once("(patch ").and_then(|(_, r)| r.split_once(')')))
        .map(|(p, _)| p.parse().unwrap())
        .collect();
    assert_eq!(named, warned, "{}", stderr(&out));
    // Bad openings and folders: one line naming the problem, exit 2.
    for (args, expected) in [
        (vec!["uncover", design, "--open", "99"], "no seam 99"),
        (vec!["uncover", design, "--open", "1:1.5"], "not in (0, 1]"),
        (
            vec![
                "uncover",
                dir.join("nowhere").to_str().unwrap(),
                "--open",
                "1",
            ],
            "design.json",
        ),
    ] {
        fails_with(&args, expected);
    }
}

#[test]
fn uncover_on_a_simulation_that_blows_up_fails_and_keeps_the_design() {
    // A relaxation stiffness no cloth has sends the cloth to infinity: that is no verdict,
    // so exit 2 with the reason, and the saved design stays as it was.
    let dir = temp_dir("uncover-nan");
    let design_dir = design_demo(&dir.join("camera"), &[]);
    let path = design_dir.join("design.json");
    let mut design = read_json(&path);
    design["relax"]["stiffness"] = 1e30.into();
    let saved = serde_json::to_string(&design).unwrap();
    std::fs::write(&path, &saved).unwrap();
    fails_with(
        &["uncover", design_dir.to_str().unwrap(), "--open", "0"],
        "non-finite",
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap(), saved);
    assert!(
        !design_dir.join("uncover.json").exists(),
        "no report of a verdict"
    );
}

#[test]
fn a_draping_cover_needs_no_uncovering_test() {
    let dir = design_demo(
        &temp_dir("uncover-draping"),
        &["--cover", "draping", "--vertices", "600"],
    );
    let report = dir.join("uncover.json");
    let out = coverwright(&["uncover", dir.to_str().unwrap(), "--open", "0"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("needs no uncovering test"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let report = read_json(&report);
    assert_eq!(report["needed"], false);
    assert_eq!(report["verdict"], "success");
}

#[test]
fn export_lays_the_pattern_out_on_the_sheet_asked_for() {
    let dir = temp_dir("export");
    let design_dir = design_demo(&dir.join("camera"), &["--vertices", "600"]);
    let out = dir.join("narrow.svg");
    let run = coverwright(&[
        "export",
        design_dir.to_str().unwrap(),
        "--format",
        "svg",
        "--sheet-width",
        "400",
        "--seam-allowance",
        "15",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let text = std::fs::read_to_string(&out).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("the SVG parses");
    assert_eq!(doc.root_element().attribute("width"), Some("400.000mm"));
    // DXF, the format taken from the extension.
    let cutter = dir.join("pattern.dxf");
    let run = coverwright(&[
        "export",
        design_dir.to_str().unwrap(),
        "--out",
        cutter.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let drawing = dxf::Drawing::load_file(&cutter).expect("the DXF reads back");
    assert!(drawing.entities().count() > 6);
    // Too narrow for a piece, a folder without a design, a file whose extension names no
    // format: one line, exit 2.
    for (args, expected) in [
        (
            vec![
                "export",
                design_dir.to_str().unwrap(),
                "--out",
                dir.join("pattern.txt").to_str().unwrap(),
            ],
            "cannot tell the format",
        ),
        (
            vec![
                "export",
                design_dir.to_str().unwrap(),
                "--sheet-width",
                "40",
                "--out",
                out.to_str().unwrap(),
            ],
            "does not fit",
        ),
        (
            vec![
                "export",
                dir.join("nowhere").to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            "design.json",
        ),
    ] {
        fails_with(&args, expected);
    }
    // The failed export left the earlier file whole.
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
    // Outline edits saved in the design (as the window saves them) are drawn: smoothing by
    // hand at every point of piece 1 changes the outlines.
    let design_path = design_dir.join("design.json");
    let mut design = read_json(&design_path);
    design["pattern"]["outline_edits"] = (0..2000)
        .map(|v| serde_json::json!({"patch": 0, "vertex": v, "change": {"smooth": 5}}))
        .collect();
    std::fs::write(&design_path, design.to_string()).unwrap();
    let edited = dir.join("edited.svg");
    let args = [
        "export",
        design_dir.to_str().unwrap(),
        "--sheet-width",
        "400",
    ];
    let run = coverwright(
        &[
            &args[..],
            &["--seam-allowance", "15", "--out", edited.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(run.status.success(), "{}", stderr(&run));
    let edited = std::fs::read_to_string(&edited).unwrap();
    let pieces = |svg: &str| -> Vec<String> {
        let doc = roxmltree::Document::parse(svg).unwrap();
        doc.descendants()
            .filter(|n| n.attribute("class") == Some("piece"))
            .map(|n| {
                n.descendants()
                    .filter_map(|d| d.attribute("d"))
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect()
    };
    let (before, after) = (pieces(&text), pieces(&edited));
    assert_eq!(before.len(), after.len());
    let changed: Vec<usize> = (0..before.len())
        .filter(|&i| before[i] != after[i])
        .collect();
    assert!(!changed.is_empty(), "the edits were not drawn");
}

/// Runs `design` on `model` with `options` into `out`.
fn design(model: &Path, options: &[&str], out: &Path) -> Output {
    let mut args = vec!["design", model.to_str().unwrap()];
    args.extend(options);
    args.extend(["--out", out.to_str().unwrap()]);
    coverwright(&args)
}

/// Checks the `design` run on `model` into `out` gave a pattern that can be sewn (every
/// piece's triangles the right way up, no outline crossing itself, measured from the
/// written flat pieces) or refused it: exit 2, the file named, and no pattern written.
fn sewable_or_refused(model: &Path, out: &Path) -> Result<(), String> {
    // Something the user saved there before: a refusal must leave the folder as it was.
    std::fs::create_dir_all(out).unwrap();
    std::fs::write(out.join("keep.txt"), "mine").unwrap();
    let run = design(model, &[], out);
    let name = model.file_name().unwrap().to_string_lossy().into_owned();
    if !run.status.success() {
        let message = stderr(&run);
        let why = ["cannot be sewn", "pass through itself"];
        if run.status.code() != Some(2)
            || !message.contains(&name)
            || !why.iter().any(|w| message.contains(w))
        {
            return Err(format!("{name}: refused badly: {message}"));
        }
        let left: Vec<_> = std::fs::read_dir(out)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        if left != ["keep.txt"] {
            return Err(format!(
                "{name}: refused, but the folder now holds {left:?}"
            ));
        }
        return Ok(());
    }
    if std::fs::read_to_string(out.join("keep.txt"))
        .ok()
        .as_deref()
        != Some("mine")
    {
        return Err(format!("{name}: designed, but the user's file is gone"));
    }
    let mut pieces = 0;
    for entry in std::fs::read_dir(out.join("patches")).unwrap() {
        let path = entry.unwrap().path();
        if !path.to_string_lossy().ends_with(".flat.obj") {
            continue;
        }
        let flat = coverwright::mesh::io::load_obj_exact(&path).unwrap();
        let uv: Vec<glam::DVec2> = flat
            .positions
            .iter()
            .map(|p| p.truncate().as_dvec2())
            .collect();
        let m = crate::flatten::measure(&flat, &uv);
        if m.flipped > 0 || m.crossings > 0 {
            return Err(format!(
                "{name}: exit 0 with {} turned over and {} crossings in {}",
                m.flipped,
                m.crossings,
                path.display()
            ));
        }
        pieces += 1;
    }
    if pieces == 0 || !out.join("pattern.svg").exists() {
        return Err(format!("{name}: exit 0 without pieces or pattern"));
    }
    Ok(())
}

#[test]
fn no_model_in_any_unit_gets_a_broken_pattern_with_exit_0() {
    // Read as millimetres, as a user who gives no --unit gets them: small boxes meet the
    // default 2 mm play, and models in metres come out a fraction of a millimetre across.
    let dir = temp_dir("cli-any-unit");
    let mut models = Vec::new();
    for size in [5.0f32, 9.0, 25.0] {
        let path = dir.join(format!("box-{size}mm.obj"));
        let points = crate::shapes::box_points(glam::Vec3::new(1.0, 0.6, 0.4) * size, 3);
        coverwright::mesh::io::write_obj(
            &path,
            &coverwright::mesh::TriMesh {
                positions: points,
                faces: Vec::new(),
            },
        )
        .unwrap();
        models.push(path);
    }
    if let Some(shared) = crate::common::shared_meshes() {
        models.extend(
            crate::common::shared_mesh_list()
                .into_iter()
                .map(|(file, _)| shared.join(file)),
        );
    }
    let mut failures: Vec<String> = models
        .iter()
        .enumerate()
        .filter_map(|(i, model)| sewable_or_refused(model, &dir.join(format!("out-{i}"))).err())
        .collect();
    // Every model designs: a small object gets a rounded cover rather than a refusal (and a
    // refusal of everything would pass the loop).
    failures.extend((0..models.len()).filter_map(|i| {
        let svg = dir.join(format!("out-{i}/pattern.svg"));
        (!svg.exists()).then(|| format!("{}: no pattern", models[i].display()))
    }));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn flatten_refuses_a_piece_that_would_overlap_itself() {
    let dir = temp_dir("cli-flatten-overlap");
    let (ramp, flat) = (dir.join("ramp.obj"), dir.join("ramp.flat.obj"));
    coverwright::mesh::io::write_obj(&ramp, &crate::flatten::spiral_ramp()).unwrap();
    fails_with(
        &[
            "flatten",
            ramp.to_str().unwrap(),
            "--out",
            flat.to_str().unwrap(),
        ],
        "cannot be sewn",
    );
    assert!(!flat.exists(), "a pattern that cannot be sewn was written");
}

/// Writes the corners of a box `size` (file units) to an OBJ in `dir`.
fn box_file(dir: &Path, name: &str, size: [f32; 3]) -> PathBuf {
    let path = dir.join(name);
    let corners: String = (0..8)
        .map(|i| {
            let c = |k: usize| if i >> k & 1 == 1 { size[k] } else { 0.0 };
            format!("v {} {} {}\n", c(0), c(1), c(2))
        })
        .collect();
    std::fs::write(&path, corners).unwrap();
    path
}

#[test]
fn a_model_in_the_wrong_unit_is_told_which_unit_fits() {
    let dir = temp_dir("wrong-unit");
    // A bottle 0.26 units tall: modelled in metres, read as millimetres without --unit.
    let bottle = box_file(&dir, "bottle.obj", [0.11, 0.26, 0.11]);
    let info = coverwright(&["info", bottle.to_str().unwrap()]);
    assert!(info.status.success(), "{}", stderr(&info));
    let stdout = String::from_utf8_lossy(&info.stdout);
    for line in [
        "in mm:    0.110 x 0.260 x 0.110 mm",
        "in cm:    0.0110 x 0.0260 x 0.0110 cm",
        "in m:     0.000110 x 0.000260 x 0.000110 m",
        "in in:    0.00433 x 0.0102 x 0.00433 in",
    ] {
        assert!(stdout.contains(line), "{line}: {stdout}");
    }
    for run in [info, design(&bottle, &[], &dir.join("mm"))] {
        let message = stderr(&run);
        assert!(
            message.contains("bottle.obj: read in mm, the model is 0.260 mm across")
                && message.contains("--unit m gives a plausible size"),
            "{message}"
        );
    }
    // Read in metres it is a plausible bottle, and nothing is said.
    let run = design(&bottle, &["--unit", "m"], &dir.join("m"));
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(!stderr(&run).contains("warning"), "{}", stderr(&run));
}

#[test]
fn a_play_over_a_tenth_of_the_thinnest_side_is_warned_about() {
    let dir = temp_dir("thin-play");
    // A tablet 8 mm thick: the default 2 mm play is a quarter of its thickness.
    let tablet = box_file(&dir, "tablet.obj", [250.0, 8.0, 175.0]);
    let run = design(&tablet, &[], &dir.join("2"));
    assert!(
        stderr(&run).contains(
            "the play (2 mm) is more than a tenth of the model's smallest dimension (8.00 mm)"
        ),
        "{}",
        stderr(&run)
    );
    let run = design(&tablet, &["--play", "0.5"], &dir.join("0.5"));
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(!stderr(&run).contains("warning"), "{}", stderr(&run));
}

/// The README's walk through the demo, through the command line: 30% of one seam of the left
/// end is stuck, every seam of the left end comes out; `export` then draws that opening (the
/// one `uncover` recorded last) as hems, and `--format pdf` tiles the pattern onto the pages
/// `--paper` names.
#[test]
fn the_demo_openings_and_their_export_hold_through_the_cli() {
    use coverwright::pattern::pdf::{MARGIN_MM, OVERLAP_MM};
    let dir = temp_dir("walkthrough");
    let design_dir = design_demo(&dir.join("camera"), &[]);
    let d = design_dir.to_str().unwrap();
    let uncover = |open: &[&str]| {
        let mut args = vec!["uncover", d];
        open.iter().for_each(|o| args.extend(["--open", o]));
        let out = coverwright(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        read_json(&design_dir.join("uncover.json"))["verdict"].clone()
    };
    let left_end = ["0", "4", "5", "6"];
    assert_eq!(uncover(&["0:0.3"]), "stuck");
    assert_eq!(uncover(&left_end), "success");

    // Hems exactly where the opening is: no stitch run of an open seam is left, and the
    // pieces on either side of them, and only those, have hems.
    let svg_path = dir.join("pattern.svg");
    // The SVG and the PDFs come from separate runs with the defaults, and lie out alike: the
    // later ones take the first's saved layout (a debug build is slow enough for the
    // nesting's time limit to end each search elsewhere).
    let export = |extra: &[&str], out: &Path| {
        let mut args = vec!["export", d, "--sheet-width", "400", "--out"];
        args.push(out.to_str().unwrap());
        args.extend(extra);
        let run = coverwright(&args);
        assert!(run.status.success(), "{}", stderr(&run));
    };
    export(&[], &svg_path);
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let report = read_json(&design_dir.join("report.json"));
    let open_seams: Vec<&str> = left_end.to_vec();
    let mut beside: Vec<String> = report["seams"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| open_seams.contains(&s["id"].to_string().as_str()))
        .flat_map(|s| {
            s["patches"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| p.to_string())
        })
        .collect();
    beside.sort();
    beside.dedup();
    let mut hemmed = Vec::new();
    for piece in doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("piece"))
    {
        let runs: Vec<_> = piece
            .descendants()
            .filter(|n| n.attribute("class") == Some("stitch"))
            .collect();
        for run in &runs {
            let seam = run.attribute("data-seam").unwrap_or("");
            assert!(
                run.attribute("data-kind") == Some("hem") || !open_seams.contains(&seam),
                "open seam {seam} is still sewn on piece {:?}",
                piece.attribute("id")
            );
        }
        if runs.iter().any(|r| r.attribute("data-kind") == Some("hem")) {
            hemmed.push(piece.attribute("data-patch").unwrap().to_string());
        }
    }
    hemmed.sort();
    assert_eq!(hemmed, beside, "hems on the pieces beside the opening");

    // PDF, asked by --format whatever the extension says, on the pages --paper names: as
    // many as the drawing (the SVG's size) needs across and down, each the paper's size.
    let size = |attribute: &str| {
        let text = doc.root_element().attribute(attribute).unwrap();
        text.trim_end_matches("mm").parse::<f64>().unwrap()
    };
    let drawing = glam::DVec2::new(size("width"), size("height"));
    for (paper, page) in [
        ("a4", Some(glam::DVec2::new(210.0, 297.0))),
        ("letter", Some(glam::DVec2::new(215.9, 279.4))),
        ("none", None),
    ] {
        let out = dir.join(format!("pattern-{paper}.print"));
        export(&["--format", "pdf", "--paper", paper], &out);
        let pages = crate::pattern::page_sizes_mm(&std::fs::read(&out).unwrap());
        let expected = match page {
            Some(page) => {
                let window = page - glam::DVec2::splat(2.0 * MARGIN_MM);
                let need = |extent: f64, w: f64| {
                    (((extent - OVERLAP_MM) / (w - OVERLAP_MM)).ceil() as usize).max(1)
                };
                need(drawing.x, window.x) * need(drawing.y, window.y)
            }
            None => 1,
        };
        assert_eq!(pages.len(), expected, "{paper}: {} pages", pages.len());
        let page = page.unwrap_or(drawing);
        for mm in pages {
            assert!(
                (mm - page).abs().max_element() < 0.5,
                "{paper}: a page of {mm} mm"
            );
        }
    }
}

#[test]
fn design_and_export_take_the_grain_the_nesting_and_the_name() {
    let dir = temp_dir("layout-flags");
    let design_dir = design_demo(
        &dir.join("camera"),
        &[
            "--sheet-width",
            "350",
            "--grain",
            "nap",
            "--name",
            "my camera",
        ],
    );
    let title = |svg: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(svg).unwrap();
        let doc = roxmltree::Document::parse(&text).expect("the SVG parses");
        doc.descendants()
            .filter(|n| n.attribute("class") == Some("title"))
            .filter_map(|n| n.attribute("data-text").map(str::to_string))
            .collect()
    };
    let written = title(&design_dir.join("pattern.svg"));
    assert_eq!(written[0], "MY CAMERA", "{written:?}");
    assert!(
        written.contains(&"FABRIC 350 MM WIDE".to_string()),
        "{written:?}"
    );
    // The design keeps its grain, name and nesting; export may change them.
    let saved = read_json(&design_dir.join("design.json"));
    assert_eq!(saved["pattern"]["grain"], "nap");
    let out = dir.join("free.svg");
    let run = coverwright(&[
        "export",
        design_dir.to_str().unwrap(),
        "--grain",
        "free",
        "--nest-seconds",
        "0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(
        String::from_utf8_lossy(&run.stdout).contains("buy "),
        "export says the fabric to buy"
    );
    assert_eq!(title(&out)[0], "MY CAMERA");
    // Nested (the default) against the rectangles only, on the design's 350 mm fabric and
    // with its grain (nap).
    let rectangles = dir.join("rectangles.svg");
    let run = coverwright(&[
        "export",
        design_dir.to_str().unwrap(),
        "--nest-seconds",
        "0",
        "--out",
        rectangles.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let length = |svg: &Path| -> f64 {
        let text = std::fs::read_to_string(svg).unwrap();
        let doc = roxmltree::Document::parse(&text).expect("the SVG parses");
        let sheet = doc
            .descendants()
            .find(|n| n.attribute("class") == Some("sheet"))
            .unwrap();
        sheet.attribute("height").unwrap().parse().unwrap()
    };
    let nested = dir.join("nested.svg");
    let run = coverwright(&[
        "export",
        design_dir.to_str().unwrap(),
        "--nest-seed",
        "7",
        "--out",
        nested.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(String::from_utf8_lossy(&run.stdout).contains("nested"));
    assert!(
        length(&nested) < length(&rectangles) - 10.0,
        "nested {} mm against the rectangles' {} mm",
        length(&nested),
        length(&rectangles)
    );
    fails_with(
        &[
            "export",
            design_dir.to_str().unwrap(),
            "--nest-seconds",
            "inf",
            "--out",
            out.to_str().unwrap(),
        ],
        "time limit",
    );
    fails_with(
        &[
            "export",
            design_dir.to_str().unwrap(),
            "--grain",
            "wool",
            "--out",
            out.to_str().unwrap(),
        ],
        "woven",
    );
}

/// The most stretched edge of each patch `design` wrote into `dir`, by patch id, measured from
/// the written patch and pattern meshes.
fn written_stretches(dir: &Path) -> Vec<(u64, f64)> {
    let report = read_json(&dir.join("report.json"));
    report["patches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|patch| {
            let id = patch["id"].as_u64().unwrap();
            let load =
                |name: String| coverwright::mesh::io::load_obj_exact(&dir.join(name)).unwrap();
            let piece = load(format!("patches/patch-{id}.obj"));
            let flat = load(format!("patches/patch-{id}.flat.obj"));
            let stretch = piece
                .edges()
                .into_iter()
                .map(|[a, b]| {
                    let length = |m: &coverwright::mesh::TriMesh| {
                        m.positions[a as usize].distance(m.positions[b as usize]) as f64
                    };
                    length(&flat) / length(&piece)
                })
                .fold(0.0, f64::max);
            let judged = patch["flatten"]["flattenability"]
                .as_str()
                .unwrap()
                .to_string();
            assert_eq!(
                judged == "too-curved",
                stretch > 1.5,
                "patch {id}: judged {judged} with an edge stretched {stretch:.3}x"
            );
            (id, stretch)
        })
        .collect()
}

#[test]
fn design_names_the_patches_too_curved_and_split_curved_cuts_them() {
    let dir = temp_dir("split-curved");
    // The demo camera draped in two patches: each a cap over three sides of the camera.
    let plain = design(
        &demo_model(),
        &["--cover", "draping", "--patches", "2"],
        &dir.join("plain"),
    );
    assert!(plain.status.success(), "{}", stderr(&plain));
    let curved: Vec<u64> = written_stretches(&dir.join("plain"))
        .into_iter()
        .filter(|&(_, s)| s > 1.5)
        .map(|(id, _)| id)
        .collect();
    assert!(
        !curved.is_empty(),
        "the two-patch drape should be too curved"
    );
    let warning = stderr(&plain);
    assert!(
        warning.contains("too curved") && warning.contains("--split-curved"),
        "{warning}"
    );
    for id in &curved {
        assert!(
            warning.contains(&format!("{id} (")),
            "patch {id} not named: {warning}"
        );
    }
    let split = design(
        &demo_model(),
        &["--cover", "draping", "--patches", "2", "--split-curved"],
        &dir.join("split"),
    );
    assert!(split.status.success(), "{}", stderr(&split));
    assert!(!stderr(&split).contains("too curved"), "{}", stderr(&split));
    let after = written_stretches(&dir.join("split"));
    assert!(after.len() > 2, "no patch was cut: {after:?}");
    assert!(after.iter().all(|&(_, s)| s <= 1.5), "{after:?}");
    // The saved design is the cut one: export and uncover read it.
    let saved = read_json(&dir.join("split/design.json"));
    let labels = saved["segmentation"]["labels"].as_array().unwrap();
    let mut ids: Vec<u64> = labels.iter().map(|l| l.as_u64().unwrap()).collect();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), after.len());
    fails_with(
        &[
            "design",
            demo_model().to_str().unwrap(),
            "--stretch-limit",
            "1",
            "--out",
            dir.join("x").to_str().unwrap(),
        ],
        "stretch limit 1 is not a number above 1",
    );
}

#[test]
fn suggest_finds_a_zipper_that_uncover_confirms_and_the_same_one_twice() {
    let dir = temp_dir("suggest");
    let design_dir = design_demo(&dir.join("camera"), &["--vertices", "600"]);
    let d = design_dir.to_str().unwrap();
    let ask = |report: &Path, more: &[&str]| {
        let mut args = vec![
            "suggest",
            d,
            "--count",
            "1",
            "--report",
            report.to_str().unwrap(),
        ];
        args.extend(more);
        let run = coverwright(&args);
        assert!(run.status.success(), "{}", stderr(&run));
        read_json(report)
    };
    let first = ask(&dir.join("first.json"), &[]);
    let again = ask(&dir.join("again.json"), &["--apply"]);
    assert_eq!(
        first["suggestions"], again["suggestions"],
        "the same design, the same advice"
    );
    let best = &first["suggestions"][0];
    let open: Vec<coverwright::cloth::opening::OpenSeam> =
        serde_json::from_value(best["open"].clone()).expect("a suggestion's opening");
    assert!(!open.is_empty(), "{best}");
    // Applied: the design's opening is the suggestion's.
    let saved = coverwright::project::Design::open(&design_dir.join("design.json")).unwrap();
    assert_eq!(saved.opening, open);
    // And the uncovering test, run again from the CLI as the table prints the opening, lets
    // the object out; its own length of the opening is the one suggested, within the zipper
    // bought and past the bound.
    let texts: Vec<String> = open.iter().map(|o| o.to_string()).collect();
    let mut args = vec!["uncover", d];
    for text in &texts {
        args.extend(["--open", text.as_str()]);
    }
    let run = coverwright(&args);
    assert!(run.status.success(), "{}", stderr(&run));
    let uncovered = read_json(&design_dir.join("uncover.json"));
    assert_eq!(uncovered["verdict"], "success");
    let length = uncovered["opening_length_mm"].as_f64().unwrap();
    let said = best["length_mm"].as_f64().unwrap();
    assert!((length - said).abs() < 0.5, "{length} mm, said {said}");
    assert!(
        best["zipper_cm"].as_f64().unwrap() * 10.0 >= length,
        "{best}"
    );
    assert!(
        length >= first["bound"]["least_mm"].as_f64().unwrap(),
        "{first}"
    );
    let whole: f64 = best["candidate"]["length_mm"].as_f64().unwrap();
    assert!(
        length <= whole + 1e-3,
        "trimmed, never longer: {length} of {whole}"
    );
    fails_with(&["suggest", d, "--avoid", "99"], "no such seam");
    fails_with(&["suggest", d, "--avoid-patch", "99"], "no such patch");
    fails_with(&["suggest", d, "--max-length", "-5"], "positive number");
}

#[test]
fn pull_takes_the_camera_out_through_its_left_end_and_a_slit_holds_it_back() {
    let dir = temp_dir("pull");
    let design_dir = design_demo(&dir.join("camera"), &[]);
    let design = design_dir.to_str().unwrap();
    let pull = |open: &[&str], extra: &[&str], report: &Path| {
        let mut args = vec!["pull", design];
        for seam in open {
            args.extend(["--open", seam]);
        }
        args.extend(extra);
        args.extend(["--report", report.to_str().unwrap()]);
        coverwright(&args)
    };
    let out_path = dir.join("out.json");
    let left = ["--direction", "left"];
    let run = pull(&["0", "4", "5", "6"], &left, &out_path);
    assert!(run.status.success(), "{}", stderr(&run));
    let out = read_json(&out_path);
    assert_eq!(out["came_out"], true, "{out}");
    let number = |r: &serde_json::Value, key: &str| {
        r[key].as_f64().unwrap_or_else(|| panic!("{key} in {r}"))
    };
    // The camera is 130 mm long: it has come out of its cover once it has moved about that,
    // well short of the whole distance (twice the cover's size).
    let out_at = number(&out, "out_at_mm");
    assert!(
        out_at > 100.0 && out_at < 0.6 * number(&out, "distance_mm"),
        "{out}"
    );
    assert_eq!(out["direction"], serde_json::json!([-1.0, 0.0, 0.0]));
    // Pulled the other way, into the hand holding the far end, it does not move.
    let into_path = dir.join("into.json");
    let run = pull(&["0", "4", "5", "6"], &["--direction", "right"], &into_path);
    assert!(run.status.success(), "{}", stderr(&run));
    let into = read_json(&into_path);
    assert!(number(&into, "pulled_mm") < 1.0, "{into}");
    assert_eq!(into["blocked_by_hand"], true, "{into}");
    let slit_path = dir.join("slit.json");
    let run = pull(&["0:0.3"], &left, &slit_path);
    assert!(
        run.status.success(),
        "held back still exits 0: {}",
        stderr(&run)
    );
    let slit = read_json(&slit_path);
    assert_eq!(slit["came_out"], false, "{slit}");
    assert!(
        number(&slit, "pulled_mm") < 0.5 * number(&slit, "distance_mm"),
        "{slit}"
    );
    assert!(String::from_utf8_lossy(&run.stdout).contains("held back"));
    // A hold given by vertex is kept; one the cover does not have is refused by name.
    let held_path = dir.join("held.json");
    let run = pull(
        &["0", "4", "5", "6"],
        &["--direction", "left", "--hold", "3"],
        &held_path,
    );
    assert!(run.status.success(), "{}", stderr(&run));
    assert_eq!(read_json(&held_path)["holds"], serde_json::json!([3]));
    let run = pull(
        &["0"],
        &["--direction", "left", "--hold", "99999"],
        &dir.join("none.json"),
    );
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("no cover vertex 99999"),
        "{}",
        stderr(&run)
    );
    assert!(stderr(&run).contains("design.json"), "{}", stderr(&run));
    fails_with(
        &["pull", design, "--open", "0", "--direction", "0,0,0"],
        "the direction has no length",
    );
    fails_with(
        &[
            "pull",
            design,
            "--open",
            "0",
            "--direction",
            "left",
            "--hold",
            "here",
        ],
        "a hold is `auto` or a cover vertex number",
    );
}

/// `--fold-pairs on` folds a symmetric design's mirror pairs: written in design.json, the
/// pattern half the fabric wide, and `export` says so and can turn it off; on a design with
/// no mirror plane it is refused (exit 2, naming the model) before anything is written.
#[test]
fn fold_pairs_cuts_mirror_pairs_on_folded_fabric() {
    let dir = temp_dir("fold-pairs");
    let model = dir.join("box.xyz");
    let points = crate::shapes::box_points(glam::Vec3::new(160.0, 90.0, 60.0), 3);
    let text: String = points
        .iter()
        .map(|p| format!("{} {} {}\n", p.x, p.y, p.z))
        .collect();
    std::fs::write(&model, text).unwrap();
    let out = dir.join("box");
    let made = design(
        &model,
        &["--symmetric", "--fold-pairs", "on", "--sheet-width", "600"],
        &out,
    );
    assert!(made.status.success(), "{}", stderr(&made));
    let saved = read_json(&out.join("design.json"));
    assert!(
        saved["pattern"]["fold_pairs"].is_object(),
        "{}",
        saved["pattern"]
    );
    let svg = std::fs::read_to_string(out.join("pattern.svg")).unwrap();
    assert!(svg.contains("data-text=\"CUT 2 MIRRORED\""));
    assert!(svg.contains("FOLDED IN HALF TO 300 MM"));
    let exported = coverwright(&[
        "export",
        out.to_str().unwrap(),
        "--out",
        dir.join("folded.svg").to_str().unwrap(),
    ]);
    let said = String::from_utf8_lossy(&exported.stdout).into_owned();
    assert!(
        said.contains("600 mm wide fabric folded to 300 mm"),
        "{said}{}",
        stderr(&exported)
    );
    let unfolded = coverwright(&[
        "export",
        out.to_str().unwrap(),
        "--fold-pairs",
        "off",
        "--out",
        dir.join("single.svg").to_str().unwrap(),
    ]);
    assert!(unfolded.status.success(), "{}", stderr(&unfolded));
    let single = std::fs::read_to_string(dir.join("single.svg")).unwrap();
    assert!(!single.contains("CUT 2 MIRRORED"));
    assert!(String::from_utf8_lossy(&unfolded.stdout).contains("a 600 mm wide sheet"));
    let plain = design(&demo_model(), &[], &dir.join("plain"));
    assert!(plain.status.success(), "{}", stderr(&plain));
    let unasked = coverwright(&[
        "export",
        dir.join("plain").to_str().unwrap(),
        "--fold-pairs",
        "on",
        "--out",
        dir.join("plain.svg").to_str().unwrap(),
    ]);
    assert_eq!(unasked.status.code(), Some(2), "{}", stderr(&unasked));
    assert!(
        stderr(&unasked).contains("design.json"),
        "{}",
        stderr(&unasked)
    );
    assert!(!dir.join("plain.svg").exists());
    let refused = design(&demo_model(), &["--fold-pairs", "on"], &dir.join("camera"));
    assert_eq!(refused.status.code(), Some(2));
    assert!(
        stderr(&refused).contains("camera.obj") && stderr(&refused).contains("symmetric"),
        "{}",
        stderr(&refused)
    );
    assert!(!dir.join("camera").exists(), "a refused design wrote files");
}

/// `export` keeps its layout beside the design, and the next export of the same pattern with
/// the same layout options takes it as it was (byte for byte the same drawing, however the
/// time limit cut the search); other options lay the pieces out anew, and a spoilt file is
/// laid out anew with a warning that names it.
#[test]
fn export_lays_the_pattern_out_again_as_the_last_export_did() {
    let dir = temp_dir("saved-layout");
    let design_dir = design_demo(&dir.join("camera"), &[]);
    let d = design_dir.to_str().unwrap();
    // A search cut by its time limit (0.2 s) ends wherever the clock says; the rectangles
    // alone (0 s) are laid out alike every time, so two layouts made anew can be compared.
    let export = |width: &str, seconds: &str, name: &str| {
        let out = dir.join(name);
        let args = [
            "export",
            d,
            "--sheet-width",
            width,
            "--nest-seconds",
            seconds,
            "--out",
            out.to_str().unwrap(),
        ];
        let run = coverwright(&args);
        assert!(run.status.success(), "{}", stderr(&run));
        let said = String::from_utf8_lossy(&run.stdout).into_owned();
        (std::fs::read_to_string(&out).unwrap(), said, stderr(&run))
    };
    let height = |svg: &str| {
        let doc = roxmltree::Document::parse(svg).unwrap();
        let text = doc.root_element().attribute("height").unwrap();
        text.trim_end_matches("mm").parse::<f64>().unwrap()
    };
    let (first, said, _) = export("400", "0.2", "first.svg");
    assert!(!said.contains("as the last export did"), "{said}");
    let (again, said, _) = export("400", "0.2", "again.svg");
    assert!(said.contains("as the last export did"), "{said}");
    assert_eq!(first, again, "the same pattern exported twice");

    // The saved layout is what the next export draws: a sheet made longer there is longer.
    let saved_path = design_dir.join("layout.json");
    let mut saved = read_json(&saved_path);
    let length = saved["layout"]["sheet_mm"][1].as_f64().unwrap();
    saved["layout"]["sheet_mm"][1] = serde_json::json!(length + 500.0);
    std::fs::write(&saved_path, serde_json::to_string(&saved).unwrap()).unwrap();
    let (longer, _, _) = export("400", "0.2", "longer.svg");
    assert!(
        (height(&longer) - height(&first) - 500.0).abs() < 1e-6,
        "{} mm against {} mm",
        height(&longer),
        height(&first)
    );

    // Another sheet is laid out anew, and its layout saved in place of the other.
    let (wider, said, _) = export("600", "0", "wider.svg");
    assert!(!said.contains("as the last export did"), "{said}");
    assert_eq!(
        read_json(&saved_path)["layout"]["sheet_mm"][0].as_f64(),
        Some(600.0)
    );

    // A layout saved under the right key but for other pieces (one left out) is not taken.
    let mut saved = read_json(&saved_path);
    saved["layout"]["places"].as_array_mut().unwrap().pop();
    std::fs::write(&saved_path, serde_json::to_string(&saved).unwrap()).unwrap();
    let (whole, said, _) = export("600", "0", "whole.svg");
    assert!(!said.contains("as the last export did"), "{said}");
    assert_eq!(whole, wider);

    // A spoilt file: laid out anew, with a warning naming it, and saved whole again.
    std::fs::write(&saved_path, "{").unwrap();
    let (anew, said, warned) = export("600", "0", "anew.svg");
    assert!(!said.contains("as the last export did"), "{said}");
    assert!(
        warned.contains("layout.json") && warned.contains("anew"),
        "{warned}"
    );
    assert_eq!(anew, wider);
    assert_eq!(
        read_json(&saved_path)["layout"]["places"]
            .as_array()
            .map(Vec::len),
        Some(6)
    );
}
