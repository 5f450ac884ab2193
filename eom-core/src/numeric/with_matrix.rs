//! One matrix of a validated model replaced: what a sweep over matrices needs at each value
//! (a gyroscopic matrix scaled by the spin speed, speed-dependent bearing coefficients)
//! without validating the unchanged matrices again.
use crate::numeric::LinearModel;
use crate::numeric::linear::{Survey, check_finite, check_positive_definite, check_symmetry};
use crate::numeric::stored_matrix::StoredMatrix;
use crate::{Error, Matrices, MatrixKind};
use nalgebra::DMatrix;

impl LinearModel {
    /// The same model with the matrix of `kind` replaced by `matrix`, which is validated as
    /// [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build) validates it: its
    /// shape (n × n, B n × r with r input names), finite entries, symmetry (M, C, K) or skew
    /// symmetry (G, H), and for M positive definiteness. The other matrices are not checked
    /// again.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`], [`Error::NonFinite`], [`Error::NotSymmetric`],
    /// [`Error::NotPositiveDefinite`], naming the matrix.
    pub fn with_matrix(&self, kind: MatrixKind, matrix: DMatrix<f64>) -> Result<Self, Error> {
        self.with_matrices([(kind, matrix)])
    }

    /// The same model with several matrices replaced at once, each validated as
    /// [`LinearModel::with_matrix`] validates it (in the order given; a kind given twice keeps
    /// the last). The same as chaining `with_matrix`, with one copy of the model instead of one
    /// per matrix (what a sweep over speed-dependent bearing coefficients needs at every speed).
    ///
    /// # Errors
    /// Those of [`LinearModel::with_matrix`], for the first matrix that fails.
    pub fn with_matrices(
        &self,
        replacements: impl IntoIterator<Item = (MatrixKind, DMatrix<f64>)>,
    ) -> Result<Self, Error> {
        let mut replaced: Matrices<Option<DMatrix<f64>>> = Matrices::from_fn(|_| None);
        for (kind, matrix) in replacements {
            self.check_replacement(kind, &matrix)?;
            replaced[kind] = Some(matrix);
        }
        // Only the matrices kept are copied.
        Ok(LinearModel {
            matrices: replaced.map(|kind, matrix| match matrix {
                Some(m) => StoredMatrix::dense(m),
                None => self.matrices[kind].clone(),
            }),
            coordinates: self.coordinates.clone(),
            inputs: self.inputs.clone(),
        })
    }

    /// The checks of [`LinearModel::with_matrix`] for one replacement.
    fn check_replacement(&self, kind: MatrixKind, matrix: &DMatrix<f64>) -> Result<(), Error> {
        let expected = kind.shape(self.dof(), self.inputs().len());
        if matrix.shape() != expected {
            return Err(Error::DimensionMismatch {
                matrix: kind.name(),
                expected,
                found: matrix.shape(),
            });
        }
        if kind == MatrixKind::Input {
            check_finite(kind.name(), matrix)?;
        } else {
            // One read decides; the checks that name the faulty entry run only on a failure.
            let survey = Survey::of(matrix, f64::from(kind.symmetry()));
            if !survey.finite {
                check_finite(kind.name(), matrix)?;
            }
            if !survey.symmetric() {
                check_symmetry(kind.name(), matrix, f64::from(kind.symmetry()))?;
            }
        }
        if kind == MatrixKind::Mass {
            check_positive_definite(kind.name(), matrix, self.coordinates())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn replaces_one_matrix_and_validates_it() {
        let model = LinearModel::new(DMatrix::identity(2, 2), DMatrix::identity(2, 2))
            .unwrap_or_else(|e| panic!("{e}"));
        let g = dmatrix![0.0, 3.0; -3.0, 0.0];
        let spun = model
            .with_matrix(MatrixKind::Gyroscopic, g.clone())
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(spun.gyroscopic(), &g);
        assert_eq!(spun.stiffness(), model.stiffness());
        let err = model.with_matrix(MatrixKind::Gyroscopic, DMatrix::identity(2, 2));
        assert!(matches!(
            err,
            Err(Error::NotSymmetric {
                matrix: "gyroscopic",
                ..
            })
        ));
        let err = model.with_matrix(MatrixKind::Damping, DMatrix::identity(3, 3));
        assert!(matches!(err, Err(Error::DimensionMismatch { .. })));
        let err = model.with_matrix(MatrixKind::Mass, dmatrix![1.0, 0.0; 0.0, -1.0]);
        assert!(matches!(err, Err(Error::NotPositiveDefinite { .. })));
    }

    #[test]
    fn several_matrices_at_once_are_the_chained_replacements() {
        let model = LinearModel::new(DMatrix::identity(2, 2), DMatrix::identity(2, 2))
            .unwrap_or_else(|e| panic!("{e}"));
        let g = dmatrix![0.0, 3.0; -3.0, 0.0];
        let k = dmatrix![2.0, -1.0; -1.0, 2.0];
        let chained = model
            .with_matrix(MatrixKind::Gyroscopic, g.clone())
            .and_then(|m| m.with_matrix(MatrixKind::Stiffness, k.clone()))
            .unwrap_or_else(|e| panic!("{e}"));
        let at_once = model
            .with_matrices([
                (MatrixKind::Gyroscopic, g.clone()),
                (MatrixKind::Stiffness, k),
            ])
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(at_once, chained);
        assert_eq!(model.with_matrices([]), Ok(model.clone()));
        // The first invalid matrix is named.
        let err = model.with_matrices([
            (MatrixKind::Gyroscopic, g),
            (MatrixKind::Damping, dmatrix![1.0, 2.0; 0.0, 1.0]),
            (MatrixKind::Stiffness, DMatrix::identity(3, 3)),
        ]);
        assert!(
            matches!(
                err,
                Err(Error::NotSymmetric {
                    matrix: "damping",
                    ..
                })
            ),
            "{err:?}"
        );
    }
}
