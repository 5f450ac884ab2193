//! Newmark time stepping of `M q̈ + (C + G) q̇ + (K + H) q = B u(t)`, with the HHT-α variant. The
//! conventions are documented on [`Newmark`].
use super::linear_ode::check_len;
use super::types::TimeResponse;
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::linalg::Lu;
use crate::numeric::modal::MassFactor;
use nalgebra::{DMatrix, DVector};

/// The parameters (α, γ, β) of a Newmark-family scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewmarkScheme {
    /// HHT α (0 for plain Newmark).
    pub alpha: f64,
    /// γ.
    pub gamma: f64,
    /// β.
    pub beta: f64,
}

impl NewmarkScheme {
    /// Average acceleration: γ = 1/2, β = 1/4, α = 0.
    pub fn average_acceleration() -> Self {
        NewmarkScheme {
            alpha: 0.0,
            gamma: 0.5,
            beta: 0.25,
        }
    }
    /// Hilber–Hughes–Taylor α: `γ = (1 − 2α)/2`, `β = (1 − α)²/4`.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] unless α ∈ [−1/3, 0].
    pub fn hht(alpha: f64) -> Result<Self, Error> {
        if !(-1.0 / 3.0..=0.0).contains(&alpha) {
            return Err(Error::InvalidArgument {
                argument: "HHT alpha",
                value: alpha,
                requirement: "in [-1/3, 0]",
            });
        }
        Ok(NewmarkScheme {
            alpha,
            gamma: 0.5 - alpha,
            beta: (1.0 - alpha).powi(2) / 4.0,
        })
    }
}

impl Default for NewmarkScheme {
    fn default() -> Self {
        Self::average_acceleration()
    }
}

/// The Newmark integrator for a linear model and a fixed step.
///
/// Newmark time stepping of `M q̈ + (C + G) q̇ + (K + H) q = B u(t)`, with the HHT-α variant.
///
/// With `D = C + G`, `S = K + H` and `F = B u`, each step of size h solves
///
/// ```text
/// M a₊ + (1 + α)(D v₊ + S d₊) − α (D v + S d) = (1 + α) F₊ − α F,
/// d₊ = d + h v + h² ((1/2 − β) a + β a₊),   v₊ = v + h ((1 − γ) a + γ a₊)
/// ```
///
/// for `a₊` with one LU factorization of `M + (1 + α)(γ h D + β h² S)`, made once. α = 0,
/// γ = 1/2, β = 1/4 is the average-acceleration (trapezoidal) rule: unconditionally stable,
/// second-order, no numerical damping. HHT-α with α ∈ [−1/3, 0] and `γ = (1 − 2α)/2`,
/// `β = (1 − α)²/4` damps the high frequencies while staying second-order.
///
/// ```
/// use eom_core::numeric::{LinearModel, Newmark, NewmarkScheme};
/// use nalgebra::dmatrix;
/// // x'' + x = 0 from x(0) = 1, 1000 steps of 0.01 s: x(10) ≈ cos 10.
/// let model = LinearModel::new(dmatrix![1.0], dmatrix![1.0])?;
/// let r = Newmark::new(NewmarkScheme::hht(-0.05)?)
///     .simulate(&model, &[1.0], &[0.0], 0.01, 1000, |_, _| {})?;
/// assert!((r.displacements[1000][0] - 10f64.cos()).abs() < 1e-3);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct Newmark {
    scheme: NewmarkScheme,
}

impl Newmark {
    /// A Newmark integrator with the given scheme.
    pub fn new(scheme: NewmarkScheme) -> Self {
        Newmark { scheme }
    }

    /// Steps the model on `t_k = k h`, k = 0…steps, from `q(0) = q0`, `q̇(0) = dq0`, with the
    /// inputs `input(t, u)` sampled at the grid points; returns every grid point.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for initial conditions of the wrong length,
    /// [`Error::InvalidTimeGrid`] for a bad step, [`Error::NonFiniteState`] if the state blows
    /// up, [`Error::NotPositiveDefinite`] if M cannot be factored.
    pub fn simulate<U>(
        &self,
        model: &LinearModel,
        q0: &[f64],
        dq0: &[f64],
        h: f64,
        steps: usize,
        mut input: U,
    ) -> Result<TimeResponse, Error>
    where
        U: FnMut(f64, &mut [f64]),
    {
        let n = model.dof();
        check_len("initial displacement", q0, n)?;
        check_len("initial velocity", dq0, n)?;
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::InvalidTimeGrid {
                reason: format!("the step must be finite and positive, but it is {h}"),
            });
        }
        let NewmarkScheme { alpha, gamma, beta } = self.scheme;
        let m = model.mass();
        let dmat = model.velocity_matrix();
        let smat = model.displacement_matrix();
        let b = model.input_matrix();
        let r = b.ncols();
        let effective: DMatrix<f64> =
            m + (&dmat * (gamma * h) + &smat * (beta * h * h)) * (1.0 + alpha);
        let lu = Lu::factor(&effective);
        let relative_pivot = lu.pivot_ratio();
        if relative_pivot <= 0.0 {
            return Err(Error::SingularMatrix {
                matrix: "Newmark effective M + (1 + α)(γh(C + G) + βh²(K + H))",
                relative_pivot,
            });
        }
        let mut u = vec![0.0; r];
        input(0.0, &mut u);
        let mut force = b * DVector::from_column_slice(&u);
        let mut d = DVector::from_column_slice(q0);
        let mut v = DVector::from_column_slice(dq0);
        let initial_force = &force - &dmat * &v - &smat * &d;
        let mut a = DVector::from_column_slice(
            MassFactor::new(model)?
                .solve(&DMatrix::from_column_slice(n, 1, initial_force.as_slice()))
                .as_slice(),
        );
        let mut out = TimeResponse::reserve(model.coordinates().to_vec(), steps.saturating_add(1));
        out.times.push(0.0);
        out.displacements.push(d.as_slice().to_vec());
        out.velocities.push(v.as_slice().to_vec());
        for k in 0..steps {
            let t_next = (k + 1) as f64 * h;
            input(t_next, &mut u);
            let force_next = b * DVector::from_column_slice(&u);
            let d_pred = &d + &v * h + &a * (h * h * (0.5 - beta));
            let v_pred = &v + &a * (h * (1.0 - gamma));
            let rhs = &force_next * (1.0 + alpha)
                - &force * alpha
                - (&dmat * &v_pred + &smat * &d_pred) * (1.0 + alpha)
                + (&dmat * &v + &smat * &d) * alpha;
            let a_next = lu.solve_vector(&rhs);
            d = d_pred + &a_next * (beta * h * h);
            v = v_pred + &a_next * (gamma * h);
            a = a_next;
            force = force_next;
            if let Some(component) = d.iter().chain(v.iter()).position(|x| !x.is_finite()) {
                return Err(Error::NonFiniteState {
                    t: t_next,
                    component,
                });
            }
            out.times.push(t_next);
            out.displacements.push(d.as_slice().to_vec());
            out.velocities.push(v.as_slice().to_vec());
        }
        Ok(out)
    }
}
