//! The matrix exponential `e^{A} = Σ Aᵏ/k!` by scaling and squaring with the [13/13] Padé
//! approximant (Higham, "The scaling and squaring method for the matrix exponential
//! revisited", SIAM J. Matrix Anal. Appl. 26, 2005):
//!
//! ```text
//! e^{A} = (r₁₃(A / 2ˢ))^(2ˢ),  r₁₃(X) = (V − U)⁻¹ (V + U),  s = max(0, ⌈log₂(‖A‖₁ / θ₁₃)⌉)
//! ```

use crate::Error;
use crate::numeric::linalg::Lu;
use nalgebra::DMatrix;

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
/// Largest ‖A‖₁ for which r₁₃ is accurate to unit roundoff without scaling.
const THETA13: f64 = 5.371920351148152;

/// `e^{A}` of a square matrix.
///
/// ```
/// use eom_core::numeric::expm;
/// use nalgebra::dmatrix;
/// // The generator of rotations: e^{A} = [[cos 1, sin 1], [−sin 1, cos 1]].
/// let e = expm(&dmatrix![0.0, 1.0; -1.0, 0.0])?;
/// assert!((e[(0, 1)] - 1f64.sin()).abs() < 1e-15);
/// # Ok::<(), eom_core::Error>(())
/// ```
///
/// # Errors
/// [`Error::NotSquare`] for a non-square matrix, [`Error::NonFinite`] for a NaN or infinite entry.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::NotSquare {
            matrix: "exponentiated",
            rows: n,
            cols: a.ncols(),
        });
    }
    for ((row, col), v) in a
        .iter()
        .enumerate()
        .map(|(k, v)| ((k % n.max(1), k / n.max(1)), v))
    {
        if !v.is_finite() {
            return Err(Error::NonFinite {
                matrix: "exponentiated matrix",
                row,
                col,
                value: *v,
            });
        }
    }
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let norm1 = (0..n)
        .map(|j| a.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = if norm1 > THETA13 {
        (norm1 / THETA13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    let x = a * 2f64.powi(-s);
    let b = PADE13;
    let id = DMatrix::<f64>::identity(n, n);
    let x2 = &x * &x;
    let x4 = &x2 * &x2;
    let x6 = &x4 * &x2;
    let u_inner = &x6 * (&x6 * b[13] + &x4 * b[11] + &x2 * b[9])
        + &x6 * b[7]
        + &x4 * b[5]
        + &x2 * b[3]
        + &id * b[1];
    let u = &x * u_inner;
    let v = &x6 * (&x6 * b[12] + &x4 * b[10] + &x2 * b[8])
        + &x6 * b[6]
        + &x4 * b[4]
        + &x2 * b[2]
        + &id * b[0];
    let lu = Lu::factor(&(&v - &u));
    if lu.pivot_ratio() <= 0.0 {
        return Err(Error::NoConvergence {
            method: "Padé approximant of the matrix exponential (singular denominator)",
            iterations: 0,
            residual: f64::NAN,
        });
    }
    let mut r = lu.solve(&(&v + &u));
    for _ in 0..s {
        r = &r * &r;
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
}
