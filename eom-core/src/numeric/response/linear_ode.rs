//! A [`LinearModel`] integrated by [`DormandPrince`]: the first-order form
//!
//! ```text
//! q̇ = v,   v̇ = M⁻¹ (B u(t) − (C + G) v − (K + H) q)
//! ```
//!
//! with `M⁻¹` applied once, up front, by a Cholesky factorization.

use super::dopri::DormandPrince;
use super::types::TimeResponse;
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::modal::MassFactor;
use nalgebra::DMatrix;

/// Row-major copies of `M⁻¹(K + H)`, `M⁻¹(C + G)` and `M⁻¹B`, for a tight right-hand side.
pub(crate) struct FirstOrderForm {
    pub n: usize,
    pub r: usize,
    pub stiffness: Vec<f64>,
    pub damping: Vec<f64>,
    pub input: Vec<f64>,
}

impl FirstOrderForm {
    pub(crate) fn new(model: &LinearModel) -> Result<Self, Error> {
        let n = model.dof();
        let chol = MassFactor::new(model)?;
        let row_major = |m: &DMatrix<f64>| -> Vec<f64> { m.transpose().as_slice().to_vec() };
        let stiffness = chol.solve(&model.displacement_matrix());
        let damping = chol.solve(&model.velocity_matrix());
        let input = chol.solve(model.input_matrix());
        Ok(FirstOrderForm {
            n,
            r: model.input_matrix().ncols(),
            stiffness: row_major(&stiffness),
            damping: row_major(&damping),
            input: row_major(&input),
        })
    }

    /// `dx = f(x, u)` for `x = [q; v]`.
    #[inline]
    #[allow(clippy::needless_range_loop)] // row i of three matrices and dv[i] together
    pub(crate) fn eval(&self, x: &[f64], u: &[f64], dx: &mut [f64]) {
        let n = self.n;
        let (q, v) = x.split_at(n);
        let (dq, dv) = dx.split_at_mut(n);
        dq.copy_from_slice(v);
        for i in 0..n {
            let ks = &self.stiffness[i * n..(i + 1) * n];
            let cs = &self.damping[i * n..(i + 1) * n];
            let mut acc = 0.0;
            for j in 0..n {
                acc -= ks[j] * q[j] + cs[j] * v[j];
            }
            let bs = &self.input[i * self.r..(i + 1) * self.r];
            for (b, uj) in bs.iter().zip(u) {
                acc += b * uj;
            }
            dv[i] = acc;
        }
    }
}

/// Checks that a vector has the model's length, naming it otherwise.
pub(crate) fn check_len(name: &'static str, v: &[f64], n: usize) -> Result<(), Error> {
    if v.len() == n {
        Ok(())
    } else {
        Err(Error::DimensionMismatch {
            matrix: name,
            expected: (n, 1),
            found: (v.len(), 1),
        })
    }
}

/// Integrates `M q̈ + (C + G) q̇ + (K + H) q = B u(t)` from `q(t0) = q0`, `q̇(t0) = dq0` to the
/// last of `times` (which must be ordered, starting at or after `t0`) and samples it there;
/// with no times nothing is integrated and the response is empty.
/// `input(t, u)` writes the r inputs at time t.
///
/// ```
/// use eom_core::numeric::{DormandPrince, LinearModel, simulate_dormand_prince};
/// use nalgebra::dmatrix;
/// // x'' + x = 0 from x(0) = 1: x = cos t.
/// let model = LinearModel::new(dmatrix![1.0], dmatrix![1.0])?;
/// let solver = DormandPrince::new().rtol(1e-10).atol(1e-12);
/// let r = simulate_dormand_prince(&model, &solver, &[1.0], &[0.0], |_, _| {}, 0.0, &[2.0])?;
/// assert!((r.displacements[0][0] - 2f64.cos()).abs() < 1e-9);
/// # Ok::<(), eom_core::Error>(())
/// ```
///
/// # Errors
/// [`Error::DimensionMismatch`] when `q0` or `dq0` is not of length n, and every error of
/// [`DormandPrince::solve`].
pub fn simulate_dormand_prince<U>(
    model: &LinearModel,
    solver: &DormandPrince,
    q0: &[f64],
    dq0: &[f64],
    mut input: U,
    t0: f64,
    times: &[f64],
) -> Result<TimeResponse, Error>
where
    U: FnMut(f64, &mut [f64]),
{
    let n = model.dof();
    check_len("initial displacement", q0, n)?;
    check_len("initial velocity", dq0, n)?;
    let form = FirstOrderForm::new(model)?;
    let mut u = vec![0.0; form.r];
    let mut x0 = q0.to_vec();
    x0.extend_from_slice(dq0);
    // No output times: integrate from t0 to t0, i.e. nothing (documented above).
    let t_end = times.last().copied().unwrap_or(t0);
    let sol = solver.solve(
        |t, x, dx| {
            input(t, &mut u);
            form.eval(x, &u, dx);
        },
        t0,
        &x0,
        t_end,
        times,
    )?;
    Ok(TimeResponse {
        coordinates: model.coordinates().to_vec(),
        times: sol.times,
        displacements: sol.states.iter().map(|x| x[..n].to_vec()).collect(),
        velocities: sol.states.iter().map(|x| x[n..].to_vec()).collect(),
        modal: None,
    })
}
