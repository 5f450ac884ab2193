//! Frequency response `H(ω) = (K + H − ω² M + iω (C + G))⁻¹ B`, directly or by modes. The
//! conventions are documented on [`FrequencyResponse`].
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::linalg::{self, Lu};
use crate::numeric::response::ModalSuperposition;
use crate::numeric::response::types::{csv_field, write_row};
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::io::{self, Write};

/// The largest condition number `κ(ω)` of a frequency's solve that the FRF functions accept
/// (see [`FrequencyResponse::conditions`]): the relative error of `H(ω)` is bounded by about
/// `κ ε`, so beyond 1e14 fewer than about two digits are left. An undamped resonance hit
/// exactly (to rounding) gives `κ ≈ 1/ε` or infinity and is reported as an error instead of a
/// meaningless 1e15.
pub const FRF_CONDITION_LIMIT: f64 = 1e14;

/// Which response quantity per unit input, the `kind` argument of [`frf_direct`],
/// [`frf_modal`] and [`frf_complex_modes`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FrfKind {
    /// Displacement per input, `H(ω)`.
    #[default]
    Receptance,
    /// Velocity per input, `iω H(ω)`.
    Mobility,
    /// Acceleration per input, `−ω² H(ω)`.
    Accelerance,
}

impl FrfKind {
    fn factor(self, omega: f64) -> Complex<f64> {
        match self {
            FrfKind::Receptance => Complex::new(1.0, 0.0),
            FrfKind::Mobility => Complex::new(0.0, omega),
            FrfKind::Accelerance => Complex::new(-omega * omega, 0.0),
        }
    }
}

/// A peak (resonance) or a trough (antiresonance) of `|H_ij(ω)|` on the frequency grid,
/// refined by a parabola through the three samples around it (in ω and log |H|).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extremum {
    /// Frequency, rad/s.
    pub frequency: f64,
    /// `|H_ij|` there.
    pub magnitude: f64,
    /// Index of the grid sample nearest to it.
    pub index: usize,
}

/// `H_ij(ω_k)` on a frequency grid.
///
/// Frequency response of `M q̈ + (C + G) q̇ + (K + H) q = B u`:
///
/// ```text
/// H(ω) = Z(ω)⁻¹ B,   Z(ω) = K + H − ω² M + iω (C + G)      (receptance, q per u)
/// ```
///
/// computed directly (one complex LU per frequency) or by modal superposition for proportional
/// damping, `H(ω) = Σ_r u_r u_rᵀ B / (ω_r² − ω² + iω c_r)` (a rigid-body mode gives
/// `−u_r u_rᵀ B / ω²`). Mobility is `iω H` and accelerance `−ω² H`. The steady-state response
/// to `Q(t) = Re(Q₀ e^{iωt})` is `q(t) = Re(X e^{iωt})` with `X = Z(ω)⁻¹ Q₀`.
///
/// [`frf_direct`], [`frf_modal`] and [`frf_complex_modes`] take the same arguments (the model,
/// the frequencies, the quantity) and give the same result where each applies.
///
/// ```
/// use eom_core::numeric::{FrfKind, LinearModel, frf_direct};
/// use nalgebra::dmatrix;
/// // m = k = 1, c = 0.1, a force input: H(ω) = 1/(1 − ω² + 0.1iω), |H(1)| = 10.
/// let model = LinearModel::builder(dmatrix![1.0], dmatrix![1.0])
///     .damping(dmatrix![0.1])
///     .input_matrix(dmatrix![1.0])
///     .build()?;
/// let omegas: Vec<f64> = (1..=200).map(|k| 0.01 * k as f64).collect();
/// let frf = frf_direct(&model, &omegas, FrfKind::Receptance)?;
/// assert!((frf.entry(99, 0, 0).norm() - 10.0).abs() < 1e-12); // ω = 1
/// assert!((frf.magnitude_db(0, 0)[99] - 20.0).abs() < 1e-12);
/// let peak = frf.resonances(0, 0)[0];
/// assert!((peak.frequency - (1.0f64 - 2.0 * 0.05 * 0.05).sqrt()).abs() < 1e-3);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrequencyResponse {
    /// The quantity.
    pub kind: FrfKind,
    /// Output (coordinate) names, the rows i.
    pub coordinates: Vec<String>,
    /// Input names, the columns j.
    pub inputs: Vec<String>,
    /// Frequencies ω_k, rad/s.
    pub frequencies: Vec<f64>,
    /// `values[k][i * inputs + j] = [Re, Im]` of `H_ij(ω_k)`.
    pub values: Vec<Vec<[f64; 2]>>,
    /// The condition number `κ(ω_k)` of the solve at each frequency: how much the rounding of
    /// the model's matrices (relative size ε) can grow in `H(ω_k)`, whose relative error is
    /// bounded by about `κ ε`; `−log₁₀(κ ε)` is roughly the number of correct digits. Near an
    /// undamped or lightly damped resonance κ grows like `1 / |ω_r² − ω²|`; above
    /// [`FRF_CONDITION_LIMIT`] the FRF functions return an error instead of a number.
    ///
    /// - [`frf_direct`]: `κ = ‖Z(ω)⁻¹‖₁ ‖ |K + H| + ω² |M| + |ω| |C + G| ‖₁`, the inverse's norm
    ///   estimated from the LU factors (Hager–Higham), against the size of the terms that make
    ///   up `Z(ω)` (so that the cancellation of `K − ω² M` near a resonance counts).
    /// - [`frf_modal`]: `κ = max_r (|ω_r²| + ω² + |ω c_r|) / |ω_r² − ω² + iω c_r|`, the same for
    ///   the diagonal modal dynamic stiffness.
    /// - [`frf_complex_modes`]: `κ = max_r κ_r (|ω| + |λ_r|) / |iω − λ_r|`, with the eigenvalue
    ///   condition numbers `κ_r` of [`ComplexModes::condition_numbers`](crate::numeric::ComplexModes::condition_numbers).
    #[serde(default)]
    pub conditions: Vec<f64>,
}

impl FrequencyResponse {
    /// `H_ij(ω_k)`.
    ///
    /// # Panics
    /// If an index is out of range, like slice indexing (as do the other accessors that take
    /// indices).
    pub fn entry(&self, k: usize, i: usize, j: usize) -> Complex<f64> {
        let [re, im] = self.values[k][i * self.inputs.len() + j];
        Complex::new(re, im)
    }
    /// `H(ω_k)` as a matrix (outputs × inputs).
    pub fn matrix(&self, k: usize) -> DMatrix<Complex<f64>> {
        let (n, r) = (self.coordinates.len(), self.inputs.len());
        DMatrix::from_fn(n, r, |i, j| self.entry(k, i, j))
    }
    /// The history of one entry over the grid.
    pub fn series(&self, i: usize, j: usize) -> Vec<Complex<f64>> {
        (0..self.frequencies.len())
            .map(|k| self.entry(k, i, j))
            .collect()
    }
    /// Bode magnitude `20 log₁₀ |H_ij|`, dB.
    pub fn magnitude_db(&self, i: usize, j: usize) -> Vec<f64> {
        self.series(i, j)
            .iter()
            .map(|h| 20.0 * h.norm().log10())
            .collect()
    }
    /// Bode phase `arg H_ij`, degrees in (−180, 180].
    pub fn phase_deg(&self, i: usize, j: usize) -> Vec<f64> {
        self.series(i, j)
            .iter()
            .map(|h| h.arg().to_degrees())
            .collect()
    }
    /// Bode phase unwrapped along the grid (jumps over 180° removed), degrees.
    pub fn phase_deg_unwrapped(&self, i: usize, j: usize) -> Vec<f64> {
        let wrapped = self.phase_deg(i, j);
        let mut out = Vec::with_capacity(wrapped.len());
        let mut offset = 0.0f64;
        for (k, p) in wrapped.iter().enumerate() {
            if k > 0 {
                let jump: f64 = p + offset - out[k - 1];
                if jump > 180.0 {
                    offset -= 360.0 * ((jump + 180.0) / 360.0).floor();
                } else if jump < -180.0 {
                    offset += 360.0 * ((-jump + 180.0) / 360.0).floor();
                }
            }
            out.push(p + offset);
        }
        out
    }
    /// Resonances of `|H_ij|`: strict local maxima on the grid, refined.
    pub fn resonances(&self, i: usize, j: usize) -> Vec<Extremum> {
        self.extrema(i, j, true)
    }
    /// Antiresonances of `|H_ij|`: strict local minima on the grid, refined.
    pub fn antiresonances(&self, i: usize, j: usize) -> Vec<Extremum> {
        self.extrema(i, j, false)
    }

    fn extrema(&self, i: usize, j: usize, maxima: bool) -> Vec<Extremum> {
        let mag: Vec<f64> = self.series(i, j).iter().map(|h| h.norm()).collect();
        let w = &self.frequencies;
        let mut out = Vec::new();
        for k in 1..mag.len().saturating_sub(1) {
            let (a, b, c) = (mag[k - 1], mag[k], mag[k + 1]);
            let is = if maxima {
                b > a && b >= c
            } else {
                b < a && b <= c
            };
            if !is {
                continue;
            }
            // Parabola through (ω, ln|H|) at the three samples.
            let (x0, x1, x2) = (w[k - 1], w[k], w[k + 1]);
            let floor = f64::MIN_POSITIVE;
            let (y0, y1, y2) = (a.max(floor).ln(), b.max(floor).ln(), c.max(floor).ln());
            let d01 = (y1 - y0) / (x1 - x0);
            let d12 = (y2 - y1) / (x2 - x1);
            let curv = (d12 - d01) / (x2 - x0);
            let (frequency, magnitude) = if curv != 0.0 && curv.is_finite() {
                let xv = 0.5 * (x0 + x1) - d01 / (2.0 * curv);
                let xv = xv.clamp(x0, x2);
                let yv = y1 + d01 * (xv - x1) + curv * (xv - x0) * (xv - x1);
                (xv, yv.exp())
            } else {
                (x1, b)
            };
            out.push(Extremum {
                frequency,
                magnitude,
                index: k,
            });
        }
        out
    }

    /// Writes CSV: `omega, Re H(<q>,<u>), Im H(<q>,<u>), …`, one row per frequency.
    ///
    /// # Errors
    /// Whatever the writer returns.
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        let mut header = vec!["omega".to_string()];
        for q in &self.coordinates {
            for u in &self.inputs {
                header.push(csv_field(&format!("re({q}/{u})")));
                header.push(csv_field(&format!("im({q}/{u})")));
            }
        }
        write_row(&mut w, header.into_iter())?;
        for (k, row) in self.values.iter().enumerate() {
            let fields = std::iter::once(self.frequencies[k].to_string()).chain(
                row.iter()
                    .flat_map(|[re, im]| [re.to_string(), im.to_string()]),
            );
            write_row(&mut w, fields)?;
        }
        Ok(())
    }
}

fn check_frequencies(omegas: &[f64]) -> Result<(), Error> {
    match omegas.iter().position(|w| !w.is_finite()) {
        Some(k) => Err(Error::NonFiniteValue {
            name: format!("frequency {k}"),
            value: omegas[k],
        }),
        None => Ok(()),
    }
}

/// The dynamic stiffness `Z(ω) = K + H − ω² M + iω (C + G)`, whose inverse times B is the
/// receptance.
///
/// ```
/// use eom_core::numeric::{LinearModel, dynamic_stiffness};
/// use nalgebra::{Complex, dmatrix};
/// let model = LinearModel::builder(dmatrix![2.0], dmatrix![8.0])
///     .damping(dmatrix![0.5])
///     .build()?;
/// assert_eq!(dynamic_stiffness(&model, 1.0)[(0, 0)], Complex::new(6.0, 0.5));
/// # Ok::<(), eom_core::Error>(())
/// ```
pub fn dynamic_stiffness(model: &LinearModel, omega: f64) -> DMatrix<Complex<f64>> {
    DynamicStiffness::new(model).matrix(omega)
}

/// `x` when every entry is finite.
fn finite(x: DMatrix<Complex<f64>>) -> Option<DMatrix<Complex<f64>>> {
    x.iter()
        .all(|v| v.re.is_finite() && v.im.is_finite())
        .then_some(x)
}

fn singular_at(omega: f64) -> Error {
    Error::InvalidArgument {
        argument: "the frequency ω (rad/s)",
        value: omega,
        requirement: "away from an undamped resonance: the dynamic stiffness Z(ω) is singular there to working precision (condition number above FRF_CONDITION_LIMIT)",
    }
}

/// `κ` is a usable condition number: finite and at most [`FRF_CONDITION_LIMIT`].
fn acceptable(condition: f64) -> bool {
    condition <= FRF_CONDITION_LIMIT
}

/// The dynamic stiffness at ω and the size of its terms, `|K + H| + ω² |M| + |ω| |C + G|`.
struct DynamicStiffness {
    displacement: DMatrix<f64>,
    velocity: DMatrix<f64>,
    abs_displacement: DMatrix<f64>,
    abs_velocity: DMatrix<f64>,
    abs_mass: DMatrix<f64>,
    mass: DMatrix<f64>,
}

impl DynamicStiffness {
    fn new(model: &LinearModel) -> Self {
        let displacement = model.displacement_matrix();
        let velocity = model.velocity_matrix();
        DynamicStiffness {
            abs_displacement: displacement.abs(),
            abs_velocity: velocity.abs(),
            abs_mass: model.mass().abs(),
            mass: model.mass().clone(),
            displacement,
            velocity,
        }
    }

    /// `Z(ω) = K + H − ω² M + iω (C + G)`.
    fn matrix(&self, omega: f64) -> DMatrix<Complex<f64>> {
        (&self.displacement - &self.mass * (omega * omega))
            .zip_map(&(&self.velocity * omega), Complex::new)
    }

    /// `Z(ω)` factored, and the condition number `κ = ‖Z⁻¹‖₁ ‖terms‖₁` of solving with it; an
    /// error when κ is above [`FRF_CONDITION_LIMIT`] (or not finite).
    fn factor(&self, omega: f64) -> Result<(Lu<Complex<f64>>, f64), Error> {
        let w2 = omega * omega;
        let z = self.matrix(omega);
        let terms = &self.abs_displacement + &self.abs_mass * w2 + &self.abs_velocity * omega.abs();
        let lu = Lu::factor(&z);
        let condition = linalg::norm1(&terms) * lu.inverse_norm1();
        if acceptable(condition) {
            Ok((lu, condition))
        } else {
            Err(singular_at(omega))
        }
    }
}

/// The frequency response by a complex LU solve of `Z(ω) H = B` at each ω: any damping,
/// gyroscopic and circulatory terms included, with the condition of each solve in
/// [`FrequencyResponse::conditions`]. See [`FrequencyResponse`] for an example.
///
/// # Errors
/// [`Error::NonFiniteValue`] for a non-finite frequency, [`Error::InvalidArgument`] (naming ω)
/// where `Z(ω)` is singular to working precision, at an undamped resonance: condition number
/// above [`FRF_CONDITION_LIMIT`].
pub fn frf_direct(
    model: &LinearModel,
    omegas: &[f64],
    kind: FrfKind,
) -> Result<FrequencyResponse, Error> {
    check_frequencies(omegas)?;
    let b = model.input_matrix().map(|v| Complex::new(v, 0.0));
    let z = DynamicStiffness::new(model);
    let mut values = Vec::with_capacity(omegas.len());
    let mut conditions = Vec::with_capacity(omegas.len());
    for &w in omegas {
        let (lu, condition) = z.factor(w)?;
        let h = finite(lu.solve(&b)).ok_or_else(|| singular_at(w))?;
        values.push(flatten(&h, kind.factor(w), w)?);
        conditions.push(condition);
    }
    Ok(FrequencyResponse {
        kind,
        coordinates: model.coordinates().to_vec(),
        inputs: model.inputs().to_vec(),
        frequencies: omegas.to_vec(),
        values,
        conditions,
    })
}

/// The entries of `factor · H`, row by row; an error if one is not finite (ω so large that ω²
/// overflows).
fn flatten(
    h: &DMatrix<Complex<f64>>,
    factor: Complex<f64>,
    omega: f64,
) -> Result<Vec<[f64; 2]>, Error> {
    let mut row = Vec::with_capacity(h.len());
    for i in 0..h.nrows() {
        for j in 0..h.ncols() {
            let v = h[(i, j)] * factor;
            if !(v.re.is_finite() && v.im.is_finite()) {
                return Err(Error::NonFiniteValue {
                    name: format!("the frequency response at ω = {omega}"),
                    value: if v.re.is_finite() { v.im } else { v.re },
                });
            }
            row.push([v.re, v.im]);
        }
    }
    Ok(row)
}

/// The larger of two condition numbers, NaN counting as infinite.
fn worse(a: f64, b: f64) -> f64 {
    if b.is_nan() { f64::INFINITY } else { a.max(b) }
}

/// The frequency response by modal superposition of a proportionally damped model,
/// `H(ω) = Σ_r u_r (u_rᵀ B) / (ω_r² − ω² + iω c_r)`: the modes once
/// ([`ModalSuperposition::new`]), then O(n² r) per frequency. To reuse the modes for several
/// grids, call [`ModalSuperposition::frequency_response`].
///
/// ```
/// use eom_core::numeric::{FrfKind, LinearModel, frf_direct, frf_modal};
/// use nalgebra::dmatrix;
/// let (m, k) = (dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![2.0, -1.0; -1.0, 2.0]);
/// let model = LinearModel::builder(m.clone(), k.clone())
///     .damping(&k * 0.01)
///     .input_matrix(dmatrix![1.0; 0.0])
///     .build()?;
/// let omegas = [0.5, 1.0, 1.5];
/// let by_modes = frf_modal(&model, &omegas, FrfKind::Accelerance)?;
/// let direct = frf_direct(&model, &omegas, FrfKind::Accelerance)?;
/// for k in 0..3 {
///     assert!((by_modes.entry(k, 1, 0) - direct.entry(k, 1, 0)).norm() < 1e-12);
/// }
/// # Ok::<(), eom_core::Error>(())
/// ```
///
/// # Errors
/// Those of [`ModalSuperposition::new`] (a model whose damping is not proportional:
/// use [`frf_direct`] or [`frf_complex_modes`]) and of
/// [`ModalSuperposition::frequency_response`].
pub fn frf_modal(
    model: &LinearModel,
    omegas: &[f64],
    kind: FrfKind,
) -> Result<FrequencyResponse, Error> {
    ModalSuperposition::new(model)?.frequency_response(omegas, kind)
}

impl ModalSuperposition {
    /// The frequency response by modal superposition,
    /// `H(ω) = Σ_r u_r (u_rᵀ B) / (ω_r² − ω² + iω c_r)` (a rigid-body mode gives
    /// `−u_r u_rᵀ B / ω²`), for the model's inputs; O(n² r) per frequency. The modes are
    /// computed once, by [`ModalSuperposition::new`], for any number of grids.
    ///
    /// # Errors
    /// [`Error::NonFiniteValue`] for a non-finite frequency, [`Error::InvalidArgument`] (naming
    /// ω) at an undamped resonance, where the condition of the modal solve (see
    /// [`FrequencyResponse::conditions`]) is above [`FRF_CONDITION_LIMIT`].
    pub fn frequency_response(
        &self,
        omegas: &[f64],
        kind: FrfKind,
    ) -> Result<FrequencyResponse, Error> {
        check_frequencies(omegas)?;
        let u = self.mode_shapes();
        let n = u.nrows();
        let modal_b = self.modal_input_matrix(); // n_modes × r
        let r = modal_b.ncols();
        let k_r = self.modal_stiffness();
        let c_r = self.modal_damping();
        let mut values = Vec::with_capacity(omegas.len());
        let mut conditions = Vec::with_capacity(omegas.len());
        let mut h = DMatrix::<Complex<f64>>::zeros(n, r);
        for &w in omegas {
            h.fill(Complex::new(0.0, 0.0));
            let mut condition = 0.0_f64;
            for m in 0..k_r.len() {
                let den = Complex::new(k_r[m] - w * w, w * c_r[m]);
                let terms = k_r[m].abs() + w * w + (w * c_r[m]).abs();
                condition = worse(condition, terms / den.norm());
                if !acceptable(condition) {
                    return Err(singular_at(w));
                }
                let g = den.inv();
                for j in 0..r {
                    let coef = g * modal_b[(m, j)];
                    for i in 0..n {
                        h[(i, j)] += coef * u[(i, m)];
                    }
                }
            }
            values.push(flatten(&h, kind.factor(w), w)?);
            conditions.push(condition);
        }
        Ok(FrequencyResponse {
            kind,
            coordinates: self.coordinates().to_vec(),
            inputs: self.inputs().to_vec(),
            frequencies: omegas.to_vec(),
            values,
            conditions,
        })
    }
}

/// Steady-state amplitude `X = Z(ω)⁻¹ Q₀` of the response `q(t) = Re(X e^{iωt})` to the
/// generalized force `Q(t) = Re(Q₀ e^{iωt})`.
///
/// ```
/// use eom_core::numeric::{LinearModel, harmonic_response};
/// use nalgebra::{Complex, dmatrix};
/// // The undamped absorber tuned to ω = 1: the main mass stands still there.
/// let model = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 0.2], dmatrix![1.2, -0.2; -0.2, 0.2])?;
/// let x = harmonic_response(&model, 1.0, &[Complex::new(1.0, 0.0), Complex::new(0.0, 0.0)])?;
/// assert!(x[0].norm() < 1e-14 && (x[1].re + 5.0).abs() < 1e-12);
/// # Ok::<(), eom_core::Error>(())
/// ```
///
/// # Errors
/// [`Error::DimensionMismatch`] for `Q₀` of the wrong length, [`Error::NonFiniteValue`] for a
/// non-finite ω, [`Error::InvalidArgument`] at an undamped resonance (the condition of the
/// solve, as in [`FrequencyResponse::conditions`], above [`FRF_CONDITION_LIMIT`]).
pub fn harmonic_response(
    model: &LinearModel,
    omega: f64,
    amplitude: &[Complex<f64>],
) -> Result<DVector<Complex<f64>>, Error> {
    let n = model.dof();
    if amplitude.len() != n {
        return Err(Error::DimensionMismatch {
            matrix: "harmonic force amplitude",
            expected: (n, 1),
            found: (amplitude.len(), 1),
        });
    }
    check_frequencies(&[omega])?;
    let rhs = DMatrix::from_column_slice(n, 1, amplitude);
    let (lu, _) = DynamicStiffness::new(model).factor(omega)?;
    let x = finite(lu.solve(&rhs)).ok_or_else(|| singular_at(omega))?;
    Ok(DVector::from_column_slice(x.as_slice()))
}

/// The frequency response by complex modes, for any damping: with `A = X Λ Yᵀ` (`Yᵀ X = I`),
///
/// ```text
/// H(ω) = [I 0] (iω I − A)⁻¹ B_ss = Σ_r X_q[:, r] (y_rᵀ B_ss) / (iω − λ_r)
/// ```
///
/// where `X_q` holds the displacement rows of the right eigenvectors.
///
/// ```
/// use eom_core::numeric::{FrfKind, LinearModel, frf_complex_modes, frf_direct};
/// use nalgebra::dmatrix;
/// // A damper on mass 1 only: non-proportional damping.
/// let model = LinearModel::builder(dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![2.0, -1.0; -1.0, 2.0])
///     .damping(dmatrix![0.3, 0.0; 0.0, 0.0])
///     .input_matrix(dmatrix![1.0; 0.0])
///     .build()?;
/// let by_modes = frf_complex_modes(&model, &[0.7, 1.9], FrfKind::Receptance)?;
/// let direct = frf_direct(&model, &[0.7, 1.9], FrfKind::Receptance)?;
/// assert!((by_modes.entry(1, 0, 0) - direct.entry(1, 0, 0)).norm() < 1e-12);
/// # Ok::<(), eom_core::Error>(())
/// ```
///
/// # Errors
/// Those of [`LinearModel::complex_modes`] (a defective state matrix, e.g. an undamped
/// rigid-body mode), [`Error::NonFiniteValue`] for a non-finite frequency,
/// [`Error::InvalidArgument`] (naming ω) at an eigenvalue on the imaginary axis, where the
/// condition of the modal solve (see [`FrequencyResponse::conditions`]) is above
/// [`FRF_CONDITION_LIMIT`].
pub fn frf_complex_modes(
    model: &LinearModel,
    omegas: &[f64],
    kind: FrfKind,
) -> Result<FrequencyResponse, Error> {
    check_frequencies(omegas)?;
    let ss = model.state_space()?;
    let modes = ss.complex_modes()?;
    let n = model.dof();
    let r = ss.b().ncols();
    let x = modes.right_eigenvectors();
    let beta = modes.left_eigenvectors().transpose() * ss.b().map(|v| Complex::new(v, 0.0));
    let lambda = modes.eigenvalues();
    let kappa = modes.condition_numbers();
    let mut values = Vec::with_capacity(omegas.len());
    let mut conditions = Vec::with_capacity(omegas.len());
    let mut h = DMatrix::<Complex<f64>>::zeros(n, r);
    for &w in omegas {
        h.fill(Complex::new(0.0, 0.0));
        let mut condition = 0.0_f64;
        for m in 0..lambda.len() {
            let den = Complex::new(0.0, w) - lambda[m];
            condition = worse(
                condition,
                kappa[m] * (w.abs() + lambda[m].norm()) / den.norm(),
            );
            if !acceptable(condition) {
                return Err(singular_at(w));
            }
            let g = den.inv();
            for j in 0..r {
                let coef = g * beta[(m, j)];
                for i in 0..n {
                    h[(i, j)] += coef * x[(i, m)];
                }
            }
        }
        values.push(flatten(&h, kind.factor(w), w)?);
        conditions.push(condition);
    }
    Ok(FrequencyResponse {
        kind,
        coordinates: model.coordinates().to_vec(),
        inputs: model.inputs().to_vec(),
        frequencies: omegas.to_vec(),
        values,
        conditions,
    })
}
