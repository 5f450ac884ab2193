//! `A P = Q R` by Householder reflections with column pivoting (Businger–Golub), for the small
//! constraint Jacobians `Φ_q` (m × n, m constraints on n coordinates) and their transposes.
//!
//! Written by hand rather than taken from faer because the choice of pivot is part of the
//! contract: at each step the column of largest remaining norm is taken, and on a tie (equal
//! to within `8 ε` of the largest norm) the **later** column wins — so that, for `Φ_q`, the
//! later-declared coordinate becomes the dependent one. The matrices are small (m ≤ a few
//! dozen), and the remaining norms are recomputed at every step rather than downdated, which
//! costs `O(m n²)` and avoids the downdating's cancellation.

use nalgebra::{DMatrix, DVector};

/// The factorization `A P = Q R` of an r × c matrix `A`.
#[derive(Debug, Clone)]
pub(crate) struct PivotedQr {
    /// `R` on and above the diagonal; the Householder vectors below it (unit first entry
    /// implied).
    packed: DMatrix<f64>,
    /// The scalar `τ_k` of the reflection `I − τ_k v_k v_kᵀ` of each step.
    tau: Vec<f64>,
    /// `order[k]`: the column of `A` chosen at step k (the permutation `P`).
    order: Vec<usize>,
    /// The norm of the largest column of `A` (the scale of the rank decision).
    scale: f64,
}

impl PivotedQr {
    /// Factors `a` (any shape).
    pub(crate) fn factor(a: &DMatrix<f64>) -> Self {
        let (rows, cols) = a.shape();
        let steps = rows.min(cols);
        let mut packed = a.clone();
        let mut order: Vec<usize> = (0..cols).collect();
        let mut tau = Vec::with_capacity(steps);
        let column_norm = |m: &DMatrix<f64>, j: usize, from: usize| -> f64 {
            m.view((from, j), (rows - from, 1)).norm()
        };
        let scale = (0..cols).map(|j| column_norm(a, j, 0)).fold(0.0, f64::max);
        for k in 0..steps {
            // Pivot: the largest remaining norm; ties go to the later original column.
            let norms: Vec<f64> = (k..cols).map(|j| column_norm(&packed, j, k)).collect();
            let largest = norms.iter().copied().fold(0.0, f64::max);
            let tie = 8.0 * f64::EPSILON * largest;
            let mut best: Option<usize> = None;
            for (offset, &norm) in norms.iter().enumerate() {
                let j = k + offset;
                if norm >= largest - tie && best.is_none_or(|b| order[j] > order[b]) {
                    best = Some(j);
                }
            }
            let best = best.unwrap_or(k);
            if best != k {
                packed.swap_columns(k, best);
                order.swap(k, best);
            }
            // Householder reflection zeroing column k below the diagonal.
            let alpha = packed[(k, k)];
            let norm = column_norm(&packed, k, k);
            if norm == 0.0 {
                tau.push(0.0);
                continue;
            }
            let beta = if alpha >= 0.0 { -norm } else { norm };
            let v0 = alpha - beta;
            for i in k + 1..rows {
                packed[(i, k)] /= v0;
            }
            let t = (beta - alpha) / beta;
            packed[(k, k)] = beta;
            tau.push(t);
            for j in k + 1..cols {
                let mut dot = packed[(k, j)];
                for i in k + 1..rows {
                    dot += packed[(i, k)] * packed[(i, j)];
                }
                let s = t * dot;
                packed[(k, j)] -= s;
                for i in k + 1..rows {
                    let v = packed[(i, k)];
                    packed[(i, j)] -= s * v;
                }
            }
        }
        PivotedQr {
            packed,
            tau,
            order,
            scale,
        }
    }

    /// The columns of `A` in the order they were chosen (`P`'s columns).
    pub(crate) fn order(&self) -> &[usize] {
        &self.order
    }

    /// `|R_kk|` for each step k: non-increasing up to rounding.
    pub(crate) fn pivots(&self) -> Vec<f64> {
        (0..self.tau.len())
            .map(|k| self.packed[(k, k)].abs())
            .collect()
    }

    /// The numerical rank: the number of pivots `|R_kk| > tolerance · max_j ‖A e_j‖`.
    pub(crate) fn rank(&self, tolerance: f64) -> usize {
        self.rank_with_scale(tolerance, self.scale)
    }

    /// The number of pivots `|R_kk| > tolerance · scale` (a rank judged against another
    /// matrix's size, e.g. a column subset against the whole).
    pub(crate) fn rank_with_scale(&self, tolerance: f64, scale: f64) -> usize {
        let bound = tolerance * scale;
        self.pivots().iter().take_while(|&&p| p > bound).count()
    }

    /// Applies the reflection of step k, `I − τ_k v_k v_kᵀ`, to `b` (its own inverse).
    fn reflect(&self, k: usize, b: &mut DVector<f64>) {
        let t = self.tau[k];
        if t == 0.0 {
            return;
        }
        let rows = self.packed.nrows();
        let mut dot = b[k];
        for i in k + 1..rows {
            dot += self.packed[(i, k)] * b[i];
        }
        let s = t * dot;
        b[k] -= s;
        for i in k + 1..rows {
            b[i] -= s * self.packed[(i, k)];
        }
    }

    /// `Qᵀ b`.
    fn apply_qt(&self, b: &mut DVector<f64>) {
        for k in 0..self.tau.len() {
            self.reflect(k, b);
        }
    }

    /// The least-squares solution `x` of `A x ≈ b` for an `A` of full column rank (c ≤ r):
    /// `x = P R⁻¹ (Qᵀ b)[..c]`.
    pub(crate) fn least_squares(&self, b: &DVector<f64>) -> DVector<f64> {
        let cols = self.packed.ncols();
        let mut y = b.clone();
        self.apply_qt(&mut y);
        let mut z = DVector::zeros(cols);
        for k in (0..cols).rev() {
            let mut s = y[k];
            for j in k + 1..cols {
                s -= self.packed[(k, j)] * z[j];
            }
            z[k] = s / self.packed[(k, k)];
        }
        let mut x = DVector::zeros(cols);
        for (k, &j) in self.order.iter().enumerate() {
            x[j] = z[k];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rebuilds `A P` from `Q R` (Q applied to R's columns by the stored reflections).
    fn rebuild(qr: &PivotedQr) -> DMatrix<f64> {
        let (rows, cols) = qr.packed.shape();
        let mut r = DMatrix::zeros(rows, cols);
        for i in 0..rows {
            for j in i..cols {
                r[(i, j)] = qr.packed[(i, j)];
            }
        }
        for j in 0..cols {
            let mut c = r.column(j).clone_owned();
            for k in (0..qr.tau.len()).rev() {
                qr.reflect(k, &mut c);
            }
            r.set_column(j, &c);
        }
        r
    }

    #[test]
    fn rebuilds_the_permuted_matrix() {
        let a = DMatrix::from_row_slice(
            3,
            4,
            &[
                1.0, -2.0, 0.5, 3.0, 0.0, 4.0, 1.5, -1.0, 2.0, 0.25, -3.0, 0.5,
            ],
        );
        let qr = PivotedQr::factor(&a);
        let rebuilt = rebuild(&qr);
        for (k, &j) in qr.order().iter().enumerate() {
            for i in 0..3 {
                assert!(
                    (rebuilt[(i, k)] - a[(i, j)]).abs() < 1e-14,
                    "entry ({i}, {j})"
                );
            }
        }
        let p = qr.pivots();
        assert!(p.windows(2).all(|w| w[0] >= w[1] - 1e-14), "pivots {p:?}");
        assert_eq!(qr.rank(1e-10), 3);
    }

    #[test]
    fn a_tie_goes_to_the_later_column() {
        // Both columns have norm 1: the later one (index 1) is chosen first.
        let a = DMatrix::from_row_slice(1, 2, &[1.0, -1.0]);
        assert_eq!(PivotedQr::factor(&a).order(), &[1, 0]);
        // A strictly larger earlier column still wins.
        let b = DMatrix::from_row_slice(1, 2, &[2.0, -1.0]);
        assert_eq!(PivotedQr::factor(&b).order(), &[0, 1]);
    }

    #[test]
    fn rank_of_a_dependent_row_set() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0]);
        assert_eq!(PivotedQr::factor(&a).rank(1e-10), 2);
        assert_eq!(PivotedQr::factor(&a.transpose()).rank(1e-10), 2);
    }

    #[test]
    fn least_squares_matches_the_normal_equations() {
        let a = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0]);
        let b = DVector::from_row_slice(&[1.0, 2.0, 2.0, 5.0]);
        let x = PivotedQr::factor(&a).least_squares(&b);
        // Normal equations by hand: [4 6; 6 14] x = [10; 21] → x = (0.7, 1.2).
        assert!(
            (x[0] - 0.7).abs() < 1e-14 && (x[1] - 1.2).abs() < 1e-14,
            "{x}"
        );
    }
}
