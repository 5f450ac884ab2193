//! Cholesky factorization `A = L Lᵀ` of a symmetric positive definite matrix, and what it is used
//! for: solves `A X = B`, the triangular solves with `L` and `Lᵀ`, and the reduction of the
//! symmetric-definite pencil `(K, A)` to the standard form `L⁻¹ K L⁻ᵀ`.

use super::backend::{PAR, view, view_mut};
use super::envelope_cholesky::{Envelope, envelope_pivots};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::reborrow::{Reborrow, ReborrowMut};
use nalgebra::DMatrix;

/// The Cholesky factorization met a pivot that is not positive to working precision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NonPositivePivot {
    /// The index of the first failing pivot.
    pub index: usize,
    /// The pivot there: the Schur complement `a_jj − Σ_{k<j} l_jk²`.
    pub pivot: f64,
}

/// `A = L Lᵀ`, `L` lower triangular with a positive diagonal.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cholesky {
    /// `L`; its strict upper triangle is zero.
    lower: DMatrix<f64>,
}

/// Whether the envelope route of [`Cholesky::check`] proves A positive definite: its envelope
/// is narrow enough to be worth it, and every pivot clears the dense threshold with the
/// rounding margin (`scale = max_i |a_ii|`; `a(i, j)` reads A inside the envelope).
fn envelope_decides(
    n: usize,
    envelope: &Envelope,
    scale: f64,
    a: impl Fn(usize, usize) -> f64,
) -> bool {
    let dense_work = (n as f64).powi(3) / 6.0;
    if ENVELOPE_ADVANTAGE * envelope.work() > dense_work {
        return false;
    }
    let w = envelope.bandwidth() as f64;
    let rounding = 8.0 * (w + 2.0) * f64::EPSILON * scale;
    let dense_threshold = f64::EPSILON * n as f64 * scale;
    let Ok(factor) = envelope_pivots(a, envelope, dense_threshold + rounding) else {
        return false;
    };
    // Pivots clear of the threshold are not enough when A is ill-conditioned: rounding in
    // the off-diagonal l_ij can then grow without bound, and the dense factorization of the
    // same A may meet a negative pivot. Decide only when A is certainly positive definite
    // far enough from singular that the dense route succeeds too. Both factorizations are
    // backward stable, `L̂ L̂ᵀ = A + E` with `‖E‖₂ ≤ γ_k ‖L̂‖_F²` (k = w + 2 inside the
    // envelope, n + 1 dense); so `λ_min(A) ≥ 1 / (‖L̂⁻¹‖₁ ‖L̂⁻¹‖_∞) − γ_{w+2} ‖L̂‖_F²`, and
    // every dense pivot is at least `λ_min(A) − γ_{n+1} ‖L̂‖_F²`, which must exceed the dense
    // threshold. γ_k is taken as 2 k ε, ‖L̂‖_F² with a factor 2 (it is trace(A) to rounding).
    let trace = 2.0 * factor.frobenius_squared();
    let smallest_eigenvalue = 1.0 / factor.inverse_norms_bound();
    let margin = 2.0 * f64::EPSILON * ((w + 2.0) + (n as f64 + 1.0)) * trace + dense_threshold;
    smallest_eigenvalue > margin
}

/// Block size of [`Cholesky::reduce_to_standard`].
const REDUCTION_BLOCK: usize = 64;

/// The smallest order at which [`Cholesky::check`] considers the envelope route (below it the
/// dense factorization costs microseconds).
const ENVELOPE_MIN_ORDER: usize = 64;

/// How much cheaper (in multiply-adds) the envelope factorization must be than the dense
/// `n³ / 6` for [`Cholesky::check`] to take it: the envelope loop is scalar, faer's dense
/// kernels are blocked and vectorized.
const ENVELOPE_ADVANTAGE: f64 = 16.0;

impl Cholesky {
    /// Factors a symmetric `A` (only its lower triangle is read) by faer's blocked Cholesky.
    ///
    /// A pivot `d_j = a_jj − Σ_{k<j} l_jk²` counts as positive when `d_j > n ε max_i |a_ii|`
    /// (below that, A is singular to working precision); the first that is not is reported with
    /// its index and value.
    pub(crate) fn factor(a: &DMatrix<f64>) -> Result<Self, NonPositivePivot> {
        let n = a.nrows();
        debug_assert_eq!(a.ncols(), n, "Cholesky of a non-square matrix");
        let scale = (0..n).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
        let threshold = f64::EPSILON * n as f64 * scale;
        let lower = match llt_in_place(a) {
            Ok(lower) => lower,
            Err(index) => return Err(first_failing_pivot(a, index, threshold)),
        };
        if let Some(index) = (0..n).find(|&j| !exceeds(lower[(j, j)] * lower[(j, j)], threshold)) {
            return Err(NonPositivePivot {
                index,
                pivot: lower[(index, index)] * lower[(index, index)],
            });
        }
        Ok(Cholesky { lower })
    }

    /// Whether a symmetric `A` (lower triangle read) is positive definite, with exactly the
    /// verdict and the failing pivot of [`Cholesky::factor`], at the cost of A's structure: a
    /// banded or sparse-profiled A of order n ≥ 64 whose envelope work `Σ_i (i − f_i + 1)² / 2`
    /// is at most `n³ / 96` is factored inside its envelope ([`envelope_pivots`]: O(n w²) for
    /// half-bandwidth w), anything else densely.
    ///
    /// The envelope route decides only when every pivot clears the dense threshold
    /// `n ε max_i |a_ii|` by more than `8 (w + 2) ε max_i |a_ii|`, a bound on how far the two
    /// factorizations' rounding can move a pivot (each pivot is `a_ii` minus at most w + 1
    /// products whose sum is at most `a_ii`); a failing or marginal pivot sends A to the dense
    /// factorization, so the error (its index and pivot value) is the dense route's, bit for
    /// bit. The envelope is found by one read of the lower triangle.
    pub(crate) fn check(a: &DMatrix<f64>) -> Result<(), NonPositivePivot> {
        let n = a.nrows();
        if n >= ENVELOPE_MIN_ORDER {
            let envelope = Envelope::of(a);
            let scale = (0..n).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
            if envelope_decides(n, &envelope, scale, |i, j| a[(i, j)]) {
                return Ok(());
            }
        }
        Self::factor(a).map(|_| ())
    }

    /// [`Cholesky::check`] of the symmetric `n × n` matrix with these structural entries
    /// `(i, j, a_ij)` (each position at most once; zeros elsewhere), with the same verdict and
    /// the same failing pivot: the envelope comes from the entries and the envelope route reads
    /// only them, so a banded or sparse-profiled A costs O(entries + n w²); `dense` makes the
    /// dense A for the dense route (a wide envelope, or a failing or marginal pivot).
    pub(crate) fn check_entries<'a>(
        n: usize,
        entries: &[(usize, usize, f64)],
        dense: impl FnOnce() -> &'a DMatrix<f64>,
    ) -> Result<(), NonPositivePivot> {
        if n >= ENVELOPE_MIN_ORDER {
            let envelope = Envelope::of_entries(n, entries);
            let scale = entries
                .iter()
                .filter(|&&(i, j, _)| i == j)
                .map(|&(_, _, v)| v.abs())
                .fold(0.0, f64::max);
            if ENVELOPE_ADVANTAGE * envelope.work() <= (n as f64).powi(3) / 6.0 {
                let packed = envelope.pack(entries);
                if envelope_decides(n, &envelope, scale, |i, j| packed.at(i, j)) {
                    return Ok(());
                }
            }
        }
        Self::factor(dense()).map(|_| ())
    }

    /// `L`.
    pub(crate) fn lower(&self) -> &DMatrix<f64> {
        &self.lower
    }

    /// Solves `A X = B` in place (`B` becomes `A⁻¹ B = L⁻ᵀ L⁻¹ B`).
    pub(crate) fn solve_in_place(&self, b: &mut DMatrix<f64>) {
        self.solve_lower_in_place(b);
        self.solve_lower_transpose_in_place(b);
    }

    /// Solves `L X = B` in place (`B` becomes `L⁻¹ B`).
    pub(crate) fn solve_lower_in_place(&self, b: &mut DMatrix<f64>) {
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            view(&self.lower),
            view_mut(b),
            PAR,
        );
    }

    /// Solves `Lᵀ X = B` in place (`B` becomes `L⁻ᵀ B`).
    pub(crate) fn solve_lower_transpose_in_place(&self, b: &mut DMatrix<f64>) {
        faer::linalg::triangular_solve::solve_upper_triangular_in_place(
            view(&self.lower).transpose(),
            view_mut(b),
            PAR,
        );
    }

    /// Reduces the symmetric-definite pencil to standard form in place, `X ← L⁻¹ X L⁻ᵀ`, for a
    /// symmetric `X` (LAPACK's `dsygst`, itype 1, lower, blocked: about n³ flops instead of the
    /// 2n³ of two triangular solves). Only the lower triangle of `X` is read and written; the
    /// strict upper triangle is left as it was.
    pub(crate) fn reduce_to_standard(&self, x: &mut DMatrix<f64>) {
        let n = x.nrows();
        let lv = view(&self.lower);
        let mut k = 0;
        while k < n {
            let kb = REDUCTION_BLOCK.min(n - k);
            let rest = n - k - kb;
            let l11 = lv.submatrix(k, k, kb, kb);
            let trailing = view_mut(x).submatrix_mut(k, k, n - k, n - k);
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
            faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                l11,
                block.as_mut(),
                PAR,
            );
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
                faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                    l22,
                    a21.rb_mut(),
                    PAR,
                );
            }
            k += kb;
        }
    }
}

/// `pivot > threshold` (false for NaN).
fn exceeds(pivot: f64, threshold: f64) -> bool {
    pivot > threshold
}

/// faer's in-place Cholesky of a copy of `a`, the strict upper triangle zeroed; on a
/// non-positive pivot, its index.
fn llt_in_place(a: &DMatrix<f64>) -> Result<DMatrix<f64>, usize> {
    let n = a.nrows();
    let mut l = a.clone();
    let mut buf = MemBuffer::new(
        faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(
            n,
            PAR,
            Default::default(),
        ),
    );
    match faer::linalg::cholesky::llt::factor::cholesky_in_place(
        view_mut(&mut l),
        LltRegularization::default(),
        PAR,
        MemStack::new(&mut buf),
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

/// The first pivot at or below `threshold` when faer's factorization failed at `index` (whose
/// pivot is not positive): the leading block before it is factored again (its pivots were
/// positive), checked against the threshold, and the failing pivot is its Schur complement
/// `a_jj − ‖L₁₁⁻¹ a₁ⱼ‖²`.
fn first_failing_pivot(a: &DMatrix<f64>, index: usize, threshold: f64) -> NonPositivePivot {
    let leading = a.view((0, 0), (index, index)).into_owned();
    let Ok(l11) = llt_in_place(&leading) else {
        // faer reports the first failing pivot, so the block before it factors; should it not,
        // the failure is at its start.
        return NonPositivePivot {
            index: 0,
            pivot: a[(0, 0)],
        };
    };
    if let Some(j) = (0..index).find(|&j| !exceeds(l11[(j, j)] * l11[(j, j)], threshold)) {
        return NonPositivePivot {
            index: j,
            pivot: l11[(j, j)] * l11[(j, j)],
        };
    }
    let mut column = a.view((0, index), (index, 1)).into_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        view(&l11),
        view_mut(&mut column),
        PAR,
    );
    NonPositivePivot {
        index,
        pivot: a[(index, index)] - column.norm_squared(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random symmetric positive definite matrix and a random symmetric one, of size n.
    fn pencil(n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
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
        (m, &h + h.transpose())
    }

    #[test]
    fn blocked_reduction_matches_two_triangular_solves() {
        // Several blocks (n > REDUCTION_BLOCK) and a ragged last one.
        for n in [1, 5, 64, 65, 150, 200] {
            let (m, k) = pencil(n);
            let chol = Cholesky::factor(&m).unwrap_or_else(|p| panic!("{p:?}"));
            // L⁻¹ K L⁻ᵀ = (L⁻¹ (L⁻¹ K)ᵀ)ᵀ, K symmetric.
            let mut expected = k.clone();
            chol.solve_lower_in_place(&mut expected);
            expected.transpose_mut();
            chol.solve_lower_in_place(&mut expected);
            let mut found = k.clone();
            chol.reduce_to_standard(&mut found);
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
    fn factor_rebuilds_the_matrix_and_solves() {
        let (m, k) = pencil(70);
        let chol = Cholesky::factor(&m).unwrap_or_else(|p| panic!("{p:?}"));
        let l = chol.lower();
        assert!((l * l.transpose() - &m).amax() <= 1e-14 * m.amax());
        let mut x = k.clone();
        chol.solve_in_place(&mut x);
        assert!((&m * x - &k).amax() <= 1e-12 * k.amax());
        assert_eq!(
            Cholesky::factor(&DMatrix::from_row_slice(2, 2, &[4.0, 2.0, 2.0, 5.0]))
                .map(|c| c.lower().clone()),
            Ok(DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 1.0, 2.0]))
        );
    }

    #[test]
    fn reports_the_failing_pivot_and_its_value() {
        // Second pivot 1 − 2²/4 = 0.
        let m = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(
            Cholesky::factor(&m),
            Err(NonPositivePivot {
                index: 1,
                pivot: 0.0
            })
        );
        // Third pivot −1 after two positive ones.
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, -1.0]);
        assert_eq!(
            Cholesky::factor(&m),
            Err(NonPositivePivot {
                index: 2,
                pivot: -1.0
            })
        );
        // Positive but below n ε max|a_ii|: singular to working precision.
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1e-17]);
        assert!(matches!(
            Cholesky::factor(&m),
            Err(NonPositivePivot { index: 1, .. })
        ));
        // A NaN pivot fails too.
        let m = DMatrix::from_row_slice(1, 1, &[f64::NAN]);
        assert!(matches!(
            Cholesky::factor(&m),
            Err(NonPositivePivot { index: 0, .. })
        ));
    }

    /// A symmetric banded matrix of order n and half-bandwidth w, `L D Lᵀ` with L unit lower
    /// banded from `entries`, D from `pivots` (any sign); when `scramble` is set, one entry far
    /// outside the band is added to both triangles so that the envelope widens for one row.
    fn banded(n: usize, w: usize, entries: &[f64], pivots: &[f64], scramble: bool) -> DMatrix<f64> {
        let mut l = DMatrix::<f64>::identity(n, n);
        let mut next = entries.iter().cycle();
        for j in 0..n {
            for i in j + 1..(j + w + 1).min(n) {
                l[(i, j)] = *next.next().unwrap_or(&0.0);
            }
        }
        let d = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                pivots[i % pivots.len()]
            } else {
                0.0
            }
        });
        let mut a = &l * d * l.transpose();
        if scramble {
            let (i, j) = (n - 1, n / 3);
            a[(i, j)] += 0.25;
            a[(j, i)] += 0.25;
        }
        a
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(96))]
        /// The envelope route gives the dense route's verdict and, on failure, its error bit
        /// for bit: random banded matrices, positive definite or with zero, tiny and negative
        /// pivots anywhere, some with an entry outside the band.
        #[test]
        fn envelope_route_agrees_with_the_dense_factorization(
            n in 64usize..160,
            w in 0usize..5,
            entries in proptest::collection::vec(-1.5f64..1.5, 1..40),
            pivots in proptest::collection::vec(
                proptest::prop_oneof![
                    8 => 0.01f64..10.0,
                    1 => -10.0f64..0.0,
                    1 => proptest::prelude::Just(0.0),
                    1 => proptest::prelude::Just(1e-17),
                ],
                1..20,
            ),
            scramble in proptest::prelude::any::<bool>(),
        ) {
            let a = banded(n, w, &entries, &pivots, scramble);
            let dense = Cholesky::factor(&a).map(|_| ());
            let routed = Cholesky::check(&a);
            proptest::prop_assert_eq!(
                routed.map_err(|e| (e.index, e.pivot.to_bits())),
                dense.map_err(|e| (e.index, e.pivot.to_bits()))
            );
        }
    }

    #[test]
    fn a_banded_matrix_takes_the_envelope_route() {
        // The route is chosen by the work inside the envelope: a band (w = 2, n = 200) is far
        // below n³/96; a full matrix is not.
        let a = banded(200, 2, &[0.3, -0.2], &[1.0, 2.0], false);
        let envelope = Envelope::of(&a);
        assert_eq!(envelope.bandwidth(), 2);
        assert!(ENVELOPE_ADVANTAGE * envelope.work() <= 200f64.powi(3) / 6.0);
        assert!(envelope_pivots(|i, j| a[(i, j)], &envelope, 0.0).is_ok());
        // Well conditioned: the envelope route decides (certified far from singular).
        let scale = (0..200).map(|i| a[(i, i)].abs()).fold(0.0, f64::max);
        assert!(envelope_decides(200, &envelope, scale, |i, j| a[(i, j)]));
        // A diagonal mass matrix of order 1600 (a chain's) is decided there too.
        let m = DMatrix::from_diagonal_element(1600, 1600, 1.25);
        assert!(envelope_decides(1600, &Envelope::of(&m), 1.25, |i, j| m[(i, j)]));
        let (m, _) = pencil(200);
        assert!(ENVELOPE_ADVANTAGE * Envelope::of(&m).work() > 200f64.powi(3) / 6.0);
    }
}
