//! PLY, ASCII and binary (either byte order): the `vertex` element's x, y, z and, if present,
//! the `face` element's `vertex_indices` lists. Other elements and properties are skipped.

use super::{Format, Problem, Raw};
use glam::Vec3;

#[derive(Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    LittleEndian,
    BigEndian,
}

#[derive(Clone, Copy)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

enum Property {
    Scalar {
        name: String,
        ty: Scalar,
    },
    List {
        name: String,
        count: Scalar,
        item: Scalar,
    },
}

struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    body_start: usize,
}

/// ASCII or binary, from the `format` line (for detection).
pub(super) fn format_of(bytes: &[u8]) -> Option<Format> {
    match parse_header(bytes).ok()?.encoding {
        Encoding::Ascii => Some(Format::PlyAscii),
        _ => Some(Format::PlyBinary),
    }
}

fn malformed(message: impl Into<String>) -> Problem {
    Problem::Malformed(message.into())
}

fn parse_header(bytes: &[u8]) -> Result<Header, Problem> {
    let end = find(bytes, b"end_header")
        .ok_or_else(|| malformed("the PLY header has no end_header line"))?;
    let mut body_start = end + b"end_header".len();
    if bytes.get(body_start) == Some(&b'\r') {
        body_start += 1;
    }
    if bytes.get(body_start) == Some(&b'\n') {
        body_start += 1;
    }
    let text = String::from_utf8_lossy(&bytes[..end]);
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for line in text.lines().skip(1) {
        let tokens: Vec<&str> = line.split_whitespace().collect();
        match tokens.as_slice() {
            ["format", "ascii", ..] => encoding = Some(Encoding::Ascii),
            ["format", "binary_little_endian", ..] => encoding = Some(Encoding::LittleEndian),
            ["format", "binary_big_endian", ..] => encoding = Some(Encoding::BigEndian),
            ["format", other, ..] => {
                return Err(malformed(format!("unknown PLY format '{other}'")));
            }
            ["element", name, count] => {
                let count = count
                    .parse()
                    .map_err(|_| malformed(format!("element {name} has a bad count '{count}'")))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            ["property", "list", count, item, name] => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| malformed("a property comes before any element"))?;
                let ty = |t: &str| {
                    Scalar::parse(t).ok_or_else(|| malformed(format!("unknown type '{t}'")))
                };
                element.properties.push(Property::List {
                    name: name.to_string(),
                    count: ty(count)?,
                    item: ty(item)?,
                });
            }
            ["property", ty, name] => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| malformed("a property comes before any element"))?;
                let ty =
                    Scalar::parse(ty).ok_or_else(|| malformed(format!("unknown type '{ty}'")))?;
                element.properties.push(Property::Scalar {
                    name: name.to_string(),
                    ty,
                });
            }
            _ => {}
        }
    }
    let encoding = encoding.ok_or_else(|| malformed("the PLY header has no format line"))?;
    Ok(Header {
        encoding,
        elements,
        body_start,
    })
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// A reader of scalar values from the body, text or binary.
struct Body<'a> {
    bytes: &'a [u8],
    pos: usize,
    encoding: Encoding,
}

impl Body<'_> {
    fn next(&mut self, ty: Scalar) -> Result<f64, Problem> {
        if self.encoding == Encoding::Ascii {
            while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            let start = self.pos;
            while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            if start == self.pos {
                return Err(malformed(
                    "the PLY body ends before the data its header announces",
                ));
            }
            let token = String::from_utf8_lossy(&self.bytes[start..self.pos]);
            return token
                .parse::<f64>()
                .map_err(|_| malformed(format!("PLY value '{token}' is not a number")));
        }
        let size = ty.size();
        let Some(raw) = self.bytes.get(self.pos..self.pos + size) else {
            return Err(Problem::Truncated {
                expected: (self.pos + size) as u64,
                found: self.bytes.len() as u64,
            });
        };
        self.pos += size;
        let mut b = [0u8; 8];
        b[..size].copy_from_slice(raw);
        if self.encoding == Encoding::BigEndian {
            b[..size].reverse();
        }
        Ok(match ty {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(b),
        })
    }
}

/// Reads the vertices and faces of a PLY file.
pub(super) fn read(bytes: &[u8]) -> Result<Raw, Problem> {
    let header = parse_header(bytes)?;
    let mut body = Body {
        bytes: &bytes[header.body_start..],
        pos: 0,
        encoding: header.encoding,
    };
    let mut raw = Raw::default();
    let mut polygon = Vec::new();
    for element in &header.elements {
        let is_vertex = element.name == "vertex";
        let is_face = element.name == "face";
        if is_vertex {
            for axis in ["x", "y", "z"] {
                let found = element
                    .properties
                    .iter()
                    .any(|p| matches!(p, Property::Scalar { name, .. } if name == axis));
                if !found {
                    return Err(malformed(format!(
                        "the vertex element has no '{axis}' property"
                    )));
                }
            }
        }
        // Every record takes at least a byte (or, of no properties, would only take time to
        // count through): refuse absurd counts early.
        if element.count > bytes.len() {
            return Err(Problem::Truncated {
                expected: element.count as u64,
                found: bytes.len() as u64,
            });
        }
        for record in 0..element.count {
            let mut p = [0.0f64; 3];
            for property in &element.properties {
                match property {
                    Property::Scalar { name, ty } => {
                        let value = body.next(*ty)?;
                        if is_vertex {
                            match name.as_str() {
                                "x" => p[0] = value,
                                "y" => p[1] = value,
                                "z" => p[2] = value,
                                _ => {}
                            }
                        }
                    }
                    Property::List { name, count, item } => {
                        let n = body.next(*count)?;
                        if !(0.0..=1.0e6).contains(&n) {
                            return Err(malformed(format!(
                                "list length {n} in element {}",
                                element.name
                            )));
                        }
                        polygon.clear();
                        for _ in 0..n as usize {
                            polygon.push(body.next(*item)? as i64);
                        }
                        if is_face && (name == "vertex_indices" || name == "vertex_index") {
                            raw.push_polygon(record, &polygon)?;
                        }
                    }
                }
            }
            if is_vertex {
                raw.points
                    .push(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32));
            }
        }
    }
    Ok(raw)
}
