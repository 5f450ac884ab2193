//! Closed-form modal superposition for undamped and proportionally damped models. The conventions
//! are documented on [`ModalSuperposition`].
use super::linear_ode::check_len;
use super::types::{ModalContributions, TimeResponse};
use crate::Error;
use crate::numeric::{LinearModel, Modes, RIGID_BODY_TOLERANCE};
use nalgebra::{Complex, DMatrix, DVector};

/// Relative tolerance of the proportional-damping test: off-diagonal entries of `Uᵀ C U` must
/// be below `1e-8 ·` its largest entry.
pub const PROPORTIONAL_TOLERANCE: f64 = 1e-8;

/// The time dependence of a load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadShape {
    /// `Q(t) = F H(t − t_s)`.
    Step,
    /// `Q(t) = F (t − t_s) H(t − t_s)`.
    Ramp,
    /// `Q(t) = F cos(Ω (t − t_s) + φ) H(t − t_s)`.
    Harmonic {
        /// Ω, rad/s.
        frequency: f64,
        /// φ, rad.
        phase: f64,
    },
}

/// What a [`Load`]'s amplitudes are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LoadTarget {
    /// One amplitude per input (a column of B): the generalized force is `Q(t) = B u f(t − t_s)`.
    /// The default, and the normal way to load a model.
    #[default]
    Inputs,
    /// One amplitude per coordinate: the generalized force is `Q(t) = F f(t − t_s)` itself,
    /// bypassing B — for a force that no input describes, such as a base excitation
    /// `Q = −M r ü_g(t)`.
    Coordinates,
}

/// A load `u(t) = a f(t − t_s)` on the model's inputs — the generalized force is `Q(t) = B u(t)`
/// — with the time dependence `f` of [`LoadShape`], switched on at `t_s` (0 unless set by
/// [`starting_at`](Self::starting_at)). [`on_coordinates`](Self::on_coordinates) makes the
/// amplitudes a generalized force per coordinate instead, `Q(t) = F f(t − t_s)`.
///
/// ```
/// use eom_core::numeric::{Load, LoadShape, LoadTarget};
/// // A unit force step on the first of two inputs, from t = 0.5 s.
/// let step = Load::step([1.0, 0.0]).starting_at(0.5);
/// assert_eq!(step.target, LoadTarget::Inputs);
/// // A harmonic ground acceleration 0.1 cos(3t) seen by two unit masses, Q = −M r ü_g.
/// let base = Load::harmonic([-0.1, -0.1], 3.0, 0.0).on_coordinates();
/// assert_eq!(base.shape, LoadShape::Harmonic { frequency: 3.0, phase: 0.0 });
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    /// The amplitudes a: one per input (r of them), or one per coordinate (n) for
    /// [`LoadTarget::Coordinates`].
    pub amplitudes: Vec<f64>,
    /// What the amplitudes are.
    pub target: LoadTarget,
    /// Its time dependence.
    pub shape: LoadShape,
    /// The time `t_s` at which it starts.
    pub start: f64,
}

impl Load {
    fn new(amplitudes: Vec<f64>, shape: LoadShape) -> Self {
        Load {
            amplitudes,
            target: LoadTarget::Inputs,
            shape,
            start: 0.0,
        }
    }
    /// A step of the inputs, `u(t) = a H(t)` (one amplitude per input).
    pub fn step(amplitudes: impl Into<Vec<f64>>) -> Self {
        Self::new(amplitudes.into(), LoadShape::Step)
    }
    /// A ramp of the inputs, `u(t) = a t H(t)` (one slope per input).
    pub fn ramp(slopes: impl Into<Vec<f64>>) -> Self {
        Self::new(slopes.into(), LoadShape::Ramp)
    }
    /// A harmonic input `u(t) = a cos(Ω t + φ) H(t)` (one amplitude per input), Ω in rad/s and
    /// φ in rad.
    pub fn harmonic(amplitudes: impl Into<Vec<f64>>, frequency: f64, phase: f64) -> Self {
        Self::new(amplitudes.into(), LoadShape::Harmonic { frequency, phase })
    }
    /// The same load switched on at `t_s` instead of 0 (its time argument becomes `t − t_s`).
    pub fn starting_at(mut self, start: f64) -> Self {
        self.start = start;
        self
    }
    /// The same load with its amplitudes read as a generalized force per coordinate,
    /// `Q(t) = F f(t − t_s)` with F of length n, instead of per input ([`LoadTarget`]).
    pub fn on_coordinates(mut self) -> Self {
        self.target = LoadTarget::Coordinates;
        self
    }
}

/// Undamped modes and modal damping of a proportionally damped model, ready for closed-form
/// responses.
///
/// With the mass-normalized undamped modes `K U = M U Ω²`, `Uᵀ M U = I`, and damping that the
/// modes decouple (`Uᵀ C U = diag(c_r)`, G = H = 0), the principal coordinates `q = U η` of
/// `M q̈ + C q̇ + K q = Q(t)` obey
///
/// ```text
/// η̈_r + c_r η̇_r + ω_r² η_r = u_rᵀ Q(t),   η(0) = Uᵀ M q(0),  η̇(0) = Uᵀ M q̇(0)
/// ```
///
/// with `c_r = 2 ζ_r ω_r` and `Q(t) = B u(t)` for loads on the inputs ([`Load`]). Each is solved
/// in closed form — rigid-body (ω_r = 0: polynomial in t, or exponential if damped), under-,
/// critically and over-damped modes alike, by
///
/// ```text
/// η_h(t) = e^{−σt} ( η₀ C(t) + (η̇₀ + σ η₀) S(t) ),   σ = c/2,  d = σ² − ω²,
/// C = cos(√−d t) | cosh(√d t),   S = sin(√−d t)/√−d | sinh(√d t)/√d   (S = t when d = 0),
/// ```
///
/// evaluated without cancellation near critical damping, plus a particular solution for each
/// step, ramp or harmonic load (resonant undamped harmonic forcing gives the secular
/// `t sin ωt` term). The modal loads `u_rᵀ B a` and initial conditions are available as
/// [`modal_load`](Self::modal_load) and [`modal_initial_conditions`](Self::modal_initial_conditions).
///
/// ```
/// use eom_core::numeric::{LinearModel, Load, ModalSuperposition};
/// use nalgebra::dmatrix;
/// // m = k = 1, a force input: x'' + x = u, u a unit step; x(t) = 1 − cos t.
/// let model = LinearModel::builder(dmatrix![1.0], dmatrix![1.0])
///     .input_matrix(dmatrix![1.0])
///     .build()?;
/// let modal = ModalSuperposition::new(&model)?;
/// let response = modal.response(&[0.0], &[0.0], &[Load::step([1.0])], &[1.0])?;
/// assert!((response.displacements[0][0] - (1.0 - 1.0f64.cos())).abs() < 1e-14);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ModalSuperposition {
    modes: Modes,
    input_matrix: DMatrix<f64>,
    inputs: Vec<String>,
    /// `Uᵀ B` (modes × r).
    modal_input: DMatrix<f64>,
    natural_frequencies: Vec<f64>,
    modal_stiffness: Vec<f64>,
    modal_damping: Vec<f64>,
}

impl ModalSuperposition {
    /// Takes the mass-normalized modes of `model` from [`LinearModel::modes`] (its order, sign
    /// and rigid-body conventions; an unstable mode, ω² < 0, grows exponentially here) and checks
    /// that its damping is proportional.
    ///
    /// # Errors
    /// [`Error::NotProportionallyDamped`] when `Uᵀ C U` is not diagonal or G, H are nonzero (use
    /// [`simulate_exact`](crate::numeric::simulate_exact) or
    /// [`ModalStepper`](crate::numeric::ModalStepper) then), and the errors of
    /// [`LinearModel::modes`].
    pub fn new(model: &LinearModel) -> Result<Self, Error> {
        let n = model.dof();
        let modes = model.modes()?;
        let omega2: Vec<f64> = modes.eigenvalues().iter().copied().collect();
        let shapes = modes.mode_shapes();
        let skew = model
            .gyroscopic()
            .iter()
            .chain(model.circulatory().iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = model
            .stiffness()
            .amax()
            .max(model.damping().amax())
            .max(f64::MIN_POSITIVE);
        if skew > PROPORTIONAL_TOLERANCE * scale {
            return Err(Error::NotProportionallyDamped {
                coupling: skew / scale,
            });
        }
        let modal_c = shapes.transpose() * model.damping() * shapes;
        let cmax = modal_c.amax();
        let mut coupling = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                if i != j {
                    coupling = coupling.max(modal_c[(i, j)].abs());
                }
            }
        }
        if cmax > 0.0 && coupling > PROPORTIONAL_TOLERANCE * cmax {
            return Err(Error::NotProportionallyDamped {
                coupling: coupling / cmax,
            });
        }
        let modal_input = shapes.transpose() * model.input_matrix();
        let abs_damping = model.damping().abs();
        Ok(ModalSuperposition {
            input_matrix: model.input_matrix().clone(),
            inputs: model.inputs().to_vec(),
            modal_input,
            modal_stiffness: omega2.clone(),
            natural_frequencies: omega2.iter().map(|w2| w2.sqrt()).collect(),
            // A mode that no damper resists (C u_r = 0, e.g. a rigid-body mode with dampers
            // between the masses) comes out with u_rᵀ C u_r at the rounding level of the
            // product, a few ε |u_r|ᵀ |C| |u_r|: snap that to 0 so the mode stays a polynomial
            // in t instead of a catastrophic (a/c) t − a (1 − e^{−ct})/c². Judged per mode, so
            // that light damping next to heavy damping is kept.
            modal_damping: (0..n)
                .map(|r| {
                    let c = modal_c[(r, r)];
                    let u = shapes.column(r).abs();
                    let level = RIGID_BODY_TOLERANCE * n as f64 * u.dot(&(&abs_damping * &u));
                    if c.abs() <= level { 0.0 } else { c }
                })
                .collect(),
            modes,
        })
    }

    /// The undamped modes the superposition uses.
    pub fn modes(&self) -> &Modes {
        &self.modes
    }
    /// Coordinate names.
    pub fn coordinates(&self) -> &[String] {
        self.modes.coordinates()
    }
    /// Input names, one per column of B.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// The model's input matrix B (n × r).
    pub fn input_matrix(&self) -> &DMatrix<f64> {
        &self.input_matrix
    }
    /// The modal input matrix `Uᵀ B` (modes × r): row r is how much each input drives mode r.
    pub fn modal_input_matrix(&self) -> &DMatrix<f64> {
        &self.modal_input
    }
    /// Natural frequencies ω_r, rad/s, ascending (0 for rigid-body modes, NaN for unstable ones).
    pub fn natural_frequencies(&self) -> &[f64] {
        &self.natural_frequencies
    }
    /// Modal stiffnesses `ω_r² = u_rᵀ K u_r` (signed).
    pub fn modal_stiffness(&self) -> &[f64] {
        &self.modal_stiffness
    }
    /// Mass-normalized mode shapes, one per column (`Uᵀ M U = I`).
    pub fn mode_shapes(&self) -> &DMatrix<f64> {
        self.modes.mode_shapes()
    }
    /// Modal damping coefficients `c_r = u_rᵀ C u_r = 2 ζ_r ω_r`. A value at the rounding level of
    /// its product, `|c_r| ≤ RIGID_BODY_TOLERANCE · n · |u_r|ᵀ |C| |u_r|` (a mode no damper
    /// resists, e.g. a rigid-body mode with dampers between the masses), is exactly 0; any larger
    /// one is kept, however small beside the others.
    pub fn modal_damping(&self) -> &[f64] {
        &self.modal_damping
    }
    /// Damping ratios `ζ_r = c_r / (2 ω_r)` (infinite for a damped rigid-body mode, 0 for an
    /// undamped one).
    pub fn damping_ratios(&self) -> Vec<f64> {
        self.natural_frequencies
            .iter()
            .zip(&self.modal_damping)
            .map(|(w, c)| {
                if *w > 0.0 {
                    c / (2.0 * w)
                } else if *c == 0.0 {
                    0.0
                } else {
                    f64::INFINITY
                }
            })
            .collect()
    }

    /// The principal initial conditions `η(0) = Uᵀ M q(0)` and `η̇(0) = Uᵀ M q̇(0)`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for vectors that are not of length n, [`Error::NonFinite`]
    /// for a non-finite entry.
    pub fn modal_initial_conditions(
        &self,
        q0: &[f64],
        dq0: &[f64],
    ) -> Result<(DVector<f64>, DVector<f64>), Error> {
        let n = self.modes.len();
        check_len("initial displacement", q0, n)?;
        check_len("initial velocity", dq0, n)?;
        check_finite_values("initial displacement", q0)?;
        check_finite_values("initial velocity", dq0)?;
        let ut_m = self.mode_shapes().transpose() * self.modes.mass();
        Ok((
            &ut_m * DVector::from_column_slice(q0),
            &ut_m * DVector::from_column_slice(dq0),
        ))
    }

    /// The modal amplitudes of a load, the right-hand sides `u_rᵀ Q` of the principal equations
    /// per unit of its time function: `Uᵀ B a` for a load on the inputs, `Uᵀ F` for one on the
    /// coordinates.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] when the amplitudes do not have one entry per input (per
    /// coordinate for [`LoadTarget::Coordinates`]), [`Error::NonFinite`] for a non-finite
    /// amplitude, [`Error::NonFiniteValue`] for a non-finite start time, frequency or phase.
    pub fn modal_load(&self, load: &Load) -> Result<DVector<f64>, Error> {
        let amplitudes = DVector::from_column_slice(&load.amplitudes);
        let (expected, name) = match load.target {
            LoadTarget::Inputs => (self.inputs.len(), "load vector"),
            LoadTarget::Coordinates => (self.modes.len(), "load vector (per coordinate)"),
        };
        check_len(name, &load.amplitudes, expected)?;
        check_finite_values(name, &load.amplitudes)?;
        let mut params = vec![("load start time", load.start)];
        if let LoadShape::Harmonic { frequency, phase } = load.shape {
            params.push(("load frequency", frequency));
            params.push(("load phase", phase));
        }
        for (name, v) in params {
            if !v.is_finite() {
                return Err(Error::NonFiniteValue {
                    name: name.into(),
                    value: v,
                });
            }
        }
        Ok(match load.target {
            LoadTarget::Inputs => &self.modal_input * amplitudes,
            LoadTarget::Coordinates => self.mode_shapes().tr_mul(&amplitudes),
        })
    }

    /// The response to `q(0) = q0`, `q̇(0) = dq0` and the sum of `loads`, at `times` (each ≥ 0),
    /// in physical and principal coordinates, with each mode's contribution `u_r η_r(t)`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for vectors of the wrong length,
    /// [`Error::InvalidTimeGrid`] for negative or non-finite times, [`Error::NonFiniteState`]
    /// when the response overflows (an unstable mode over a long time), and the errors of
    /// [`modal_initial_conditions`](Self::modal_initial_conditions) and
    /// [`modal_load`](Self::modal_load).
    pub fn response(
        &self,
        q0: &[f64],
        dq0: &[f64],
        loads: &[Load],
        times: &[f64],
    ) -> Result<TimeResponse, Error> {
        let n = self.modes.len();
        let (eta0, deta0) = self.modal_initial_conditions(q0, dq0)?;
        let modal_loads = loads
            .iter()
            .map(|l| self.modal_load(l))
            .collect::<Result<Vec<_>, _>>()?;
        for (i, t) in times.iter().enumerate() {
            if !t.is_finite() || *t < 0.0 {
                return Err(Error::InvalidTimeGrid {
                    reason: format!(
                        "time {i} is {t}; closed-form times must be finite and non-negative"
                    ),
                });
            }
        }

        let shapes = self.mode_shapes();
        let modes = n;
        let mut principal = vec![vec![0.0; modes]; times.len()];
        let mut principal_velocities = vec![vec![0.0; modes]; times.len()];
        for r in 0..modes {
            let k = self.modal_stiffness[r];
            let c = self.modal_damping[r];
            for (ti, &t) in times.iter().enumerate() {
                let (mut x, mut v) = free_response(k, c, eta0[r], deta0[r], t);
                for (load, f) in loads.iter().zip(&modal_loads) {
                    let tau = t - load.start;
                    if tau < 0.0 {
                        continue;
                    }
                    let (xl, vl) = forced_response(k, c, f[r], load.shape, tau);
                    x += xl;
                    v += vl;
                }
                principal[ti][r] = x;
                principal_velocities[ti][r] = v;
            }
        }
        let mut displacements = vec![vec![0.0; n]; times.len()];
        let mut velocities = vec![vec![0.0; n]; times.len()];
        let mut per_mode = vec![vec![vec![0.0; n]; times.len()]; modes];
        for ti in 0..times.len() {
            for r in 0..modes {
                for i in 0..n {
                    let u = shapes[(i, r)];
                    let contribution = u * principal[ti][r];
                    per_mode[r][ti][i] = contribution;
                    displacements[ti][i] += contribution;
                    velocities[ti][i] += u * principal_velocities[ti][r];
                }
            }
        }
        // The closed forms overflow only for extreme data (an unstable mode over a long time,
        // damping near f64::MAX): say so rather than return infinities or NaN.
        for (ti, (q, v)) in displacements.iter().zip(&velocities).enumerate() {
            if let Some(component) = q.iter().chain(v).position(|x| !x.is_finite()) {
                return Err(Error::NonFiniteState {
                    t: times[ti],
                    component,
                });
            }
        }
        Ok(TimeResponse {
            coordinates: self.coordinates().to_vec(),
            times: times.to_vec(),
            displacements,
            velocities,
            modal: Some(ModalContributions {
                natural_frequencies: self.natural_frequencies.clone(),
                principal,
                principal_velocities,
                per_mode,
            }),
        })
    }
}

/// Every value finite, or the first that is not.
fn check_finite_values(name: &'static str, values: &[f64]) -> Result<(), Error> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(row) => Err(Error::NonFinite {
            matrix: name,
            row,
            col: 0,
            value: values[row],
        }),
    }
}

/// `(C(t) e^{−σt}, S(t) e^{−σt})` of the module docs, for `d = σ² − k`, without overflow or
/// cancellation.
fn propagators(sigma: f64, d: f64, t: f64) -> (f64, f64) {
    let small = d.abs() * t * t;
    if small < 1e-6 {
        // Series in d t²: C = 1 + d t²/2 + d² t⁴/24, S = t (1 + d t²/6 + d² t⁴/120).
        let e = (-sigma * t).exp();
        let c = 1.0 + small.copysign(d) / 2.0 + small * small / 24.0;
        let s = t * (1.0 + small.copysign(d) / 6.0 + small * small / 120.0);
        (c * e, s * e)
    } else if d < 0.0 {
        let wd = (-d).sqrt();
        let e = (-sigma * t).exp();
        let (sn, cs) = (wd * t).sin_cos();
        (cs * e, sn / wd * e)
    } else {
        let mu = d.sqrt();
        // Exponents σ ∓ μ of the two real roots; slow = μ − σ written without cancellation.
        let fast = -(sigma + mu);
        let slow = if sigma > 0.0 {
            -(sigma * sigma - d) / (sigma + mu)
        } else {
            mu - sigma
        };
        let (ef, es) = ((fast * t).exp(), (slow * t).exp());
        ((es + ef) / 2.0, (es - ef) / (2.0 * mu))
    }
}

/// Free response `(η, η̇)` at t of `η̈ + c η̇ + k η = 0` from `(x0, v0)`.
fn free_response(k: f64, c: f64, x0: f64, v0: f64, t: f64) -> (f64, f64) {
    let sigma = c / 2.0;
    let d = sigma * sigma - k;
    let (cc, ss) = propagators(sigma, d, t);
    let x = x0 * cc + (v0 + sigma * x0) * ss;
    let v = v0 * cc - (sigma * v0 + k * x0) * ss;
    (x, v)
}

/// Response `(η, η̇)` at τ ≥ 0 of `η̈ + c η̇ + k η = a f(τ)` from rest at τ = 0.
fn forced_response(k: f64, c: f64, a: f64, shape: LoadShape, tau: f64) -> (f64, f64) {
    if a == 0.0 {
        return (0.0, 0.0);
    }
    let frequency = match shape {
        LoadShape::Harmonic { frequency, .. } => frequency.abs(),
        _ => 0.0,
    };
    if k.abs().sqrt() * tau < SERIES_LIMIT
        && c.abs() * tau < SERIES_LIMIT
        && frequency * tau < SERIES_LIMIT
    {
        forced_series(k, c, a, shape, tau)
    } else {
        forced_closed(k, c, a, shape, tau)
    }
}

/// The closed form of [`forced_response`]: particular solution plus the homogeneous solution
/// that cancels its initial values.
fn forced_closed(k: f64, c: f64, a: f64, shape: LoadShape, tau: f64) -> (f64, f64) {
    let particular = |t: f64| -> (f64, f64) {
        match shape {
            LoadShape::Step => step_particular(k, c, a, t),
            LoadShape::Ramp => {
                if k > 0.0 {
                    (a / k * (t - c / k), a / k)
                } else if c != 0.0 {
                    (
                        a * t * t / (2.0 * c) - a * t / (c * c),
                        a * t / c - a / (c * c),
                    )
                } else {
                    (a * t.powi(3) / 6.0, a * t * t / 2.0)
                }
            }
            LoadShape::Harmonic { frequency, phase } => {
                let w = frequency;
                let z = Complex::new(k - w * w, c * w);
                let scale = k.abs().max(w * w).max((c * w).abs());
                if w == 0.0 {
                    step_particular(k, c, a * phase.cos(), t)
                } else if z.norm() > 1e-12 * scale {
                    let e = Complex::from_polar(a, w * t + phase) / z;
                    (e.re, (Complex::new(0.0, w) * e).re)
                } else {
                    // Undamped resonance: η_p = Re[a t e^{iθ} / (2iω)].
                    let e = Complex::from_polar(a, w * t + phase);
                    let two_iw = Complex::new(0.0, 2.0 * w);
                    let x = (e * t / two_iw).re;
                    let v = (e / two_iw).re + (e * t / 2.0).re;
                    (x, v)
                }
            }
        }
    };
    let (p0, dp0) = particular(0.0);
    let (p, dp) = particular(tau);
    let (h, dh) = free_response(k, c, -p0, -dp0, tau);
    (p + h, dp + dh)
}

/// Below this value of `√|k| τ`, `|c| τ` and `Ω τ` the forced response is summed as a Taylor
/// series, where the closed form would subtract nearly equal terms (`a/k − a/k cos …` for a
/// slow mode at small τ).
const SERIES_LIMIT: f64 = 0.25;

/// Taylor series of the zero-initial-condition response: with `η = Σ e_j τʲ` and the forcing
/// `p(τ) = Σ p_j τʲ`, `e₀ = e₁ = 0`, `e_{j+2} = (p_j − c (j+1) e_{j+1} − k e_j) / ((j+1)(j+2))`.
fn forced_series(k: f64, c: f64, a: f64, shape: LoadShape, tau: f64) -> (f64, f64) {
    const TERMS: usize = 40;
    let mut p = [0.0f64; TERMS];
    match shape {
        LoadShape::Step => p[0] = a,
        LoadShape::Ramp => p[1] = a,
        LoadShape::Harmonic { frequency, phase } => {
            // a cos(Ωτ + φ) = Re(a e^{iφ} e^{iΩτ}): p_j = Re(a e^{iφ} (iΩ)ʲ / j!).
            let mut term = Complex::from_polar(a, phase);
            for (j, pj) in p.iter_mut().enumerate() {
                *pj = term.re;
                term *= Complex::new(0.0, frequency) / (j + 1) as f64;
            }
        }
    }
    let mut e = [0.0f64; TERMS + 2];
    for j in 0..TERMS {
        e[j + 2] = (p[j] - c * (j + 1) as f64 * e[j + 1] - k * e[j]) / (((j + 1) * (j + 2)) as f64);
    }
    let (mut x, mut v) = (0.0, 0.0);
    for j in (1..TERMS + 2).rev() {
        x = x * tau + e[j];
        v = v * tau + j as f64 * e[j];
    }
    (x * tau, v)
}

fn step_particular(k: f64, c: f64, a: f64, t: f64) -> (f64, f64) {
    if k > 0.0 {
        (a / k, 0.0)
    } else if c != 0.0 {
        (a / c * t, a / c)
    } else {
        (a * t * t / 2.0, a * t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_closed_form_agree_at_the_switch() {
        for shape in [
            LoadShape::Step,
            LoadShape::Ramp,
            LoadShape::Harmonic {
                frequency: 0.9,
                phase: 0.3,
            },
        ] {
            // Just above the limit the closed form is used, just below the series.
            let tau = SERIES_LIMIT / 0.9;
            let (k, c) = (0.81, 0.05);
            let (xs, vs) = forced_series(k, c, 1.3, shape, tau);
            let (xc, vc) = forced_closed(k, c, 1.3, shape, tau);
            assert!(
                (xs - xc).abs() < 1e-13 * xs.abs().max(1e-3),
                "{shape:?}: {xs} vs {xc}"
            );
            assert!(
                (vs - vc).abs() < 1e-12 * vs.abs().max(1e-3),
                "{shape:?}: {vs} vs {vc}"
            );
        }
    }

    #[test]
    fn slow_mode_step_response_keeps_its_digits() {
        // k = 1e-8, c = 0, τ = 0.01: η = (1 − cos(√k τ))/k ≈ τ²/2 − k τ⁴/24.
        let (x, v) = forced_response(1e-8, 0.0, 1.0, LoadShape::Step, 0.01);
        let expect = 0.01f64.powi(2) / 2.0 - 1e-8 * 0.01f64.powi(4) / 24.0;
        assert!((x - expect).abs() < 1e-15 * expect, "{x} vs {expect}");
        let expect_v = 0.01 - 1e-8 * 0.01f64.powi(3) / 6.0;
        assert!((v - expect_v).abs() < 1e-15 * expect_v);
    }

    #[test]
    fn free_response_is_continuous_across_critical_damping() {
        let (x_crit, v_crit) = free_response(4.0, 4.0, 1.0, -0.5, 1.3);
        let (x_u, v_u) = free_response(4.0, 4.0 - 1e-7, 1.0, -0.5, 1.3);
        let (x_o, v_o) = free_response(4.0, 4.0 + 1e-7, 1.0, -0.5, 1.3);
        assert!((x_crit - x_u).abs() < 1e-7 && (x_crit - x_o).abs() < 1e-7);
        assert!((v_crit - v_u).abs() < 1e-7 && (v_crit - v_o).abs() < 1e-7);
    }
}
