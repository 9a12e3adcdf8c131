//! XYZ point clouds: one point per line, `x y z` (space, tab or comma separated); further
//! columns (normals, colours) and `#` comments are ignored.

use super::{Problem, Raw, parse_f32};
use glam::Vec3;

/// Reads the points of an XYZ file.
pub(super) fn read(bytes: &[u8]) -> Result<Raw, Problem> {
    let text = String::from_utf8_lossy(bytes);
    let mut raw = Raw::default();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("//") {
            continue;
        }
        let mut tokens = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|t| !t.is_empty());
        let x = parse_f32(tokens.next(), i + 1, "x")?;
        let y = parse_f32(tokens.next(), i + 1, "y")?;
        let z = parse_f32(tokens.next(), i + 1, "z")?;
        raw.points.push(Vec3::new(x, y, z));
    }
    Ok(raw)
}
