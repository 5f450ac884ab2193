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

    /// The envelope of an `n × n` matrix given by its structural entries `(i, j, a_ij)` (the
    /// whole matrix or its lower triangle; other positions are zero): the same as
    /// [`Envelope::of`] the dense matrix, since only nonzero values below the diagonal count.
    pub(crate) fn of_entries(n: usize, entries: &[(usize, usize, f64)]) -> Self {
        let mut first: Vec<usize> = (0..n).collect();
        for &(i, j, value) in entries {
            if j < i && value != 0.0 && j < first[i] {
                first[i] = j;
            }
        }
        Envelope { first }
    }

    /// Packs the lower triangle inside the envelope, row by row (`a_ij` for
    /// `first[i] ≤ j ≤ i` at `offset[i] + j − first[i]`), from the structural entries of a
    /// matrix of this envelope; returns the packed values and the accessor
    /// `(i, j) ↦ a_ij` over the envelope that [`envelope_pivots`] reads.
    pub(crate) fn pack(&self, entries: &[(usize, usize, f64)]) -> PackedEnvelope<'_> {
        let offset = self.offsets();
        let mut values = vec![0.0; offset[self.first.len()]];
        for &(i, j, value) in entries {
            if j <= i && j >= self.first[i] {
                values[offset[i] + j - self.first[i]] = value;
            }
        }
        PackedEnvelope {
            envelope: self,
            offset,
            values,
        }
    }

    /// Where each row of the envelope starts in a row-by-row packing, and the total (n + 1
    /// values).
    fn offsets(&self) -> Vec<usize> {
        let mut offset = Vec::with_capacity(self.first.len() + 1);
        offset.push(0usize);
        for (i, f) in self.first.iter().enumerate() {
            offset.push(offset[i] + (i - f + 1));
        }
        offset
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

/// The lower triangle of a symmetric matrix inside its envelope, packed row by row
/// ([`Envelope::pack`]).
pub(crate) struct PackedEnvelope<'e> {
    envelope: &'e Envelope,
    offset: Vec<usize>,
    values: Vec<f64>,
}

impl PackedEnvelope<'_> {
    /// `a_ij` for `first[i] ≤ j ≤ i`.
    pub(crate) fn at(&self, i: usize, j: usize) -> f64 {
        self.values[self.offset[i] + j - self.envelope.first[i]]
    }
}

/// The pivots `d_i` of `A = L Lᵀ` computed inside the envelope (A's lower triangle read
/// through `a(i, j)`, `first[i] ≤ j ≤ i`), as long as they are greater than `threshold`, with
/// the factor; the index of the first that is not (NaN counts as not greater).
pub(crate) fn envelope_pivots<'e>(
    a: impl Fn(usize, usize) -> f64,
    envelope: &'e Envelope,
    threshold: f64,
) -> Result<EnvelopeFactor<'e>, usize> {
    let first = &envelope.first;
    let n = first.len();
    // Row i of L, columns first[i]..=i, at offset[i] in one flat buffer.
    let offset = envelope.offsets();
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
            row[j - fi] = (a(i, j) - dot) / lj[j - fj];
        }
        let squares: f64 = row[..i - fi].iter().map(|x| x * x).sum();
        let pivot = a(i, i) - squares;
        // `pivot > threshold` is false for NaN too.
        if pivot.partial_cmp(&threshold) != Some(std::cmp::Ordering::Greater) {
            return Err(i);
        }
        row[i - fi] = pivot.sqrt();
        pivots.push(pivot);
    }
    Ok(EnvelopeFactor {
        envelope,
        offset,
        lower: l,
        pivots,
    })
}

/// `L` of `A = L Lᵀ` inside the envelope, packed row by row, and its pivots `d_i = l_ii²`.
#[derive(Debug)]
pub(crate) struct EnvelopeFactor<'e> {
    envelope: &'e Envelope,
    offset: Vec<usize>,
    lower: Vec<f64>,
    /// `d_i`, one per row (read by the tests).
    #[cfg_attr(not(test), expect(dead_code))]
    pivots: Vec<f64>,
}

impl EnvelopeFactor<'_> {
    /// Row i of L, columns `first[i]..=i`.
    fn row(&self, i: usize) -> &[f64] {
        &self.lower[self.offset[i]..self.offset[i + 1]]
    }

    /// `‖L‖_F² = Σ l_ij²` (the trace of `L Lᵀ`).
    pub(crate) fn frobenius_squared(&self) -> f64 {
        self.lower.iter().map(|x| x * x).sum()
    }

    /// An upper bound of `‖L⁻¹‖₁ ‖L⁻¹‖_∞` (which bounds `‖L⁻¹‖₂² = 1 / λ_min(L Lᵀ)`) from the
    /// comparison matrix `⟨L⟩` (`|l_ii|` on the diagonal, `−|l_ij|` off it): `|L⁻¹| ≤ ⟨L⟩⁻¹`
    /// entrywise, so the row sums of `⟨L⟩⁻¹` (one forward substitution, `⟨L⟩ y = e`) bound
    /// `‖L⁻¹‖_∞` and its column sums (one back substitution, `⟨L⟩ᵀ z = e`) bound `‖L⁻¹‖₁`.
    /// Every term is non-negative, so nothing cancels; O(entries of L). Infinite or NaN when
    /// L is too close to singular for the bound to be finite.
    pub(crate) fn inverse_norms_bound(&self) -> f64 {
        let first = &self.envelope.first;
        let n = first.len();
        let mut y = vec![0.0_f64; n];
        for i in 0..n {
            let row = self.row(i);
            let w = i - first[i];
            let sum: f64 = row[..w]
                .iter()
                .zip(&y[first[i]..i])
                .map(|(l, y)| l.abs() * y)
                .sum();
            y[i] = (1.0 + sum) / row[w].abs();
        }
        // ⟨L⟩ᵀ z = e from the last row up: z_i is final once the rows below have added
        // their |l_ki| z_k.
        let mut z = vec![0.0_f64; n];
        for i in (0..n).rev() {
            let row = self.row(i);
            let w = i - first[i];
            let zi = (1.0 + z[i]) / row[w].abs();
            z[i] = zi;
            for (l, zj) in row[..w].iter().zip(&mut z[first[i]..i]) {
                *zj += l.abs() * zi;
            }
        }
        let largest = |v: &[f64]| {
            v.iter()
                .fold(0.0_f64, |m, &x| if x > m || x.is_nan() { x } else { m })
        };
        largest(&y) * largest(&z)
    }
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
    fn envelope_and_packing_from_entries_match_the_dense_matrix() {
        // An arrowhead with an explicit zero entry (which does not widen the envelope) and
        // upper-triangle entries (which are ignored).
        let entries = [
            (0, 0, 4.0),
            (3, 0, 1.0),
            (1, 1, 4.0),
            (2, 1, 0.0),
            (2, 2, 4.0),
            (3, 2, 0.5),
            (0, 3, 1.0),
            (2, 3, 0.5),
            (3, 3, 4.0),
        ];
        let mut a = DMatrix::zeros(4, 4);
        for &(i, j, v) in &entries {
            a[(i, j)] = v;
        }
        let envelope = Envelope::of_entries(4, &entries);
        assert_eq!(envelope, Envelope::of(&a));
        assert_eq!(envelope.first, [0, 1, 2, 0]);
        let packed = envelope.pack(&entries);
        for i in 0..4 {
            for j in envelope.first[i]..=i {
                assert_eq!(packed.at(i, j).to_bits(), a[(i, j)].to_bits(), "({i}, {j})");
            }
        }
        assert_eq!(
            envelope_pivots(|i, j| packed.at(i, j), &envelope, 0.0).map(|f| f.pivots),
            envelope_pivots(|i, j| a[(i, j)], &envelope, 0.0).map(|f| f.pivots)
        );
    }

    #[test]
    fn inverse_norms_bound_of_a_diagonal_and_of_a_bidiagonal_factor() {
        // A = diag(4, 1, 9): L = diag(2, 1, 3), ‖L⁻¹‖₁ = ‖L⁻¹‖_∞ = 1.
        let a = DMatrix::from_diagonal(&nalgebra::dvector![4.0, 1.0, 9.0]);
        let envelope = Envelope::of(&a);
        let factor =
            envelope_pivots(|i, j| a[(i, j)], &envelope, 0.0).unwrap_or_else(|i| panic!("{i}"));
        assert!((factor.inverse_norms_bound() - 1.0).abs() <= 1e-15);
        assert!((factor.frobenius_squared() - 14.0).abs() <= 1e-13);
        // L = [1 0; −2 1] (A = L Lᵀ = [1 −2; −2 5]): L⁻¹ = [1 0; 2 1], both norms 3, and the
        // comparison matrix gives exactly that for a bidiagonal factor.
        let a = DMatrix::from_row_slice(2, 2, &[1.0, -2.0, -2.0, 5.0]);
        let envelope = Envelope::of(&a);
        let factor =
            envelope_pivots(|i, j| a[(i, j)], &envelope, 0.0).unwrap_or_else(|i| panic!("{i}"));
        assert!((factor.inverse_norms_bound() - 9.0).abs() <= 1e-14);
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
        let envelope = Envelope::of(&a);
        let factor =
            envelope_pivots(|i, j| a[(i, j)], &envelope, 0.0).unwrap_or_else(|i| panic!("{i}"));
        for (i, d) in factor.pivots.iter().enumerate() {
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
        assert_eq!(
            envelope_pivots(|i, j| a[(i, j)], &Envelope::of(&a), 0.0).map(|f| f.pivots),
            Err(1)
        );
    }
}
