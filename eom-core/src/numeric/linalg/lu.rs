//! LU factorization with partial pivoting, `P A = L U`, of a real or complex square matrix, and
//! what it is used for: solves `A X = B`, the inverse, and an estimate of `‖A⁻¹‖₁` for the
//! condition number `κ₁(A) = ‖A‖₁ ‖A⁻¹‖₁`.

use super::backend::{PAR, view, view_mut};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::{Conj, MatMut, MatRef};
use nalgebra::{Complex, DMatrix, DVector, Scalar};
use std::ops::{Add, Div, Mul, Sub};

/// A matrix entry the LU works on: `f64` or `Complex<f64>`.
pub(crate) trait Entry:
    faer::traits::ComplexField
    + Scalar
    + Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
{
    /// `|z|`.
    fn modulus(self) -> f64;
    /// The real number `x` as an entry.
    fn from_real(x: f64) -> Self;
}

impl Entry for f64 {
    fn modulus(self) -> f64 {
        self.abs()
    }
    fn from_real(x: f64) -> Self {
        x
    }
}

impl Entry for Complex<f64> {
    fn modulus(self) -> f64 {
        self.norm()
    }
    fn from_real(x: f64) -> Self {
        Complex::new(x, 0.0)
    }
}

/// `P A = L U` with `L` unit lower triangular and `U` upper triangular, both packed in one
/// matrix, by faer's blocked partial-pivoting LU.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Lu<T: Entry> {
    /// `L` below the diagonal (its unit diagonal implied), `U` on and above it.
    packed: DMatrix<T>,
    /// The row permutation and its inverse.
    forward: Vec<usize>,
    backward: Vec<usize>,
}

impl<T: Entry> Lu<T> {
    /// Factors a square `A`. Never fails: an exactly singular `A` has a zero on the diagonal
    /// of `U` (see [`Lu::pivot_ratio`]), and its solves are not finite.
    pub(crate) fn factor(a: &DMatrix<T>) -> Self {
        let n = a.nrows();
        debug_assert_eq!(a.ncols(), n, "LU of a non-square matrix");
        let mut packed = a.clone();
        let mut forward = vec![0usize; n];
        let mut backward = vec![0usize; n];
        let mut buf = MemBuffer::new(
            faer::linalg::lu::partial_pivoting::factor::lu_in_place_scratch::<usize, T>(
                n,
                n,
                PAR,
                Default::default(),
            ),
        );
        faer::linalg::lu::partial_pivoting::factor::lu_in_place(
            view_mut(&mut packed),
            &mut forward,
            &mut backward,
            PAR,
            MemStack::new(&mut buf),
            Default::default(),
        );
        Lu {
            packed,
            forward,
            backward,
        }
    }

    /// The order n of `A`.
    pub(crate) fn dim(&self) -> usize {
        self.packed.nrows()
    }

    fn permutation(&self) -> PermRef<'_, usize> {
        PermRef::new_checked(&self.forward, &self.backward, self.dim())
    }

    fn factors(&self) -> MatRef<'_, T> {
        view(&self.packed)
    }

    /// Solves `A X = B` in place (`B` becomes `A⁻¹ B`; B must have n rows).
    pub(crate) fn solve_in_place(&self, b: &mut DMatrix<T>) {
        let columns = b.ncols();
        self.solve_columns_in_place(b.as_mut_slice(), columns);
    }

    /// `A⁻¹ b` for one right-hand side.
    pub(crate) fn solve_vector(&self, b: &DVector<T>) -> DVector<T> {
        let mut x = b.clone();
        self.solve_columns_in_place(x.as_mut_slice(), 1);
        x
    }

    /// Solves `A X = B` for the `columns` columns of B stored column-major in `data`.
    fn solve_columns_in_place(&self, data: &mut [T], columns: usize) {
        let n = self.dim();
        let mut buf = MemBuffer::new(
            faer::linalg::lu::partial_pivoting::solve::solve_in_place_scratch::<usize, T>(
                n, columns, PAR,
            ),
        );
        faer::linalg::lu::partial_pivoting::solve::solve_in_place_with_conj(
            self.factors(),
            self.factors(),
            self.permutation(),
            Conj::No,
            MatMut::from_column_major_slice_mut(data, n, columns),
            PAR,
            MemStack::new(&mut buf),
        );
    }

    /// `A⁻¹ B`.
    pub(crate) fn solve(&self, b: &DMatrix<T>) -> DMatrix<T> {
        let mut x = b.clone();
        self.solve_in_place(&mut x);
        x
    }

    /// Solves `Aᴴ X = B` in place (the conjugate transpose; `Aᵀ` for a real A).
    fn solve_adjoint_in_place(&self, b: &mut DMatrix<T>) {
        let n = self.dim();
        let mut buf = MemBuffer::new(
            faer::linalg::lu::partial_pivoting::solve::solve_transpose_in_place_scratch::<usize, T>(
                n,
                b.ncols(),
                PAR,
            ),
        );
        faer::linalg::lu::partial_pivoting::solve::solve_transpose_in_place_with_conj(
            self.factors(),
            self.factors(),
            self.permutation(),
            Conj::Yes,
            view_mut(b),
            PAR,
            MemStack::new(&mut buf),
        );
    }

    /// `A⁻¹` (n solves with the columns of I; not finite when A is singular).
    pub(crate) fn inverse(&self) -> DMatrix<T> {
        let n = self.dim();
        self.solve(&DMatrix::from_fn(n, n, |i, j| {
            T::from_real(if i == j { 1.0 } else { 0.0 })
        }))
    }

    /// `min_i |u_ii| / max_i |u_ii|`: 0 when A is exactly singular, 1 for n = 0. A cheap
    /// indicator of singularity, not a condition number (see [`Lu::inverse_norm1`]).
    pub(crate) fn pivot_ratio(&self) -> f64 {
        let n = self.dim();
        if n == 0 {
            return 1.0;
        }
        let pivots = (0..n).map(|i| self.packed[(i, i)].modulus());
        let (smallest, largest) =
            pivots.fold((f64::INFINITY, 0.0_f64), |(s, l), p| (s.min(p), l.max(p)));
        if largest > 0.0 {
            smallest / largest
        } else {
            0.0
        }
    }

    /// An estimate of `‖A⁻¹‖₁` (largest column sum of moduli) by Hager's method as refined by
    /// Higham (LAPACK's `xLACN2`): a few solves with A and Aᴴ, O(n²) after the factorization.
    /// The estimate is a lower bound, in practice within a factor of about 3; it is infinite or
    /// NaN when A is singular. 0 for n = 0.
    pub(crate) fn inverse_norm1(&self) -> f64 {
        let n = self.dim();
        if n == 0 {
            return 0.0;
        }
        let norm1 = |v: &DMatrix<T>| v.iter().map(|z| z.modulus()).sum::<f64>();
        let sign = |v: &DMatrix<T>| {
            v.map(|z| {
                let m = z.modulus();
                if m > 0.0 {
                    z / T::from_real(m)
                } else {
                    T::from_real(1.0)
                }
            })
        };
        let largest = |v: &DMatrix<T>| {
            let mut best = (0, f64::NEG_INFINITY);
            for (i, z) in v.iter().enumerate() {
                if z.modulus() > best.1 {
                    best = (i, z.modulus());
                }
            }
            best
        };
        let mut x = DMatrix::from_element(n, 1, T::from_real(1.0 / n as f64));
        self.solve_in_place(&mut x);
        if n == 1 {
            return x[(0, 0)].modulus();
        }
        let mut estimate = norm1(&x);
        let mut z = sign(&x);
        self.solve_adjoint_in_place(&mut z);
        let mut j = largest(&z).0;
        for _ in 1..5 {
            let mut y = DMatrix::from_element(n, 1, T::from_real(0.0));
            y[(j, 0)] = T::from_real(1.0);
            self.solve_in_place(&mut y);
            let next = norm1(&y);
            if next.is_nan() || next <= estimate {
                break;
            }
            estimate = next;
            let mut z = sign(&y);
            self.solve_adjoint_in_place(&mut z);
            let (k, zk) = largest(&z);
            if k == j || zk <= z[(j, 0)].modulus() {
                break;
            }
            j = k;
        }
        // Higham's alternative vector x_i = (−1)^i (1 + i/(n − 1)) guards against the cases
        // where the iteration stalls.
        let mut alt = DMatrix::from_fn(n, 1, |i, _| {
            let v = 1.0 + i as f64 / (n - 1) as f64;
            T::from_real(if i % 2 == 0 { v } else { -v })
        });
        self.solve_in_place(&mut alt);
        estimate.max(2.0 * norm1(&alt) / (3.0 * n as f64))
    }
}

/// `‖A‖₁`, the largest column sum of moduli.
pub(crate) fn norm1<T: Entry>(a: &DMatrix<T>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|z| z.modulus()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize) -> DMatrix<f64> {
        let mut seed = 0x9e37_79b9_u64 + n as u64;
        DMatrix::from_fn(n, n, |_, _| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
    }

    #[test]
    fn solves_real_and_complex_systems() {
        for n in [1, 3, 40, 130] {
            let a = sample(n) + DMatrix::identity(n, n);
            let b = DMatrix::from_fn(n, 2, |i, j| (i as f64 - 1.5) * (j as f64 + 0.5));
            let x = Lu::factor(&a).solve(&b);
            assert!((&a * &x - &b).amax() <= 1e-12 * (1.0 + x.amax()), "n = {n}");
            let ac = a.zip_map(&sample(n), Complex::new);
            let bc = b.map(|v| Complex::new(v, -v));
            let xc = Lu::factor(&ac).solve(&bc);
            let residual = (&ac * &xc - &bc)
                .iter()
                .fold(0.0_f64, |m, z| m.max(z.norm()));
            assert!(residual <= 1e-12 * (1.0 + xc.iter().fold(0.0_f64, |m, z| m.max(z.norm()))));
            let inverse = Lu::factor(&a).inverse();
            assert!((&a * inverse - DMatrix::identity(n, n)).amax() <= 1e-10);
        }
    }

    #[test]
    fn inverse_norm_estimate_is_close_to_the_true_norm() {
        for n in [1, 2, 5, 30, 90] {
            let a = sample(n) + DMatrix::identity(n, n) * 0.3;
            let lu = Lu::factor(&a);
            let exact = norm1(&lu.inverse());
            let estimate = lu.inverse_norm1();
            assert!(
                estimate <= exact * (1.0 + 1e-10) && estimate >= exact / 3.0,
                "n = {n}: {estimate} vs {exact}"
            );
            let ac = a.map(|v| Complex::new(v, 0.5 * v));
            let luc = Lu::factor(&ac);
            let exact = norm1(&luc.inverse());
            let estimate = luc.inverse_norm1();
            assert!(estimate <= exact * (1.0 + 1e-10) && estimate >= exact / 3.0);
        }
    }

    #[test]
    fn singular_and_empty_matrices() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let lu = Lu::factor(&a);
        assert!(lu.pivot_ratio() <= 0.0);
        assert!(!lu.inverse_norm1().is_finite());
        let empty = Lu::factor(&DMatrix::<f64>::zeros(0, 0));
        assert!(empty.pivot_ratio() >= 1.0);
        assert_eq!(empty.solve(&DMatrix::zeros(0, 3)).shape(), (0, 3));
        assert!(empty.inverse_norm1() <= 0.0);
    }
}
