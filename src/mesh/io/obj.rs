//! Wavefront OBJ: `v` lines and `f` polygons (fan-triangulated); everything else is ignored.

use super::{Problem, Raw, parse_f32};
use crate::atomic::write_atomic;
use crate::mesh::TriMesh;
use std::fmt::Write as _;
use std::path::Path;

/// Reads the vertices and faces of an OBJ file.
pub(super) fn read(bytes: &[u8]) -> Result<Raw, Problem> {
    let text = String::from_utf8_lossy(bytes);
    let mut raw = Raw::default();
    let mut polygon = Vec::new();
    let mut face = 0;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let mut tokens = line.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let x = parse_f32(tokens.next(), line_no, "x")?;
                let y = parse_f32(tokens.next(), line_no, "y")?;
                let z = parse_f32(tokens.next(), line_no, "z")?;
                raw.points.push(glam::Vec3::new(x, y, z));
            }
            Some("f") => {
                polygon.clear();
                for token in tokens {
                    let index_text = token.split('/').next().unwrap_or(token);
                    let index: i64 = index_text.parse().map_err(|_| Problem::Syntax {
                        line: line_no,
                        message: format!("face index '{token}' is not an integer"),
                    })?;
                    // OBJ indices are 1-based; negative ones count back from the last vertex.
                    let zero_based = match index {
                        0 => {
                            return Err(Problem::IndexOutOfRange {
                                face,
                                index,
                                count: raw.points.len(),
                            });
                        }
                        i if i > 0 => i - 1,
                        i => raw.points.len() as i64 + i,
                    };
                    polygon.push(zero_based);
                }
                if polygon.len() < 3 {
                    return Err(Problem::Syntax {
                        line: line_no,
                        message: "a face needs at least 3 vertices".into(),
                    });
                }
                raw.push_polygon(face, &polygon)?;
                face += 1;
            }
            _ => {}
        }
    }
    Ok(raw)
}

/// Writes a mesh as OBJ, atomically (a temporary file renamed over the target).
pub fn write_obj(path: &Path, mesh: &TriMesh) -> std::io::Result<()> {
    let mut text = String::with_capacity(mesh.positions.len() * 40 + mesh.faces.len() * 24);
    text.push_str("# written by Coverwright (millimetres, y up)\n");
    for p in &mesh.positions {
        let _ = writeln!(text, "v {} {} {}", p.x, p.y, p.z);
    }
    write_faces(path, text, &mesh.faces)
}

/// Writes a 2D pattern as OBJ at full (f64) precision: vertex i at (u, v, 0), then the faces,
/// atomically.
pub fn write_pattern_obj(
    path: &Path,
    uv: &[glam::DVec2],
    faces: &[[u32; 3]],
) -> std::io::Result<()> {
    let mut text = String::with_capacity(uv.len() * 48 + faces.len() * 24);
    text.push_str("# pattern written by Coverwright (millimetres, z = 0)\n");
    for p in uv {
        let _ = writeln!(text, "v {} {} 0", p.x, p.y);
    }
    write_faces(path, text, faces)
}

/// Appends the faces to `text` (1-based indices) and writes it atomically.
fn write_faces(path: &Path, mut text: String, faces: &[[u32; 3]]) -> std::io::Result<()> {
    for f in faces {
        let _ = writeln!(text, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    write_atomic(path, text.as_bytes())
}
