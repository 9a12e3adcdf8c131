//! STL, ASCII and binary: an unindexed triangle list (welded later by exact position).

use super::{Problem, Raw, parse_f32};
use glam::Vec3;

/// True when the size matches the triangle count in a binary STL header.
pub(super) fn is_binary(bytes: &[u8]) -> bool {
    bytes.len() >= 84 && bytes.len() as u64 == 84 + 50 * triangle_count(bytes)
}

fn triangle_count(bytes: &[u8]) -> u64 {
    u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64
}

/// Reads a binary STL: 80-byte header, triangle count, 50 bytes per triangle.
pub(super) fn read_binary(bytes: &[u8]) -> Result<Raw, Problem> {
    if bytes.len() < 84 {
        return Err(Problem::Truncated {
            expected: 84,
            found: bytes.len() as u64,
        });
    }
    let count = triangle_count(bytes);
    let expected = 84 + 50 * count;
    if (bytes.len() as u64) < expected {
        return Err(Problem::Truncated {
            expected,
            found: bytes.len() as u64,
        });
    }
    if count == 0 {
        return Err(Problem::NoGeometry("the STL holds no triangles".into()));
    }
    let mut raw = Raw::default();
    let f =
        |at: usize| f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
    for t in 0..count as usize {
        let base = 84 + 50 * t + 12; // skip the stored normal
        let first = raw.points.len() as u32;
        for corner in 0..3 {
            let at = base + corner * 12;
            raw.points.push(Vec3::new(f(at), f(at + 4), f(at + 8)));
        }
        raw.triangles.push([first, first + 1, first + 2]);
    }
    Ok(raw)
}

/// Reads an ASCII STL: every three `vertex` lines make a triangle.
pub(super) fn read_ascii(bytes: &[u8]) -> Result<Raw, Problem> {
    let text = String::from_utf8_lossy(bytes);
    let mut raw = Raw::default();
    for (i, line) in text.lines().enumerate() {
        let mut tokens = line.split_whitespace();
        if tokens.next() == Some("vertex") {
            let x = parse_f32(tokens.next(), i + 1, "x")?;
            let y = parse_f32(tokens.next(), i + 1, "y")?;
            let z = parse_f32(tokens.next(), i + 1, "z")?;
            raw.points.push(Vec3::new(x, y, z));
            if raw.points.len() % 3 == 0 {
                let n = raw.points.len() as u32;
                raw.triangles.push([n - 3, n - 2, n - 1]);
            }
        }
    }
    if raw.points.len() % 3 != 0 {
        return Err(Problem::Malformed(format!(
            "{} vertex lines do not make whole triangles",
            raw.points.len()
        )));
    }
    Ok(raw)
}
