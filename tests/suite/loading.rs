//! Every reader on the same known box, written here in each format; units and up axis.

use crate::common::temp_dir;
use crate::fuzz_inputs;
use coverwright::mesh::io::{self, Format, LoadOptions, Unit, UpAxis};
use coverwright::mesh::{Aabb, TriMesh};
use glam::Vec3;
use std::fmt::Write as _;
use std::path::Path;

/// A box from (0,0,0) to (30,20,10) as 12 triangles.
fn known_box() -> TriMesh {
    coverwright::mesh::demo::cuboid(Vec3::ZERO, Vec3::new(30.0, 20.0, 10.0))
}

fn stl_ascii(m: &TriMesh) -> Vec<u8> {
    let mut s = String::from("solid box\n");
    for f in 0..m.faces.len() {
        s.push_str("facet normal 0 0 0\n outer loop\n");
        for p in m.triangle(f) {
            let _ = writeln!(s, "  vertex {} {} {}", p.x, p.y, p.z);
        }
        s.push_str(" endloop\nendfacet\n");
    }
    s.push_str("endsolid box\n");
    s.into_bytes()
}

fn stl_binary(m: &TriMesh) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend((m.faces.len() as u32).to_le_bytes());
    for f in 0..m.faces.len() {
        b.extend([0u8; 12]);
        for p in m.triangle(f) {
            for c in p.to_array() {
                b.extend(c.to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

/// `m` as PLY in `encoding`, its faces as a face element where `m` has any (a mesh with no
/// faces is written as points only: no face element at all).
fn ply(m: &TriMesh, encoding: &str) -> Vec<u8> {
    let faces = if m.faces.is_empty() {
        String::new()
    } else {
        format!(
            "element face {}\nproperty list uchar int vertex_indices\n",
            m.faces.len()
        )
    };
    let mut b = format!(
        "ply\nformat {encoding} 1.0\ncomment test\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n{faces}end_header\n",
        m.positions.len(),
    )
    .into_bytes();
    let big = encoding == "binary_big_endian";
    let f32b = |v: f32| {
        if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    let i32b = |v: i32| {
        if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    for p in &m.positions {
        if encoding == "ascii" {
            b.extend(format!("{} {} {} 255\n", p.x, p.y, p.z).bytes());
        } else {
            for c in p.to_array() {
                b.extend(f32b(c));
            }
            b.push(255);
        }
    }
    for f in &m.faces {
        if encoding == "ascii" {
            b.extend(format!("3 {} {} {}\n", f[0], f[1], f[2]).bytes());
        } else {
            b.push(3);
            for &v in f {
                b.extend(i32b(v as i32));
            }
        }
    }
    b
}

fn obj(m: &TriMesh) -> Vec<u8> {
    let mut s = String::from("# box\no box\n");
    for p in &m.positions {
        let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
    }
    let _ = writeln!(s, "vt 0 0");
    for f in &m.faces {
        // Negative (relative) indices and v/vt pairs, as exporters write them.
        let rel = |v: u32| v as i64 - m.positions.len() as i64;
        let _ = writeln!(s, "f {}/1 {}/1 {}/1", rel(f[0]), rel(f[1]), rel(f[2]));
    }
    s.into_bytes()
}

fn base64(bytes: &[u8]) -> String {
    const TABLE: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = (chunk[0] as u32) << 16
            | (*chunk.get(1).unwrap_or(&0) as u32) << 8
            | *chunk.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(TABLE[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A glTF document with two meshes of the box: one under a node translated by (100, 0, 0)
/// whose child scales it by 2, the other turned a quarter about y (x to -z) and moved by
/// (0, 0, -50); plus its binary buffer.
fn gltf_parts(m: &TriMesh, uri: Option<String>) -> (String, Vec<u8>) {
    let mut bin = Vec::new();
    for p in &m.positions {
        for c in p.to_array() {
            bin.extend(c.to_le_bytes());
        }
    }
    let index_offset = bin.len();
    for &v in m.faces.iter().flatten() {
        bin.extend((v as u16).to_le_bytes());
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let uri = uri.map_or(String::new(), |u| format!(r#","uri":"{u}""#));
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,2]}}],
"nodes":[{{"children":[1],"translation":[100,0,0]}},{{"mesh":0,"scale":[2,2,2]}},
{{"mesh":1,"rotation":[0,0.70710678,0,0.70710678],"translation":[0,0,-50]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}},
{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"buffers":[{{"byteLength":{len}{uri}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{index_offset}}},{{"buffer":0,"byteOffset":{index_offset},"byteLength":{ilen}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{n},"type":"VEC3","min":[0,0,0],"max":[30,20,10]}},
{{"bufferView":1,"componentType":5123,"count":{ni},"type":"SCALAR"}}]}}"#,
        len = bin.len(),
        ilen = m.faces.len() * 6,
        n = m.positions.len(),
        ni = m.faces.len() * 3,
    );
    (json, bin)
}

/// Packs a glTF JSON document and its buffer into a GLB container.
pub fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut out = Vec::new();
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&json);
    if !bin.is_empty() {
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
    }
    out
}

fn load(dir: &Path, name: &str, bytes: &[u8], opts: &LoadOptions) -> io::Model {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    io::load(&path, opts).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_format_reads_the_same_box() {
    let dir = temp_dir("formats");
    let m = known_box();
    let xyz: String = m
        .positions
        .iter()
        .map(|p| format!("{}, {}, {} 0 0 1\n", p.x, p.y, p.z))
        .collect();
    let points = TriMesh {
        positions: m.positions.clone(),
        faces: Vec::new(),
    };
    let cases: Vec<(&str, Vec<u8>, Format, usize)> = vec![
        ("box.obj", obj(&m), Format::Obj, 12),
        ("box_ascii.stl", stl_ascii(&m), Format::StlAscii, 12),
        ("box_binary.stl", stl_binary(&m), Format::StlBinary, 12),
        ("box_ascii.ply", ply(&m, "ascii"), Format::PlyAscii, 12),
        (
            "box_le.ply",
            ply(&m, "binary_little_endian"),
            Format::PlyBinary,
            12,
        ),
        (
            "box_be.ply",
            ply(&m, "binary_big_endian"),
            Format::PlyBinary,
            12,
        ),
        (
            "points_ascii.ply",
            ply(&points, "ascii"),
            Format::PlyAscii,
            0,
        ),
        (
            "points_le.ply",
            ply(&points, "binary_little_endian"),
            Format::PlyBinary,
            0,
        ),
        (
            "box.xyz",
            format!("# x y z nx ny nz\n{xyz}").into_bytes(),
            Format::Xyz,
            0,
        ),
        // The content decides, not a wrong extension.
        (
            "box_really_binary_stl.dat",
            stl_binary(&m),
            Format::StlBinary,
            12,
        ),
    ];
    for (name, bytes, format, triangles) in cases {
        let model = load(&dir, name, &bytes, &LoadOptions::default());
        assert_eq!(model.format, format, "{name}");
        assert_eq!(
            model.points.len(),
            8,
            "{name}: the STL soup welds to 8 corners"
        );
        assert_eq!(model.triangles.len(), triangles, "{name}");
        let b = model.bbox();
        assert_eq!(
            (b.min, b.max),
            (Vec3::ZERO, Vec3::new(30.0, 20.0, 10.0)),
            "{name}"
        );
    }
}

#[test]
fn gltf_applies_node_transforms_and_metres() {
    let dir = temp_dir("gltf");
    let m = known_box();
    let (json, bin) = gltf_parts(&m, None);
    let (json_external, _) = gltf_parts(&m, Some("box.bin".into()));
    std::fs::write(dir.join("box.bin"), &bin).unwrap();
    let (json_embedded, _) = gltf_parts(
        &m,
        Some(format!(
            "data:application/octet-stream;base64,{}",
            base64(&bin)
        )),
    );
    for (name, bytes, format) in [
        ("box.glb", glb(&json, &bin), Format::Glb),
        (
            "box_external.gltf",
            json_external.into_bytes(),
            Format::Gltf,
        ),
        (
            "box_embedded.gltf",
            json_embedded.into_bytes(),
            Format::Gltf,
        ),
    ] {
        let model = load(&dir, name, &bytes, &LoadOptions::default());
        assert_eq!(model.format, format);
        assert_eq!(model.unit, Unit::M, "glTF is in metres");
        // Each mesh where its nodes put it, in millimetres: the first at x (0..30)·2 + 100 =
        // 100..160 m; the second turned (x 0..10 m from its z, z -30..0 from its x) and moved.
        let box_of = |triangles: &[[u32; 3]]| {
            let corners = triangles
                .iter()
                .flatten()
                .map(|&v| model.points[v as usize]);
            Aabb::of(&corners.collect::<Vec<_>>()).unwrap()
        };
        assert_eq!(model.triangles.len(), 24, "{name}: both meshes");
        let (first, second) = model.triangles.split_at(12);
        let near = |a: Vec3, b: Vec3| (a - b).abs().max_element() < 0.1;
        for (got, min, max) in [
            (
                box_of(first),
                Vec3::new(100e3, 0.0, 0.0),
                Vec3::new(160e3, 40e3, 20e3),
            ),
            (
                box_of(second),
                Vec3::new(0.0, 0.0, -80e3),
                Vec3::new(10e3, 20e3, -50e3),
            ),
        ] {
            assert!(
                near(got.min, min) && near(got.max, max),
                "{name}: {got:?}, not {min}..{max}"
            );
        }
    }
}

#[test]
fn units_and_up_axis_convert_to_millimetres_y_up() {
    let dir = temp_dir("units");
    let m = known_box();
    let inches = load(
        &dir,
        "box.obj",
        &obj(&m),
        &LoadOptions {
            unit: Some(Unit::In),
            up: UpAxis::Y,
        },
    );
    assert!((inches.bbox().max - Vec3::new(762.0, 508.0, 254.0)).length() < 1e-3);
    let z_up = load(
        &dir,
        "box.obj",
        &obj(&m),
        &LoadOptions {
            unit: Some(Unit::Cm),
            up: UpAxis::Z,
        },
    );
    // File z (10 cm tall) becomes y; file y becomes -z.
    let b = z_up.bbox();
    assert_eq!(b.size(), Vec3::new(300.0, 100.0, 200.0));
    assert_eq!(b.max.z, 0.0);
    let aabb = Aabb::of(&z_up.points).unwrap();
    assert_eq!(aabb.min.y, 0.0);
}

#[test]
fn shared_meshes_load_with_their_documented_counts() {
    let Some(dir) = crate::common::shared_meshes() else {
        return;
    };
    // (file, format, distinct points, triangles) as the shared README documents them.
    let expected = [
        ("teapot_solid.stl", Format::StlBinary, 4719, 9438),
        ("spot.obj", Format::Obj, 2930, 5856),
        ("cesium_milk_truck.glb", Format::Glb, 1840, 3624),
        ("water_bottle.obj", Format::Obj, 2385, 4510),
        ("lantern.stl", Format::StlBinary, 2737, 5394),
        ("milk_carton_scan.ply", Format::PlyBinary, 13704, 0),
    ];
    for (file, format, points, triangles) in expected {
        let model =
            io::load(&dir.join(file), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(model.format, format, "{file}");
        // Instanced wheels share positions once transformed, so count a little loosely there.
        let slack = if file == "cesium_milk_truck.glb" {
            points / 2
        } else {
            0
        };
        assert!(
            model.points.len().abs_diff(points) <= slack,
            "{file}: {} points",
            model.points.len()
        );
        assert_eq!(model.triangles.len(), triangles, "{file}");
    }
    let boombox = io::load(&dir.join("boombox.glb"), &LoadOptions::default()).unwrap();
    let size = boombox.bbox().size();
    assert!(
        (size.x - 19.8).abs() < 0.2 && (size.y - 19.5).abs() < 0.2,
        "boombox is about 2 cm: {size}"
    );
}

/// Mutations of each seed file per run of the suite (`examples/fuzz_loaders` runs longer).
const FUZZ_CASES: usize = 300;

#[test]
fn mutated_files_load_or_fail_cleanly_and_quickly() {
    // On a thread of its own, so a load that hangs fails the test instead of stalling it.
    let (done, finished) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut rng = crate::shapes::rng(20);
        let mut failures = Vec::new();
        for (loader, seeds) in fuzz_inputs::seeds() {
            for (name, bytes) in &seeds {
                if !matches!(
                    fuzz_inputs::load_once(name, bytes).0,
                    fuzz_inputs::Outcome::Loaded
                ) {
                    failures.push(format!("{loader}: the seed {name} does not load"));
                }
                for case in 0..FUZZ_CASES {
                    let mutated = fuzz_inputs::mutate(bytes, &mut rng);
                    let (outcome, took) = fuzz_inputs::load_once(name, &mutated);
                    if let fuzz_inputs::Outcome::Panicked(message) = outcome {
                        failures.push(format!("{loader} {name} case {case}: panicked: {message}"));
                    } else if took > std::time::Duration::from_secs(5) {
                        failures.push(format!("{loader} {name} case {case}: took {took:?}"));
                    }
                }
            }
        }
        let _ = done.send(failures);
    });
    let failures = finished
        .recv_timeout(std::time::Duration::from_secs(300))
        .expect("a mutated file hung its loader");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn allocation_bombs_and_known_crashers_are_refused() {
    for (name, bytes) in fuzz_inputs::hostile() {
        let (outcome, took) = fuzz_inputs::load_once(name, &bytes);
        assert!(
            matches!(outcome, fuzz_inputs::Outcome::Refused),
            "{name}: not refused cleanly"
        );
        assert!(
            took < std::time::Duration::from_secs(5),
            "{name}: took {took:?}"
        );
    }
}
