//! Exact discretization of the state space `ẋ = A x + B u`, x = [q; q̇], for any damping
//! (gyroscopic and circulatory included).
//!
//! Over one step h with the input held (zero-order hold, `u = u_k`) or interpolated linearly
//! (first-order hold, `u = u_k + (s/h)(u_{k+1} − u_k)`), the solution is exactly
//!
//! ```text
//! x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1},   Φ = e^{A h},
//! Γ₀ = Γ_u − Γ_w / h,  Γ₁ = Γ_w / h,  Γ_u = ∫₀ʰ e^{A(h−s)} B ds,  Γ_w = ∫₀ʰ e^{A(h−s)} B s ds
//! ```
//!
//! (for ZOH, Γ₀ = Γ_u and Γ₁ = 0). All blocks come from one exponential of the augmented matrix
//!
//! ```text
//! exp( [[A, B, 0], [0, 0, I], [0, 0, 0]] h ) = [[Φ, Γ_u, Γ_w], [0, I, h I], [0, 0, I]].
//! ```
//!
//! [`ModalStepper`] does the same in the complex modal coordinates `z = Yᵀ x` of a
//! diagonalizable `A = X Λ Yᵀ`, where each step costs O(n) instead of O(n²).

use super::expm::expm;
use super::linear_ode::check_len;
use super::types::TimeResponse;
use crate::{Error, LinearModel};
use nalgebra::{Complex, DMatrix, DVector};

/// How the input varies between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hold {
    /// Zero-order hold: `u(t) = u_k` on `[t_k, t_{k+1})`.
    Zero,
    /// First-order hold: `u` linear between `u_k` and `u_{k+1}` (exact for piecewise-linear
    /// inputs whose kinks are on the grid). The default.
    #[default]
    First,
}

/// The state matrices `(A, B)` of [`LinearModel::state_space`], x = [q; q̇].
///
/// # Errors
/// Those of [`LinearModel::state_space`].
pub fn state_space(model: &LinearModel) -> Result<(DMatrix<f64>, DMatrix<f64>), Error> {
    let ss = model.state_space()?;
    Ok((ss.a().clone(), ss.b().clone()))
}

/// The exact one-step map `x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1}` for a step h.
#[derive(Debug, Clone, PartialEq)]
pub struct Discretization {
    /// The step h.
    pub step: f64,
    /// The hold the input matrices assume.
    pub hold: Hold,
    /// `Φ = e^{A h}`.
    pub transition: DMatrix<f64>,
    /// `Γ₀`, which multiplies `u_k`.
    pub input_current: DMatrix<f64>,
    /// `Γ₁`, which multiplies `u_{k+1}` (zero for a zero-order hold).
    pub input_next: DMatrix<f64>,
}

impl Discretization {
    /// One step: `Φ x + Γ₀ u_k + Γ₁ u_next`.
    pub fn step(
        &self,
        x: &DVector<f64>,
        u_k: &DVector<f64>,
        u_next: &DVector<f64>,
    ) -> DVector<f64> {
        let mut next = &self.transition * x;
        if u_k.len() > 0 {
            next.gemv(1.0, &self.input_current, u_k, 1.0);
            if self.hold == Hold::First {
                next.gemv(1.0, &self.input_next, u_next, 1.0);
            }
        }
        next
    }
}

/// Discretizes `ẋ = A x + B u` exactly for the step h by one augmented matrix exponential.
///
/// # Errors
/// [`Error::NotSquare`] / [`Error::DimensionMismatch`] for inconsistent A and B,
/// [`Error::InvalidTimeGrid`] for a step that is not finite and positive,
/// [`Error::NonFinite`] for non-finite entries.
pub fn discretize(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    h: f64,
    hold: Hold,
) -> Result<Discretization, Error> {
    let m = a.nrows();
    if a.ncols() != m {
        return Err(Error::NotSquare {
            matrix: "state",
            rows: m,
            cols: a.ncols(),
        });
    }
    if b.nrows() != m {
        return Err(Error::DimensionMismatch {
            matrix: "state input matrix",
            expected: (m, b.ncols()),
            found: b.shape(),
        });
    }
    check_step(h)?;
    let r = b.ncols();
    let size = match hold {
        Hold::Zero => m + r,
        Hold::First => m + 2 * r,
    };
    let mut aug = DMatrix::zeros(size, size);
    aug.view_mut((0, 0), (m, m)).copy_from(&(a * h));
    aug.view_mut((0, m), (m, r)).copy_from(&(b * h));
    if hold == Hold::First {
        aug.view_mut((m, m + r), (r, r)).fill_with_identity();
        aug.view_mut((m, m + r), (r, r)).scale_mut(h);
    }
    let e = expm(&aug)?;
    let transition = e.view((0, 0), (m, m)).into_owned();
    let gamma_u = e.view((0, m), (m, r)).into_owned();
    let (input_current, input_next) = match hold {
        Hold::Zero => (gamma_u, DMatrix::zeros(m, r)),
        Hold::First => {
            // The (x, w) block of the exponential is Γ_w = ∫₀ʰ e^{A(h−s)} B s ds.
            let gamma_w_over_h = e.view((0, m + r), (m, r)).into_owned() / h;
            (&gamma_u - &gamma_w_over_h, gamma_w_over_h)
        }
    };
    Ok(Discretization {
        step: h,
        hold,
        transition,
        input_current,
        input_next,
    })
}

fn check_step(h: f64) -> Result<(), Error> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidTimeGrid {
            reason: format!("the step must be finite and positive, but it is {h}"),
        })
    }
}

/// Simulates `M q̈ + (C + G) q̇ + (K + H) q = B u(t)` exactly on the grid `t_k = k h`,
/// k = 0…steps, from `q(0) = q0`, `q̇(0) = dq0`, with `input(t, u)` sampled at the grid points
/// and held as `hold` says in between. Returns the state at every grid point.
///
/// # Errors
/// [`Error::DimensionMismatch`] for initial conditions of the wrong length, and the errors of
/// [`state_space`] and [`discretize`].
pub fn simulate_exact<U>(
    model: &LinearModel,
    q0: &[f64],
    dq0: &[f64],
    h: f64,
    steps: usize,
    hold: Hold,
    mut input: U,
) -> Result<TimeResponse, Error>
where
    U: FnMut(f64, &mut [f64]),
{
    let n = model.dof();
    check_len("initial displacement", q0, n)?;
    check_len("initial velocity", dq0, n)?;
    let (a, b) = state_space(model)?;
    let d = discretize(&a, &b, h, hold)?;
    let r = b.ncols();
    let mut x = DVector::from_iterator(2 * n, q0.iter().chain(dq0).copied());
    let mut u_k = DVector::zeros(r);
    let mut u_next = DVector::zeros(r);
    input(0.0, u_k.as_mut_slice());
    let mut out = TimeResponse {
        coordinates: model.coordinates().to_vec(),
        times: Vec::with_capacity(steps + 1),
        displacements: Vec::with_capacity(steps + 1),
        velocities: Vec::with_capacity(steps + 1),
        modal: None,
    };
    let push = |out: &mut TimeResponse, t: f64, x: &DVector<f64>| {
        out.times.push(t);
        out.displacements.push(x.as_slice()[..n].to_vec());
        out.velocities.push(x.as_slice()[n..].to_vec());
    };
    push(&mut out, 0.0, &x);
    for k in 0..steps {
        let t_next = (k + 1) as f64 * h;
        input(t_next, u_next.as_mut_slice());
        x = d.step(&x, &u_k, &u_next);
        if let Some(component) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteState {
                t: t_next,
                component,
            });
        }
        push(&mut out, t_next, &x);
        std::mem::swap(&mut u_k, &mut u_next);
    }
    Ok(out)
}

/// Exact stepping in the modal coordinates of a diagonalizable state matrix: with
/// `A = X Λ Yᵀ` (`Yᵀ X = I`) and `z = Yᵀ x`, each mode advances independently,
///
/// ```text
/// z_{k+1} = e^{λh} z_k + (g_u(λ) − g_w(λ)/h) β u_k + (g_w(λ)/h) β u_{k+1},   β = Yᵀ B,
/// g_u = (e^{λh} − 1)/λ,   g_w = (e^{λh} − 1 − λh)/λ²
/// ```
///
/// (series for small |λh|), so a step costs O(n·r) for r inputs; the physical state `x = X z`
/// is formed only when asked for.
#[derive(Debug, Clone)]
pub struct ModalStepper {
    step: f64,
    hold: Hold,
    eigenvalues: Vec<Complex<f64>>,
    right: DMatrix<Complex<f64>>,
    left: DMatrix<Complex<f64>>,
    /// `β = Yᵀ B` (2n × r), row-major.
    beta: Vec<Complex<f64>>,
    inputs: usize,
    decay: Vec<Complex<f64>>,
    gain_current: Vec<Complex<f64>>,
    gain_next: Vec<Complex<f64>>,
    state: Vec<Complex<f64>>,
}

impl ModalStepper {
    /// Diagonalizes the state matrix of `model` by its complex modes
    /// ([`LinearModel::complex_modes`], `A = X Λ Yᵀ`, `Yᵀ X = I`) and prepares the per-mode
    /// step factors.
    ///
    /// # Errors
    /// [`Error::DefectiveStateMatrix`] for a defective state matrix (an undamped rigid-body
    /// mode, a critically damped mode: use [`simulate_exact`], which has no such limit), and
    /// the other errors of [`LinearModel::complex_modes`].
    pub fn new(model: &LinearModel, h: f64, hold: Hold) -> Result<Self, Error> {
        check_step(h)?;
        let ss = model.state_space()?;
        let b = ss.b();
        let modes = ss.complex_modes()?;
        let eigenvalues: Vec<Complex<f64>> = modes.eigenvalues().iter().copied().collect();
        let right = modes.right_eigenvectors().clone();
        let left = modes.left_eigenvectors().clone();
        let m = eigenvalues.len();
        let bc = b.map(|v| Complex::new(v, 0.0));
        let beta_m = left.transpose() * bc;
        let r = b.ncols();
        let beta = beta_m.transpose().as_slice().to_vec();
        let mut decay = Vec::with_capacity(m);
        let mut gain_current = Vec::with_capacity(m);
        let mut gain_next = Vec::with_capacity(m);
        for &lambda in &eigenvalues {
            let (e, gu, gw) = step_integrals(lambda, h);
            decay.push(e);
            match hold {
                Hold::Zero => {
                    gain_current.push(gu);
                    gain_next.push(Complex::new(0.0, 0.0));
                }
                Hold::First => {
                    gain_current.push(gu - gw / h);
                    gain_next.push(gw / h);
                }
            }
        }
        Ok(ModalStepper {
            step: h,
            hold,
            eigenvalues,
            right,
            left,
            beta,
            inputs: r,
            decay,
            gain_current,
            gain_next,
            state: vec![Complex::new(0.0, 0.0); m],
        })
    }

    /// The step h.
    pub fn step_size(&self) -> f64 {
        self.step
    }
    /// The eigenvalues λ of the state matrix, in the solver's order.
    pub fn eigenvalues(&self) -> &[Complex<f64>] {
        &self.eigenvalues
    }
    /// Sets the physical state `x = [q; q̇]`: `z = Yᵀ x`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a state of the wrong length.
    pub fn set_state(&mut self, x: &[f64]) -> Result<(), Error> {
        let m = self.state.len();
        check_len("state", x, m)?;
        let xc = DVector::from_iterator(m, x.iter().map(|v| Complex::new(*v, 0.0)));
        let z = self.left.transpose() * xc;
        self.state.copy_from_slice(z.as_slice());
        Ok(())
    }
    /// The modal state z.
    pub fn modal_state(&self) -> &[Complex<f64>] {
        &self.state
    }
    /// The physical state `x = Re(X z)` (O(n²)).
    pub fn physical_state(&self) -> Vec<f64> {
        let m = self.state.len();
        let mut x = vec![0.0; m];
        for (j, zj) in self.state.iter().enumerate() {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi += (self.right[(i, j)] * zj).re;
            }
        }
        x
    }
    /// State component `i` of the physical state, `Re(Σ_j X_ij z_j)` (O(n): for a few outputs
    /// per step without forming the whole state).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] when `i` is not below the state dimension 2n.
    pub fn state_component(&self, i: usize) -> Result<f64, Error> {
        let m = self.state.len();
        if i >= m {
            return Err(Error::DimensionMismatch {
                matrix: "state component index",
                expected: (m, 1),
                found: (i + 1, 1),
            });
        }
        Ok(self
            .state
            .iter()
            .enumerate()
            .map(|(j, z)| (self.right[(i, j)] * z).re)
            .sum())
    }
    /// Advances one step with the inputs `u_k` at the start and `u_next` at the end of the step
    /// (`u_next` is ignored under a zero-order hold). Costs O(n·r).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for inputs of the wrong length.
    pub fn advance(&mut self, u_k: &[f64], u_next: &[f64]) -> Result<(), Error> {
        check_len("input vector u_k", u_k, self.inputs)?;
        if self.hold == Hold::First {
            check_len("input vector u_next", u_next, self.inputs)?;
        }
        let r = self.inputs;
        for (i, z) in self.state.iter_mut().enumerate() {
            let row = &self.beta[i * r..(i + 1) * r];
            let mut f0 = Complex::new(0.0, 0.0);
            let mut f1 = Complex::new(0.0, 0.0);
            for (j, b) in row.iter().enumerate() {
                f0 += b * u_k[j];
                if self.hold == Hold::First {
                    f1 += b * u_next[j];
                }
            }
            *z = self.decay[i] * *z + self.gain_current[i] * f0 + self.gain_next[i] * f1;
        }
        Ok(())
    }
}

/// `(e^{λh}, ∫₀ʰ e^{λ(h−s)} ds, ∫₀ʰ e^{λ(h−s)} s ds)`, by series when |λh| is small.
fn step_integrals(lambda: Complex<f64>, h: f64) -> (Complex<f64>, Complex<f64>, Complex<f64>) {
    let x = lambda * h;
    let e = x.exp();
    if x.norm() < 1e-3 {
        // (e^x − 1)/x = Σ x^k/(k+1)!,  (e^x − 1 − x)/x² = Σ x^k/(k+2)!
        let mut g1 = Complex::new(0.0, 0.0);
        let mut g2 = Complex::new(0.0, 0.0);
        let mut term = Complex::new(1.0, 0.0);
        let mut fact1 = 1.0;
        let mut fact2 = 2.0;
        for k in 0..8 {
            g1 += term / fact1;
            g2 += term / fact2;
            term *= x;
            fact1 *= (k + 2) as f64;
            fact2 *= (k + 3) as f64;
        }
        (e, g1 * h, g2 * h * h)
    } else {
        let gu = (e - 1.0) / lambda;
        let gw = (e - 1.0 - x) / (lambda * lambda);
        (e, gu, gw)
    }
}
