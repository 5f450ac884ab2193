//! LU factorization with partial pivoting of a banded matrix, `P A = L U` (LAPACK's `gbtf2` and
//! `gbtrs`), for the shifted dynamic stiffness of finite-element models: a shaft of beam
//! elements numbered node by node couples each node only to its neighbours, so its matrices
//! have a bandwidth of a few coordinates however long the shaft is, and the factorization
//! costs `O(n kl (kl + ku))` instead of `O(n³)`.
//!
//! Storage is LAPACK's: with `kv = kl + ku`, entry `A(i, j)` lives in row `kv + i − j` of
//! column j of a `(2 kl + ku + 1) × n` array; the top `kl` rows hold the fill-in of `U`, whose
//! upper bandwidth grows to `kv` under row interchanges.

use crate::numeric::linalg::scalar::Scalar;

/// The LU factors of a banded matrix: `P A = L U`, L unit lower with bandwidth `kl`, U upper
/// with bandwidth `kl + ku`.
#[derive(Debug, Clone)]
pub(crate) struct BandedLu<T> {
    n: usize,
    kl: usize,
    ku: usize,
    /// `(2 kl + ku + 1) × n`, column-major.
    band: Vec<T>,
    /// Row `j` was interchanged with row `pivots[j] ≥ j` at step j.
    pivots: Vec<usize>,
}

/// The lower and upper bandwidths `(kl, ku)` of the union of the nonzero patterns of `entries`:
/// `a_ij ≠ 0` only for `−ku ≤ i − j ≤ kl`.
pub(crate) fn bandwidths<'a>(
    n: usize,
    matrices: impl IntoIterator<Item = &'a nalgebra::DMatrix<f64>>,
) -> (usize, usize) {
    let (mut kl, mut ku) = (0, 0);
    for m in matrices {
        for (j, column) in m.as_slice().chunks_exact(n.max(1)).enumerate().take(n) {
            // Only the rows outside the band found so far can widen it.
            let above = j.saturating_sub(ku);
            if let Some(i) = first_nonzero(&column[..above]) {
                ku = j - i;
            }
            let below = (j + kl + 1).min(n);
            if let Some(i) = last_nonzero(&column[below..]) {
                kl = below + i - j;
            }
        }
    }
    (kl, ku)
}

/// Width of the blocks [`first_nonzero`] and [`last_nonzero`] test at once.
const ZERO_BLOCK: usize = 16;

/// Some entry of `block` is not exactly zero (NaN counts as nonzero); no early exit, so that
/// it vectorizes.
fn any_nonzero(block: &[f64]) -> bool {
    block.iter().fold(false, |any, &v| any | (v != 0.0))
}

/// The index of the first entry of `column` that is not exactly zero.
fn first_nonzero(column: &[f64]) -> Option<usize> {
    let blocks = column.chunks(ZERO_BLOCK);
    for (b, block) in blocks.enumerate() {
        if any_nonzero(block) {
            return block
                .iter()
                .position(|&v| v != 0.0)
                .map(|i| b * ZERO_BLOCK + i);
        }
    }
    None
}

/// The index of the last entry of `column` that is not exactly zero.
fn last_nonzero(column: &[f64]) -> Option<usize> {
    let len = column.len();
    for (b, block) in column.rchunks(ZERO_BLOCK).enumerate() {
        if any_nonzero(block) {
            let start = len.saturating_sub((b + 1) * ZERO_BLOCK);
            return block.iter().rposition(|&v| v != 0.0).map(|i| start + i);
        }
    }
    None
}

impl<T: Scalar> BandedLu<T> {
    /// Factors the n × n matrix with entries `entry(i, j)`, read only inside the band
    /// `−ku ≤ i − j ≤ kl`. Returns the factors and the smallest pivot size relative to the
    /// largest entry size (0 for an exactly singular matrix).
    pub(crate) fn factor(
        n: usize,
        kl: usize,
        ku: usize,
        entry: impl Fn(usize, usize) -> T,
    ) -> (Self, f64) {
        let kv = kl + ku;
        let rows = 2 * kl + ku + 1;
        let mut band = vec![T::NULL; rows * n];
        let mut scale = 0.0_f64;
        for j in 0..n {
            let lo = j.saturating_sub(ku);
            let hi = (j + kl).min(n.saturating_sub(1));
            for i in lo..=hi {
                let v = entry(i, j);
                scale = scale.max(v.size());
                band[j * rows + kv + i - j] = v;
            }
        }
        let mut pivots = vec![0; n];
        let mut smallest = f64::INFINITY;
        // `ju`: the last column touched by the row interchanges so far.
        let mut ju = 0;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            let column = j * rows + kv;
            let mut jp = 0;
            let mut best = band[column].size();
            for p in 1..=km {
                let s = band[column + p].size();
                if s > best {
                    best = s;
                    jp = p;
                }
            }
            pivots[j] = j + jp;
            smallest = smallest.min(best);
            if best == 0.0 {
                // An exactly singular column: nothing to eliminate (reported by `smallest`).
                continue;
            }
            ju = ju.max((j + ku + jp).min(n - 1));
            if jp != 0 {
                for c in j..=ju {
                    let a = c * rows + kv + j - c;
                    band.swap(a, a + jp);
                }
            }
            let pivot = band[column];
            for p in 1..=km {
                let l = band[column + p] / pivot;
                band[column + p] = l;
            }
            for c in (j + 1)..=ju {
                let t = band[c * rows + kv + j - c];
                if t == T::NULL {
                    continue;
                }
                for p in 1..=km {
                    let l = band[column + p];
                    band[c * rows + kv + j + p - c] -= l * t;
                }
            }
        }
        let relative = if n == 0 {
            1.0
        } else if scale > 0.0 {
            smallest / scale
        } else {
            0.0
        };
        (
            BandedLu {
                n,
                kl,
                ku,
                band,
                pivots,
            },
            relative,
        )
    }

    /// Solves `A x = b` in place (`b` becomes `x`).
    pub(crate) fn solve_in_place(&self, b: &mut [T]) {
        let (n, kl) = (self.n, self.kl);
        let kv = kl + self.ku;
        let rows = 2 * kl + self.ku + 1;
        // L y = P b
        for j in 0..n {
            let p = self.pivots[j];
            if p != j {
                b.swap(j, p);
            }
            let bj = b[j];
            if bj == T::NULL {
                continue;
            }
            let km = kl.min(n - 1 - j);
            let column = j * rows + kv;
            for q in 1..=km {
                b[j + q] -= self.band[column + q] * bj;
            }
        }
        // U x = y
        for j in (0..n).rev() {
            let column = j * rows;
            let xj = b[j] / self.band[column + kv];
            b[j] = xj;
            if xj == T::NULL {
                continue;
            }
            let top = j.saturating_sub(kv);
            for (i, bi) in b.iter_mut().enumerate().take(j).skip(top) {
                *bi -= self.band[column + kv + i - j] * xj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Complex, DMatrix, DVector};

    fn random(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// The bandwidths by the definition: every entry read.
    fn bandwidths_by_definition(matrices: &[DMatrix<f64>]) -> (usize, usize) {
        let (mut kl, mut ku) = (0, 0);
        for m in matrices {
            for j in 0..m.ncols() {
                for i in 0..m.nrows() {
                    if m[(i, j)] != 0.0 {
                        if i > j {
                            kl = kl.max(i - j);
                        } else {
                            ku = ku.max(j - i);
                        }
                    }
                }
            }
        }
        (kl, ku)
    }

    #[test]
    fn bandwidths_read_the_pattern_of_scattered_entries() {
        let mut seed = 0x9E37_79B9_7F4A_7C15;
        for n in [0, 1, 2, 15, 16, 17, 33, 70] {
            for _ in 0..20 {
                // A few entries anywhere (a NaN among them counts as nonzero), in two matrices.
                let scattered = |seed: &mut u64| {
                    let mut m = DMatrix::zeros(n, n);
                    for _ in 0..3 {
                        if n > 0 {
                            let i = ((random(seed) + 0.5) * n as f64) as usize % n;
                            let j = ((random(seed) + 0.5) * n as f64) as usize % n;
                            m[(i, j)] = if random(seed) > 0.4 {
                                f64::NAN
                            } else {
                                random(seed)
                            };
                        }
                    }
                    m
                };
                let pair = [scattered(&mut seed), scattered(&mut seed)];
                assert_eq!(
                    bandwidths(n, pair.iter()),
                    bandwidths_by_definition(&pair),
                    "n = {n}: {pair:?}"
                );
            }
        }
    }

    #[test]
    fn solves_banded_systems_like_a_dense_solve() {
        let mut seed = 0x2545_F491_4F6C_DD1D;
        for (n, kl, ku) in [
            (1, 0, 0),
            (7, 1, 1),
            (20, 3, 2),
            (30, 0, 4),
            (25, 5, 0),
            (12, 11, 11),
        ] {
            // Small diagonal: the pivoting is exercised.
            let a = DMatrix::from_fn(n, n, |i, j| {
                let inside = i <= j + kl && j <= i + ku;
                if inside {
                    random(&mut seed) + if i == j { 0.01 } else { 0.0 }
                } else {
                    0.0
                }
            });
            assert_eq!(
                bandwidths(n, [&a]),
                (kl.min(n - 1), ku.min(n - 1)),
                "n = {n}"
            );
            let b = DVector::from_fn(n, |_, _| random(&mut seed));
            let expected = a
                .clone()
                .lu()
                .solve(&b)
                .unwrap_or_else(|| panic!("singular"));
            let (lu, relative) = BandedLu::<f64>::factor(n, kl, ku, |i, j| a[(i, j)]);
            assert!(relative > 0.0);
            let mut x = b.as_slice().to_vec();
            lu.solve_in_place(&mut x);
            let gap = x
                .iter()
                .zip(expected.iter())
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(gap <= 1e-10 * expected.amax(), "n = {n}: {gap:e}");
            // The same in complex arithmetic, with a complex shift on the diagonal.
            let s = Complex::new(0.3, -0.7);
            let (lu, _) = BandedLu::<Complex<f64>>::factor(n, kl, ku, |i, j| {
                Complex::new(a[(i, j)], 0.0) + if i == j { s } else { Complex::new(0.0, 0.0) }
            });
            let ac = DMatrix::from_fn(n, n, |i, j| {
                Complex::new(a[(i, j)], 0.0) + if i == j { s } else { Complex::new(0.0, 0.0) }
            });
            let bc = b.map(|v| Complex::new(v, -v));
            let expected = ac.lu().solve(&bc).unwrap_or_else(|| panic!("singular"));
            let mut x = bc.as_slice().to_vec();
            lu.solve_in_place(&mut x);
            let gap = x
                .iter()
                .zip(expected.iter())
                .map(|(p, q)| (p - q).norm())
                .fold(0.0, f64::max);
            assert!(gap <= 1e-10 * expected.camax(), "complex n = {n}: {gap:e}");
        }
    }

    #[test]
    fn reports_an_exactly_singular_matrix() {
        let (_, relative) =
            BandedLu::<f64>::factor(3, 1, 1, |i, j| if i == j && i != 1 { 1.0 } else { 0.0 });
        assert!(relative <= 0.0, "{relative}");
    }
}
