//! glTF 2.0 (JSON or GLB): every mesh primitive of every node of the default scene (or of all
//! scenes), with node transforms applied. Positions are in metres by the specification.

use super::{Problem, Raw};
use glam::{Mat4, Vec3};
use std::path::Path;

/// Reads all positions and triangles of a glTF or GLB file; `base` resolves external buffers.
pub(super) fn read(bytes: &[u8], base: Option<&Path>) -> Result<Raw, Problem> {
    let invalid = |e: gltf::Error| Problem::Malformed(format!("invalid glTF: {e}"));
    // The glTF crate's own checks, and its reader, index some arrays unchecked: look first.
    let unchecked = gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    check_primitives(unchecked.document.as_json())?;
    let gltf = gltf::Gltf::from_slice(bytes).map_err(invalid)?;
    check_buffer_sources(&gltf.document, base)?;
    let buffers = gltf::import_buffers(&gltf.document, base, gltf.blob.clone())
        .map_err(|e| Problem::Malformed(format!("cannot read glTF buffers: {e}")))?;
    let document = &gltf.document;
    if document.meshes().len() == 0 {
        return Err(Problem::NoGeometry("the glTF file has no mesh".into()));
    }
    let mut raw = Raw::default();
    let scenes: Vec<gltf::Scene> = match document.default_scene() {
        Some(scene) => vec![scene],
        None => document.scenes().collect(),
    };
    if scenes.is_empty() {
        // No scene graph: take every mesh as it is.
        for mesh in document.meshes() {
            add_mesh(&mut raw, &mesh, Mat4::IDENTITY, &buffers)?;
        }
    }
    let mut visits = 0;
    for scene in scenes {
        for node in scene.nodes() {
            add_node(&mut raw, &node, Mat4::IDENTITY, &buffers, 0, &mut visits)?;
        }
    }
    Ok(raw)
}

/// Refuses a primitive the glTF crate would panic on: attributes or indices naming an accessor
/// the file does not have, positions that are not one float VEC3 each, indices that are not
/// unsigned integer scalars, an empty or sparse accessor, or a buffer view whose stride is
/// shorter than its element.
fn check_primitives(root: &gltf::json::Root) -> Result<(), Problem> {
    use gltf::json::accessor::{ComponentType, GenericComponentType, Type};
    use gltf::json::validation::Checked;
    let accessors = &root.accessors;
    for (m, mesh) in root.meshes.iter().enumerate() {
        let refused = |why: String| Problem::Malformed(format!("glTF mesh {m}: {why}"));
        for primitive in &mesh.primitives {
            let named = primitive.attributes.values().chain(&primitive.indices);
            if let Some(missing) = named.map(|a| a.value()).find(|&a| a >= accessors.len()) {
                return Err(refused(format!(
                    "accessor {missing} of {}",
                    accessors.len()
                )));
            }
            let positions = primitive
                .attributes
                .iter()
                .find(|(semantic, _)| {
                    matches!(
                        semantic,
                        Checked::Valid(gltf::json::mesh::Semantic::Positions)
                    )
                })
                .map(|(_, a)| a.value());
            let used = positions
                .map(|a| (a, "positions", Type::Vec3, &[ComponentType::F32][..], 12))
                .into_iter()
                .chain(primitive.indices.map(|a| {
                    let integers = &[ComponentType::U8, ComponentType::U16, ComponentType::U32];
                    (a.value(), "indices", Type::Scalar, &integers[..], 1)
                }));
            for (a, what, kind, components, element) in used {
                let accessor = &accessors[a];
                let component_ok = matches!(
                    accessor.component_type,
                    Checked::Valid(GenericComponentType(c)) if components.contains(&c)
                );
                if accessor.type_ != Checked::Valid(kind) || !component_ok {
                    return Err(refused(format!("its {what} are not of the type glTF says")));
                }
                if accessor.count.0 == 0 || accessor.sparse.is_some() {
                    return Err(refused(format!("its {what} are empty or sparse")));
                }
                let stride = accessor
                    .buffer_view
                    .and_then(|v| root.buffer_views.get(v.value()))
                    .and_then(|v| v.byte_stride);
                if stride.is_some_and(|s| s.0 < element) {
                    return Err(refused(format!(
                        "its {what} overlap (byte stride too short)"
                    )));
                }
            }
        }
    }
    Ok(())
}

/// Most points a scene may place (a mesh may be placed by many nodes).
const MAX_POINTS: usize = 50_000_000;

/// Most node visits a scene may take: a node may be the child of many others, so a small file
/// can name 2^64 paths to one node.
const MAX_NODE_VISITS: usize = 100_000;

/// Refuses external buffers outside the model's folder (an absolute path, a `..`, another
/// scheme) and ones that are not regular files as long as they say: a crafted file would
/// otherwise read any file on the machine, or `/dev/zero` forever.
fn check_buffer_sources(document: &gltf::Document, base: Option<&Path>) -> Result<(), Problem> {
    use std::path::Component;
    for buffer in document.buffers() {
        let gltf::buffer::Source::Uri(uri) = buffer.source() else {
            continue;
        };
        if uri.starts_with("data:") {
            continue;
        }
        let refused = |why: &str| Problem::Malformed(format!("glTF buffer '{uri}' {why}"));
        let decoded = percent_decoded(uri).ok_or_else(|| refused("is not a valid URI"))?;
        let relative = Path::new(&decoded);
        if decoded.contains(':')
            || !relative
                .components()
                .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
        {
            return Err(refused("is not a file beside the model"));
        }
        let file = base.unwrap_or(Path::new(".")).join(relative);
        let meta =
            std::fs::metadata(&file).map_err(|e| refused(&format!("cannot be read: {e}")))?;
        if !meta.is_file() || meta.len() > buffer.length() as u64 + 4 {
            return Err(refused("is not a file of the length it declares"));
        }
    }
    Ok(())
}

fn add_node(
    raw: &mut Raw,
    node: &gltf::Node,
    parent: Mat4,
    buffers: &[gltf::buffer::Data],
    depth: usize,
    visits: &mut usize,
) -> Result<(), Problem> {
    if depth > 64 {
        return Err(Problem::Malformed(
            "the glTF node hierarchy is deeper than 64 (a cycle?)".into(),
        ));
    }
    *visits += 1;
    if *visits > MAX_NODE_VISITS {
        return Err(Problem::Malformed(format!(
            "the glTF scene places nodes more than {MAX_NODE_VISITS} times"
        )));
    }
    let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if let Some(mesh) = node.mesh() {
        add_mesh(raw, &mesh, world, buffers)?;
    }
    for child in node.children() {
        add_node(raw, &child, world, buffers, depth + 1, visits)?;
    }
    Ok(())
}

fn add_mesh(
    raw: &mut Raw,
    mesh: &gltf::Mesh,
    world: Mat4,
    buffers: &[gltf::buffer::Data],
) -> Result<(), Problem> {
    for primitive in mesh.primitives() {
        let reader = primitive.reader(|buffer| buffers.get(buffer.index()).map(|d| &d.0[..]));
        let Some(positions) = reader.read_positions() else {
            continue;
        };
        if raw.points.len() + positions.len() > MAX_POINTS {
            return Err(Problem::Malformed(format!(
                "the glTF scene places more than {MAX_POINTS} points"
            )));
        }
        let first = raw.points.len();
        raw.points
            .extend(positions.map(|p| world.transform_point3(Vec3::from(p))));
        let count = raw.points.len() - first;
        if primitive.mode() != gltf::mesh::Mode::Triangles {
            continue; // points, lines and strips still give points for the hull
        }
        let indices: Vec<u32> = match reader.read_indices() {
            Some(indices) => indices.into_u32().collect(),
            None => (0..count as u32).collect(),
        };
        for (t, tri) in indices.chunks_exact(3).enumerate() {
            let local: Vec<i64> = tri.iter().map(|&i| i as i64).collect();
            if let Some(&index) = local.iter().find(|&&i| i as usize >= count) {
                return Err(Problem::IndexOutOfRange {
                    face: t,
                    index,
                    count,
                });
            }
            let global: Vec<i64> = local.iter().map(|i| i + first as i64).collect();
            raw.push_polygon(t, &global)?;
        }
    }
    Ok(())
}

/// `uri` with its %XX escapes decoded, or `None` if one is malformed or the result is not
/// UTF-8 (the glTF crate panics on those).
fn percent_decoded(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}
