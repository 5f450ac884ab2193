//! Matrices of a validated model replaced by their nonzero entries: what a sweep over a large
//! sparse model (finite-element bearings and seals at each speed) needs, without an n × n
//! matrix per speed to allocate, fill, validate and read back.
use crate::numeric::LinearModel;
use crate::numeric::linear::{
    check_finite_entries, check_positive_definite_stored, check_symmetry_of_entries,
};
use crate::numeric::stored_matrix::{StoredMatrix, column_major_unique};
use crate::{Error, Matrices, MatrixKind};

impl LinearModel {
    /// The same model with several matrices replaced, each given as its entries
    /// `(row, column, value)` (zero elsewhere; a position given twice keeps the last value, in
    /// any order). Each replacement is validated as
    /// [`LinearModel::with_matrices`] validates the dense matrix with these entries — finite
    /// entries, symmetry (M, C, K) or skew symmetry (G, H) to the same tolerance, M positive
    /// definite — with the same verdicts and errors, at the cost of the entries; the other
    /// matrices are not checked again, and no replaced matrix is made dense until it is read.
    /// A kind given twice keeps the last.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] for an entry outside its matrix, then those of
    /// [`LinearModel::with_matrices`]: [`Error::NonFinite`], [`Error::NotSymmetric`],
    /// [`Error::NotPositiveDefinite`], naming the matrix, for the first matrix that fails.
    pub fn with_entries(
        &self,
        replacements: impl IntoIterator<Item = (MatrixKind, Vec<(usize, usize, f64)>)>,
    ) -> Result<Self, Error> {
        let (n, r) = (self.dof(), self.inputs().len());
        let mut replaced: Matrices<Option<StoredMatrix>> = Matrices::from_fn(|_| None);
        for (kind, entries) in replacements {
            let shape = kind.shape(n, r);
            if let Some(&(i, j, _)) = entries
                .iter()
                .find(|&&(i, j, _)| i >= shape.0 || j >= shape.1)
            {
                return Err(Error::InvalidArgument {
                    argument: "the row or column of a matrix entry",
                    value: i.max(j) as f64,
                    requirement: "inside the matrix",
                });
            }
            let entries = column_major_unique(entries);
            check_finite_entries(kind.name(), &entries)?;
            if kind != MatrixKind::Input {
                check_symmetry_of_entries(kind.name(), &entries, f64::from(kind.symmetry()))?;
            }
            let stored = StoredMatrix::from_entries(shape, entries);
            if kind == MatrixKind::Mass {
                check_positive_definite_stored(&stored, self.coordinates())?;
            }
            replaced[kind] = Some(stored);
        }
        Ok(LinearModel {
            matrices: replaced.map(|kind, matrix| match matrix {
                Some(m) => m,
                None => self.matrices[kind].clone(),
            }),
            coordinates: self.coordinates.clone(),
            inputs: self.inputs.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Complex, DMatrix};

    /// A matrix kind and the entries that replace it.
    type Replacement = (MatrixKind, Vec<(usize, usize, f64)>);

    /// The dense matrix with these entries (the last value per position).
    fn dense(n: usize, entries: &[(usize, usize, f64)]) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(n, n);
        for &(i, j, v) in entries {
            m[(i, j)] = v;
        }
        m
    }

    /// A chain of n masses: tridiagonal M and K, C = K / 100, G coupling neighbours.
    fn chain_entries(n: usize) -> [Replacement; 4] {
        let mut m = Vec::new();
        let mut k = Vec::new();
        let mut g = Vec::new();
        for i in 0..n {
            m.push((i, i, 1.0 + 0.1 * i as f64));
            k.push((i, i, 2.0 + 0.05 * i as f64));
            if i + 1 < n {
                m.push((i, i + 1, 0.05));
                m.push((i + 1, i, 0.05));
                k.push((i + 1, i, -1.0));
                k.push((i, i + 1, -1.0));
                g.push((i, i + 1, 0.3));
                g.push((i + 1, i, -0.3));
            }
        }
        // A position given twice keeps the last value.
        k.push((0, 0, 2.5));
        let c: Vec<_> = k.iter().map(|&(i, j, v)| (i, j, 0.01 * v)).collect();
        [
            (MatrixKind::Mass, m),
            (MatrixKind::Stiffness, k),
            (MatrixKind::Damping, c),
            (MatrixKind::Gyroscopic, g),
        ]
    }

    fn base(n: usize) -> LinearModel {
        LinearModel::new(DMatrix::identity(n, n), DMatrix::identity(n, n))
            .unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn entries_give_the_model_of_the_dense_matrices() {
        for n in [3, 40] {
            let replacements = chain_entries(n);
            let from_entries = base(n)
                .with_entries(replacements.clone())
                .unwrap_or_else(|e| panic!("{e}"));
            let from_dense = base(n)
                .with_matrices(replacements.iter().map(|(kind, e)| (*kind, dense(n, e))))
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(from_entries, from_dense);
            assert!((from_entries.stiffness()[(0, 0)] - 2.5).abs() <= 0.0);
            // The solvers read the same pencil from either storage.
            let shift = Complex::new(0.1, 0.0);
            let near = |m: &LinearModel| {
                m.eigenvalues_near(shift, 4)
                    .unwrap_or_else(|e| panic!("{e}"))
            };
            assert_eq!(near(&from_entries), near(&from_dense));
        }
    }

    #[test]
    fn entries_are_validated_as_the_dense_matrix_is() {
        let n = 4;
        let cases: [Replacement; 4] = [
            (MatrixKind::Stiffness, vec![(0, 1, 1.0), (1, 0, 1.5)]),
            (MatrixKind::Gyroscopic, vec![(2, 3, 1.0), (3, 2, 1.0)]),
            (MatrixKind::Damping, vec![(1, 1, f64::NAN)]),
            (
                MatrixKind::Mass,
                vec![(0, 0, 1.0), (1, 1, 1.0), (2, 2, -1.0), (3, 3, 1.0)],
            ),
        ];
        for (kind, entries) in cases {
            let from_entries = base(n).with_entries([(kind, entries.clone())]);
            let from_dense = base(n).with_matrices([(kind, dense(n, &entries))]);
            let (Err(a), Err(b)) = (&from_entries, &from_dense) else {
                panic!("{kind:?}: {from_entries:?} / {from_dense:?}");
            };
            assert_eq!(a.to_string(), b.to_string());
        }
        let outside = base(n).with_entries([(MatrixKind::Stiffness, vec![(0, 4, 1.0)])]);
        assert!(
            matches!(outside, Err(Error::InvalidArgument { .. })),
            "{outside:?}"
        );
    }
}
