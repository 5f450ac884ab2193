//! The numeric side of the nonlinear equations `M(q) q̈ = f(q, q̇, u, t)`: the linear solve
//! each acceleration needs (Cholesky, falling back to LU), input checks, operating points and the
//! Newton iteration for `equilibrium(solve(...))`.

use crate::{Error, LinearModel};
use nalgebra::{DMatrix, DVector};

/// Relative pivot below which the mass matrix counts as singular: `pivot ≤ ε·n·max|M_ii|`.
pub const SINGULAR_PIVOT: f64 = f64::EPSILON;

/// Whether every value is finite, without a branch per value: `Σ 0·x` is 0 when every `x` is
/// finite and NaN as soon as one is NaN or infinite. The generated code tests this first and
/// calls the checks that name the value at fault only when it fails.
#[inline]
pub fn all_finite(values: &[f64]) -> bool {
    values
        .iter()
        .fold(0.0f64, |acc, &x| acc + x * 0.0)
        .is_finite()
}

/// Every entry of `values` finite and `values.len() == names.len()`; errors name the entry
/// (`what` is `"coordinate"`, `"velocity"` or `"input"`).
#[inline]
pub fn check_vector(what: &'static str, names: &[&str], values: &[f64]) -> Result<(), Error> {
    if values.len() != names.len() {
        return Err(Error::DimensionMismatch {
            matrix: match what {
                "coordinate" => "coordinate vector q",
                "velocity" => "velocity vector q̇",
                _ => "input vector u",
            },
            expected: (names.len(), 1),
            found: (values.len(), 1),
        });
    }
    for (name, &v) in names.iter().zip(values) {
        if !v.is_finite() {
            return Err(Error::NonFiniteValue {
                name: format!("{what} `{name}`"),
                value: v,
            });
        }
    }
    Ok(())
}

/// A finite time, or an error.
#[inline]
pub fn check_time(t: f64) -> Result<(), Error> {
    if t.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFiniteValue {
            name: "time `t`".to_string(),
            value: t,
        })
    }
}

/// Solves `M x = b` in place (`rhs` becomes x) for the symmetric `mass` (row-major n × n, both
/// triangles filled), without allocating: Cholesky `M = L Lᵀ` first; if a pivot is not
/// positive, Gaussian elimination with partial pivoting on the matrix restored from its upper
/// triangle and `diagonal` (scratch of length n). A pivot `≤ SINGULAR_PIVOT·n·max|M_ii|` in both
/// is a singular mass matrix, named by its coordinate.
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
/// [`solve_mass`] for a size known at compile time (the generated code's): `M x = b` with `M`
/// symmetric (both triangles filled), Cholesky first, Gaussian elimination with partial pivoting
/// if a pivot is not positive, on stack arrays — no allocation. `rhs` becomes x.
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

/// The model linearized at an operating point `(q, q̇ = 0, u)` — not necessarily an
/// equilibrium — with the generalized force left there.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// The configuration q.
    pub configuration: DVector<f64>,
    /// The inputs u.
    pub inputs: DVector<f64>,
    /// `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu + r` about the point.
    pub model: LinearModel,
    /// The residual generalized force `r = f(q, 0, u, 0)` (zero at an equilibrium).
    pub residual: DVector<f64>,
    /// The size of the terms making up each residual.
    pub residual_scale: DVector<f64>,
}

/// Builds the [`LinearModel`] of an operating point from a flat tape output laid out as
/// residuals (n), scales (n), then `entries`.
pub fn assemble_operating_point(
    values: &[f64],
    entries: &[(crate::lagrange::program::MatrixKind, usize, usize)],
    coordinates: &[&str],
    inputs: &[&str],
    q: &[f64],
    u: &[f64],
) -> Result<OperatingPoint, Error> {
    use crate::lagrange::program::MatrixKind;
    let n = coordinates.len();
    let r = inputs.len();
    let mut m: Vec<DMatrix<f64>> = MatrixKind::ALL
        .iter()
        .map(|k| match k {
            MatrixKind::Input => DMatrix::zeros(n, r),
            _ => DMatrix::zeros(n, n),
        })
        .collect();
    let (head, tail) = values.split_at(2 * n.min(values.len() / 2));
    for (&(kind, i, j), &v) in entries.iter().zip(tail) {
        if let Some(slot) = m.get_mut(kind.index())
            && i < slot.nrows()
            && j < slot.ncols()
        {
            slot[(i, j)] = v;
        }
    }
    let mut it = m.into_iter();
    let mut next = || it.next().unwrap_or_else(|| DMatrix::zeros(0, 0));
    let (mass, c, g, k, h, b) = (next(), next(), next(), next(), next(), next());
    let model = LinearModel::builder(mass, k)
        .damping(c)
        .gyroscopic(g)
        .circulatory(h)
        .input_matrix(b)
        .coordinates(coordinates.iter().copied())
        .inputs(inputs.iter().copied())
        .build()?;
    Ok(OperatingPoint {
        configuration: DVector::from_column_slice(q),
        inputs: DVector::from_column_slice(u),
        model,
        residual: DVector::from_iterator(n, head.iter().take(n).copied()),
        residual_scale: DVector::from_iterator(n, head.iter().skip(n).take(n).copied()),
    })
}

/// Iterations Newton's method may take.
pub const NEWTON_MAX_ITERATIONS: usize = 100;
/// Newton converges when `|f_i| ≤ NEWTON_TOLERANCE · s_i` for every coordinate (s_i the size
/// of the terms of f_i there).
pub const NEWTON_TOLERANCE: f64 = 1e-12;

/// Newton's method with a backtracking line search for the static equilibrium
/// `f(q, 0, 0, 0) = 0`: each step solves `(K + H)(q) δ = f(q)` (the Jacobian is `−(K + H)`),
/// then halves δ until `‖f‖` decreases. `point(q)` evaluates the residual, its scale and the
/// matrices at q.
pub fn newton_equilibrium(
    guess: &[f64],
    mut point: impl FnMut(&[f64]) -> Result<OperatingPoint, Error>,
) -> Result<DVector<f64>, Error> {
    let mut q = DVector::from_column_slice(guess);
    let mut p = point(q.as_slice())?;
    let converged = |p: &OperatingPoint| {
        p.residual
            .iter()
            .zip(p.residual_scale.iter())
            .all(|(r, s)| r.abs() <= NEWTON_TOLERANCE * s.max(f64::MIN_POSITIVE))
    };
    for iteration in 0..NEWTON_MAX_ITERATIONS {
        if converged(&p) {
            return Ok(q);
        }
        let jacobian = p.model.displacement_matrix();
        let Some(step) = jacobian.clone().lu().solve(&p.residual) else {
            return Err(Error::NoConvergence {
                method: "Newton's method for the equilibrium (singular stiffness)",
                iterations: iteration,
                residual: p.residual.norm(),
            });
        };
        let norm = p.residual.norm();
        let mut alpha = 1.0;
        loop {
            let trial = &q + &step * alpha;
            match point(trial.as_slice()) {
                Ok(tp)
                    if tp.residual.iter().all(|v| v.is_finite()) && tp.residual.norm() < norm =>
                {
                    q = trial;
                    p = tp;
                    break;
                }
                _ if alpha > 1e-10 => alpha *= 0.5,
                _ => {
                    if step.norm() <= 1e-14 * (1.0 + q.norm()) {
                        return Ok(q);
                    }
                    return Err(Error::NoConvergence {
                        method: "Newton's method for the equilibrium (line search failed)",
                        iterations: iteration + 1,
                        residual: norm,
                    });
                }
            }
        }
    }
    if converged(&p) {
        return Ok(q);
    }
    Err(Error::NoConvergence {
        method: "Newton's method for the equilibrium",
        iterations: NEWTON_MAX_ITERATIONS,
        residual: p.residual.norm(),
    })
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
