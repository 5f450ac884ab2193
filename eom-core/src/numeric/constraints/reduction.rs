//! The linear model in the independent coordinates of a constrained system.

use nalgebra::DMatrix;

use super::basis::ConstraintBasis;
use super::check_finite_matrix;
use crate::numeric::LinearModel;
use crate::{Error, Matrices, MatrixKind};

/// Reduces the linearized matrices of all n coordinates (`full`, each n × n; the input matrix
/// n × p) to the n − m independent coordinates of `basis`:
///
/// `M_r = Nᵀ M N`, `C_r = Nᵀ C N`, `G_r = Nᵀ G N`, `K_r = Nᵀ (K − S) N`, `H_r = Nᵀ H N`,
/// `B_r = Nᵀ B`, with `S = Σ_k λ_k ∂²φ_k/∂q²` (`multiplier_stiffness`, symmetric, n × n).
///
/// Since `K + H = −∂f/∂q`, the reduced `K_r + H_r = −Nᵀ (∂f/∂q + S) N`: S is the stiffness of
/// the constraint forces `Φ_qᵀ λ` (a pendulum written in (x, y) with x² + y² = l² gets all of
/// its stiffness m g / l from it). The symmetric results are symmetrized (`(A + Aᵀ)/2`) and
/// the skew ones skew-symmetrized, which only removes the rounding of the products.
///
/// `coordinates` are the names of all n coordinates (the model keeps the independent ones);
/// `inputs` the names of the inputs.
///
/// # Errors
/// [`Error::DimensionMismatch`] when a matrix does not match `basis`, [`Error::NonFinite`] for a
/// non-finite entry, and whatever [`LinearModel::builder`]'s checks report for the reduced
/// model (e.g. [`Error::NotPositiveDefinite`] when the reduced mass matrix is singular).
pub fn reduce_linear_model(
    full: &Matrices<DMatrix<f64>>,
    multiplier_stiffness: &DMatrix<f64>,
    basis: &ConstraintBasis,
    coordinates: &[String],
    inputs: &[String],
) -> Result<LinearModel, Error> {
    let map = basis.map();
    let n = map.nrows();
    for (kind, matrix) in full.iter() {
        let expected = if kind == MatrixKind::Input {
            (n, inputs.len())
        } else {
            (n, n)
        };
        if matrix.shape() != expected {
            return Err(Error::DimensionMismatch {
                matrix: kind.name(),
                expected,
                found: matrix.shape(),
            });
        }
        check_finite_matrix(kind.name(), matrix)?;
    }
    if multiplier_stiffness.shape() != (n, n) {
        return Err(Error::DimensionMismatch {
            matrix: "constraint-force stiffness",
            expected: (n, n),
            found: multiplier_stiffness.shape(),
        });
    }
    check_finite_matrix("constraint-force stiffness", multiplier_stiffness)?;
    let project = |a: &DMatrix<f64>, symmetry: i8| -> DMatrix<f64> {
        let r = map.transpose() * a * map;
        match symmetry {
            1 => (&r + r.transpose()) * 0.5,
            -1 => (&r - r.transpose()) * 0.5,
            _ => r,
        }
    };
    let stiffness = &full[MatrixKind::Stiffness] - multiplier_stiffness;
    let reduced = full.clone().map(|kind, matrix| match kind {
        MatrixKind::Input => map.transpose() * matrix,
        MatrixKind::Stiffness => project(&stiffness, 1),
        _ => project(&matrix, kind.symmetry()),
    });
    let names: Vec<String> = basis
        .independent()
        .iter()
        .map(|&c| coordinates[c].clone())
        .collect();
    let [mass, damping, gyroscopic, stiffness, circulatory, input] = reduced.into_array();
    LinearModel::builder(mass, stiffness)
        .damping(damping)
        .gyroscopic(gyroscopic)
        .circulatory(circulatory)
        .input_matrix(input)
        .coordinates(names)
        .inputs(inputs.iter().cloned())
        .build()
}
