//! Exact discretization of the state space `ẋ = A x + B u`, x = [q; q̇], for any damping
//! (gyroscopic and circulatory included). The conventions are documented on [`Discretization`]
//! and [`ModalStepper`].
use super::expm::expm;
use super::linear_ode::check_len;
use super::types::TimeResponse;
use crate::Error;
use crate::numeric::LinearModel;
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

/// The state matrices `(A, B)` of [`LinearModel::state_space`], x = [q; q̇] (the two
/// [`discretize`] takes).
///
/// # Errors
/// Those of [`LinearModel::state_space`].
pub fn state_space(model: &LinearModel) -> Result<(DMatrix<f64>, DMatrix<f64>), Error> {
    let ss = model.state_space()?;
    Ok((ss.a().clone(), ss.b().clone()))
}

/// The exact one-step map `x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1}` for a step h, from
/// [`discretize`].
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
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] when `x` does not have the state's length or an input
    /// vector the input count.
    pub fn step(
        &self,
        x: &DVector<f64>,
        u_k: &DVector<f64>,
        u_next: &DVector<f64>,
    ) -> Result<DVector<f64>, Error> {
        let (m, r) = self.input_current.shape();
        check_len("state", x.as_slice(), m)?;
        check_len("input vector u_k", u_k.as_slice(), r)?;
        if self.hold == Hold::First {
            check_len("input vector u_next", u_next.as_slice(), r)?;
        }
        let mut next = &self.transition * x;
        if r > 0 {
            next.gemv(1.0, &self.input_current, u_k, 1.0);
            if self.hold == Hold::First {
                next.gemv(1.0, &self.input_next, u_next, 1.0);
            }
        }
        Ok(next)
    }
}

/// Discretizes `ẋ = A x + B u` exactly for the step h by one augmented matrix exponential (see
/// [`ModalStepper`] for the formulas; [`expm`](crate::numeric::expm) balances the matrix first,
/// so that stiff systems, `ω h` in the hundreds or thousands, keep their accuracy).
///
/// ```
/// use eom_core::numeric::{Hold, discretize};
/// use nalgebra::{dmatrix, dvector};
/// // ẍ + x = u as ẋ = A x + B u: Φ = e^{A h} is a rotation by h.
/// let (a, b) = (dmatrix![0.0, 1.0; -1.0, 0.0], dmatrix![0.0; 1.0]);
/// let d = discretize(&a, &b, 0.5, Hold::Zero)?;
/// assert!((d.transition[(0, 0)] - 0.5f64.cos()).abs() < 1e-15);
/// // One step from rest under u = 1: x = 1 − cos h.
/// let x = d.step(&dvector![0.0, 0.0], &dvector![1.0], &dvector![1.0])?;
/// assert!((x[0] - (1.0 - 0.5f64.cos())).abs() < 1e-15);
/// # Ok::<(), eom_core::Error>(())
/// ```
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
/// ```
/// use eom_core::numeric::{Hold, LinearModel, simulate_exact};
/// use nalgebra::dmatrix;
/// // x'' + x = u with u = 1 from rest: x(t) = 1 − cos t, exactly at the grid points.
/// let model = LinearModel::builder(dmatrix![1.0], dmatrix![1.0])
///     .input_matrix(dmatrix![1.0])
///     .build()?;
/// let r = simulate_exact(&model, &[0.0], &[0.0], 0.1, 30, Hold::Zero, |_t, u| u[0] = 1.0)?;
/// assert!((r.displacements[30][0] - (1.0 - 3.0f64.cos())).abs() < 1e-13);
/// # Ok::<(), eom_core::Error>(())
/// ```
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
    let mut out = TimeResponse::reserve(model.coordinates().to_vec(), steps.saturating_add(1));
    let push = |out: &mut TimeResponse, t: f64, x: &DVector<f64>| {
        out.times.push(t);
        out.displacements.push(x.as_slice()[..n].to_vec());
        out.velocities.push(x.as_slice()[n..].to_vec());
    };
    push(&mut out, 0.0, &x);
    for k in 0..steps {
        let t_next = (k + 1) as f64 * h;
        input(t_next, u_next.as_mut_slice());
        x = d.step(&x, &u_k, &u_next)?;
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

/// Exact stepping in modal coordinates, so that a step costs O(n·r) for r inputs instead of the
/// O(n²) of the dense map; the physical state is formed only when asked for.
///
/// Two paths, chosen by [`ModalStepper::new`]:
/// - **real modes**, for proportional damping (G = H = 0, `Uᵀ C U` diagonal, rigid-body modes
///   allowed): each principal coordinate `(η_r, η̇_r)` of `η̈ + c_r η̇ + ω_r² η = u_rᵀ B u`
///   advances by its own exact 2×2 map, `[η; η̇]₊ = Φ_r [η; η̇] + γ₀_r f_r + γ₁_r f_r₊`, with
///   `Φ_r, γ_r` from the augmented exponential of the 2×2 block (no cancellation for slow modes);
/// - **complex modes**, for any other diagonalizable `A = X Λ Yᵀ` (`Yᵀ X = I`), `z = Yᵀ x`:
///
/// ```text
/// z_{k+1} = e^{λh} z_k + (g_u(λ) − g_w(λ)/h) β u_k + (g_w(λ)/h) β u_{k+1},   β = Yᵀ B,
/// g_u = (e^{λh} − 1)/λ,   g_w = (e^{λh} − 1 − λh)/λ²
/// ```
///
/// (series for small |λh|).
///
/// Exact discretization of the state space `ẋ = A x + B u`, x = [q; q̇], for any damping
/// (gyroscopic and circulatory included).
///
/// Over one step h with the input held (zero-order hold, `u = u_k`) or interpolated linearly
/// (first-order hold, `u = u_k + (s/h)(u_{k+1} − u_k)`), the solution is exactly
///
/// ```text
/// x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1},   Φ = e^{A h},
/// Γ₀ = Γ_u − Γ_w / h,  Γ₁ = Γ_w / h,  Γ_u = ∫₀ʰ e^{A(h−s)} B ds,  Γ_w = ∫₀ʰ e^{A(h−s)} B s ds
/// ```
///
/// (for ZOH, Γ₀ = Γ_u and Γ₁ = 0). All blocks come from one exponential of the augmented matrix
///
/// ```text
/// exp( [[A, B, 0], [0, 0, I], [0, 0, 0]] h ) = [[Φ, Γ_u, Γ_w], [0, I, h I], [0, 0, I]].
/// ```
///
/// [`ModalStepper`] does the same in modal coordinates (real modes for proportional damping,
/// complex modes otherwise), where each step costs O(n) instead of O(n²).
///
/// ```
/// use eom_core::numeric::{Hold, LinearModel, ModalStepper};
/// use nalgebra::dmatrix;
/// // x'' + 0.2 x' + x = u, u = 1, from rest; 100 steps of 0.1 s.
/// let model = LinearModel::builder(dmatrix![1.0], dmatrix![1.0])
///     .damping(dmatrix![0.2])
///     .input_matrix(dmatrix![1.0])
///     .build()?;
/// let mut stepper = ModalStepper::new(&model, 0.1, Hold::First)?;
/// assert!(stepper.uses_real_modes());
/// stepper.set_state(&[0.0, 0.0])?;
/// for _ in 0..100 {
///     stepper.advance(&[1.0], &[1.0])?;
/// }
/// let (zeta, wd) = (0.1f64, (1.0f64 - 0.01).sqrt());
/// let t = 10.0f64;
/// let x = 1.0 - (-zeta * t).exp() * ((wd * t).cos() + zeta / wd * (wd * t).sin());
/// assert!((stepper.state_component(0)? - x).abs() < 1e-12);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct ModalStepper {
    step: f64,
    hold: Hold,
    inputs: usize,
    path: ModalPath,
}

#[derive(Debug, Clone)]
enum ModalPath {
    Real(RealModal),
    Complex(ComplexModal),
}

#[derive(Debug, Clone)]
struct RealModal {
    n: usize,
    /// Mode shapes U (n × n), and `Uᵀ M` for setting the state.
    shapes: DMatrix<f64>,
    ut_m: DMatrix<f64>,
    /// `Uᵀ B`, row-major (modes × r).
    modal_input: Vec<f64>,
    /// Per mode: Φ (row-major 2×2), γ₀ and γ₁ (2 each).
    phi: Vec<[f64; 4]>,
    gain_current: Vec<[f64; 2]>,
    gain_next: Vec<[f64; 2]>,
    /// `[η₁, η̇₁, η₂, η̇₂, …]`.
    state: Vec<f64>,
}

#[derive(Debug, Clone)]
struct ComplexModal {
    right: DMatrix<Complex<f64>>,
    left: DMatrix<Complex<f64>>,
    /// `β = Yᵀ B` (2n × r), row-major.
    beta: Vec<Complex<f64>>,
    decay: Vec<Complex<f64>>,
    gain_current: Vec<Complex<f64>>,
    gain_next: Vec<Complex<f64>>,
    state: Vec<Complex<f64>>,
}

impl ModalStepper {
    /// Prepares modal stepping with step h: by real modes when the model is proportionally
    /// damped (see [`ModalSuperposition`](super::ModalSuperposition)), otherwise by complex modes
    /// ([`LinearModel::complex_modes`]).
    ///
    /// # Errors
    /// [`Error::InvalidTimeGrid`] for a bad step; on the complex path
    /// [`Error::DefectiveStateMatrix`] for a defective state matrix (e.g. a critically damped
    /// mode with non-proportional damping: use [`simulate_exact`], which has no such limit),
    /// and the other errors of [`LinearModel::complex_modes`].
    pub fn new(model: &LinearModel, h: f64, hold: Hold) -> Result<Self, Error> {
        check_step(h)?;
        let r = model.input_matrix().ncols();
        let path = match super::ModalSuperposition::new(model) {
            Ok(ms) => ModalPath::Real(RealModal::new(model, &ms, h, hold)?),
            Err(Error::NotProportionallyDamped { .. }) => {
                ModalPath::Complex(ComplexModal::new(model, h, hold)?)
            }
            Err(e) => return Err(e),
        };
        Ok(ModalStepper {
            step: h,
            hold,
            inputs: r,
            path,
        })
    }

    /// The step h.
    pub fn step_size(&self) -> f64 {
        self.step
    }
    /// True when stepping by real (undamped) modes, false for complex modes.
    pub fn uses_real_modes(&self) -> bool {
        matches!(self.path, ModalPath::Real(_))
    }
    /// The modal state: `[η₁, η̇₁, η₂, η̇₂, …]` on the real path, `[Re z₁, Im z₁, …]` on the
    /// complex path.
    pub fn modal_state(&self) -> Vec<f64> {
        match &self.path {
            ModalPath::Real(p) => p.state.clone(),
            ModalPath::Complex(p) => p.state.iter().flat_map(|z| [z.re, z.im]).collect(),
        }
    }
    /// Sets the physical state `x = [q; q̇]` (`η = Uᵀ M q`, or `z = Yᵀ x`); the stepper starts
    /// at rest.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a state of the wrong length.
    pub fn set_state(&mut self, x: &[f64]) -> Result<(), Error> {
        match &mut self.path {
            ModalPath::Real(p) => {
                check_len("state", x, 2 * p.n)?;
                let eta = &p.ut_m * DVector::from_column_slice(&x[..p.n]);
                let deta = &p.ut_m * DVector::from_column_slice(&x[p.n..]);
                for r in 0..p.n {
                    p.state[2 * r] = eta[r];
                    p.state[2 * r + 1] = deta[r];
                }
            }
            ModalPath::Complex(p) => {
                let m = p.state.len();
                check_len("state", x, m)?;
                let xc = DVector::from_iterator(m, x.iter().map(|v| Complex::new(*v, 0.0)));
                let z = p.left.transpose() * xc;
                p.state.copy_from_slice(z.as_slice());
            }
        }
        Ok(())
    }
    /// The physical state `x = [q; q̇]` (O(n²)).
    pub fn physical_state(&self) -> Vec<f64> {
        let m = self.state_len();
        (0..m).map(|i| self.component(i)).collect()
    }
    /// State component `i` of the physical state (O(n): for a few outputs per step without
    /// forming the whole state).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] when `i` is not below the state dimension 2n.
    pub fn state_component(&self, i: usize) -> Result<f64, Error> {
        let m = self.state_len();
        if i >= m {
            return Err(Error::DimensionMismatch {
                matrix: "state component index",
                expected: (m, 1),
                found: (i.saturating_add(1), 1),
            });
        }
        Ok(self.component(i))
    }
    fn state_len(&self) -> usize {
        match &self.path {
            ModalPath::Real(p) => 2 * p.n,
            ModalPath::Complex(p) => p.state.len(),
        }
    }
    fn component(&self, i: usize) -> f64 {
        match &self.path {
            ModalPath::Real(p) => {
                let (row, offset) = if i < p.n { (i, 0) } else { (i - p.n, 1) };
                (0..p.n)
                    .map(|r| p.shapes[(row, r)] * p.state[2 * r + offset])
                    .sum()
            }
            ModalPath::Complex(p) => p
                .state
                .iter()
                .enumerate()
                .map(|(j, z)| (p.right[(i, j)] * z).re)
                .sum(),
        }
    }
    /// Advances one step with the inputs `u_k` at the start and `u_next` at the end of the step
    /// (`u_next` is ignored under a zero-order hold). Costs O(n·r).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for inputs of the wrong length.
    pub fn advance(&mut self, u_k: &[f64], u_next: &[f64]) -> Result<(), Error> {
        check_len("input vector u_k", u_k, self.inputs)?;
        let first = self.hold == Hold::First;
        if first {
            check_len("input vector u_next", u_next, self.inputs)?;
        }
        let r = self.inputs;
        match &mut self.path {
            ModalPath::Real(p) => {
                for m in 0..p.n {
                    let row = &p.modal_input[m * r..(m + 1) * r];
                    let f0: f64 = row.iter().zip(u_k).map(|(b, u)| b * u).sum();
                    let f1: f64 = if first {
                        row.iter().zip(u_next).map(|(b, u)| b * u).sum()
                    } else {
                        0.0
                    };
                    let (x, v) = (p.state[2 * m], p.state[2 * m + 1]);
                    let ph = &p.phi[m];
                    let (g0, g1) = (&p.gain_current[m], &p.gain_next[m]);
                    p.state[2 * m] = ph[0] * x + ph[1] * v + g0[0] * f0 + g1[0] * f1;
                    p.state[2 * m + 1] = ph[2] * x + ph[3] * v + g0[1] * f0 + g1[1] * f1;
                }
            }
            ModalPath::Complex(p) => {
                for (i, z) in p.state.iter_mut().enumerate() {
                    let row = &p.beta[i * r..(i + 1) * r];
                    let mut f0 = Complex::new(0.0, 0.0);
                    let mut f1 = Complex::new(0.0, 0.0);
                    for (j, b) in row.iter().enumerate() {
                        f0 += b * u_k[j];
                        if first {
                            f1 += b * u_next[j];
                        }
                    }
                    *z = p.decay[i] * *z + p.gain_current[i] * f0 + p.gain_next[i] * f1;
                }
            }
        }
        Ok(())
    }
}

impl RealModal {
    fn new(
        model: &LinearModel,
        ms: &super::ModalSuperposition,
        h: f64,
        hold: Hold,
    ) -> Result<Self, Error> {
        let n = model.dof();
        let shapes = ms.mode_shapes().clone();
        let ut_m = shapes.transpose() * model.mass();
        let modal_b = shapes.transpose() * model.input_matrix();
        let mut phi = Vec::with_capacity(n);
        let mut gain_current = Vec::with_capacity(n);
        let mut gain_next = Vec::with_capacity(n);
        let b = DMatrix::from_column_slice(2, 1, &[0.0, 1.0]);
        for r in 0..n {
            let a = DMatrix::from_row_slice(
                2,
                2,
                &[0.0, 1.0, -ms.modal_stiffness()[r], -ms.modal_damping()[r]],
            );
            let d = discretize(&a, &b, h, hold)?;
            let t = &d.transition;
            phi.push([t[(0, 0)], t[(0, 1)], t[(1, 0)], t[(1, 1)]]);
            gain_current.push([d.input_current[(0, 0)], d.input_current[(1, 0)]]);
            gain_next.push([d.input_next[(0, 0)], d.input_next[(1, 0)]]);
        }
        Ok(RealModal {
            n,
            shapes,
            ut_m,
            modal_input: modal_b.transpose().as_slice().to_vec(),
            phi,
            gain_current,
            gain_next,
            state: vec![0.0; 2 * n],
        })
    }
}

impl ComplexModal {
    fn new(model: &LinearModel, h: f64, hold: Hold) -> Result<Self, Error> {
        let ss = model.state_space()?;
        let modes = ss.complex_modes()?;
        let eigenvalues: Vec<Complex<f64>> = modes.eigenvalues().iter().copied().collect();
        let right = modes.right_eigenvectors().clone();
        let left = modes.left_eigenvectors().clone();
        let m = eigenvalues.len();
        let beta_m = left.transpose() * ss.b().map(|v| Complex::new(v, 0.0));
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
        Ok(ComplexModal {
            right,
            left,
            beta,
            decay,
            gain_current,
            gain_next,
            state: vec![Complex::new(0.0, 0.0); m],
        })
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
