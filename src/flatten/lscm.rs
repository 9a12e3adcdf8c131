//! Least-squares conformal maps (Lévy et al. 2002): the free-scale start of the shrink-free
//! method and, scaled to the patch's area, the baseline it is compared with.
//!
//! Each triangle contributes its Cauchy-Riemann residuals (`u_x - v_y`, `u_y + v_x`), squared
//! and weighted by its area; two pinned vertices fix the similarity the energy leaves free.

use super::sparse::SpdSystem;
use super::{Disk, FlattenError, centre_edge, place_at_origin, unknown_indices};
use faer::Mat;
use glam::DVec2;

/// The conformal map with vertex `pins[i]` at `at[i]`.
pub fn solve(disk: &Disk, pins: [u32; 2], at: [DVec2; 2]) -> Result<Vec<DVec2>, FlattenError> {
    let n = disk.positions.len();
    let (free, count) = unknown_indices(n, pins);
    let unknown = |v: u32, c: usize| match free[v as usize] {
        usize::MAX => None,
        i => Some(2 * i + c),
    };
    let pinned = |v: u32, c: usize| {
        let p = at[if pins[0] == v { 0 } else { 1 }];
        if c == 0 { p.x } else { p.y }
    };
    let mut stamps = Vec::with_capacity(disk.faces.len() * 21);
    let mut values = Vec::with_capacity(disk.faces.len() * 21);
    let mut rhs = Mat::<f64>::zeros(2 * count, 1);
    for (face, tri) in disk.faces.iter().zip(&disk.local) {
        let m = conformal_matrix(tri);
        for a in 0..6 {
            let (va, ca) = (face[a / 2], a % 2);
            let Some(ga) = unknown(va, ca) else { continue };
            for b in 0..6 {
                let (vb, cb) = (face[b / 2], b % 2);
                match unknown(vb, cb) {
                    Some(gb) if ga >= gb => {
                        stamps.push((ga, gb));
                        values.push(m[a][b]);
                    }
                    Some(_) => {}
                    None => rhs[(ga, 0)] -= m[a][b] * pinned(vb, cb),
                }
            }
        }
    }
    SpdSystem::new(2 * count, &stamps)?
        .factor(&values)?
        .solve(rhs.as_mut())?;
    Ok((0..n)
        .map(|v| match free[v] {
            usize::MAX => at[if pins[0] == v as u32 { 0 } else { 1 }],
            i => DVec2::new(rhs[(2 * i, 0)], rhs[(2 * i + 1, 0)]),
        })
        .collect())
}

/// The baseline: the conformal map, scaled so its area equals the patch's 3D area.
pub fn flatten_area_scaled(disk: &Disk) -> Result<Vec<DVec2>, FlattenError> {
    let pins = centre_edge(disk);
    let length = disk.positions[pins[0] as usize].distance(disk.positions[pins[1] as usize]);
    let mut uv = solve(disk, pins, [DVec2::ZERO, DVec2::new(length, 0.0)])?;
    let area_3d: f64 = disk.local.iter().map(|t| signed_area(*t)).sum();
    let area_2d: f64 = disk
        .faces
        .iter()
        .map(|f| signed_area(f.map(|v| uv[v as usize])))
        .sum();
    let scale = (area_3d / area_2d.abs()).sqrt();
    uv.iter_mut().for_each(|p| *p *= scale);
    place_at_origin(disk, &mut uv);
    Ok(uv)
}

/// Signed area of a 2D triangle (positive when counter-clockwise).
pub fn signed_area([a, b, c]: [DVec2; 3]) -> f64 {
    0.5 * (b - a).perp_dot(c - a)
}

/// The 6 x 6 matrix of one triangle's conformal energy over `[u0, v0, u1, v1, u2, v2]`.
fn conformal_matrix(tri: &[DVec2; 3]) -> [[f64; 6]; 6] {
    let area = signed_area(*tri);
    // Gradient of the hat function of corner k: the opposite edge turned a quarter, / 2A.
    let grad: [DVec2; 3] = std::array::from_fn(|k| {
        let e = tri[(k + 2) % 3] - tri[(k + 1) % 3];
        DVec2::new(-e.y, e.x) / (2.0 * area)
    });
    let mut r1 = [0.0; 6]; // u_x - v_y
    let mut r2 = [0.0; 6]; // u_y + v_x
    for k in 0..3 {
        r1[2 * k] = grad[k].x;
        r1[2 * k + 1] = -grad[k].y;
        r2[2 * k] = grad[k].y;
        r2[2 * k + 1] = grad[k].x;
    }
    std::array::from_fn(|a| std::array::from_fn(|b| area * (r1[a] * r1[b] + r2[a] * r2[b])))
}
