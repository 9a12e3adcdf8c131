//! The built-in demo model: a compact camera (body, lens, viewfinder hump, shutter button,
//! grip), made of simple solids, in millimetres with the base on y = 0. It lets a new user
//! see a cover at once, and gives the tests a model that needs no file.

use super::TriMesh;
use glam::Vec3;

/// A camera-like object about 130 × 95 × 105 mm.
pub fn camera() -> TriMesh {
    let mut mesh = TriMesh::default();
    add_box(
        &mut mesh,
        Vec3::new(-65.0, 0.0, -30.0),
        Vec3::new(65.0, 80.0, 30.0),
    );
    add_box(
        &mut mesh,
        Vec3::new(-20.0, 80.0, -22.0),
        Vec3::new(20.0, 95.0, 18.0),
    );
    add_box(
        &mut mesh,
        Vec3::new(38.0, 5.0, 30.0),
        Vec3::new(62.0, 75.0, 42.0),
    );
    add_cylinder(
        &mut mesh,
        Vec3::new(-5.0, 40.0, 30.0),
        Vec3::Z,
        30.0,
        45.0,
        48,
    );
    add_cylinder(
        &mut mesh,
        Vec3::new(-5.0, 40.0, 75.0),
        Vec3::Z,
        24.0,
        4.0,
        48,
    );
    add_cylinder(&mut mesh, Vec3::new(45.0, 80.0, 5.0), Vec3::Y, 7.0, 6.0, 24);
    mesh
}

/// An axis-aligned box from `min` to `max`: 8 corners, 12 outward-facing triangles.
pub fn cuboid(min: Vec3, max: Vec3) -> TriMesh {
    let mut mesh = TriMesh::default();
    add_box(&mut mesh, min, max);
    mesh
}

/// Appends an axis-aligned box with outward-facing triangles.
fn add_box(mesh: &mut TriMesh, min: Vec3, max: Vec3) {
    let first = mesh.positions.len() as u32;
    for i in 0..8 {
        let pick = |bit: u32, lo: f32, hi: f32| if i & bit != 0 { hi } else { lo };
        mesh.positions.push(Vec3::new(
            pick(1, min.x, max.x),
            pick(2, min.y, max.y),
            pick(4, min.z, max.z),
        ));
    }
    // Each side as a quad of corner indices (bit 1 = +x, bit 2 = +y, bit 4 = +z), counter-clockwise from outside.
    const SIDES: [[u32; 4]; 6] = [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ];
    for [a, b, c, d] in SIDES {
        mesh.faces.push([first + a, first + b, first + c]);
        mesh.faces.push([first + a, first + c, first + d]);
    }
}

/// Appends a closed cylinder from `base` along the unit `axis`.
fn add_cylinder(
    mesh: &mut TriMesh,
    base: Vec3,
    axis: Vec3,
    radius: f32,
    length: f32,
    segments: u32,
) {
    let u = axis.any_orthonormal_vector();
    let v = axis.cross(u);
    let first = mesh.positions.len() as u32;
    for ring in 0..2 {
        let centre = base + axis * (length * ring as f32);
        for s in 0..segments {
            let t = std::f32::consts::TAU * s as f32 / segments as f32;
            mesh.positions
                .push(centre + radius * (u * t.cos() + v * t.sin()));
        }
    }
    let bottom_centre = mesh.positions.len() as u32;
    mesh.positions.push(base);
    mesh.positions.push(base + axis * length);
    let top_centre = bottom_centre + 1;
    for s in 0..segments {
        let (a, b) = (first + s, first + (s + 1) % segments);
        let (c, d) = (a + segments, b + segments);
        mesh.faces.push([a, b, d]);
        mesh.faces.push([a, d, c]);
        mesh.faces.push([bottom_centre, b, a]);
        mesh.faces.push([top_centre, c, d]);
    }
}
