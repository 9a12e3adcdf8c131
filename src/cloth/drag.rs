//! The uncovering test's drag (its step 2): the opening's moves carried into the rest of the
//! cloth, fading with the distance from the opening, as a screened Poisson field: per
//! coordinate, `(L + a) f = 0` over the cloth's free vertices, with `L` the graph Laplacian of
//! the cloth's edges, `f` the opening's own moves at its vertices, and `a` set by the reach.
//! Away from a straight opening the field fades as `exp(-d / reach)`.
//!
//! A smooth field, where a nearest-vertex rule (each vertex moving as its nearest opening
//! vertex does) jumps wherever two parts of the cloth follow differently moving stretches of
//! the opening: at a flap's corners the rule moved neighbours half an edge apart each
//! iteration, and the cloth then waited many ticks to take that stretch back. The matrix
//! stays the same while the cut cloth and the reach do, so it is factored once (faer's sparse
//! Cholesky) and every drag is one solve with three right-hand sides.

use super::Cloth;
use crate::flatten::sparse::{Factor, SpdSystem};
use glam::Vec3;

/// The factored field of one cut cloth at one reach.
pub struct DragField {
    /// Per cloth vertex, its unknown's index (`usize::MAX` on the opening, which is given).
    unknown: Vec<usize>,
    /// How many unknowns there are.
    count: usize,
    /// Each edge from a free vertex to a given one, as the free vertex's unknown and the
    /// given vertex (in the cloth's edge order: each solve sums them alike).
    coupled: Vec<(usize, usize)>,
    factor: Factor,
}

impl std::fmt::Debug for DragField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DragField")
            .field("vertices", &self.unknown.len())
            .field("unknowns", &self.count)
            .finish_non_exhaustive()
    }
}

/// The uniform Laplacian of a regular triangle lattice of spacing `h` is 3/2 h² times the
/// continuous one: the screening term of a field fading as `exp(-d / reach)` is this times
/// `(h / reach)²`.
const LATTICE: f64 = 1.5;

impl DragField {
    /// The field over `cloth` with the vertices `fixed` given (the opening's), fading by
    /// exp(-1) at `reach_mm` from them; `None` for a reach that is not a positive number
    /// (no drag then), a cloth with no edges, a `fixed` not one flag per vertex, or a
    /// factorisation that fails (a rest length that is not finite).
    pub fn new(cloth: &Cloth, fixed: &[bool], reach_mm: f32) -> Option<DragField> {
        let h = f64::from(cloth.mean_rest_edge());
        let usable = reach_mm > 0.0 && reach_mm.is_finite() && h > 0.0 && h.is_finite();
        if !usable || cloth.edges.is_empty() || fixed.len() != cloth.positions.len() {
            return None;
        }
        let screening = LATTICE * (h / f64::from(reach_mm)).powi(2);
        let mut unknown = vec![usize::MAX; cloth.positions.len()];
        let mut count = 0;
        for (v, index) in unknown.iter_mut().enumerate() {
            if !fixed[v] {
                *index = count;
                count += 1;
            }
        }
        let mut stamps: Vec<(usize, usize)> = (0..count).map(|i| (i, i)).collect();
        let mut values = vec![screening; count];
        let mut coupled = Vec::new();
        for e in &cloth.edges {
            let [a, b] = e.vertices.map(|v| v as usize);
            let (ia, ib) = (unknown[a], unknown[b]);
            for (i, other) in [(ia, b), (ib, a)] {
                if i != usize::MAX && unknown[other] == usize::MAX {
                    coupled.push((i, other));
                }
            }
            for i in [ia, ib].into_iter().filter(|&i| i != usize::MAX) {
                stamps.push((i, i));
                values.push(1.0);
            }
            if ia != usize::MAX && ib != usize::MAX {
                stamps.push((ia.max(ib), ia.min(ib)));
                values.push(-1.0);
            }
        }
        let factor = SpdSystem::new(count, &stamps).ok()?.factor(&values).ok()?;
        Some(DragField {
            unknown,
            count,
            coupled,
            factor,
        })
    }

    /// Per cloth vertex, its move: `given` (one per vertex of the cloth it was made for) at
    /// the fixed vertices, the field elsewhere; no move at all for a `given` of another length.
    pub fn solve(&self, given: &[Vec3]) -> Vec<Vec3> {
        if given.len() != self.unknown.len() {
            return vec![Vec3::ZERO; given.len()];
        }
        let mut rhs = faer::Mat::<f64>::zeros(self.count, 3);
        for &(i, other) in &self.coupled {
            for c in 0..3 {
                rhs[(i, c)] += f64::from(given[other][c]);
            }
        }
        // A non-finite solution (from a non-finite move given) moves no free vertex: the
        // test then stops on the cloth that is not finite.
        let solved = self.factor.solve(rhs.as_mut()).is_ok();
        let mut field = given.to_vec();
        for (v, &i) in self.unknown.iter().enumerate() {
            if i != usize::MAX {
                field[v] = if solved {
                    Vec3::new(rhs[(i, 0)] as f32, rhs[(i, 1)] as f32, rhs[(i, 2)] as f32)
                } else {
                    Vec3::ZERO
                };
            }
        }
        field
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    /// A flat strip of a regular triangle lattice, `columns` edges long and `rows` high, with
    /// edges of 1 mm.
    fn strip(columns: usize, rows: usize) -> Cloth {
        let at = |i: usize, j: usize| {
            let shift = if j % 2 == 1 { 0.5 } else { 0.0 };
            Vec2::new(i as f32 + shift, j as f32 * 3f32.sqrt() / 2.0)
        };
        let index = |i: usize, j: usize| (j * (columns + 1) + i) as u32;
        let mut positions = Vec::new();
        for j in 0..=rows {
            for i in 0..=columns {
                positions.push(at(i, j).extend(0.0));
            }
        }
        let mut faces = Vec::new();
        for j in 0..rows {
            for i in 0..columns {
                let (a, b) = (index(i, j), index(i + 1, j));
                let (c, d) = (index(i, j + 1), index(i + 1, j + 1));
                faces.extend(if j % 2 == 0 {
                    [[a, b, c], [b, d, c]]
                } else {
                    [[a, d, c], [a, b, d]]
                });
            }
        }
        let rest = faces
            .iter()
            .map(|f| f.map(|v| positions[v as usize].truncate()))
            .collect();
        let mut cloth = Cloth {
            positions,
            piece: vec![0; faces.len()],
            faces,
            rest,
            edges: Vec::new(),
        };
        cloth.rebuild_edges();
        cloth
    }

    /// Held at one end and moved along the strip, the cloth a reach away follows by exp(-1),
    /// two reaches away by exp(-2) (within 10%: the lattice is discrete and the strip ends),
    /// and the held end keeps exactly its move.
    #[test]
    fn the_field_fades_by_e_over_a_reach() {
        let cloth = strip(80, 10);
        let fixed: Vec<bool> = cloth.positions.iter().map(|p| p.x < 0.6).collect();
        let field = DragField::new(&cloth, &fixed, 10.0).expect("a field");
        let given: Vec<Vec3> = fixed
            .iter()
            .map(|&f| if f { Vec3::X } else { Vec3::ZERO })
            .collect();
        let moves = field.solve(&given);
        let mean_at = |x: f32| {
            let near: Vec<f32> = (0..moves.len())
                .filter(|&v| (cloth.positions[v].x - x).abs() < 0.3)
                .map(|v| moves[v].x)
                .collect();
            near.iter().sum::<f32>() / near.len() as f32
        };
        let start = mean_at(0.25);
        for (reaches, expected) in [(1.0, (-1.0f32).exp()), (2.0, (-2.0f32).exp())] {
            let found = mean_at(0.25 + 10.0 * reaches) / start;
            assert!(
                (found / expected - 1.0).abs() < 0.1,
                "{reaches} reaches along: {found:.3} of the move, against {expected:.3}"
            );
        }
        for (v, &f) in fixed.iter().enumerate() {
            if f {
                assert_eq!(moves[v], Vec3::X, "a held vertex moved otherwise");
            }
        }
        assert!(
            moves.iter().all(|m| m.y == 0.0 && m.z == 0.0),
            "a move across the strip"
        );
    }
}
