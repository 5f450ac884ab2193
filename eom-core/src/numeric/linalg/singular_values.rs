//! Singular values of a real matrix, `A = U Σ Vᵀ` (Σ only), by faer's bidiagonal divide and
//! conquer.

use super::backend::view;
use crate::Error;
use nalgebra::{DMatrix, DVector};

/// The singular values `σ₁ ≥ σ₂ ≥ … ≥ 0` of `A` (min(rows, cols) of them).
///
/// # Errors
/// [`Error::NoConvergence`] if the iteration fails (faer's limit) or the values are not
/// finite.
pub(crate) fn singular_values(a: &DMatrix<f64>) -> Result<DVector<f64>, Error> {
    let failure = Error::NoConvergence {
        method: "singular value decomposition",
        iterations: 30 * a.nrows().max(a.ncols()).max(1),
        residual: f64::NAN,
    };
    if a.iter().any(|x| !x.is_finite()) {
        return Err(failure);
    }
    let values = view(a).singular_values().map_err(|_| failure.clone())?;
    Ok(DVector::from_vec(values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn singular_values_of_a_rank_one_matrix() {
        let a = DMatrix::from_fn(3, 2, |i, j| ((i + 1) * (j + 1)) as f64);
        let s = singular_values(&a).unwrap_or_else(|e| panic!("{e}"));
        // ‖[1, 2, 3]‖ ‖[1, 2]‖ = √14 √5, and 0.
        assert!((s[0] - (14.0f64 * 5.0).sqrt()).abs() < 1e-12);
        assert!(s[1].abs() < 1e-12);
        assert!(singular_values(&DMatrix::from_element(1, 1, f64::NAN)).is_err());
    }
}
