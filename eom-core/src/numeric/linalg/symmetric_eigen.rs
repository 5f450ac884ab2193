//! Eigen-decomposition of a real symmetric matrix, `A V = V diag(λ)`, `Vᵀ V = I`: faer's
//! Householder tridiagonalization, eom's divide and conquer on the tridiagonal matrix, faer's
//! blocked back-transformation.

use super::backend::{PAR, view, view_mut};
use super::tridiagonal_eigen::{MAX_ITERATIONS, tridiagonal_eigen};
use crate::Error;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd;
use nalgebra::{DMatrix, DVector};

/// Eigen-decomposition of a real symmetric matrix, `A V = V diag(s)`, `Vᵀ V = I`, eigenvalues
/// ascending. Only the lower triangle of `A` is read; `A` is consumed as workspace.
///
/// faer reduces `A` to tridiagonal form `A = H T Hᵀ` (Householder, blocked); `T = Z Λ Zᵀ` by
/// eom's divide and conquer ([`tridiagonal_eigen`](super::tridiagonal_eigen), about 2.4× faster than faer's at
/// n = 1000); then `V = H Z` with faer's blocked Householder application. A tridiagonal `A`
/// (every entry below the sub-diagonal exactly zero) skips the reduction.
pub(crate) fn symmetric_eigen(mut a: DMatrix<f64>) -> Result<(DVector<f64>, DMatrix<f64>), Error> {
    let n = a.nrows();
    let mut v = DMatrix::<f64>::zeros(n, n);
    if n == 0 {
        return Ok((DVector::zeros(0), v));
    }
    // Householder reduction A = H T Hᵀ unless A is tridiagonal already; keeps the block
    // factors of H (its vectors stay in A) and the workspace both stages share.
    let reduction = (!is_tridiagonal(&a)).then(|| {
        let block = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n, n);
        let params = Default::default();
        let mut factors = DMatrix::<f64>::zeros(block, n - 1);
        let mut buf = MemBuffer::new(faer::dyn_stack::StackReq::any_of(&[
            evd::tridiag::tridiag_in_place_scratch::<f64>(n, PAR, params),
            faer::linalg::householder::apply_block_householder_sequence_on_the_left_in_place_scratch::<
                f64,
            >(n - 1, block, n),
        ]));
        evd::tridiag::tridiag_in_place(
            view_mut(&mut a),
            view_mut(&mut factors),
            PAR,
            MemStack::new(&mut buf),
            params,
        );
        (factors, buf)
    });
    let mut diag: Vec<f64> = (0..n).map(|i| a[(i, i)]).collect();
    let mut sub: Vec<f64> = (0..n - 1).map(|i| a[(i + 1, i)]).collect();
    // Every failure (a leaf's QR or a secular root out of iterations, or a non-finite reduced
    // matrix) is the eigensolver not converging to a finite decomposition.
    tridiagonal_eigen(&mut diag, &mut sub, v.as_mut_slice()).map_err(|_| Error::NoConvergence {
        method: "symmetric eigensolver",
        iterations: MAX_ITERATIONS,
        residual: f64::NAN,
    })?;
    // V = H Z.
    if let Some((factors, mut buf)) = reduction {
        faer::linalg::householder::apply_block_householder_sequence_on_the_left_in_place_with_conj(
            view(&a).submatrix(1, 0, n - 1, n - 1),
            view(&factors),
            faer::Conj::No,
            view_mut(&mut v).subrows_mut(1, n - 1),
            PAR,
            MemStack::new(&mut buf),
        );
    }
    Ok((DVector::from_vec(diag), v))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rebuilds_the_matrix_from_its_eigenpairs() {
        // Dense (Householder reduction) and tridiagonal (no reduction) inputs.
        for n in [1, 2, 7, 40] {
            let dense = DMatrix::from_fn(n, n, |i, j| 1.0 / (1.0 + i as f64 + j as f64));
            let tridiagonal = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
                0 => 2.0 + i as f64,
                1 => -1.0,
                _ => 0.0,
            });
            for a in [dense, tridiagonal] {
                let (values, vectors) =
                    symmetric_eigen(a.clone()).unwrap_or_else(|e| panic!("{e}"));
                let rebuilt = &vectors * DMatrix::from_diagonal(&values) * vectors.transpose();
                assert!(
                    (rebuilt - &a).amax() <= 1e-13 * a.amax().max(1.0),
                    "n = {n}"
                );
                let orthogonality = vectors.transpose() * &vectors - DMatrix::identity(n, n);
                assert!(orthogonality.amax() <= 1e-13);
                assert!(values.as_slice().windows(2).all(|w| w[0] <= w[1]));
            }
        }
    }
}
