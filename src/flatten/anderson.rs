//! Anderson acceleration of a fixed-point iteration `x <- G(x)` (Walker and Ni 2011), as Peng et
//! al. 2018 apply it to local-global solvers such as ARAP: the next iterate mixes the last few
//! values of G so that the same mix of their residuals `G(x) - x` is least. The caller keeps the
//! plain iterate whenever the mix does not lower its energy, so the iteration stays monotone.

use std::collections::VecDeque;

/// Past iterates kept: more costs a dot product each per iteration and helps little.
pub const DEPTH: usize = 5;

/// The mixing state: the last G value and residual, and the differences of the ones before.
#[derive(Default)]
pub struct Anderson {
    last: Option<(Vec<f64>, Vec<f64>)>,
    /// Differences of consecutive G values and of consecutive residuals, oldest first.
    differences: VecDeque<(Vec<f64>, Vec<f64>)>,
}

impl Anderson {
    /// The accelerated iterate after `x`, given `g = G(x)`; `None` when there is no history yet
    /// (or the mix is degenerate), and the plain `g` is next.
    pub fn next(&mut self, x: &[f64], g: &[f64]) -> Option<Vec<f64>> {
        let residual: Vec<f64> = g.iter().zip(x).map(|(g, x)| g - x).collect();
        if let Some((last_g, last_residual)) = self.last.replace((g.to_vec(), residual.clone())) {
            let dg = g.iter().zip(&last_g).map(|(a, b)| a - b).collect();
            let df = residual
                .iter()
                .zip(&last_residual)
                .map(|(a, b)| a - b)
                .collect();
            if self.differences.len() == DEPTH {
                self.differences.pop_front();
            }
            self.differences.push_back((dg, df));
        }
        if self.differences.is_empty() {
            return None;
        }
        // theta = argmin |residual - sum theta_j df_j|, by the normal equations.
        let m = self.differences.len();
        let mut normal = vec![vec![0.0; m + 1]; m];
        for (i, (_, a)) in self.differences.iter().enumerate() {
            for (j, (_, b)) in self.differences.iter().enumerate().take(i + 1) {
                let d = dot(a, b);
                normal[i][j] = d;
                normal[j][i] = d;
            }
            normal[i][m] = dot(a, &residual);
        }
        let theta = solve_small(normal)?;
        let mut mixed = g.to_vec();
        for ((dg, _), t) in self.differences.iter().zip(theta) {
            mixed.iter_mut().zip(dg).for_each(|(y, d)| *y -= t * d);
        }
        mixed.iter().all(|v| v.is_finite()).then_some(mixed)
    }

    /// Forgets the history (after a rejected mix).
    pub fn reset(&mut self) {
        self.last = None;
        self.differences.clear();
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// Solves the small system whose rows are `[A | b]` by Gaussian elimination with partial
/// pivoting, a tiny ridge on the diagonal keeping nearly dependent differences apart; `None`
/// when it is singular anyway.
fn solve_small(mut rows: Vec<Vec<f64>>) -> Option<Vec<f64>> {
    let m = rows.len();
    let scale = (0..m).map(|i| rows[i][i]).fold(0.0, f64::max);
    if !(scale > 0.0) {
        return None;
    }
    (0..m).for_each(|i| rows[i][i] += 1e-10 * scale);
    for col in 0..m {
        let pivot = (col..m).max_by(|&a, &b| rows[a][col].abs().total_cmp(&rows[b][col].abs()))?;
        rows.swap(col, pivot);
        let p = rows[col][col];
        if p.abs() <= 1e-14 * scale {
            return None;
        }
        for r in col + 1..m {
            let f = rows[r][col] / p;
            for c in col..=m {
                rows[r][c] -= f * rows[col][c];
            }
        }
    }
    let mut theta = vec![0.0; m];
    for r in (0..m).rev() {
        let tail: f64 = (r + 1..m).map(|c| rows[r][c] * theta[c]).sum();
        theta[r] = (rows[r][m] - tail) / rows[r][r];
    }
    Some(theta)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x <- A x + b with A a contraction of rate 0.9 in 3 dimensions: plain iteration is still
    /// far off after 6 steps; the mixing, whose history spans the space, has solved it.
    #[test]
    fn mixing_solves_a_slow_linear_iteration_in_a_few_steps() {
        let a = [[0.9, 0.05, 0.0], [0.0, 0.8, 0.1], [0.05, 0.0, 0.85]];
        let b = [1.0, -2.0, 0.5];
        let map = |x: &[f64]| -> Vec<f64> {
            (0..3)
                .map(|i| (0..3).map(|j| a[i][j] * x[j]).sum::<f64>() + b[i])
                .collect()
        };
        let residual = |x: &[f64]| -> f64 {
            let g = map(x);
            g.iter()
                .zip(x)
                .map(|(g, x)| (g - x).abs())
                .fold(0.0, f64::max)
        };
        let (mut plain, mut mixed) = (vec![0.0; 3], vec![0.0; 3]);
        let mut anderson = Anderson::default();
        for _ in 0..6 {
            plain = map(&plain);
            let g = map(&mixed);
            mixed = anderson.next(&mixed, &g).unwrap_or(g);
        }
        assert!(residual(&plain) > 1e-2, "plain: {}", residual(&plain));
        assert!(residual(&mixed) < 1e-8, "mixed: {}", residual(&mixed));
    }
}
