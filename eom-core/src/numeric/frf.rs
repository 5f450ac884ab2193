//! Frequency response `H(ω) = (K + H − ω² M + iω (C + G))⁻¹ B`, directly or by modes. The
//! conventions are documented on [`FrequencyResponse`].
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::linalg::{self, Lu};
use crate::numeric::modal::MassFactor;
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
    ///   On its eigen-reduction route ([`FrfRoute::StateSpaceEigen`]) the frequencies it keeps
    ///   report an upper bound of the same number instead, `β(ω) ‖terms‖₁` with
    ///   `β ≥ ‖Z(ω)⁻¹‖₁` from the eigen-decomposition (see [`frf_direct`]).
    /// - [`frf_modal`]: `κ = max_r (|ω_r²| + ω² + |ω c_r|) / |ω_r² − ω² + iω c_r|`, the same for
    ///   the diagonal modal dynamic stiffness.
    /// - [`frf_complex_modes`]: `κ = max_r κ_r (|ω| + |λ_r|) / |iω − λ_r|`, with the eigenvalue
    ///   condition numbers `κ_r` of [`ComplexModes::condition_numbers`](crate::numeric::ComplexModes::condition_numbers).
    #[serde(default)]
    pub conditions: Vec<f64>,
    /// How the response was computed ([`frf_direct`] chooses between its two routes).
    #[serde(default)]
    pub route: FrfRoute,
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
    /// The column sums of `|K + H|`, `|M|` and `|C + G|`.
    column_sums: [Vec<f64>; 3],
    /// `(i, j, (K + H)_ij, M_ij, (C + G)_ij)` over the union of their nonzeros, when it holds
    /// at most [`SPARSE_RESIDUAL_DENSITY`] of the entries.
    nonzeros: Option<Vec<Nonzero>>,
}

/// `(i, j, (K + H)_ij, M_ij, (C + G)_ij)`.
type Nonzero = (usize, usize, f64, f64, f64);

/// The largest fraction of nonzero entries at which the reduction route's residuals are
/// computed entry by entry rather than by dense products.
const SPARSE_RESIDUAL_DENSITY: f64 = 0.05;

impl DynamicStiffness {
    fn new(model: &LinearModel) -> Self {
        let displacement = model.displacement_matrix();
        let velocity = model.velocity_matrix();
        let (abs_displacement, abs_velocity) = (displacement.abs(), velocity.abs());
        let abs_mass = model.mass().abs();
        let sums = |m: &DMatrix<f64>| m.column_iter().map(|c| c.sum()).collect();
        let n = model.dof();
        let mass = model.mass();
        let mut nonzeros = Vec::new();
        let limit = (SPARSE_RESIDUAL_DENSITY * (n * n) as f64) as usize;
        'scan: for j in 0..n {
            for i in 0..n {
                let (d, m, v) = (displacement[(i, j)], mass[(i, j)], velocity[(i, j)]);
                if d != 0.0 || m != 0.0 || v != 0.0 {
                    if nonzeros.len() == limit {
                        nonzeros.clear();
                        nonzeros.shrink_to_fit();
                        break 'scan;
                    }
                    nonzeros.push((i, j, d, m, v));
                }
            }
        }
        let nonzeros = (!nonzeros.is_empty() || n == 0).then_some(nonzeros);
        DynamicStiffness {
            nonzeros,
            column_sums: [
                sums(&abs_displacement),
                sums(&abs_mass),
                sums(&abs_velocity),
            ],
            abs_displacement,
            abs_velocity,
            abs_mass,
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

    /// `‖ |K + H| + ω² |M| + |ω| |C + G| ‖₁`, from the column sums of the three terms.
    fn terms_norm1(&self, omega: f64) -> f64 {
        let (w2, w) = (omega * omega, omega.abs());
        let [displacement, mass, velocity] = &self.column_sums;
        (0..self.mass.ncols())
            .map(|j| displacement[j] + w2 * mass[j] + w * velocity[j])
            .fold(0.0, f64::max)
    }

    /// `‖Z(ω_k) H_k − B‖₁` for each frequency of `omegas`, with `H_k` the k-th n × r block of
    /// `h_re + i h_im` (three real products for the whole batch).
    fn residual_norms(
        &self,
        h_re: &DMatrix<f64>,
        h_im: &DMatrix<f64>,
        input: &DMatrix<f64>,
        omegas: &[f64],
    ) -> Vec<f64> {
        let (n, r) = input.shape();
        let columns = h_re.ncols();
        // Z H for every frequency: through the nonzeros when the matrices are sparse, else
        // three dense products of the stacked [Re H, Im H].
        let products = match &self.nonzeros {
            Some(_) => None,
            None => {
                let mut h = DMatrix::<f64>::zeros(n, 2 * columns);
                h.columns_mut(0, columns).copy_from(h_re);
                h.columns_mut(columns, columns).copy_from(h_im);
                Some([
                    linalg::matmul(&self.displacement, &h),
                    linalg::matmul(&self.mass, &h),
                    linalg::matmul(&self.velocity, &h),
                ])
            }
        };
        let mut res_re = vec![0.0_f64; n];
        let mut res_im = vec![0.0_f64; n];
        omegas
            .iter()
            .enumerate()
            .map(|(k, &w)| {
                let w2 = w * w;
                (0..r)
                    .map(|j| {
                        let c = k * r + j;
                        let b = column_of(input, j);
                        let (x_re, x_im) = (column_of(h_re, c), column_of(h_im, c));
                        match (&self.nonzeros, &products) {
                            (Some(nonzeros), _) => {
                                res_re.iter_mut().zip(b).for_each(|(x, b)| *x = -b);
                                res_im.fill(0.0);
                                for &(i, l, d, m, v) in nonzeros {
                                    let stiffness = d - w2 * m;
                                    let damping = w * v;
                                    res_re[i] += stiffness * x_re[l] - damping * x_im[l];
                                    res_im[i] += stiffness * x_im[l] + damping * x_re[l];
                                }
                            }
                            (None, Some([dh, mh, vh])) => {
                                let (re, im) = (c, columns + c);
                                let (d_re, d_im) = (column_of(dh, re), column_of(dh, im));
                                let (m_re, m_im) = (column_of(mh, re), column_of(mh, im));
                                let (v_re, v_im) = (column_of(vh, re), column_of(vh, im));
                                for i in 0..n {
                                    res_re[i] = d_re[i] - w2 * m_re[i] - w * v_im[i] - b[i];
                                    res_im[i] = d_im[i] - w2 * m_im[i] + w * v_re[i];
                                }
                            }
                            (None, None) => unreachable!(
                                "dense products are formed when there are no nonzero lists"
                            ),
                        }
                        // |z| without hypot's care: an overflow makes the bound infinite, and
                        // the frequency goes to the LU.
                        res_re
                            .iter()
                            .zip(&res_im)
                            .map(|(a, b)| (a * a + b * b).sqrt())
                            .sum::<f64>()
                    })
                    .fold(0.0, f64::max)
            })
            .collect()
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

/// The frequency response `H(ω) = Z(ω)⁻¹ B` for any damping, gyroscopic and circulatory terms,
/// with the condition of each frequency's solve in [`FrequencyResponse::conditions`] and the
/// route taken in [`FrequencyResponse::route`]. See [`FrequencyResponse`] for an example.
///
/// Two routes, chosen here:
/// - **Per-frequency LU** ([`FrfRoute::DynamicStiffnessLu`]): a complex LU of `Z(ω)` at each ω,
///   O(n³) each. Taken for grids of fewer than [`FRF_REDUCTION_MIN_FREQUENCIES`] frequencies,
///   for a model without inputs, and when the reduction below is not to be trusted.
/// - **Eigen-reduction** ([`FrfRoute::StateSpaceEigen`]): the real eigendecomposition of the
///   scaled state matrix once, `A = P D P⁻¹` (x = [q; q̇/σ], σ = √‖M⁻¹(K + H)‖₁), then
///   `H(ω) = P_q (iω − D)⁻¹ P⁻¹ [0; M⁻¹B/σ]`, O(n² r) per frequency (two real matrix
///   products per batch of frequencies). It is refused as a whole when `κ₁(P) > 10¹⁰` (a
///   defective or nearly defective state matrix). Each frequency's result is then checked a
///   posteriori: with the residual `R = Z(ω) Ĥ − B` and the bound
///   `‖Z⁻¹‖₁ ≤ β(ω) = Σ_b ‖P_q[:, b]‖₁ ‖(iω − D_b)⁻¹‖₁ ‖W[b, :]‖₁` (`W = P⁻¹[:, n..] M⁻¹/σ`, blocks
///   b of D), the relative error `‖Ĥ − H‖₁ / ‖Ĥ‖₁ ≤ β ‖R‖₁ / ‖Ĥ‖₁` must be at most
///   [`FRF_REDUCTION_TOLERANCE`] and `κ` (below) at most [`FRF_CONDITION_LIMIT`]; a frequency
///   that fails is solved by the LU (and listed in the route), so the result agrees with the
///   LU route to about `FRF_REDUCTION_TOLERANCE` plus the LU's own error `κ ε`, and the
///   resonance error is raised exactly where the LU route raises it.
///
/// `conditions[k]`: on the LU route (and for the frequencies solved by LU) the estimate
/// `‖Z⁻¹‖₁ ‖terms‖₁` of [`FrequencyResponse::conditions`]; on the reduction route the upper
/// bound `β(ω) ‖terms‖₁` of the same number (larger than the LU's lower-bound estimate by up to
/// about `κ₁(P)` for strongly coupled modes).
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
    let reduction = (omegas.len() >= FRF_REDUCTION_MIN_FREQUENCIES && b.ncols() > 0)
        .then(|| Reduction::new(model))
        .flatten();
    let mut values = Vec::with_capacity(omegas.len());
    let mut conditions = Vec::with_capacity(omegas.len());
    let by_lu = |w: f64| -> Result<(Vec<[f64; 2]>, f64), Error> {
        let (lu, condition) = z.factor(w)?;
        let h = finite(lu.solve(&b)).ok_or_else(|| singular_at(w))?;
        Ok((flatten(&h, kind.factor(w), w)?, condition))
    };
    let route = match reduction {
        None => {
            for &w in omegas {
                let (row, condition) = by_lu(w)?;
                values.push(row);
                conditions.push(condition);
            }
            FrfRoute::DynamicStiffnessLu
        }
        Some(reduction) => {
            let (n, r) = (model.dof(), b.ncols());
            let mut lu_frequencies = Vec::new();
            for (batch_number, batch) in omegas.chunks(REDUCTION_BATCH).enumerate() {
                let (h_re, h_im, bounds) = reduction.responses(batch);
                let residuals = z.residual_norms(&h_re, &h_im, model.input_matrix(), batch);
                for (k, &w) in batch.iter().enumerate() {
                    let h = DMatrix::from_fn(n, r, |i, j| {
                        Complex::new(h_re[(i, k * r + j)], h_im[(i, k * r + j)])
                    });
                    let condition = z.terms_norm1(w) * bounds[k];
                    let error = if residuals[k] == 0.0 {
                        0.0
                    } else {
                        bounds[k] * residuals[k] / linalg::norm1(&h)
                    };
                    let kept = error <= FRF_REDUCTION_TOLERANCE && acceptable(condition);
                    match kept.then(|| finite(h)).flatten() {
                        Some(h) => {
                            values.push(flatten(&h, kind.factor(w), w)?);
                            conditions.push(condition);
                        }
                        None => {
                            lu_frequencies.push(batch_number * REDUCTION_BATCH + k);
                            let (row, condition) = by_lu(w)?;
                            values.push(row);
                            conditions.push(condition);
                        }
                    }
                }
            }
            FrfRoute::StateSpaceEigen { lu_frequencies }
        }
    };
    Ok(FrequencyResponse {
        kind,
        coordinates: model.coordinates().to_vec(),
        inputs: model.inputs().to_vec(),
        frequencies: omegas.to_vec(),
        values,
        conditions,
        route,
    })
}

/// The smallest grid on which [`frf_direct`] tries the eigen-reduction route: below it the
/// per-frequency LU costs less than the one-time eigendecomposition.
pub const FRF_REDUCTION_MIN_FREQUENCIES: usize = 64;

/// The a-posteriori bound on the relative error of the reduction route's `H(ω)` (in the 1-norm)
/// under which [`frf_direct`] keeps it; above it that frequency is solved by LU.
pub const FRF_REDUCTION_TOLERANCE: f64 = 1e-9;

/// The largest condition number `κ₁(P)` of the (column-equilibrated) eigenvector matrix that the
/// reduction route accepts; above it the state matrix is too close to defective for the route to
/// pay (nearly every frequency would fail [`FRF_REDUCTION_TOLERANCE`]) and every frequency is
/// solved by LU.
const REDUCTION_CONDITION_LIMIT: f64 = 1e10;

/// Frequencies per batch of the reduction route (bounds its work space to about
/// `(2n + 4n) · REDUCTION_BATCH · r` numbers).
const REDUCTION_BATCH: usize = 256;

/// How [`frf_direct`] (and the other FRF functions) computed a [`FrequencyResponse`].
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FrfRoute {
    /// One complex LU of `Z(ω)` per frequency.
    #[default]
    DynamicStiffnessLu,
    /// The real eigendecomposition of the (scaled) state matrix once, then O(n² r) per
    /// frequency, each frequency kept only when its a-posteriori error bound is below
    /// [`FRF_REDUCTION_TOLERANCE`]; the frequencies (indices into the grid) that failed it were
    /// solved by LU instead.
    StateSpaceEigen {
        /// Indices of the frequencies solved by LU.
        lu_frequencies: Vec<usize>,
    },
    /// Modal superposition of a proportionally damped model ([`frf_modal`]).
    Modal,
    /// Complex modes ([`frf_complex_modes`]).
    ComplexModes,
}

/// One eigenvalue of the state matrix in real form: a real λ (one column of `P`) or a
/// conjugate pair `a ± ib` (two columns `p, q` with `A [p q] = [p q] [[a, b], [−b, a]]`).
#[derive(Debug, Clone, Copy)]
enum Block {
    Real { column: usize, lambda: f64 },
    Pair { column: usize, re: f64, im: f64 },
}

/// `(sI − D_b)⁻¹` of one block at `s = iω` applied to `g`: one value, or two for a pair; and
/// the block inverse's 1-norm.
impl Block {
    fn columns(self) -> std::ops::Range<usize> {
        match self {
            Block::Real { column, .. } => column..column + 1,
            Block::Pair { column, .. } => column..column + 2,
        }
    }
}

/// The eigen-reduction of `Z(ω)⁻¹ B`: with the scaled state `x = [q; q̇/σ]`,
///
/// ```text
/// A = [[0, σI], [−M⁻¹(K + H)/σ, −M⁻¹(C + G)]] = P D P⁻¹        (D real block diagonal)
/// Z(ω)⁻¹ = P_q (iω − D)⁻¹ W,   W = P⁻¹[:, n..] M⁻¹ / σ,   H(ω) = P_q (iω − D)⁻¹ (W B)
/// ```
///
/// with `P_q` the displacement rows of `P`. Each frequency then costs the 1 × 1 and 2 × 2 block
/// solves and one product with `P_q`, done for a batch of frequencies as two real products.
struct Reduction {
    /// `P_q` (n × 2n).
    displacement_rows: DMatrix<f64>,
    blocks: Vec<Block>,
    /// `W B` (2n × r).
    modal_input: DMatrix<f64>,
    /// Per block, `‖P_q[:, b]‖₁ ‖W[b, :]‖₁`: `‖Z⁻¹‖₁ ≤ Σ_b this · ‖(iω − D_b)⁻¹‖₁`.
    block_bounds: Vec<f64>,
}

impl Reduction {
    /// The reduction of the model, or `None` when it is not to be trusted (the eigensolver
    /// failed, a non-finite value, or `κ₁(P)` above [`REDUCTION_CONDITION_LIMIT`]).
    fn new(model: &LinearModel) -> Option<Self> {
        let n = model.dof();
        let mass = MassFactor::new(model).ok()?;
        let stiffness = mass.solve(&model.displacement_matrix());
        let velocity = mass.solve(&model.velocity_matrix());
        let sigma = match linalg::norm1(&stiffness).sqrt() {
            s if s > 0.0 && s.is_finite() => s,
            _ => 1.0,
        };
        let size = 2 * n;
        let mut a = DMatrix::<f64>::zeros(size, size);
        for i in 0..n {
            a[(i, n + i)] = sigma;
        }
        a.view_mut((n, 0), (n, n)).copy_from(&(stiffness / -sigma));
        a.view_mut((n, n), (n, n)).copy_from(&(-velocity));
        let eigen = linalg::general_eigen_right(&a).ok()?;
        if !(eigen.right.iter().chain(&eigen.re).chain(&eigen.im)).all(|v| v.is_finite()) {
            return None;
        }
        let blocks: Vec<Block> = eigen
            .units()
            .into_iter()
            .map(|(column, pair)| {
                if pair {
                    Block::Pair {
                        column,
                        re: eigen.re[column],
                        im: eigen.im[column],
                    }
                } else {
                    Block::Real {
                        column,
                        lambda: eigen.re[column],
                    }
                }
            })
            .collect();
        let mut p = eigen.right;
        // Equilibrate: unit 2-norm per block (one real scale keeps a pair's 2 × 2 form).
        for block in &blocks {
            let columns = block.columns();
            let norm = columns
                .clone()
                .map(|j| p.column(j).norm_squared())
                .sum::<f64>()
                .sqrt();
            // Also catches a NaN norm.
            if norm.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            for j in columns {
                p.column_mut(j).scale_mut(1.0 / norm);
            }
        }
        let inverse = Lu::factor(&p).inverse();
        let condition = linalg::norm1(&p) * linalg::norm1(&inverse);
        // NaN (a singular P) fails too.
        if condition.is_nan() || condition > REDUCTION_CONDITION_LIMIT {
            return None;
        }
        // W = P⁻¹[:, n..] M⁻¹ / σ = (M⁻¹ P⁻¹[:, n..]ᵀ)ᵀ / σ (M symmetric).
        let w = mass
            .solve(&inverse.view((0, n), (size, n)).transpose())
            .transpose()
            / sigma;
        let modal_input = &w * model.input_matrix();
        let displacement_rows = p.rows(0, n).into_owned();
        let block_bounds = blocks
            .iter()
            .map(|block| {
                let columns = block.columns();
                let left = columns
                    .clone()
                    .map(|j| {
                        displacement_rows
                            .column(j)
                            .iter()
                            .map(|v| v.abs())
                            .sum::<f64>()
                    })
                    .fold(0.0, f64::max);
                let right = (0..n)
                    .map(|k| columns.clone().map(|j| w[(j, k)].abs()).sum::<f64>())
                    .fold(0.0, f64::max);
                left * right
            })
            .collect();
        Some(Reduction {
            displacement_rows,
            blocks,
            modal_input,
            block_bounds,
        })
    }

    /// `H(ω_k)` for each ω_k of `omegas`, as the real and imaginary parts of the n × (F r)
    /// matrix `[H(ω_1) … H(ω_F)]`, and the bound `‖Z(ω_k)⁻¹‖₁ ≤ Σ_b ‖P_q[:, b]‖₁
    /// ‖(iω_k − D_b)⁻¹‖₁ ‖W[b, :]‖₁` for each.
    fn responses(&self, omegas: &[f64]) -> (DMatrix<f64>, DMatrix<f64>, Vec<f64>) {
        let size = self.displacement_rows.ncols();
        let r = self.modal_input.ncols();
        let g = &self.modal_input;
        let mut v_re = DMatrix::<f64>::zeros(size, omegas.len() * r);
        let mut v_im = DMatrix::<f64>::zeros(size, omegas.len() * r);
        let mut bounds = Vec::with_capacity(omegas.len());
        for (k, &w) in omegas.iter().enumerate() {
            let s = Complex::new(0.0, w);
            let mut bound = 0.0_f64;
            for (block, weight) in self.blocks.iter().zip(&self.block_bounds) {
                match *block {
                    Block::Real { column, lambda } => {
                        let inv = (s - lambda).inv();
                        bound += weight * inv.norm();
                        for j in 0..r {
                            let v = inv * g[(column, j)];
                            v_re[(column, k * r + j)] = v.re;
                            v_im[(column, k * r + j)] = v.im;
                        }
                    }
                    Block::Pair { column, re, im } => {
                        // (sI − [[a, b], [−b, a]])⁻¹ = [[s − a, b], [−b, s − a]] / ((s − a)² + b²)
                        let shifted = s - re;
                        let inv_det = (shifted * shifted + im * im).inv();
                        bound += weight * (shifted.norm() + im.abs()) * inv_det.norm();
                        for j in 0..r {
                            let (g1, g2) = (g[(column, j)], g[(column + 1, j)]);
                            let v1 = (shifted * g1 + im * g2) * inv_det;
                            let v2 = (shifted * g2 - im * g1) * inv_det;
                            v_re[(column, k * r + j)] = v1.re;
                            v_im[(column, k * r + j)] = v1.im;
                            v_re[(column + 1, k * r + j)] = v2.re;
                            v_im[(column + 1, k * r + j)] = v2.im;
                        }
                    }
                }
            }
            bounds.push(bound);
        }
        let h_re = linalg::matmul(&self.displacement_rows, &v_re);
        let h_im = linalg::matmul(&self.displacement_rows, &v_im);
        (h_re, h_im, bounds)
    }
}

/// Column `c` of a matrix, as a slice.
fn column_of(m: &DMatrix<f64>, c: usize) -> &[f64] {
    let n = m.nrows();
    &m.as_slice()[c * n..(c + 1) * n]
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

/// One frequency's entries of `H`, row by row, as `[re, im]`.
type FrfRow = Vec<[f64; 2]>;

/// The frequency response rows and conditions of a modal superposition,
/// `H(ω) = Σ_m shapes[0..n, m] inputs[m, :] / d_m(ω)` (the first `n` rows of the shapes: the
/// displacements of state-space vectors), at every ω of `omegas`: `mode(m, ω)` gives
/// the denominator `d_m(ω)` and the condition of the mode's term, the worst of which is the
/// frequency's condition (both modal routes, with real or complex modes).
///
/// # Errors
/// [`Error::InvalidArgument`] (naming ω) where that condition passes [`FRF_CONDITION_LIMIT`];
/// [`Error::NonFiniteValue`] for an entry that overflows.
fn superpose<S, B>(
    omegas: &[f64],
    kind: FrfKind,
    n: usize,
    shapes: &DMatrix<S>,
    inputs: &DMatrix<B>,
    mode: impl Fn(usize, f64) -> (Complex<f64>, f64),
) -> Result<(Vec<FrfRow>, Vec<f64>), Error>
where
    S: nalgebra::Scalar + Copy,
    B: nalgebra::Scalar + Copy,
    Complex<f64>: std::ops::Mul<S, Output = Complex<f64>> + std::ops::Mul<B, Output = Complex<f64>>,
{
    let r = inputs.ncols();
    let mut values = Vec::with_capacity(omegas.len());
    let mut conditions = Vec::with_capacity(omegas.len());
    let mut h = DMatrix::<Complex<f64>>::zeros(n, r);
    for &w in omegas {
        h.fill(Complex::new(0.0, 0.0));
        let mut condition = 0.0_f64;
        for m in 0..inputs.nrows() {
            let (den, term_condition) = mode(m, w);
            condition = worse(condition, term_condition);
            if !acceptable(condition) {
                return Err(singular_at(w));
            }
            let g = den.inv();
            for j in 0..r {
                let coef = g * inputs[(m, j)];
                for i in 0..n {
                    h[(i, j)] += coef * shapes[(i, m)];
                }
            }
        }
        values.push(flatten(&h, kind.factor(w), w)?);
        conditions.push(condition);
    }
    Ok((values, conditions))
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
        let modal_b = self.modal_input_matrix(); // n_modes × r
        let k_r = self.modal_stiffness();
        let c_r = self.modal_damping();
        let (values, conditions) = superpose(omegas, kind, u.nrows(), u, modal_b, |m, w| {
            let den = Complex::new(k_r[m] - w * w, w * c_r[m]);
            (
                den,
                (k_r[m].abs() + w * w + (w * c_r[m]).abs()) / den.norm(),
            )
        })?;
        Ok(FrequencyResponse {
            kind,
            coordinates: self.coordinates().to_vec(),
            inputs: self.inputs().to_vec(),
            frequencies: omegas.to_vec(),
            values,
            conditions,
            route: FrfRoute::Modal,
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
    let x = modes.right_eigenvectors();
    let beta = modes.left_eigenvectors().transpose() * ss.b().map(|v| Complex::new(v, 0.0));
    let lambda = modes.eigenvalues();
    let kappa = modes.condition_numbers();
    let (values, conditions) = superpose(omegas, kind, n, x, &beta, |m, w| {
        let den = Complex::new(0.0, w) - lambda[m];
        (den, kappa[m] * (w.abs() + lambda[m].norm()) / den.norm())
    })?;
    Ok(FrequencyResponse {
        kind,
        coordinates: model.coordinates().to_vec(),
        inputs: model.inputs().to_vec(),
        frequencies: omegas.to_vec(),
        values,
        conditions,
        route: FrfRoute::ComplexModes,
    })
}
