//! Fuzzing the model loaders: small valid files of every format, mutations of them (bit flips,
//! cut lengths, huge counts, swapped and replaced tokens) and allocation bombs (headers that
//! announce billions of elements). The test runs a bounded number of cases; `examples/
//! fuzz_loaders` runs for minutes. No crate-internal paths, so the example includes this file.

use coverwright::mesh::io::{LoadOptions, load_bytes};
use rand::Rng;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

/// A file to load: its name (which gives the format's extension) and its bytes.
pub type File = (&'static str, Vec<u8>);

/// The loaders fuzzed, by name, each with its valid seed files.
pub fn seeds() -> Vec<(&'static str, Vec<File>)> {
    vec![
        ("obj", vec![("seed.obj", obj())]),
        (
            "stl",
            vec![("seed.stl", stl_ascii()), ("seed.stl", stl_binary())],
        ),
        (
            "ply",
            vec![("seed.ply", ply_ascii()), ("seed.ply", ply_binary())],
        ),
        ("gltf", vec![("seed.gltf", gltf()), ("seed.glb", glb())]),
        ("xyz", vec![("seed.xyz", xyz())]),
    ]
}

/// A tetrahedron's corners and faces.
const CORNERS: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [10.0, 0.0, 0.0],
    [0.0, 10.0, 0.0],
    [0.0, 0.0, 10.0],
];
const FACES: [[u32; 3]; 4] = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];

fn obj() -> Vec<u8> {
    let mut text = String::from("# a tetrahedron\no tet\n");
    for [x, y, z] in CORNERS {
        text += &format!("v {x} {y} {z}\n");
    }
    text += "vn 0 0 1\nvt 0.5 0.5\n";
    for [a, b, c] in FACES {
        text += &format!("f {}/1/1 {}/1/1 {}/1/1\n", a + 1, b + 1, c + 1);
    }
    text.into_bytes()
}

fn triangles() -> impl Iterator<Item = [[f32; 3]; 3]> {
    FACES.iter().map(|f| f.map(|v| CORNERS[v as usize]))
}

fn stl_ascii() -> Vec<u8> {
    let mut text = String::from("solid tet\n");
    for t in triangles() {
        text += "facet normal 0 0 0\nouter loop\n";
        for [x, y, z] in t {
            text += &format!("vertex {x} {y} {z}\n");
        }
        text += "endloop\nendfacet\n";
    }
    text += "endsolid tet\n";
    text.into_bytes()
}

fn stl_binary() -> Vec<u8> {
    let mut bytes = vec![0u8; 80];
    bytes.extend((FACES.len() as u32).to_le_bytes());
    for t in triangles() {
        bytes.extend([0u8; 12]);
        for c in t.iter().flatten() {
            bytes.extend(c.to_le_bytes());
        }
        bytes.extend([0u8; 2]);
    }
    bytes
}

fn ply_header(format: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment a tetrahedron\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
    )
}

fn ply_ascii() -> Vec<u8> {
    let mut text = ply_header("ascii");
    for [x, y, z] in CORNERS {
        text += &format!("{x} {y} {z}\n");
    }
    for [a, b, c] in FACES {
        text += &format!("3 {a} {b} {c}\n");
    }
    text.into_bytes()
}

fn ply_binary() -> Vec<u8> {
    let mut bytes = ply_header("binary_little_endian").into_bytes();
    for c in CORNERS.iter().flatten() {
        bytes.extend(c.to_le_bytes());
    }
    for f in FACES {
        bytes.push(3);
        for v in f {
            bytes.extend(v.to_le_bytes());
        }
    }
    bytes
}

/// The tetrahedron's buffer: positions then u16 indices.
fn gltf_buffer() -> Vec<u8> {
    let mut bytes: Vec<u8> = CORNERS
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    for v in FACES.iter().flatten() {
        bytes.extend((*v as u16).to_le_bytes());
    }
    bytes
}

/// The glTF JSON for the buffer, which is at `uri` (or the GLB's binary chunk when `None`).
fn gltf_json(uri: Option<String>) -> String {
    let length = gltf_buffer().len();
    let uri = uri.map_or(String::new(), |u| format!(r#""uri":"{u}","#));
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"translation":[1,2,3],"children":[1]}},{{"mesh":0,"scale":[2,2,2]}}],"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],"buffers":[{{{uri}"byteLength":{length}}}],"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":24}}],"accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[10,10,10]}},{{"bufferView":1,"componentType":5123,"count":12,"type":"SCALAR"}}]}}"#
    )
}

/// Standard base64, for the glTF's embedded buffer.
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, &b)| n | (b as u32) << (16 - 8 * i));
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn gltf() -> Vec<u8> {
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64(&gltf_buffer())
    );
    gltf_json(Some(uri)).into_bytes()
}

fn glb() -> Vec<u8> {
    let mut json = gltf_json(None).into_bytes();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = gltf_buffer();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut bytes = b"glTF".to_vec();
    bytes.extend(2u32.to_le_bytes());
    bytes.extend((total as u32).to_le_bytes());
    bytes.extend((json.len() as u32).to_le_bytes());
    bytes.extend(b"JSON");
    bytes.extend(json);
    bytes.extend((bin.len() as u32).to_le_bytes());
    bytes.extend(b"BIN\0");
    bytes.extend(bin);
    bytes
}

fn xyz() -> Vec<u8> {
    CORNERS
        .iter()
        .map(|[x, y, z]| format!("{x} {y} {z} 0.5 0.5 0.5\n"))
        .collect::<String>()
        .into_bytes()
}

/// Headers announcing billions of elements, references far past the file's end or outside the
/// model's folder, and files the fuzzer once crashed a loader with: each must be refused, and
/// without allocating what it announces.
pub fn hostile() -> Vec<File> {
    let mut stl = vec![0u8; 80];
    stl.extend(4_000_000_000u32.to_le_bytes());
    stl.extend([0u8; 100]);
    let ply = |format: &str| {
        format!("ply\nformat {format} 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n").into_bytes()
    };
    let mut ply_list = ply_header("binary_little_endian").into_bytes();
    ply_list.extend([0u8; 48]);
    ply_list.push(255);
    let huge_gltf = gltf().replace_bytes(r#""count":4,"#, r#""count":4000000000,"#);
    // Nodes 2k and 2k + 1 both have nodes 2k + 2 and 2k + 3 as children: 2^32 paths.
    let nodes: Vec<String> = (0..64)
        .map(|i| {
            let next = (i / 2 + 1) * 2;
            if next < 64 {
                format!(r#"{{"mesh":0,"children":[{next},{}]}}"#, next + 1)
            } else {
                r#"{"mesh":0}"#.to_string()
            }
        })
        .collect();
    let dag = gltf().replace_bytes(
        r#""nodes":[{"mesh":0,"translation":[1,2,3],"children":[1]},{"mesh":0,"scale":[2,2,2]}]"#,
        &format!(r#""nodes":[{}]"#, nodes.join(",")),
    );
    let mut glb_bomb = glb();
    glb_bomb[12..16].copy_from_slice(&4_000_000_000u32.to_le_bytes());
    vec![
        ("bomb.stl", stl),
        ("bomb.ply", ply("ascii")),
        ("bomb.ply", ply("binary_little_endian")),
        ("list.ply", ply_list),
        // Forty billion records of nothing: no memory, but minutes of counting them.
        (
            "empty.ply",
            b"ply\nformat ascii 1.0\nelement junk 40000000000\nend_header\n".to_vec(),
        ),
        (
            "bomb.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4000000000\n".to_vec(),
        ),
        ("bomb.gltf", huge_gltf),
        ("bomb.glb", glb_bomb),
        ("dag.gltf", dag),
        // The glTF crate's checks index the POSITION accessor unchecked, and its reader
        // expects integer indices.
        (
            "position.gltf",
            gltf().replace_bytes(r#""POSITION":0"#, r#""POSITION":7"#),
        ),
        (
            "float.gltf",
            gltf().replace_bytes(r#""componentType":5123"#, r#""componentType":5126"#),
        ),
        ("far.gltf", gltf_json(Some("/dev/zero".into())).into_bytes()),
        (
            "up.gltf",
            gltf_json(Some("../../../../../../dev/zero".into())).into_bytes(),
        ),
    ]
}

/// Text replacement in a file's bytes.
trait ReplaceBytes {
    fn replace_bytes(self, from: &str, to: &str) -> Vec<u8>;
}

impl ReplaceBytes for Vec<u8> {
    fn replace_bytes(self, from: &str, to: &str) -> Vec<u8> {
        String::from_utf8(self)
            .expect("the seed is text")
            .replace(from, to)
            .into_bytes()
    }
}

/// Tokens a mutation puts in place of another: huge counts, negative and odd numbers.
const ODD_TOKENS: [&str; 10] = [
    "4294967295",
    "99999999999",
    "-1",
    "0",
    "nan",
    "inf",
    "1e39",
    "-0",
    "18446744073709551616",
    "",
];

/// `bytes` changed by one to four random edits.
pub fn mutate(bytes: &[u8], rng: &mut impl Rng) -> Vec<u8> {
    let mut out = bytes.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        if out.is_empty() {
            out.push(rng.random());
            continue;
        }
        let at = rng.random_range(0..out.len());
        match rng.random_range(0..8) {
            0 => out[at] ^= 1 << rng.random_range(0..8),
            1 => out[at] = rng.random(),
            2 => out.truncate(at),
            3 => {
                let end = rng.random_range(at..=out.len().min(at + 64));
                let copy = out[at..end].to_vec();
                let to = rng.random_range(0..=out.len());
                out.splice(to..to, copy);
            }
            4 => {
                let end = rng.random_range(at..=out.len().min(at + 16));
                out.drain(at..end);
            }
            5 => {
                // A little-endian u32 written over four bytes: counts and lengths of the
                // binary formats.
                let value: u32 = match rng.random_range(0..3) {
                    0 => u32::MAX,
                    1 => rng.random_range(0..1 << 20),
                    _ => rng.random(),
                };
                let at = at.min(out.len().saturating_sub(4)) & !3;
                let end = (at + 4).min(out.len());
                out[at..end].copy_from_slice(&value.to_le_bytes()[..end - at]);
            }
            _ => out = retoken(&out, rng),
        }
    }
    out
}

/// Swaps two tokens of a text (runs of letters, digits and `.+-_`), or replaces one with an
/// odd token, keeping everything between them: a count in a header, a number in a JSON.
fn retoken(bytes: &[u8], rng: &mut impl Rng) -> Vec<u8> {
    let is_token = |b: u8| b.is_ascii_alphanumeric() || b"._+-".contains(&b);
    // Alternating runs of token and other bytes.
    let mut runs: Vec<Vec<u8>> = Vec::new();
    for &b in bytes {
        match runs.last_mut() {
            Some(run) if is_token(run[0]) == is_token(b) => run.push(b),
            _ => runs.push(vec![b]),
        }
    }
    let tokens: Vec<usize> = (0..runs.len()).filter(|&i| is_token(runs[i][0])).collect();
    if tokens.is_empty() {
        return bytes.to_vec();
    }
    let pick = |rng: &mut dyn rand::RngCore| tokens[rng.random_range(0..tokens.len())];
    if rng.random_bool(0.5) {
        let (i, j) = (pick(rng), pick(rng));
        runs.swap(i, j);
    } else {
        let i = pick(rng);
        runs[i] = ODD_TOKENS[rng.random_range(0..ODD_TOKENS.len())]
            .as_bytes()
            .to_vec();
    }
    runs.concat()
}

/// How one load ended.
pub enum Outcome {
    /// A model.
    Loaded,
    /// A clean error.
    Refused,
    /// A panic, with its message.
    Panicked(String),
}

/// Loads `bytes` as the file `name` in an empty folder of its own (so a glTF buffer named
/// beside it is not found, and one named with `..` or an absolute path would be) and says
/// how it ended and how long it took.
pub fn load_once(name: &str, bytes: &[u8]) -> (Outcome, Duration) {
    let folder = std::env::temp_dir().join("coverwright-fuzz-models");
    let _ = std::fs::create_dir_all(&folder);
    let path = folder.join(name);
    let started = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| {
        load_bytes(bytes, &path, &LoadOptions::default()).is_ok()
    }));
    let outcome = match result {
        Ok(true) => Outcome::Loaded,
        Ok(false) => Outcome::Refused,
        Err(panic) => Outcome::Panicked(
            panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default(),
        ),
    };
    (outcome, started.elapsed())
}
