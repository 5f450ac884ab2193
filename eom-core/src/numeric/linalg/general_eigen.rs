//! Eigen-decomposition of a general real matrix with both sets of eigenvectors (faer's
//! Hessenberg QR), in LAPACK's packed real layout.

use super::backend::{PAR, no_convergence, view, view_mut};
use crate::Error;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use nalgebra::{Complex, DMatrix};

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
    eigen(a, true)
}

/// [`general_eigen`] without the left eigenvectors (`left` is 0 × 0): `A X = X Λ` only, which
/// saves the left vectors' triangular solves and back-transformation.
pub(crate) fn general_eigen_right(a: &DMatrix<f64>) -> Result<RealEigen, Error> {
    eigen(a, false)
}

fn eigen(a: &DMatrix<f64>, with_left: bool) -> Result<RealEigen, Error> {
    let n = a.nrows();
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    let left_size = if with_left { n } else { 0 };
    let mut left = DMatrix::<f64>::zeros(left_size, left_size);
    let mut right = DMatrix::<f64>::zeros(n, n);
    if n > 0 {
        let params = Default::default();
        let compute_left = if with_left {
            ComputeEigenvectors::Yes
        } else {
            ComputeEigenvectors::No
        };
        let mut buf = MemBuffer::new(evd::evd_scratch::<f64>(
            n,
            compute_left,
            ComputeEigenvectors::Yes,
            PAR,
            params,
        ));
        let stack = MemStack::new(&mut buf);
        evd::evd_real(
            view(a),
            faer::ColMut::from_slice_mut(&mut re).as_diagonal_mut(),
            faer::ColMut::from_slice_mut(&mut im).as_diagonal_mut(),
            with_left.then(|| view_mut(&mut left)),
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
    fn eigenpairs_of_a_rotation_and_a_real_spectrum() {
        // [[0, 1], [−4, 0]]: λ = ±2i; upper triangular [[1, 5], [0, 3]]: λ = 1, 3.
        for (a, expected) in [
            (
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, 0.0]),
                vec![Complex::new(0.0, 2.0), Complex::new(0.0, -2.0)],
            ),
            (
                DMatrix::from_row_slice(2, 2, &[1.0, 5.0, 0.0, 3.0]),
                vec![Complex::new(1.0, 0.0), Complex::new(3.0, 0.0)],
            ),
        ] {
            let eig = general_eigen(&a).unwrap_or_else(|e| panic!("{e}"));
            let ac = a.map(|v| Complex::new(v, 0.0));
            let mut found = Vec::new();
            for (j, pair) in eig.units() {
                for conjugate in [false, true].into_iter().take(if pair { 2 } else { 1 }) {
                    let lambda = eig.value(j, pair, conjugate);
                    found.push(lambda);
                    let mut x = vec![Complex::new(0.0, 0.0); 2];
                    eig.vector(&eig.right, j, pair, conjugate, &mut x);
                    let x = nalgebra::DVector::from_vec(x);
                    assert!((&ac * &x - &x * lambda).norm() <= 1e-13 * x.norm());
                }
            }
            found.sort_by(|p, q| p.re.total_cmp(&q.re).then(q.im.total_cmp(&p.im)));
            for (f, e) in found.iter().zip(&expected) {
                assert!((f - e).norm() <= 1e-13, "{f} vs {e}");
            }
        }
    }
}
