//! Reading models (OBJ, STL, PLY, glTF/GLB, XYZ) and writing meshes (OBJ).
//!
//! The format is taken from the file's content first and its extension second. Every reader
//! returns the raw points and triangles in file units; [`load`] then checks them (finite
//! coordinates, indices in range), welds exact duplicates, and converts to millimetres, y up.

mod gltf;
mod obj;
mod ply;
mod stl;
pub mod units;
mod xyz;

pub use obj::{write_obj, write_pattern_obj};

use super::{Aabb, TriMesh};
use glam::Vec3;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A loaded model: the points that matter for a cover, and any triangles between them.
#[derive(Clone, Debug)]
pub struct Model {
    /// The file format it was read from.
    pub format: Format,
    /// The unit its coordinates were read in.
    pub unit: Unit,
    /// The points, in millimetres, y up; a mesh's corners welded where bit-identical.
    pub points: Vec<Vec3>,
    /// Triangles as indices into `points` (empty for a point cloud).
    pub triangles: Vec<[u32; 3]>,
}

impl Model {
    /// Bounding box of the points (a loaded model always has at least one point).
    pub fn bbox(&self) -> Aabb {
        Aabb::of(&self.points).unwrap_or(Aabb {
            min: Vec3::ZERO,
            max: Vec3::ZERO,
        })
    }
}

/// The file formats Coverwright reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// ASCII STL.
    StlAscii,
    /// Binary STL.
    StlBinary,
    /// ASCII PLY.
    PlyAscii,
    /// Binary PLY (either byte order).
    PlyBinary,
    /// glTF 2.0 JSON with external or embedded buffers.
    Gltf,
    /// glTF 2.0 binary container.
    Glb,
    /// Plain text point cloud: x y z per line.
    Xyz,
}

impl Format {
    /// The unit a format defines for its coordinates, if it defines one (glTF: metres).
    pub fn defined_unit(self) -> Option<Unit> {
        matches!(self, Format::Gltf | Format::Glb).then_some(Unit::M)
    }

    /// Short user-facing name.
    pub fn name(self) -> &'static str {
        match self {
            Format::Obj => "OBJ",
            Format::StlAscii => "STL (ASCII)",
            Format::StlBinary => "STL (binary)",
            Format::PlyAscii => "PLY (ASCII)",
            Format::PlyBinary => "PLY (binary)",
            Format::Gltf => "glTF",
            Format::Glb => "GLB",
            Format::Xyz => "XYZ point cloud",
        }
    }
}

/// Length unit of a model file.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum Unit {
    /// Millimetres (the internal unit).
    #[default]
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
    /// Inches.
    In,
}

impl Unit {
    /// Millimetres per unit.
    pub fn to_mm(self) -> f32 {
        match self {
            Unit::Mm => 1.0,
            Unit::Cm => 10.0,
            Unit::M => 1000.0,
            Unit::In => 25.4,
        }
    }
}

/// Which file axis points up. Internally y is up, as in Bevy and glTF.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum UpAxis {
    /// +y is up (glTF, most OBJ).
    #[default]
    Y,
    /// +z is up (most STL, CAD and scans).
    Z,
}

/// How to interpret a model file.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LoadOptions {
    /// The file's unit; `None` takes the format's own (glTF: metres) or millimetres.
    pub unit: Option<Unit>,
    /// The file's up axis. Default y.
    pub up: UpAxis,
}

/// A model file that could not be read, with the file named.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct LoadError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub problem: Problem,
}

/// What is wrong with a model file.
#[derive(Debug, thiserror::Error)]
pub enum Problem {
    /// The file could not be read at all.
    #[error("cannot read file: {0}")]
    Io(#[from] std::io::Error),
    /// Zero bytes.
    #[error("the file is empty")]
    Empty,
    /// Neither the content nor the extension names a known format.
    #[error("unknown format (expected OBJ, STL, PLY, glTF/GLB or XYZ)")]
    UnknownFormat,
    /// A text format has a line it cannot parse.
    #[error("line {line}: {message}")]
    Syntax {
        /// 1-based line number.
        line: usize,
        /// What was expected.
        message: String,
    },
    /// A binary file ends before the data its header announces.
    #[error("truncated: the header announces {expected} bytes of data but the file has {found}")]
    Truncated {
        /// Bytes the header implies.
        expected: u64,
        /// Bytes present.
        found: u64,
    },
    /// A malformed header or structure.
    #[error("{0}")]
    Malformed(String),
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFinite {
        /// 0-based point index.
        index: usize,
        /// Coordinates as read.
        x: f32,
        /// Coordinates as read.
        y: f32,
        /// Coordinates as read.
        z: f32,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {index}, but there are only {count} vertices")]
    IndexOutOfRange {
        /// 0-based face index.
        face: usize,
        /// The offending vertex index (as written, 1-based for OBJ).
        index: i64,
        /// Number of vertices.
        count: usize,
    },
    /// The file parses but holds no points.
    #[error("no geometry: {0}")]
    NoGeometry(String),
}

/// Points and triangles as a reader found them, in file units and axes.
#[derive(Debug, Default)]
pub(crate) struct Raw {
    pub points: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl Raw {
    /// Adds a polygon as a triangle fan, checking its indices (already 0-based).
    pub(crate) fn push_polygon(&mut self, face: usize, indices: &[i64]) -> Result<(), Problem> {
        let count = self.points.len();
        for &index in indices {
            if index < 0 || index as usize >= count {
                return Err(Problem::IndexOutOfRange { face, index, count });
            }
        }
        for k in 1..indices.len().saturating_sub(1) {
            self.triangles
                .push([indices[0] as u32, indices[k] as u32, indices[k + 1] as u32]);
        }
        Ok(())
    }
}

/// Reads a model file, taking the format from its content and extension.
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Model, LoadError> {
    let err = |problem| LoadError {
        path: path.to_path_buf(),
        problem,
    };
    let bytes = std::fs::read(path).map_err(|e| err(Problem::Io(e)))?;
    load_bytes(&bytes, path, opts).map_err(err)
}

/// Reads an OBJ mesh exactly as stored: vertices and faces in file order, nothing welded,
/// coordinates as written. For `flatten`, whose output must line up with its input.
pub fn load_obj_exact(path: &Path) -> Result<TriMesh, LoadError> {
    let err = |problem| LoadError {
        path: path.to_path_buf(),
        problem,
    };
    let bytes = std::fs::read(path).map_err(|e| err(Problem::Io(e)))?;
    if bytes.is_empty() {
        return Err(err(Problem::Empty));
    }
    let raw = obj::read(&bytes).map_err(err)?;
    if let Some((index, p)) = raw.points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(err(Problem::NonFinite {
            index,
            x: p.x,
            y: p.y,
            z: p.z,
        }));
    }
    if raw.triangles.is_empty() {
        return Err(err(Problem::NoGeometry("the file holds no faces".into())));
    }
    Ok(TriMesh {
        positions: raw.points,
        faces: raw.triangles,
    })
}

/// Reads a model from bytes; `path` gives the extension and the folder of external glTF buffers.
pub fn load_bytes(bytes: &[u8], path: &Path, opts: &LoadOptions) -> Result<Model, Problem> {
    if bytes.is_empty() {
        return Err(Problem::Empty);
    }
    let format = detect(bytes, path).ok_or(Problem::UnknownFormat)?;
    let raw = match format {
        Format::Obj => obj::read(bytes)?,
        Format::StlAscii => stl::read_ascii(bytes)?,
        Format::StlBinary => stl::read_binary(bytes)?,
        Format::PlyAscii | Format::PlyBinary => ply::read(bytes)?,
        Format::Gltf | Format::Glb => gltf::read(bytes, path.parent())?,
        Format::Xyz => xyz::read(bytes)?,
    };
    if raw.points.is_empty() {
        return Err(Problem::NoGeometry("the file holds no points".into()));
    }
    if let Some((index, p)) = raw.points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(Problem::NonFinite {
            index,
            x: p.x,
            y: p.y,
            z: p.z,
        });
    }
    let unit = opts.unit.or(format.defined_unit()).unwrap_or_default();
    // Triangles need shared corners; a point cloud's duplicates change nothing for a hull.
    let (points, triangles) = if raw.triangles.is_empty() {
        (raw.points, raw.triangles)
    } else {
        weld_exact(&raw.points, &raw.triangles)
    };
    let scale = unit.to_mm();
    let points = points
        .into_iter()
        .map(|p| {
            let p = p * scale;
            match opts.up {
                UpAxis::Y => p,
                UpAxis::Z => Vec3::new(p.x, p.z, -p.y),
            }
        })
        .collect();
    Ok(Model {
        format,
        unit,
        points,
        triangles,
    })
}

/// Identifies the format: magic bytes and structure first, the extension for text that could
/// be several things.
fn detect(bytes: &[u8], path: &Path) -> Option<Format> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    if bytes.starts_with(b"glTF") {
        return Some(Format::Glb);
    }
    if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
        return ply::format_of(bytes);
    }
    let head = &bytes[..bytes.len().min(512)];
    let text_head = String::from_utf8_lossy(head);
    let trimmed = text_head.trim_start();
    if stl::is_binary(bytes) && (ext == "stl" || !trimmed.starts_with("solid")) {
        return Some(Format::StlBinary);
    }
    if trimmed.starts_with("solid") && (ext == "stl" || text_head.contains("facet")) {
        return Some(Format::StlAscii);
    }
    if trimmed.starts_with('{') && (ext == "gltf" || text_head.contains("\"asset\"")) {
        return Some(Format::Gltf);
    }
    match ext.as_str() {
        "obj" => Some(Format::Obj),
        "stl" => Some(Format::StlBinary),
        "gltf" => Some(Format::Gltf),
        "glb" => Some(Format::Glb),
        "xyz" | "pts" | "txt" | "asc" => Some(Format::Xyz),
        _ if trimmed.lines().any(|l| l.starts_with("v ")) => Some(Format::Obj),
        _ => None,
    }
}

/// Merges points with bit-identical coordinates (STL and glTF store one copy per corner) and
/// drops triangles that become degenerate.
fn weld_exact(points: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut index_of: HashMap<[u32; 3], u32> = HashMap::with_capacity(points.len());
    let mut welded = Vec::with_capacity(points.len());
    let remap: Vec<u32> = points
        .iter()
        .map(|p| {
            // Adding 0.0 turns -0.0 into +0.0, so the two weld together.
            let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f32::to_bits);
            *index_of.entry(key).or_insert_with(|| {
                welded.push(*p);
                (welded.len() - 1) as u32
            })
        })
        .collect();
    let triangles = triangles
        .iter()
        .map(|t| t.map(|v| remap[v as usize]))
        .filter(|[a, b, c]| a != b && b != c && a != c)
        .collect();
    (welded, triangles)
}

/// Parses a float token for a text format, naming the line on failure.
pub(crate) fn parse_f32(token: Option<&str>, line: usize, what: &str) -> Result<f32, Problem> {
    let token = token.ok_or_else(|| Problem::Syntax {
        line,
        message: format!("missing {what}"),
    })?;
    token.parse::<f32>().map_err(|_| Problem::Syntax {
        line,
        message: format!("{what} '{token}' is not a number"),
    })
}
