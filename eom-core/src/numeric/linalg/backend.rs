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
use faer::reborrow::{Reborrow, ReborrowMut};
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

#[cfg(test)]
/// Solves `L Z = Bᵀ` in place for lower-triangular `L`, working on the transposed view of `B`'s
/// storage: afterwards the storage of `B` holds `Zᵀ = B L⁻ᵀ`.
pub(crate) fn solve_lower_on_transpose_in_place(l: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        view(l),
        view_mut(b).transpose_mut(),
        PAR,
    );
}

/// Block size of [`reduce_to_standard`].
const REDUCTION_BLOCK: usize = 64;

/// Reduces the symmetric-definite pencil to standard form in place, `A ← L⁻¹ A L⁻ᵀ`, for a
/// symmetric `A` and lower-triangular `L` (LAPACK's `dsygst`, itype 1, lower, blocked: about n³
/// flops instead of the 2n³ of two triangular solves). Only the lower triangle of `A` is read and
/// written; the strict upper triangle is left as it was.
pub(crate) fn reduce_to_standard(l: &DMatrix<f64>, a: &mut DMatrix<f64>) {
    let n = a.nrows();
    let lv = view(l);
    let mut k = 0;
    while k < n {
        let kb = REDUCTION_BLOCK.min(n - k);
        let rest = n - k - kb;
        let l11 = lv.submatrix(k, k, kb, kb);
        let trailing = view_mut(a).submatrix_mut(k, k, n - k, n - k);
        let (mut a11, _, mut a21, mut a22) = trailing.split_at_mut(kb, kb);
        // A11 ← L11⁻¹ A11 L11⁻ᵀ (small and dense: two triangular solves on a full copy).
        let mut block =
            faer::Mat::<f64>::from_fn(
                kb,
                kb,
                |i, j| {
                    if i >= j { a11[(i, j)] } else { a11[(j, i)] }
                },
            );
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(l11, block.as_mut(), PAR);
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l11,
            block.as_mut().transpose_mut(),
            PAR,
        );
        for j in 0..kb {
            for i in j..kb {
                let v = 0.5 * (block[(i, j)] + block[(j, i)]);
                a11[(i, j)] = v;
                block[(i, j)] = v;
                block[(j, i)] = v;
            }
        }
        if rest > 0 {
            let l21 = lv.submatrix(k + kb, k, rest, kb);
            let l22 = lv.submatrix(k + kb, k + kb, rest, rest);
            // A21 ← A21 L11⁻ᵀ
            faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                l11,
                a21.rb_mut().transpose_mut(),
                PAR,
            );
            // A21 ← A21 − ½ L21 A11
            faer::linalg::matmul::matmul(
                a21.rb_mut(),
                faer::Accum::Add,
                l21,
                block.as_ref(),
                -0.5,
                PAR,
            );
            // A22 ← A22 − A21 L21ᵀ − L21 A21ᵀ (lower triangle)
            use faer::linalg::matmul::triangular::{BlockStructure, matmul as tri_matmul};
            tri_matmul(
                a22.rb_mut(),
                BlockStructure::TriangularLower,
                faer::Accum::Add,
                a21.rb(),
                BlockStructure::Rectangular,
                l21.transpose(),
                BlockStructure::Rectangular,
                -1.0,
                PAR,
            );
            tri_matmul(
                a22.rb_mut(),
                BlockStructure::TriangularLower,
                faer::Accum::Add,
                l21,
                BlockStructure::Rectangular,
                a21.rb().transpose(),
                BlockStructure::Rectangular,
                -1.0,
                PAR,
            );
            // A21 ← A21 − ½ L21 A11
            faer::linalg::matmul::matmul(
                a21.rb_mut(),
                faer::Accum::Add,
                l21,
                block.as_ref(),
                -0.5,
                PAR,
            );
            // A21 ← L22⁻¹ A21
            faer::linalg::triangular_solve::solve_lower_triangular_in_place(l22, a21.rb_mut(), PAR);
        }
        k += kb;
    }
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
/// ascending. Only the lower triangle of `A` is read; `A` is consumed as workspace.
///
/// faer reduces `A` to tridiagonal form `A = H T Hᵀ` (Householder, blocked); `T = Z Λ Zᵀ` by
/// eom's divide and conquer ([`crate::numeric::linalg::tridiagonal_eigen`], about 2.4× faster than faer's at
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
    crate::numeric::linalg::tridiagonal_eigen::tridiagonal_eigen(
        &mut diag,
        &mut sub,
        v.as_mut_slice(),
    )
    .map_err(|_| Error::NoConvergence {
        method: "symmetric eigensolver",
        iterations: crate::numeric::linalg::tridiagonal_eigen::MAX_ITERATIONS,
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

/// The real eigen-decomposition of a general real matrix in LAPACK's layout: eigenvalues
/// `re[j] + i·im[j]`; for a real eigenvalue column j of `right` (`left`) is its right (left)
/// eigenvector; a complex-conjugate pair occupies columns j, j + 1, holding the real and
/// imaginary parts of the vector of the eigenvalue `re[j] + i·im[j]`.
pub(crate) struct RealEigen {
    /// Real parts of the eigenvalues.
    pub re: Vec<f64>,
    /// Imaginary parts of the eigenvalues.
    pub im: Vec<f64>,
    /// Left eigenvectors `u` (`uᴴ A = λ uᴴ`), packed.
    pub left: DMatrix<f64>,
    /// Right eigenvectors `x` (`A x = λ x`), packed.
    pub right: DMatrix<f64>,
}

impl RealEigen {
    /// The eigenvalues grouped as units `(first column, is a conjugate pair)`.
    pub fn units(&self) -> Vec<(usize, bool)> {
        let n = self.re.len();
        let mut units = Vec::with_capacity(n);
        let mut j = 0;
        while j < n {
            let pair = self.im[j] != 0.0 && j + 1 < n;
            units.push((j, pair));
            j += if pair { 2 } else { 1 };
        }
        units
    }

    /// The eigenvalue of a unit: for a pair the member with positive imaginary part, or its
    /// conjugate when `conjugate`.
    pub fn value(&self, j: usize, pair: bool, conjugate: bool) -> Complex<f64> {
        if !pair {
            return Complex::new(self.re[j], 0.0);
        }
        let im = self.im[j].abs();
        Complex::new(self.re[j], if conjugate { -im } else { im })
    }

    /// Writes the eigenvector (from `packed`, `left` or `right`) of the eigenvalue
    /// `value(j, pair, conjugate)` into `out`.
    pub fn vector(
        &self,
        packed: &DMatrix<f64>,
        j: usize,
        pair: bool,
        conjugate: bool,
        out: &mut [Complex<f64>],
    ) {
        let n = packed.nrows();
        let data = packed.as_slice();
        let re = &data[j * n..(j + 1) * n];
        if !pair {
            for (o, r) in out.iter_mut().zip(re) {
                *o = Complex::new(*r, 0.0);
            }
            return;
        }
        let im = &data[(j + 1) * n..(j + 2) * n];
        let flip = (self.im[j] < 0.0) != conjugate;
        for ((o, r), i) in out.iter_mut().zip(re).zip(im) {
            *o = Complex::new(*r, if flip { -*i } else { *i });
        }
    }
}

/// Eigen-decomposition of a real general matrix with both sets of eigenvectors:
/// `A X = X Λ` (right) and `Uᴴ A = Λ Uᴴ` (left, LAPACK's convention), in LAPACK's packed real
/// layout ([`RealEigen`]). The vectors are not normalized against each other.
pub(crate) fn general_eigen(a: &DMatrix<f64>) -> Result<RealEigen, Error> {
    let n = a.nrows();
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    let mut left = DMatrix::<f64>::zeros(n, n);
    let mut right = DMatrix::<f64>::zeros(n, n);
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
            faer::ColMut::from_slice_mut(&mut re).as_diagonal_mut(),
            faer::ColMut::from_slice_mut(&mut im).as_diagonal_mut(),
            Some(view_mut(&mut left)),
            Some(view_mut(&mut right)),
            PAR,
            stack,
            params,
        )
        .map_err(|e| no_convergence("non-symmetric eigensolver", e, n))?;
    }
    Ok(RealEigen {
        re,
        im,
        left,
        right,
    })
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
    fn blocked_reduction_matches_two_triangular_solves() {
        // Several blocks (n > REDUCTION_BLOCK) and a ragged last one.
        for n in [1, 5, 64, 65, 150, 200] {
            let mut seed = 0x1234_5678_u64 + n as u64;
            let mut next = || {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let g = DMatrix::from_fn(n, n, |_, _| next());
            let m = g.transpose() * &g / n as f64 + DMatrix::identity(n, n);
            let h = DMatrix::from_fn(n, n, |_, _| next());
            let k = &h + h.transpose();
            let l = cholesky(&m).unwrap_or_else(|i| panic!("pivot {i}"));
            let mut expected = k.clone();
            solve_lower_in_place(&l, &mut expected);
            solve_lower_on_transpose_in_place(&l, &mut expected);
            let mut found = k.clone();
            reduce_to_standard(&l, &mut found);
            let mut gap = 0.0_f64;
            for j in 0..n {
                for i in j..n {
                    gap = gap.max((found[(i, j)] - expected[(i, j)]).abs());
                    // The strict upper triangle is untouched.
                    if i > j {
                        assert_eq!(found[(j, i)].to_bits(), k[(j, i)].to_bits());
                    }
                }
            }
            assert!(gap <= 1e-12 * expected.amax(), "n = {n}: gap {gap:e}");
        }
    }

    #[test]
    fn cholesky_reports_the_failing_pivot() {
        let m = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(cholesky(&m), Err(1));
        let l = cholesky(&DMatrix::from_row_slice(2, 2, &[4.0, 2.0, 2.0, 5.0]));
        assert_eq!(l, Ok(DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 1.0, 2.0])));
    }
}
