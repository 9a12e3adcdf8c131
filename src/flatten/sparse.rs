//! A symmetric positive definite sparse system whose pattern is analysed once and whose values
//! change from solve to solve (faer's sparse Cholesky with a reused symbolic factorisation).

use super::FlattenError;
use faer::MatMut;
use faer::Side;
use faer::prelude::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};

/// The pattern of an SPD matrix given as stamps: `(row, col)` positions in the lower triangle,
/// repeats allowed (their values add up).
pub struct SpdSystem {
    structure: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    symbolic: SymbolicLlt<usize>,
    stamps: usize,
}

impl SpdSystem {
    /// Analyses the pattern of an `n` x `n` matrix with these stamps (`row >= col`).
    pub fn new(n: usize, stamps: &[(usize, usize)]) -> Result<Self, FlattenError> {
        let pairs: Vec<Pair<usize, usize>> = stamps
            .iter()
            .map(|&(row, col)| Pair::new(row, col))
            .collect();
        let (structure, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
            .map_err(|e| FlattenError::Solver(format!("{e:?}")))?;
        let symbolic = SymbolicLlt::try_new(structure.as_ref(), Side::Lower)
            .map_err(|e| FlattenError::Solver(format!("{e:?}")))?;
        Ok(SpdSystem {
            structure,
            argsort,
            symbolic,
            stamps: stamps.len(),
        })
    }

    /// Factors the matrix with one value per stamp.
    pub fn factor(&self, values: &[f64]) -> Result<Factor, FlattenError> {
        debug_assert_eq!(values.len(), self.stamps);
        let matrix = SparseColMat::new_from_argsort(self.structure.clone(), &self.argsort, values)
            .map_err(|e| FlattenError::Solver(format!("{e:?}")))?;
        Llt::try_new_with_symbolic(self.symbolic.clone(), matrix.as_ref(), Side::Lower)
            .map(Factor)
            .map_err(|e| FlattenError::Solver(format!("{e}")))
    }
}

/// A numeric factorisation of an [`SpdSystem`]'s matrix, reusable for many right-hand sides.
pub struct Factor(Llt<usize, f64>);

impl Factor {
    /// Solves for every column of `rhs`, in place.
    pub fn solve(&self, mut rhs: MatMut<'_, f64>) -> Result<(), FlattenError> {
        self.0.solve_in_place(rhs.as_mut());
        if rhs
            .col_iter()
            .flat_map(|c| c.iter())
            .any(|x| !x.is_finite())
        {
            return Err(FlattenError::Solver("a non-finite solution".into()));
        }
        Ok(())
    }
}
