//! Cholesky factorization `A = L Lᵀ` inside the envelope (profile, skyline) of a symmetric
//! matrix: row i of `L` is nonzero only from the first nonzero `f_i` of row i of A's lower
//! triangle, so a banded or otherwise sparse-profiled A costs `Σ_i (i − f_i)² / 2` flops
//! instead of the dense `n³ / 3` (a tridiagonal A: O(n)).
//!
//! ```text
//! l_ij = (a_ij − Σ_{k = max(f_i, f_j)}^{j−1} l_ik l_jk) / l_jj     f_i ≤ j < i
//! d_i  = a_ii − Σ_{k = f_i}^{i−1} l_ik²,   l_ii = √d_i
//! ```
//!
//! No fill falls outside the envelope: `l_ij = 0` for `j < f_i`, since every term of the sum is
//! then zero.

use nalgebra::DMatrix;

/// The envelope of the lower triangle: `first[i]` is the column of the first nonzero of row i
/// at or left of the diagonal (`i` when the row is zero there).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Envelope {
    first: Vec<usize>,
}

impl Envelope {
    /// Reads the lower triangle of a square `a` once, column by column.
    pub(crate) fn of(a: &DMatrix<f64>) -> Self {
        let n = a.nrows();
        let mut first: Vec<usize> = (0..n).collect();
        let data = a.as_slice();
        for j in 0..n {
            let column = &data[j * n..(j + 1) * n];
            for (i, &value) in column.iter().enumerate().skip(j + 1) {
                // Rows are visited left to right, so the first column that sets `first[i]`
                // below its diagonal value is its first nonzero.
                if value != 0.0 && first[i] == i {
                    first[i] = j;
                }
            }
        }
        Envelope { first }
    }

    /// The largest row width `max_i (i − f_i)`, the half-bandwidth of a banded matrix.
    pub(crate) fn bandwidth(&self) -> usize {
        self.first
            .iter()
            .enumerate()
            .map(|(i, f)| i - f)
            .max()
            .unwrap_or(0)
    }

    /// The multiply-adds of the factorization inside the envelope, `Σ_i (i − f_i + 1)² / 2`
    /// (an upper bound: row pairs overlap at most that much).
    pub(crate) fn work(&self) -> f64 {
        self.first
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let w = (i - f + 1) as f64;
                0.5 * w * w
            })
            .sum()
    }
}

/// The pivots `d_i` of `A = L Lᵀ` computed inside the envelope (A's lower triangle read), as
/// long as they are greater than `threshold`; the index of the first that is not (NaN counts as
/// not greater). The factor itself is dropped: this is the positive-definiteness test.
pub(crate) fn envelope_pivots(
    a: &DMatrix<f64>,
    envelope: &Envelope,
    threshold: f64,
) -> Result<Vec<f64>, usize> {
    let n = a.nrows();
    let first = &envelope.first;
    // Row i of L, columns first[i]..=i, at offset[i] in one flat buffer.
    let mut offset = Vec::with_capacity(n + 1);
    offset.push(0usize);
    for (i, f) in first.iter().enumerate() {
        offset.push(offset[i] + (i - f + 1));
    }
    let mut l = vec![0.0_f64; offset[n]];
    let mut pivots = Vec::with_capacity(n);
    for i in 0..n {
        let fi = first[i];
        let (done, rest) = l.split_at_mut(offset[i]);
        let row = &mut rest[..i - fi + 1];
        for j in fi..i {
            let fj = first[j];
            let start = fi.max(fj);
            let lj = &done[offset[j]..offset[j] + (j - fj + 1)];
            let dot: f64 = row[start - fi..j - fi]
                .iter()
                .zip(&lj[start - fj..j - fj])
                .map(|(x, y)| x * y)
                .sum();
            row[j - fi] = (a[(i, j)] - dot) / lj[j - fj];
        }
        let squares: f64 = row[..i - fi].iter().map(|x| x * x).sum();
        let pivot = a[(i, i)] - squares;
        // `pivot > threshold` is false for NaN too.
        if pivot.partial_cmp(&threshold) != Some(std::cmp::Ordering::Greater) {
            return Err(i);
        }
        row[i - fi] = pivot.sqrt();
        pivots.push(pivot);
    }
    Ok(pivots)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_of_a_band_and_of_a_skyline() {
        // Tridiagonal: every row starts one left of the diagonal.
        let a = DMatrix::from_fn(5, 5, |i, j| if i.abs_diff(j) <= 1 { 1.0 } else { 0.0 });
        let e = Envelope::of(&a);
        assert_eq!(e.first, [0, 0, 1, 2, 3]);
        assert_eq!(e.bandwidth(), 1);
        // Last row full, the others diagonal (an arrowhead pointing down).
        let a = DMatrix::from_fn(
            4,
            4,
            |i, j| if i == j || i == 3 || j == 3 { 1.0 } else { 0.0 },
        );
        assert_eq!(Envelope::of(&a).first, [0, 1, 2, 0]);
    }

    #[test]
    fn pivots_of_the_second_difference_matrix() {
        // tridiag(−1, 2, −1): d_i = (i + 2) / (i + 1), the textbook LDLᵀ of the 1-D Laplacian.
        let n = 50;
        let a = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => 2.0,
            1 => -1.0,
            _ => 0.0,
        });
        let pivots = envelope_pivots(&a, &Envelope::of(&a), 0.0).unwrap_or_else(|i| panic!("{i}"));
        for (i, d) in pivots.iter().enumerate() {
            let expected = (i + 2) as f64 / (i + 1) as f64;
            assert!(
                (d - expected).abs() <= 1e-14,
                "d_{i} = {d}, expected {expected}"
            );
        }
    }

    #[test]
    fn stops_at_the_first_non_positive_pivot() {
        // [[1, 1], [1, 1]] ⊕ [1]: the second pivot is 0.
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(envelope_pivots(&a, &Envelope::of(&a), 0.0), Err(1));
    }
}
