//! The matrix exponential `e^{A} = Σ Aᵏ/k!` by balancing and scaling and squaring with Padé
//! approximants, as Al-Mohy & Higham choose them ("A new scaling and squaring algorithm for the
//! matrix exponential", SIAM J. Matrix Anal. Appl. 31, 2009; Higham, SIAM J. Matrix Anal. Appl.
//! 26, 2005):
//!
//! ```text
//! e^{A} = D (r_m(2⁻ˢ B))^(2ˢ) D⁻¹,   B = D⁻¹ A D,   r_m(X) = (V_m − U_m)⁻¹ (V_m + U_m)
//! ```
//!
//! 1. **Balancing**: `D` is a diagonal of powers of two (exact) that makes the off-diagonal row
//!    and column sums of `B` alike (Parlett & Reinsch, LAPACK's `xGEBAL` without permutations).
//!    The state matrix of a stiff oscillator, `[[0, h], [−ω² h, 0]]`, has `‖A‖₁ = ω² h` but its
//!    balanced form `[[0, ω h], [−ω h, 0]]` has `‖B‖₁ = ω h`: far fewer squarings, each of which
//!    doubles the rounding error.
//! 2. **Degree and scaling** from `d_k = ‖Bᵏ‖₁^{1/k}` rather than `‖B‖₁` (which overestimates
//!    the growth of non-normal matrices): the smallest `m ∈ {3, 5, 7, 9}` with
//!    `max(d_{m'}, …) ≤ θ_m`, else `m = 13` and `s = ⌈log₂(min(η₃, η₄)/θ₁₃)⌉`, plus the
//!    correction `ℓ` that guards against overscaling a nearly nilpotent part.
//! 3. `r_m` by one LU solve, `s` squarings, and `D · D⁻¹` back.

use crate::Error;
use crate::numeric::linalg::{self, Lu};
use nalgebra::{DMatrix, DVector};

/// Padé [13/13] coefficients b₀…b₁₃.
const PADE13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
/// Padé [3/3] coefficients.
const PADE3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
/// Padé [5/5] coefficients.
const PADE5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
/// Padé [7/7] coefficients.
const PADE7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
/// Padé [9/9] coefficients.
const PADE9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
/// Largest `η` for which `r_m` is accurate to unit roundoff, m = 3, 5, 7, 9, 13 (Al-Mohy &
/// Higham 2009, Table 3.1).
const THETA3: f64 = 1.495585217958292e-2;
const THETA5: f64 = 2.539_398_330_063_23e-1;
const THETA7: f64 = 9.504178996162932e-1;
const THETA9: f64 = 2.097847961257068;
const THETA13: f64 = 4.25;
/// The unit roundoff u = 2⁻⁵³.
const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// `e^{A}` of a square matrix (balanced, then scaling and squaring with the Padé degree of
/// Al-Mohy & Higham 2009; see the module documentation).
///
/// ```
/// use eom_core::numeric::expm;
/// use nalgebra::dmatrix;
/// // The generator of rotations: e^{A} = [[cos 1, sin 1], [−sin 1, cos 1]].
/// let e = expm(&dmatrix![0.0, 1.0; -1.0, 0.0])?;
/// assert!((e[(0, 1)] - 1f64.sin()).abs() < 1e-15);
/// // A stiff oscillator's step, ω = 1e6, h = 1e-4: still a rotation by ωh = 100 rad.
/// let e = expm(&dmatrix![0.0, 1e-4; -1e8, 0.0])?;
/// assert!((e[(0, 0)] - 100f64.cos()).abs() < 1e-12);
/// # Ok::<(), eom_core::Error>(())
/// ```
///
/// # Errors
/// [`Error::NotSquare`] for a non-square matrix, [`Error::NonFinite`] for a NaN or infinite
/// entry of `A`, or for an exponential that overflows (an entry of `e^{A}` beyond `f64::MAX`).
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::NotSquare {
            matrix: "exponentiated",
            rows: n,
            cols: a.ncols(),
        });
    }
    check_finite("exponentiated matrix", a)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let (b, scale) = balance(a);
    let mut x = scaled_pade(&b)?;
    for j in 0..n {
        for i in 0..n {
            x[(i, j)] *= scale[i] / scale[j];
        }
    }
    check_finite("matrix exponential (overflow)", &x)?;
    Ok(x)
}

/// Every entry finite, or the first that is not.
fn check_finite(matrix: &'static str, a: &DMatrix<f64>) -> Result<(), Error> {
    let n = a.nrows().max(1);
    match a.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(Error::NonFinite {
            matrix,
            row: k % n,
            col: k / n,
            value: a[k],
        }),
    }
}

/// `B = D⁻¹ A D` with `D = diag(scale)` of powers of two that equalize the off-diagonal row and
/// column 1-norms (Parlett & Reinsch's iteration as in LAPACK's `dgebal`, job 'S'). Rows or
/// columns without off-diagonal entries are left alone.
fn balance(a: &DMatrix<f64>) -> (DMatrix<f64>, DVector<f64>) {
    const RADIX: f64 = 2.0;
    let n = a.nrows();
    let mut b = a.clone();
    let mut scale = DVector::from_element(n, 1.0);
    // Each sweep scales by powers of two; a bound on the sweeps keeps the loop finite even if
    // rounding makes a sweep oscillate.
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let column: f64 = (0..n).filter(|&k| k != i).map(|k| b[(k, i)].abs()).sum();
            let row: f64 = (0..n).filter(|&k| k != i).map(|k| b[(i, k)].abs()).sum();
            if column == 0.0 || row == 0.0 {
                continue;
            }
            // Scaling column i by f and row i by 1/f takes (c, r) to (f c, r / f): find the
            // power of two that brings them within a factor RADIX of each other.
            let (mut c, mut r) = (column, row);
            let total = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            while c < g && f < 1e150 {
                f *= RADIX;
                c *= RADIX;
                r /= RADIX;
                g /= RADIX;
            }
            g = c / RADIX;
            while g >= r && f > 1e-150 {
                f /= RADIX;
                c /= RADIX;
                g /= RADIX;
                r *= RADIX;
            }
            // Scale only for a real gain (the 0.95 of LAPACK).
            if c + r < 0.95 * total {
                converged = false;
                scale[i] *= f;
                for k in 0..n {
                    b[(i, k)] /= f;
                    b[(k, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    (b, scale)
}

/// `‖X‖₁`.
fn norm1(x: &DMatrix<f64>) -> f64 {
    linalg::norm1(x)
}

/// `‖ |A|ᵖ ‖₁` by p products of `|A|ᵀ` with the vector of ones (no matrix powers formed).
fn abs_power_norm1(a: &DMatrix<f64>, p: usize) -> f64 {
    let abs_t = a.abs().transpose();
    let mut v = DVector::from_element(a.nrows(), 1.0);
    for _ in 0..p {
        v = &abs_t * v;
    }
    v.amax()
}

/// Al-Mohy & Higham's correction `ℓ(A, m) = max(⌈log₂(α/u) / 2m⌉, 0)` with
/// `α = |c_{2m+1}| ‖|A|^{2m+1}‖₁ / ‖A‖₁` and `|c_{2m+1}| = (m!)² / ((2m)! (2m+1)!)`, the
/// leading coefficient of the backward error of `r_m`.
fn ell(a: &DMatrix<f64>, m: usize) -> i32 {
    let norm = norm1(a);
    if norm == 0.0 {
        return 0;
    }
    let factorial = |k: usize| (1..=k).map(|j| j as f64).product::<f64>();
    let c = factorial(m).powi(2) / (factorial(2 * m) * factorial(2 * m + 1));
    let alpha = c * abs_power_norm1(a, 2 * m + 1) / norm;
    if alpha.is_nan() || alpha <= 0.0 || alpha.is_infinite() {
        return 0;
    }
    ((alpha / UNIT_ROUNDOFF).log2() / (2 * m) as f64)
        .ceil()
        .max(0.0) as i32
}

/// `e^{B}` for a balanced `B`: Padé degree and scaling by Al-Mohy & Higham 2009 (Algorithm 5.1,
/// with the 1-norms of the powers computed exactly rather than estimated). Should a power
/// overflow (entries near `f64::MAX`), the scaling falls back to the bound `‖B‖₁`, taken in
/// logarithms so that it cannot overflow itself, and the powers are formed after scaling.
fn scaled_pade(b: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    let n = b.nrows();
    // s with ‖2⁻ˢ B‖₁ ≤ θ₁₃, from log₂ ‖B‖₁ ≤ log₂ max|b_ij| + log₂ n: valid for every d_k.
    let largest = b.amax();
    let s_bound = if largest > 0.0 {
        (largest.log2() + (n as f64).log2() - THETA13.log2())
            .ceil()
            .max(0.0) as i32
    } else {
        0
    };
    let b2 = linalg::matmul(b, b);
    let b4 = linalg::matmul(&b2, &b2);
    let b6 = linalg::matmul(&b2, &b4);
    let finite = |m: &DMatrix<f64>| m.iter().all(|x| x.is_finite());
    if !(finite(&b2) && finite(&b4) && finite(&b6)) {
        return pade13_scaled(b, s_bound);
    }
    let d4 = norm1(&b4).powf(0.25);
    let d6 = norm1(&b6).powf(1.0 / 6.0);
    let eta1 = d4.max(d6);
    if eta1 <= THETA3 && ell(b, 3) == 0 {
        return pade(b, &b2, &b4, &b6, &PADE3, 0);
    }
    if eta1 <= THETA5 && ell(b, 5) == 0 {
        return pade(b, &b2, &b4, &b6, &PADE5, 0);
    }
    let b8 = linalg::matmul(&b4, &b4);
    let d8 = norm1(&b8).powf(0.125);
    let eta3 = d6.max(d8);
    if eta3 <= THETA7 && ell(b, 7) == 0 {
        return pade(b, &b2, &b4, &b6, &PADE7, 0);
    }
    if eta3 <= THETA9 && ell(b, 9) == 0 {
        return pade(b, &b2, &b4, &b6, &PADE9, 0);
    }
    let d10 = norm1(&linalg::matmul(&b4, &b6)).powf(0.1);
    let eta5 = eta3.min(d8.max(d10));
    let s = if eta5 > THETA13 {
        ((eta5 / THETA13).log2().ceil() as i32).min(s_bound)
    } else {
        0
    };
    let s = s + ell(&(b * 2f64.powi(-s)), 13).min(MAX_EXTRA_SQUARINGS);
    let scale = |m: &DMatrix<f64>, power: i32| m * 2f64.powi(-power * s);
    pade(
        &scale(b, 1),
        &scale(&b2, 2),
        &scale(&b4, 4),
        &scale(&b6, 6),
        &PADE13,
        s,
    )
}

/// The most squarings `ℓ` may add to the norm-based choice (it adds a few, for nearly nilpotent
/// parts); bounds the arithmetic on `s`.
const MAX_EXTRA_SQUARINGS: i32 = 64;

/// `r₁₃(2⁻ˢ B)^(2ˢ)` with the powers formed from the scaled matrix.
fn pade13_scaled(b: &DMatrix<f64>, s: i32) -> Result<DMatrix<f64>, Error> {
    let x = b * 2f64.powi(-s);
    let x2 = linalg::matmul(&x, &x);
    let x4 = linalg::matmul(&x2, &x2);
    let x6 = linalg::matmul(&x2, &x4);
    pade(&x, &x2, &x4, &x6, &PADE13, s)
}

/// `r_m(X)^(2ˢ)` from `X`, `X²`, `X⁴`, `X⁶`: `U = X Σ_{odd j} b_j X^{j−1}`,
/// `V = Σ_{even j} b_j X^j` (for m = 13 in Higham's nested form), `r_m = (V − U)⁻¹ (V + U)`.
fn pade(
    x: &DMatrix<f64>,
    x2: &DMatrix<f64>,
    x4: &DMatrix<f64>,
    x6: &DMatrix<f64>,
    b: &[f64],
    squarings: i32,
) -> Result<DMatrix<f64>, Error> {
    let n = x.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let (u, v) = if b.len() == 14 {
        let u_inner = linalg::matmul(x6, &(x6 * b[13] + x4 * b[11] + x2 * b[9]))
            + x6 * b[7]
            + x4 * b[5]
            + x2 * b[3]
            + &id * b[1];
        let v = linalg::matmul(x6, &(x6 * b[12] + x4 * b[10] + x2 * b[8]))
            + x6 * b[6]
            + x4 * b[4]
            + x2 * b[2]
            + &id * b[0];
        (linalg::matmul(x, &u_inner), v)
    } else {
        // Powers X⁰, X², X⁴, X⁶, X⁸ as needed by degree m = b.len() − 1 ≤ 9.
        let x8 = (b.len() > 9).then(|| linalg::matmul(x4, x4));
        let even = [Some(&id), Some(x2), Some(x4), Some(x6), x8.as_ref()];
        let mut u_inner = DMatrix::<f64>::zeros(n, n);
        let mut v = DMatrix::<f64>::zeros(n, n);
        for (j, coefficient) in b.iter().enumerate() {
            // X^{2k} with k = j / 2: the odd coefficient b_{2k+1} multiplies it inside U.
            let Some(power) = even[j / 2] else {
                unreachable!("degree {} needs X^{}", b.len() - 1, 2 * (j / 2));
            };
            if j % 2 == 0 {
                v += power * *coefficient;
            } else {
                u_inner += power * *coefficient;
            }
        }
        (linalg::matmul(x, &u_inner), v)
    };
    let lu = Lu::factor(&(&v - &u));
    if lu.pivot_ratio() <= 0.0 {
        return Err(Error::NoConvergence {
            method: "Padé approximant of the matrix exponential (singular denominator)",
            iterations: 0,
            residual: f64::NAN,
        });
    }
    let mut r = lu.solve(&(&v + &u));
    for _ in 0..squarings {
        r = linalg::matmul(&r, &r);
    }
    Ok(r)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn rotation_generator_gives_a_rotation() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]) * 7.5;
        let e = expm(&a).unwrap();
        let (s, c) = 7.5f64.sin_cos();
        let expect = DMatrix::from_row_slice(2, 2, &[c, s, -s, c]);
        assert!((e - expect).amax() < 1e-13);
    }

    #[test]
    fn nilpotent_matrix_is_a_finite_series() {
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 3.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0]);
        let e = expm(&a).unwrap();
        let expect =
            DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0 + 4.0, 0.0, 1.0, 4.0, 0.0, 0.0, 1.0]);
        assert!((e - expect).amax() < 1e-13);
    }

    #[test]
    fn every_pade_degree_matches_the_series() {
        // Diagonal matrices of growing norm pick m = 3, 5, 7, 9 and 13 (with scaling).
        for x in [1e-3, 0.1, 0.7, 1.8, 3.0, 40.0, -40.0] {
            let a = DMatrix::from_diagonal(&DVector::from_vec(vec![x, 0.5 * x]));
            let e = expm(&a).unwrap();
            // e^x has relative condition |x|: allow a few ulps per unit of it.
            let tol = |y: f64| 4.0 * (1.0 + y.abs()) * f64::EPSILON * y.exp();
            let relative = e[(0, 0)] / x.exp() - 1.0;
            assert!((e[(0, 0)] - x.exp()).abs() <= tol(x), "{x}: {relative:e}");
            assert!((e[(1, 1)] - (0.5 * x).exp()).abs() <= tol(0.5 * x));
        }
    }

    #[test]
    fn balancing_is_a_similarity_by_powers_of_two() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 1e6, 0.0, 1e-6, 2.0, 3e5, 0.0, 4e-5, -1.0]);
        let (b, d) = balance(&a);
        for j in 0..3 {
            assert!(d[j].log2().fract().abs() < 1e-15, "{}", d[j]);
            for i in 0..3 {
                assert_eq!(b[(i, j)].to_bits(), (a[(i, j)] * d[j] / d[i]).to_bits());
            }
        }
        assert!(norm1(&b) < 1e-3 * norm1(&a));
    }

    #[test]
    fn an_overflowing_exponential_is_an_error() {
        let err = expm(&DMatrix::from_element(1, 1, 1e3));
        assert!(matches!(err, Err(Error::NonFinite { .. })), "{err:?}");
    }
}
