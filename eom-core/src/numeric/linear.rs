//! The linear model every solver works on, `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu`. The
//! conventions are documented on [`LinearModel`].
use crate::{Error, Matrices, MatrixKind};
use nalgebra::DMatrix;

/// Relative tolerance of the symmetry checks: `|A_ij − A_ji| ≤ SYMMETRY_TOLERANCE · max|A|`.
pub const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// A linear(ized) mechanical model `M q̈ + (C + G) q̇ + (K + H) q = B u`.
///
/// The linear model every solver works on:
///
/// ```text
/// M δq̈ + (C + G) δq̇ + (K + H) δq = B δu
/// ```
///
/// with M symmetric positive definite (mass), C symmetric (damping), G skew (gyroscopic),
/// K symmetric (stiffness), H skew (circulatory) and B the input matrix (n × r).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    pub(crate) matrices: Matrices<DMatrix<f64>>,
    coordinates: Vec<String>,
    inputs: Vec<String>,
}

impl LinearModel {
    /// Starts a model built by hand from its mass and stiffness matrices; the other matrices
    /// default to zero (no inputs), the coordinates to `q1, q2, …`. Validation happens in
    /// [`LinearModelBuilder::build`].
    pub fn builder(mass: DMatrix<f64>, stiffness: DMatrix<f64>) -> LinearModelBuilder {
        LinearModelBuilder {
            matrices: Matrices::default(),
            coordinates: None,
            inputs: None,
        }
        .matrix(MatrixKind::Mass, mass)
        .matrix(MatrixKind::Stiffness, stiffness)
    }

    /// An undamped model `M q̈ + K q = 0` from plain matrices (validated as in
    /// [`LinearModelBuilder::build`]).
    pub fn new(mass: DMatrix<f64>, stiffness: DMatrix<f64>) -> Result<Self, Error> {
        Self::builder(mass, stiffness).build()
    }

    /// Number of degrees of freedom n.
    pub fn dof(&self) -> usize {
        self.mass().nrows()
    }
    /// The matrix of the given kind (B is n × r, the others n × n).
    pub fn matrix(&self, kind: MatrixKind) -> &DMatrix<f64> {
        &self.matrices[kind]
    }
    /// All six matrices, indexed by [`MatrixKind`].
    pub fn matrices(&self) -> &Matrices<DMatrix<f64>> {
        &self.matrices
    }
    /// The mass matrix M (n × n, symmetric positive definite).
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Mass]
    }
    /// The damping matrix C (n × n, symmetric).
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Damping]
    }
    /// The gyroscopic matrix G (n × n, skew-symmetric).
    pub fn gyroscopic(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Gyroscopic]
    }
    /// The stiffness matrix K (n × n, symmetric).
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Stiffness]
    }
    /// The circulatory matrix H (n × n, skew-symmetric).
    pub fn circulatory(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Circulatory]
    }
    /// The input matrix B (n × r).
    pub fn input_matrix(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Input]
    }
    /// The names of the coordinates, in order.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }
    /// The names of the inputs, in order.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// `C + G`, the whole velocity matrix.
    pub fn velocity_matrix(&self) -> DMatrix<f64> {
        self.damping() + self.gyroscopic()
    }
    /// `K + H`, the whole displacement matrix.
    pub fn displacement_matrix(&self) -> DMatrix<f64> {
        self.stiffness() + self.circulatory()
    }
    /// True when C, G and H are all zero (an undamped conservative model).
    pub fn is_undamped(&self) -> bool {
        let zero = |m: &DMatrix<f64>| m.iter().all(|v| *v == 0.0);
        zero(self.damping()) && zero(self.gyroscopic()) && zero(self.circulatory())
    }
}

/// Builds a [`LinearModel`] from plain matrices, validating them.
#[derive(Debug, Clone)]
pub struct LinearModelBuilder {
    /// The matrices given so far; `None` defaults to zero (B: n × 0).
    matrices: Matrices<Option<DMatrix<f64>>>,
    coordinates: Option<Vec<String>>,
    inputs: Option<Vec<String>>,
}

impl LinearModelBuilder {
    /// Sets the matrix of the given kind (replacing an earlier one).
    pub fn matrix(mut self, kind: MatrixKind, matrix: DMatrix<f64>) -> Self {
        self.matrices[kind] = Some(matrix);
        self
    }
    /// Sets the (symmetric) damping matrix C.
    pub fn damping(self, damping: DMatrix<f64>) -> Self {
        self.matrix(MatrixKind::Damping, damping)
    }
    /// Sets the (skew-symmetric) gyroscopic matrix G.
    pub fn gyroscopic(self, gyroscopic: DMatrix<f64>) -> Self {
        self.matrix(MatrixKind::Gyroscopic, gyroscopic)
    }
    /// Sets the (skew-symmetric) circulatory matrix H.
    pub fn circulatory(self, circulatory: DMatrix<f64>) -> Self {
        self.matrix(MatrixKind::Circulatory, circulatory)
    }
    /// Sets the input matrix B (n × r).
    pub fn input_matrix(self, input_matrix: DMatrix<f64>) -> Self {
        self.matrix(MatrixKind::Input, input_matrix)
    }
    /// Names the coordinates (n names).
    pub fn coordinates<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.coordinates = Some(names.into_iter().map(Into::into).collect());
        self
    }
    /// Names the inputs (r names, one per column of B).
    pub fn inputs<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.inputs = Some(names.into_iter().map(Into::into).collect());
        self
    }

    /// Validates and builds the model. Checks, in order, naming the matrix at fault: every matrix
    /// square (B: n rows) and of the mass matrix's size; every entry finite; M, C, K symmetric and
    /// G, H skew-symmetric (relative tolerance [`SYMMETRY_TOLERANCE`]); M positive definite
    /// (the error names the coordinate whose Cholesky pivot fails); names of the right count.
    pub fn build(self) -> Result<LinearModel, Error> {
        let mut given = self.matrices;
        // `LinearModel::builder` always sets M and K.
        let mass = given[MatrixKind::Mass]
            .take()
            .unwrap_or_else(|| DMatrix::zeros(0, 0));
        let n = mass.nrows();
        if mass.ncols() != n {
            return Err(Error::NotSquare {
                matrix: MatrixKind::Mass.name(),
                rows: n,
                cols: mass.ncols(),
            });
        }
        let mut matrices = Matrices::default();
        matrices[MatrixKind::Mass] = mass;
        // Shapes, in the order K, C, G, H, then B.
        for kind in [
            MatrixKind::Stiffness,
            MatrixKind::Damping,
            MatrixKind::Gyroscopic,
            MatrixKind::Circulatory,
        ] {
            let m = given[kind].take().unwrap_or_else(|| DMatrix::zeros(n, n));
            if m.nrows() != m.ncols() {
                return Err(Error::NotSquare {
                    matrix: kind.name(),
                    rows: m.nrows(),
                    cols: m.ncols(),
                });
            }
            if m.nrows() != n {
                return Err(Error::DimensionMismatch {
                    matrix: kind.name(),
                    expected: (n, n),
                    found: m.shape(),
                });
            }
            matrices[kind] = m;
        }
        let input_matrix = given[MatrixKind::Input]
            .take()
            .unwrap_or_else(|| DMatrix::zeros(n, 0));
        if input_matrix.nrows() != n {
            return Err(Error::DimensionMismatch {
                matrix: MatrixKind::Input.name(),
                expected: (n, input_matrix.ncols()),
                found: input_matrix.shape(),
            });
        }
        matrices[MatrixKind::Input] = input_matrix;
        for (kind, m) in matrices.iter() {
            check_finite(kind.name(), m)?;
        }
        for kind in [
            MatrixKind::Mass,
            MatrixKind::Damping,
            MatrixKind::Stiffness,
            MatrixKind::Gyroscopic,
            MatrixKind::Circulatory,
        ] {
            check_symmetry(kind.name(), &matrices[kind], f64::from(kind.symmetry()))?;
        }
        let coordinates = self
            .coordinates
            .unwrap_or_else(|| (1..=n).map(|i| format!("q{i}")).collect());
        if coordinates.len() != n {
            return Err(Error::DimensionMismatch {
                matrix: "coordinate names",
                expected: (n, 1),
                found: (coordinates.len(), 1),
            });
        }
        let r = matrices[MatrixKind::Input].ncols();
        let inputs = self
            .inputs
            .unwrap_or_else(|| (1..=r).map(|i| format!("u{i}")).collect());
        if inputs.len() != r {
            return Err(Error::DimensionMismatch {
                matrix: "input names",
                expected: (r, 1),
                found: (inputs.len(), 1),
            });
        }
        check_positive_definite(
            MatrixKind::Mass.name(),
            &matrices[MatrixKind::Mass],
            &coordinates,
        )?;
        Ok(LinearModel {
            matrices,
            coordinates,
            inputs,
        })
    }
}

/// Every entry of `m` finite, or the first that is not.
pub(crate) fn check_finite(matrix: &'static str, m: &DMatrix<f64>) -> Result<(), Error> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let value = m[(i, j)];
            if !value.is_finite() {
                return Err(Error::NonFinite {
                    matrix,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// `A = sign · Aᵀ` within [`SYMMETRY_TOLERANCE`] relative to the largest entry; reports the worst
/// entry otherwise (`sign = 1` symmetric, `-1` skew).
pub(crate) fn check_symmetry(
    matrix: &'static str,
    a: &DMatrix<f64>,
    sign: f64,
) -> Result<(), Error> {
    let scale = a.amax();
    let mut worst = (0.0, 0, 0);
    for j in 0..a.ncols() {
        for i in 0..=j {
            let gap = (a[(i, j)] - sign * a[(j, i)]).abs();
            if gap > worst.0 {
                worst = (gap, i, j);
            }
        }
    }
    if worst.0 > SYMMETRY_TOLERANCE * scale {
        let (_, i, j) = worst;
        return Err(Error::NotSymmetric {
            matrix,
            row: i,
            col: j,
            value: a[(i, j)],
            transposed: a[(j, i)],
        });
    }
    Ok(())
}

/// Cholesky `A = L Lᵀ` pivot by pivot; the first pivot `≤ ε·max|A_ii|` names its coordinate.
pub(crate) fn check_positive_definite(
    matrix: &'static str,
    a: &DMatrix<f64>,
    coordinates: &[String],
) -> Result<(), Error> {
    let n = a.nrows();
    let scale = (0..n).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
    let threshold = f64::EPSILON * n as f64 * scale;
    let mut l = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let mut pivot = a[(j, j)];
        for k in 0..j {
            pivot -= l[(j, k)] * l[(j, k)];
        }
        if pivot <= threshold || n == 0 {
            return Err(Error::NotPositiveDefinite {
                matrix,
                coordinate: coordinates
                    .get(j)
                    .cloned()
                    .unwrap_or_else(|| format!("q{}", j + 1)),
                pivot,
            });
        }
        let d = pivot.sqrt();
        l[(j, j)] = d;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn builds_a_valid_model_with_defaults() {
        let model = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 2.0], dmatrix![2.0, -1.0; -1.0, 3.0]);
        let model = model.unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(model.dof(), 2);
        assert_eq!(model.coordinates(), ["q1", "q2"]);
        assert_eq!(model.input_matrix().shape(), (2, 0));
        assert!(model.is_undamped());
    }

    #[test]
    fn names_the_matrix_that_is_not_square() {
        let err = LinearModel::new(DMatrix::identity(2, 3), DMatrix::identity(2, 2));
        assert_eq!(
            err,
            Err(Error::NotSquare {
                matrix: "mass",
                rows: 2,
                cols: 3
            })
        );
    }

    #[test]
    fn names_the_matrix_of_the_wrong_size() {
        let err = LinearModel::builder(DMatrix::identity(2, 2), DMatrix::identity(2, 2))
            .damping(DMatrix::identity(3, 3))
            .build();
        assert!(matches!(
            err,
            Err(Error::DimensionMismatch {
                matrix: "damping",
                ..
            })
        ));
        let err = LinearModel::builder(DMatrix::identity(2, 2), DMatrix::identity(2, 2))
            .input_matrix(DMatrix::identity(3, 1))
            .build();
        assert!(matches!(
            err,
            Err(Error::DimensionMismatch {
                matrix: "input matrix",
                ..
            })
        ));
    }

    #[test]
    fn names_the_non_finite_entry() {
        let err = LinearModel::new(
            DMatrix::identity(2, 2),
            dmatrix![1.0, f64::NAN; f64::NAN, 1.0],
        );
        assert!(matches!(
            err,
            Err(Error::NonFinite {
                matrix: "stiffness",
                row: 1,
                col: 0,
                ..
            })
        ));
    }

    #[test]
    fn rejects_asymmetric_stiffness_and_symmetric_gyroscopic() {
        let err = LinearModel::new(DMatrix::identity(2, 2), dmatrix![1.0, 2.0; 0.0, 1.0]);
        assert!(matches!(
            err,
            Err(Error::NotSymmetric {
                matrix: "stiffness",
                row: 0,
                col: 1,
                ..
            })
        ));
        let err = LinearModel::builder(DMatrix::identity(2, 2), DMatrix::identity(2, 2))
            .gyroscopic(dmatrix![0.0, 1.0; 1.0, 0.0])
            .build();
        let err = err.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(
            err.contains("gyroscopic matrix is not skew-symmetric"),
            "{err}"
        );
    }

    #[test]
    fn names_the_coordinate_where_mass_is_not_positive_definite() {
        let err = LinearModel::builder(dmatrix![1.0, 0.0; 0.0, 0.0], DMatrix::identity(2, 2))
            .coordinates(["x", "theta"])
            .build();
        assert!(
            matches!(&err, Err(Error::NotPositiveDefinite { matrix: "mass", coordinate, .. }) if coordinate == "theta"),
            "{err:?}"
        );
    }
}
