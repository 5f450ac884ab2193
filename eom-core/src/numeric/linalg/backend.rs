//! The bridge to faer, eom's dense linear-algebra backend: views and products.
//!
//! The public API speaks nalgebra (`DMatrix<T>`, column-major); faer does the heavy work. Both
//! store a dense matrix column by column, so a nalgebra matrix is handed to faer as a view of its
//! column-major slice, and faer writes its results straight into the storage of nalgebra
//! matrices: no copies at the boundary. Everything runs single-threaded ([`PAR`]).

use crate::Error;
use faer::linalg::evd::EvdError;
use faer::{MatMut, MatRef, Par};
use nalgebra::{DMatrix, Scalar};

/// The parallelism of every faer call: sequential.
pub(crate) const PAR: Par = Par::Seq;

/// A faer view of a nalgebra matrix (column-major storage, no copy).
pub(crate) fn view<T: Scalar>(m: &DMatrix<T>) -> MatRef<'_, T> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

/// A mutable faer view of a nalgebra matrix (column-major storage, no copy).
pub(crate) fn view_mut<T: Scalar>(m: &mut DMatrix<T>) -> MatMut<'_, T> {
    let (r, c) = m.shape();
    MatMut::from_column_major_slice_mut(m.as_mut_slice(), r, c)
}

/// Maps faer's eigensolver failure to eom's error: the QR iteration of `method` hit faer's
/// iteration limit.
pub(crate) fn no_convergence(method: &'static str, _err: EvdError, n: usize) -> Error {
    Error::NoConvergence {
        method,
        // faer does not report its iteration count; its limit is proportional to n.
        iterations: 30 * n.max(1),
        residual: f64::NAN,
    }
}

/// `C = A B` (dense product through faer).
pub(crate) fn matmul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut c = DMatrix::<f64>::zeros(a.nrows(), b.ncols());
    faer::linalg::matmul::matmul(
        view_mut(&mut c),
        faer::Accum::Replace,
        view(a),
        view(b),
        1.0,
        PAR,
    );
    c
}

/// `C = Aᵀ B` (dense product through faer).
pub(crate) fn matmul_tn(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut c = DMatrix::<f64>::zeros(a.ncols(), b.ncols());
    faer::linalg::matmul::matmul(
        view_mut(&mut c),
        faer::Accum::Replace,
        view(a).transpose(),
        view(b),
        1.0,
        PAR,
    );
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faer_no_convergence_maps_to_the_named_error() {
        // faer's eigensolvers fail only by hitting their iteration limit; this is the value
        // that failure becomes.
        let err = no_convergence("symmetric eigensolver", EvdError::NoConvergence, 4);
        assert!(matches!(
            err,
            Error::NoConvergence {
                method: "symmetric eigensolver",
                ..
            }
        ));
        assert!(err.to_string().contains("did not converge"));
    }

    #[test]
    fn products_match_nalgebra() {
        let a = DMatrix::from_fn(3, 2, |i, j| (i + 2 * j) as f64 - 1.5);
        let b = DMatrix::from_fn(2, 4, |i, j| (3 * i + j) as f64 * 0.25);
        assert_eq!(matmul(&a, &b), &a * &b);
        assert_eq!(matmul_tn(&a, &a), a.transpose() * &a);
    }
}
