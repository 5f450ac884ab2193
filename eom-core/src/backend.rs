//! The bridge to faer, eom's dense linear-algebra backend.
//!
//! The public API speaks nalgebra (`DMatrix<f64>`, column-major); faer does the heavy
//! decompositions. Both store a dense matrix column by column, so a nalgebra matrix is handed
//! to faer as a view of its column-major slice, and faer writes its results straight into the
//! storage of nalgebra matrices: no copies at the boundary. Everything runs single-threaded
//! (`Par::Seq`).
//!
//! This module is private; its functions state the equation they solve and return eom's
//! [`Error`] values.

use crate::Error;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::linalg::evd::{self, ComputeEigenvectors, EvdError};
use faer::{MatMut, MatRef, Par};
use nalgebra::{Complex, DMatrix, DVector};

const PAR: Par = Par::Seq;

/// A faer view of a nalgebra matrix (column-major storage, no copy).
pub(crate) fn view(m: &DMatrix<f64>) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(m.as_slice(), m.nrows(), m.ncols())
}

/// A mutable faer view of a nalgebra matrix (column-major storage, no copy).
pub(crate) fn view_mut(m: &mut DMatrix<f64>) -> MatMut<'_, f64> {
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

/// The lower Cholesky factor `L` of a symmetric positive definite matrix, `A = L Lᵀ` (only the
/// lower triangle of `A` is read; the strict upper triangle of the result is zero).
///
/// On a non-positive pivot returns its index.
pub(crate) fn cholesky(a: &DMatrix<f64>) -> Result<DMatrix<f64>, usize> {
    let n = a.nrows();
    let mut l = a.clone();
    let mut buf = MemBuffer::new(
        faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(
            n,
            PAR,
            Default::default(),
        ),
    );
    let stack = MemStack::new(&mut buf);
    match faer::linalg::cholesky::llt::factor::cholesky_in_place(
        view_mut(&mut l),
        LltRegularization::default(),
        PAR,
        stack,
        Default::default(),
    ) {
        Ok(_) => {}
        Err(LltError::NonPositivePivot { index }) => return Err(index),
    }
    for j in 1..n {
        for i in 0..j {
            l[(i, j)] = 0.0;
        }
    }
    Ok(l)
}

/// Solves `L X = B` in place for lower-triangular `L` (`B` becomes `L⁻¹ B`).
pub(crate) fn solve_lower_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(view(l), view_mut(b), PAR);
}

/// Solves `L Z = Bᵀ` in place for lower-triangular `L`, working on the transposed view of `B`'s
/// storage: afterwards the storage of `B` holds `Zᵀ = B L⁻ᵀ`.
pub(crate) fn solve_lower_on_transpose_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        view(l),
        view_mut(b).transpose_mut(),
        PAR,
    );
}

/// Solves `Lᵀ X = B` in place for lower-triangular `L` (`B` becomes `L⁻ᵀ B`).
pub(crate) fn solve_lower_transpose_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        view(l).transpose(),
        view_mut(b),
        PAR,
    );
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

/// Eigen-decomposition of a real symmetric matrix, `A V = V diag(s)`, `Vᵀ V = I`, eigenvalues
/// ascending. Only the lower triangle of `A` is read. A tridiagonal `A` (every entry outside the
/// three central diagonals exactly zero) skips the Householder reduction.
pub(crate) fn symmetric_eigen(a: &DMatrix<f64>) -> Result<(DVector<f64>, DMatrix<f64>), Error> {
    let n = a.nrows();
    let mut s = DVector::<f64>::zeros(n);
    let mut v = DMatrix::<f64>::zeros(n, n);
    if n == 0 {
        return Ok((s, v));
    }
    let params = Default::default();
    let mut buf = MemBuffer::new(evd::self_adjoint_evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        PAR,
        params,
    ));
    let stack = MemStack::new(&mut buf);
    let s_view = faer::ColMut::from_slice_mut(s.as_mut_slice()).as_diagonal_mut();
    let result = if is_tridiagonal(a) {
        let diag: Vec<f64> = (0..n).map(|i| a[(i, i)]).collect();
        let sub: Vec<f64> = (0..n)
            .map(|i| if i + 1 < n { a[(i + 1, i)] } else { 0.0 })
            .collect();
        evd::tridiagonal_self_adjoint_evd(
            faer::ColRef::from_slice(&diag).as_diagonal(),
            faer::ColRef::from_slice(&sub).as_diagonal(),
            s_view,
            Some(view_mut(&mut v)),
            PAR,
            stack,
            params,
        )
    } else {
        evd::self_adjoint_evd(view(a), s_view, Some(view_mut(&mut v)), PAR, stack, params)
    };
    result.map_err(|e| no_convergence("symmetric eigensolver", e, n))?;
    Ok((s, v))
}

fn is_tridiagonal(a: &DMatrix<f64>) -> bool {
    let n = a.nrows();
    for j in 0..n {
        for i in (j + 2)..n {
            if a[(i, j)] != 0.0 {
                return false;
            }
        }
    }
    true
}

/// Eigenvalues, right eigenvectors and left eigenvectors (LAPACK convention) of a real matrix.
pub(crate) type GeneralEigen = (
    Vec<Complex<f64>>,
    DMatrix<Complex<f64>>,
    DMatrix<Complex<f64>>,
);

/// Eigen-decomposition of a real general matrix with both sets of eigenvectors:
/// `A X = X Λ` (right) and `Uᴴ A = Λ Uᴴ` (left, LAPACK's convention), as complex matrices.
/// Complex eigenvalues come in adjacent conjugate pairs, positive imaginary part first.
/// The vectors are not normalized against each other.
pub(crate) fn general_eigen(a: &DMatrix<f64>) -> Result<GeneralEigen, Error> {
    let n = a.nrows();
    let mut s_re = vec![0.0; n];
    let mut s_im = vec![0.0; n];
    let mut ul = DMatrix::<f64>::zeros(n, n);
    let mut ur = DMatrix::<f64>::zeros(n, n);
    if n > 0 {
        let params = Default::default();
        let mut buf = MemBuffer::new(evd::evd_scratch::<f64>(
            n,
            ComputeEigenvectors::Yes,
            ComputeEigenvectors::Yes,
            PAR,
            params,
        ));
        let stack = MemStack::new(&mut buf);
        evd::evd_real(
            view(a),
            faer::ColMut::from_slice_mut(&mut s_re).as_diagonal_mut(),
            faer::ColMut::from_slice_mut(&mut s_im).as_diagonal_mut(),
            Some(view_mut(&mut ul)),
            Some(view_mut(&mut ur)),
            PAR,
            stack,
            params,
        )
        .map_err(|e| no_convergence("non-symmetric eigensolver", e, n))?;
    }
    let mut values = Vec::with_capacity(n);
    let mut left = DMatrix::<Complex<f64>>::zeros(n, n);
    let mut right = DMatrix::<Complex<f64>>::zeros(n, n);
    let mut j = 0;
    while j < n {
        if s_im[j] == 0.0 || j + 1 == n {
            values.push(Complex::new(s_re[j], 0.0));
            for i in 0..n {
                left[(i, j)] = Complex::new(ul[(i, j)], 0.0);
                right[(i, j)] = Complex::new(ur[(i, j)], 0.0);
            }
            j += 1;
        } else {
            // LAPACK layout: columns j, j+1 hold the real and imaginary parts of the vector of
            // the eigenvalue with positive imaginary part; the partner is its conjugate.
            let (re, im) = (s_re[j], s_im[j].abs());
            let flip = s_im[j] < 0.0;
            values.push(Complex::new(re, im));
            values.push(Complex::new(re, -im));
            for i in 0..n {
                let mut r = Complex::new(ur[(i, j)], ur[(i, j + 1)]);
                let mut l = Complex::new(ul[(i, j)], ul[(i, j + 1)]);
                if flip {
                    r = r.conj();
                    l = l.conj();
                }
                right[(i, j)] = r;
                right[(i, j + 1)] = r.conj();
                left[(i, j)] = l;
                left[(i, j + 1)] = l.conj();
            }
            j += 2;
        }
    }
    Ok((values, right, left))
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
    fn cholesky_reports_the_failing_pivot() {
        let m = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(cholesky(&m), Err(1));
        let l = cholesky(&DMatrix::from_row_slice(2, 2, &[4.0, 2.0, 2.0, 5.0]));
        assert_eq!(l, Ok(DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 1.0, 2.0])));
    }
}
