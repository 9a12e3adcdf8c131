//! glTF 2.0 (JSON or GLB): every mesh primitive of every node of the default scene (or of all
//! scenes), with node transforms applied. Positions are in metres by the specification.

use super::{Problem, Raw};
use glam::{Mat4, Vec3};
use std::path::Path;

/// Reads all positions and triangles of a glTF or GLB file; `base` resolves external buffers.
pub(super) fn read(bytes: &[u8], base: Option<&Path>) -> Result<Raw, Problem> {
    let gltf = gltf::Gltf::from_slice(bytes)
        .map_err(|e| Problem::Malformed(format!("invalid glTF: {e}")))?;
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
    for scene in scenes {
        for node in scene.nodes() {
            add_node(&mut raw, &node, Mat4::IDENTITY, &buffers, 0)?;
        }
    }
    Ok(raw)
}

fn add_node(
    raw: &mut Raw,
    node: &gltf::Node,
    parent: Mat4,
    buffers: &[gltf::buffer::Data],
    depth: usize,
) -> Result<(), Problem> {
    if depth > 64 {
        return Err(Problem::Malformed(
            "the glTF node hierarchy is deeper than 64 (a cycle?)".into(),
        ));
    }
    let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if let Some(mesh) = node.mesh() {
        add_mesh(raw, &mesh, world, buffers)?;
    }
    for child in node.children() {
        add_node(raw, &child, world, buffers, depth + 1)?;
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
