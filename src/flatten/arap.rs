//! As-rigid-as-possible flattening (Liu et al. 2008) with per-edge weights and targets.
//!
//! The energy is `sum over faces t, edges (i, j) of t: c_tij w_ij |(u_i - u_j) - R_t g_ij (x_i - x_j)|^2`,
//! with `x` the triangle laid flat, `c` its cotangent weight, `w` the edge's weight (the
//! shrink-free refinement raises it on shortened edges), `g` the edge's target scale (1 but
//! where the refinement lengthens a target) and `R_t` a rotation. One [`Arap::step`] fits the
//! rotations to the current 2D positions (local step) and then solves for the positions with
//! the rotations fixed (global step, one sparse Cholesky solve; the matrix's pattern is
//! analysed once in [`Arap::new`], its values factored by [`Arap::factor`] whenever the weights change). Two pinned vertices remove the translation and rotation.

use super::sparse::{Factor, SpdSystem};
use super::{Disk, FlattenError, unknown_indices};
use faer::MatMut;
use glam::DVec2;

/// Cotangent weights are kept at least this large so that obtuse triangles cannot make the
/// system indefinite.
const MIN_COT: f64 = 0.01;

/// A weighted edge's cotangent weight is kept at least this large: the edge opposite an
/// obtuse corner has a cotangent near zero, so without it no weight could lengthen that edge
/// (on large patches the refinement stalled on such edges a hair under the floor).
const WEIGHTED_MIN_COT: f64 = 0.3;

/// The fixed part of an ARAP problem on one patch.
pub struct Arap<'a> {
    disk: &'a Disk,
    /// Per face, per corner k: half the cotangent at k, the weight of the opposite edge.
    cot: Vec<[f64; 3]>,
    /// Per edge, the sum of its faces' cotangent weights, as is and with each at least
    /// [`WEIGHTED_MIN_COT`] (the matrix is assembled per edge from these).
    edge_cot: Vec<[f64; 2]>,
    /// Unknown index per vertex (`usize::MAX` when pinned).
    free: Vec<usize>,
    unknowns: usize,
    system: SpdSystem,
}

impl<'a> Arap<'a> {
    /// Sets up the problem with `pins` held where the positions given to [`Arap::step`] have them.
    pub fn new(disk: &'a Disk, pins: [u32; 2]) -> Result<Self, FlattenError> {
        let (free, unknowns) = unknown_indices(disk.positions.len(), pins);
        let cot = disk
            .local
            .iter()
            .map(|tri| {
                std::array::from_fn(|k| {
                    let a = tri[(k + 1) % 3] - tri[k];
                    let b = tri[(k + 2) % 3] - tri[k];
                    (0.5 * a.dot(b) / a.perp_dot(b)).max(MIN_COT)
                })
            })
            .collect::<Vec<[f64; 3]>>();
        let mut edge_cot = vec![[0.0; 2]; disk.edges.len()];
        for (t, corners) in cot.iter().enumerate() {
            for (k, &c) in corners.iter().enumerate() {
                let sums = &mut edge_cot[disk.face_edges[t][k] as usize];
                sums[0] += c;
                sums[1] += c.max(WEIGHTED_MIN_COT);
            }
        }
        let mut stamps = Vec::with_capacity(disk.edges.len() * 3);
        for_each_stamp(disk, &free, |stamp, _, _| stamps.push(stamp));
        let system = SpdSystem::new(unknowns, &stamps)?;
        Ok(Arap {
            disk,
            cot,
            edge_cot,
            free,
            unknowns,
            system,
        })
    }

    /// The energy's coefficient of edge k of face t with edge weight `weight`: the cotangent
    /// weight times the edge weight, the cotangent at least [`WEIGHTED_MIN_COT`] on a weighted
    /// edge.
    fn coefficient(&self, t: usize, k: usize, weight: f64) -> f64 {
        let cot = self.cot[t][k];
        weighted(cot, cot.max(WEIGHTED_MIN_COT), weight)
    }

    /// Factors the global step's matrix for these edge weights (reused while they hold).
    pub fn factor(&self, weights: &[f64]) -> Result<Factor, FlattenError> {
        let mut values = Vec::with_capacity(self.disk.edges.len() * 3);
        for_each_stamp(self.disk, &self.free, |_, e, sign| {
            let [cot, weighted_cot] = self.edge_cot[e];
            values.push(sign * weighted(cot, weighted_cot, weights[e]))
        });
        self.system.factor(&values)
    }

    /// One local/global iteration from `uv` with edge weights (factored in `factor`) and
    /// target scales; returns the new positions (pins unchanged).
    pub fn step(
        &self,
        factor: &Factor,
        uv: &[DVec2],
        weights: &[f64],
        targets: &[f64],
    ) -> Result<Vec<DVec2>, FlattenError> {
        let (rotations, _) = self.fit(uv, weights, targets);
        self.solve(factor, uv, &rotations, weights, targets)
    }

    /// The global step: the positions that best fit these per-face `rotations` (from
    /// [`Arap::fit`]), the pins kept where `uv` has them.
    pub fn solve(
        &self,
        factor: &Factor,
        uv: &[DVec2],
        rotations: &[DVec2],
        weights: &[f64],
        targets: &[f64],
    ) -> Result<Vec<DVec2>, FlattenError> {
        // Column-major, the x column then the y column.
        let n = self.unknowns;
        let mut rhs = vec![0.0; 2 * n];
        let mut add = |row: usize, v: DVec2| {
            rhs[row] += v.x;
            rhs[n + row] += v.y;
        };
        for (t, face) in self.disk.faces.iter().enumerate() {
            for k in 0..3 {
                let (i, j) = (face[(k + 1) % 3] as usize, face[(k + 2) % 3] as usize);
                let e = self.disk.face_edges[t][k] as usize;
                let a = self.coefficient(t, k, weights[e]);
                let x = self.disk.local[t][(k + 1) % 3] - self.disk.local[t][(k + 2) % 3];
                let d = a * rotations[t].rotate(targets[e] * x);
                // Row i: a (u_i - u_j) = d; a pinned neighbour's term moves to the right.
                match (self.free[i], self.free[j]) {
                    (usize::MAX, usize::MAX) => {}
                    (usize::MAX, fj) => add(fj, a * uv[i] - d),
                    (fi, usize::MAX) => add(fi, a * uv[j] + d),
                    (fi, fj) => {
                        add(fi, d);
                        add(fj, -d);
                    }
                }
            }
        }
        factor.solve(MatMut::from_column_major_slice_mut(&mut rhs, n, 2))?;
        Ok((0..uv.len())
            .map(|v| match self.free[v] {
                usize::MAX => uv[v],
                f => DVec2::new(rhs[f], rhs[n + f]),
            })
            .collect())
    }

    /// Local step: per face, the rotation (as a unit complex number) that best maps the
    /// targets onto the current 2D edges; also the ARAP energy of `uv` with those rotations
    /// (what the iterations lower).
    pub fn fit(&self, uv: &[DVec2], weights: &[f64], targets: &[f64]) -> (Vec<DVec2>, f64) {
        let mut energy = 0.0;
        let rotations = self
            .disk
            .faces
            .iter()
            .enumerate()
            .map(|(t, face)| {
                // Covariance S = sum a g (u_i - u_j)(x_i - x_j)^T; the best angle is
                // atan2(S10 - S01, S00 + S11), and at it the face's energy is
                // sum a (|u|^2 + g^2 |x|^2) - 2 |(S00 + S11, S10 - S01)|.
                let (mut cos, mut sin) = (0.0, 0.0);
                for k in 0..3 {
                    let (i, j) = (face[(k + 1) % 3] as usize, face[(k + 2) % 3] as usize);
                    let e = self.disk.face_edges[t][k] as usize;
                    let a = self.coefficient(t, k, weights[e]);
                    let g = targets[e];
                    let u = uv[i] - uv[j];
                    let x = self.disk.local[t][(k + 1) % 3] - self.disk.local[t][(k + 2) % 3];
                    cos += a * g * u.dot(x);
                    sin += a * g * x.perp_dot(u);
                    energy += a * (u.length_squared() + g * g * x.length_squared());
                }
                let covariance = DVec2::new(cos, sin);
                energy -= 2.0 * covariance.length();
                covariance.try_normalize().unwrap_or(DVec2::X)
            })
            .collect();
        (rotations, energy.max(0.0))
    }
}

/// The cotangent weight `cot` times the edge weight, or `weighted_cot` (the cotangent kept at
/// least [`WEIGHTED_MIN_COT`]) on a weighted edge: one rule for a face's corner and for an
/// edge's sum over its faces, so the matrix and the right-hand side agree.
fn weighted(cot: f64, weighted_cot: f64, weight: f64) -> f64 {
    if weight > 1.0 {
        weighted_cot * weight
    } else {
        cot * weight
    }
}

/// Calls `f(stamp, edge, sign)` for every matrix stamp in a fixed order: per edge, the
/// diagonal of each free end (sign 1), then the off-diagonal when both ends are free (sign -1).
fn for_each_stamp(disk: &Disk, free: &[usize], mut f: impl FnMut((usize, usize), usize, f64)) {
    for (e, &[i, j]) in disk.edges.iter().enumerate() {
        let (fi, fj) = (free[i as usize], free[j as usize]);
        if fi != usize::MAX {
            f((fi, fi), e, 1.0);
        }
        if fj != usize::MAX {
            f((fj, fj), e, 1.0);
        }
        if fi != usize::MAX && fj != usize::MAX {
            f((fi.max(fj), fi.min(fj)), e, -1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flatten::centre_edge;
    use crate::mesh::TriMesh;
    use glam::Vec3;
    use rand::{Rng, SeedableRng};

    /// A 6 x 6 grid bent over a cylinder: a disk with every kind of vertex.
    fn bent_grid() -> Disk {
        let n = 6;
        let positions = (0..=n)
            .flat_map(|j| {
                (0..=n).map(move |i| {
                    let a = i as f32 * 0.25;
                    Vec3::new(40.0 * a.sin(), 10.0 * j as f32, 40.0 * (1.0 - a.cos()))
                })
            })
            .collect();
        let at = |i: u32, j: u32| j * (n + 1) + i;
        let faces = (0..n)
            .flat_map(|j| {
                (0..n).flat_map(move |i| {
                    [
                        [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                        [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
                    ]
                })
            })
            .collect();
        Disk::new(&TriMesh { positions, faces }).unwrap()
    }

    /// The energy summed term by term: sum over faces and their edges of
    /// a |(u_i - u_j) - R g (x_i - x_j)|^2.
    fn summed_energy(
        arap: &Arap,
        uv: &[DVec2],
        rotations: &[DVec2],
        weights: &[f64],
        targets: &[f64],
    ) -> f64 {
        let disk = arap.disk;
        let mut energy = 0.0;
        for (t, face) in disk.faces.iter().enumerate() {
            for k in 0..3 {
                let (i, j) = (face[(k + 1) % 3] as usize, face[(k + 2) % 3] as usize);
                let e = disk.face_edges[t][k] as usize;
                let x = disk.local[t][(k + 1) % 3] - disk.local[t][(k + 2) % 3];
                let r = (uv[i] - uv[j]) - rotations[t].rotate(targets[e] * x);
                energy += arap.coefficient(t, k, weights[e]) * r.length_squared();
            }
        }
        energy
    }

    /// Weights on both sides of 1 (the weighted cotangent's branch too), targets off 1, and
    /// positions off the isometric ones.
    fn problem(disk: &Disk) -> (Vec<f64>, Vec<f64>, Vec<DVec2>) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let weights = (0..disk.edges.len())
            .map(|_| {
                if rng.random_bool(0.5) {
                    1.0
                } else {
                    rng.random_range(2.0..1000.0)
                }
            })
            .collect();
        let targets = (0..disk.edges.len())
            .map(|_| rng.random_range(1.0..1.1))
            .collect();
        let uv = disk
            .positions
            .iter()
            .map(|p| DVec2::new(p.x, p.y) + DVec2::new(rng.random_range(-1.0..1.0), 0.0))
            .collect();
        (weights, targets, uv)
    }

    #[test]
    fn the_fits_energy_is_the_summed_energy_at_its_rotations_and_they_are_the_best() {
        let disk = bent_grid();
        let arap = Arap::new(&disk, centre_edge(&disk)).unwrap();
        let (weights, targets, uv) = problem(&disk);
        let (rotations, energy) = arap.fit(&uv, &weights, &targets);
        let summed = summed_energy(&arap, &uv, &rotations, &weights, &targets);
        assert!(
            (energy - summed).abs() <= 1e-9 * summed,
            "{energy} against {summed}"
        );
        // Any other rotation of a face costs more.
        for angle in [-0.05f64, 0.05] {
            let turned: Vec<DVec2> = rotations
                .iter()
                .map(|r| r.rotate(DVec2::from_angle(angle)))
                .collect();
            assert!(summed_energy(&arap, &uv, &turned, &weights, &targets) > summed);
        }
    }

    #[test]
    fn the_global_step_minimises_the_energy_for_its_rotations() {
        let disk = bent_grid();
        let pins = centre_edge(&disk);
        let arap = Arap::new(&disk, pins).unwrap();
        let (weights, targets, uv) = problem(&disk);
        let (rotations, _) = arap.fit(&uv, &weights, &targets);
        let factor = arap.factor(&weights).unwrap();
        let solved = arap
            .solve(&factor, &uv, &rotations, &weights, &targets)
            .unwrap();
        let least = summed_energy(&arap, &solved, &rotations, &weights, &targets);
        assert!(least < summed_energy(&arap, &uv, &rotations, &weights, &targets));
        // Moving any free vertex either way costs energy; the pins stay put.
        for v in 0..disk.positions.len() {
            if pins.contains(&(v as u32)) {
                assert_eq!(solved[v], uv[v]);
                continue;
            }
            for step in [DVec2::X, DVec2::NEG_X, DVec2::Y, DVec2::NEG_Y] {
                let mut moved = solved.clone();
                moved[v] += 1e-3 * step;
                let energy = summed_energy(&arap, &moved, &rotations, &weights, &targets);
                assert!(
                    energy > least,
                    "vertex {v} moved by {step}: {energy} <= {least}"
                );
            }
        }
    }
}
