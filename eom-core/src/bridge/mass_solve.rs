//! The linear solve of each acceleration, `M(q) q̈ = f`: Cholesky, falling back to Gaussian
//! elimination with partial pivoting when M(q) is not positive definite; a singular M(q) is an
//! error naming its coordinate.

use crate::Error;

/// Relative pivot below which the mass matrix counts as singular: `pivot ≤ ε·n·max|M_ii|`.
pub const SINGULAR_PIVOT: f64 = f64::EPSILON;
/// Solves `M x = b` in place (`rhs` becomes x) for the symmetric `mass` (row-major n × n, both
/// triangles filled), without allocating: Cholesky `M = L Lᵀ` first; if a pivot is not
/// positive, Gaussian elimination with partial pivoting on the matrix restored from its upper
/// triangle and `diagonal` (scratch of length n). A pivot `≤ SINGULAR_PIVOT·n·max|M_ii|` in both
/// is a singular mass matrix, named by its coordinate.
///
/// # Errors
/// [`Error::SingularMassMatrix`] naming the coordinate of the failing pivot;
/// [`Error::DimensionMismatch`] when the slices do not fit together.
pub fn solve_mass(
    mass: &mut [f64],
    rhs: &mut [f64],
    diagonal: &mut [f64],
    coordinates: &[&str],
    q: &[f64],
) -> Result<(), Error> {
    let n = rhs.len();
    if mass.len() != n * n || diagonal.len() != n {
        return Err(Error::DimensionMismatch {
            matrix: "mass matrix",
            expected: (n, n),
            found: (mass.len() / n.max(1), n),
        });
    }
    let mut scale = 0.0f64;
    for i in 0..n {
        diagonal[i] = mass[i * n + i];
        scale = scale.max(diagonal[i].abs());
    }
    let threshold = SINGULAR_PIVOT * n as f64 * scale;
    let singular = |j: usize| Error::SingularMassMatrix {
        coordinate: coordinates
            .get(j)
            .map_or_else(|| format!("q{}", j + 1), |c| (*c).to_string()),
        configuration: q.to_vec(),
    };
    // Cholesky into the lower triangle (the strict upper triangle keeps M).
    let mut cholesky_ok = true;
    'factor: for j in 0..n {
        let mut d = diagonal[j];
        for k in 0..j {
            d -= mass[j * n + k] * mass[j * n + k];
        }
        if d.is_nan() || d <= threshold {
            cholesky_ok = false;
            break 'factor;
        }
        let d = d.sqrt();
        mass[j * n + j] = d;
        for i in (j + 1)..n {
            let mut s = mass[j * n + i]; // M_ij from the upper triangle
            for k in 0..j {
                s -= mass[i * n + k] * mass[j * n + k];
            }
            mass[i * n + j] = s / d;
        }
    }
    if cholesky_ok {
        for i in 0..n {
            let mut s = rhs[i];
            for k in 0..i {
                s -= mass[i * n + k] * rhs[k];
            }
            rhs[i] = s / mass[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = rhs[i];
            for k in (i + 1)..n {
                s -= mass[k * n + i] * rhs[k];
            }
            rhs[i] = s / mass[i * n + i];
        }
        return Ok(());
    }
    // Restore M from the upper triangle and the saved diagonal, then eliminate with pivoting.
    for i in 0..n {
        mass[i * n + i] = diagonal[i];
        for j in 0..i {
            mass[i * n + j] = mass[j * n + i];
        }
    }
    for col in 0..n {
        let (mut best, mut row) = (0.0f64, col);
        for r in col..n {
            let v = mass[r * n + col].abs();
            if v > best {
                best = v;
                row = r;
            }
        }
        if best.is_nan() || best <= threshold {
            return Err(singular(col));
        }
        if row != col {
            for k in 0..n {
                mass.swap(row * n + k, col * n + k);
            }
            rhs.swap(row, col);
        }
        let pivot = mass[col * n + col];
        for r in (col + 1)..n {
            let factor = mass[r * n + col] / pivot;
            if factor != 0.0 {
                for k in col..n {
                    mass[r * n + k] -= factor * mass[col * n + k];
                }
                rhs[r] -= factor * rhs[col];
            }
        }
    }
    for i in (0..n).rev() {
        let mut s = rhs[i];
        for k in (i + 1)..n {
            s -= mass[i * n + k] * rhs[k];
        }
        rhs[i] = s / mass[i * n + i];
    }
    Ok(())
}

// Dense factorizations read best with explicit indices.
#[allow(clippy::needless_range_loop)]
/// `solve_mass` for a size known at compile time (the generated code's): `M x = b` with `M`
/// symmetric (both triangles filled), Cholesky first, Gaussian elimination with partial pivoting
/// if a pivot is not positive, on stack arrays — no allocation. `rhs` becomes x.
///
/// # Errors
/// [`Error::SingularMassMatrix`] naming the coordinate of the failing pivot.
#[inline]
pub fn solve_mass_array<const N: usize>(
    mass: &[[f64; N]; N],
    rhs: &mut [f64; N],
    coordinates: &[&str],
    q: &[f64],
) -> Result<(), Error> {
    let mut scale = 0.0f64;
    for (i, row) in mass.iter().enumerate() {
        scale = scale.max(row[i].abs());
    }
    let threshold = SINGULAR_PIVOT * N as f64 * scale;
    let mut l = [[0.0f64; N]; N];
    let mut cholesky_ok = true;
    'factor: for j in 0..N {
        let mut d = mass[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d.is_nan() || d <= threshold {
            cholesky_ok = false;
            break 'factor;
        }
        let d = d.sqrt();
        l[j][j] = d;
        for i in (j + 1)..N {
            let mut s = mass[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / d;
        }
    }
    if cholesky_ok {
        for i in 0..N {
            let mut s = rhs[i];
            for k in 0..i {
                s -= l[i][k] * rhs[k];
            }
            rhs[i] = s / l[i][i];
        }
        for i in (0..N).rev() {
            let mut s = rhs[i];
            for k in (i + 1)..N {
                s -= l[k][i] * rhs[k];
            }
            rhs[i] = s / l[i][i];
        }
        return Ok(());
    }
    let mut a = *mass;
    for col in 0..N {
        let (mut best, mut row) = (0.0f64, col);
        for (r, a_r) in a.iter().enumerate().skip(col) {
            if a_r[col].abs() > best {
                best = a_r[col].abs();
                row = r;
            }
        }
        if best.is_nan() || best <= threshold {
            return Err(Error::SingularMassMatrix {
                coordinate: coordinates
                    .get(col)
                    .map_or_else(|| format!("q{}", col + 1), |c| (*c).to_string()),
                configuration: q.to_vec(),
            });
        }
        a.swap(row, col);
        rhs.swap(row, col);
        let pivot = a[col][col];
        for r in (col + 1)..N {
            let factor = a[r][col] / pivot;
            if factor != 0.0 {
                for k in col..N {
                    a[r][k] -= factor * a[col][k];
                }
                rhs[r] -= factor * rhs[col];
            }
        }
    }
    for i in (0..N).rev() {
        let mut s = rhs[i];
        for k in (i + 1)..N {
            s -= a[i][k] * rhs[k];
        }
        rhs[i] = s / a[i][i];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_and_lu_paths_solve_the_same_system() {
        // SPD: Cholesky path.
        let mut m = vec![4.0, 1.0, 1.0, 3.0];
        let mut b = vec![1.0, 2.0];
        solve_mass(&mut m, &mut b, &mut [0.0; 2], &["a", "b"], &[0.0, 0.0])
            .unwrap_or_else(|e| panic!("{e}"));
        let expected = [(3.0 - 2.0) / 11.0, (8.0 - 1.0) / 11.0];
        assert!(
            (b[0] - expected[0]).abs() < 1e-15 && (b[1] - expected[1]).abs() < 1e-15,
            "{b:?}"
        );
        // Symmetric indefinite: Cholesky fails, LU solves.
        let mut m = vec![1.0, 2.0, 2.0, 1.0];
        let mut b = vec![3.0, 3.0];
        solve_mass(&mut m, &mut b, &mut [0.0; 2], &["a", "b"], &[0.0, 0.0])
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(
            (b[0] - 1.0).abs() < 1e-15 && (b[1] - 1.0).abs() < 1e-15,
            "{b:?}"
        );
    }

    #[test]
    fn the_array_solver_agrees_with_the_slice_solver() {
        for m in [[[4.0, 1.0], [1.0, 3.0]], [[1.0, 2.0], [2.0, 1.0]]] {
            let mut x = [1.0, 2.0];
            solve_mass_array(&m, &mut x, &["a", "b"], &[0.0, 0.0])
                .unwrap_or_else(|e| panic!("{e}"));
            let mut flat = vec![m[0][0], m[0][1], m[1][0], m[1][1]];
            let mut y = vec![1.0, 2.0];
            solve_mass(&mut flat, &mut y, &mut [0.0; 2], &["a", "b"], &[0.0, 0.0])
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(
                (x[0] - y[0]).abs() < 1e-15 && (x[1] - y[1]).abs() < 1e-15,
                "{x:?} {y:?}"
            );
        }
        let err = solve_mass_array(
            &[[1.0, 1.0], [1.0, 1.0]],
            &mut [1.0, 2.0],
            &["x", "theta"],
            &[0.5, 0.25],
        );
        assert!(
            matches!(err, Err(Error::SingularMassMatrix { coordinate, .. }) if coordinate == "theta")
        );
    }

    #[test]
    fn singular_mass_names_the_coordinate() {
        let mut m = vec![1.0, 1.0, 1.0, 1.0];
        let mut b = vec![1.0, 2.0];
        let err = solve_mass(&mut m, &mut b, &mut [0.0; 2], &["x", "theta"], &[0.5, 0.25]);
        assert_eq!(
            err,
            Err(Error::SingularMassMatrix {
                coordinate: "theta".to_string(),
                configuration: vec![0.5, 0.25]
            })
        );
    }
}
