//! Frequency response `H(ω) = (K + H − ω² M + iω (C + G))⁻¹ B`, directly or by modes. The
//! conventions are documented on [`FrequencyResponse`].
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::linalg::Lu;
use crate::numeric::response::ModalSuperposition;
use crate::numeric::response::types::{csv_field, write_row};
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::io::{self, Write};

/// Which response quantity per unit input.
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

/// The dynamic stiffness `Z(ω) = K + H − ω² M + iω (C + G)`.
pub fn dynamic_stiffness(model: &LinearModel, omega: f64) -> DMatrix<Complex<f64>> {
    let s = model.displacement_matrix() - model.mass() * (omega * omega);
    let d = model.velocity_matrix() * omega;
    DMatrix::from_fn(model.dof(), model.dof(), |i, j| {
        Complex::new(s[(i, j)], d[(i, j)])
    })
}

/// Solves `Z X = B` by the complex LU of the linear-algebra layer. `None` when the solution is not
/// finite (Z singular).
fn solve_complex(
    z: &DMatrix<Complex<f64>>,
    b: &DMatrix<Complex<f64>>,
) -> Option<DMatrix<Complex<f64>>> {
    let out = Lu::factor(z).solve(b);
    out.iter()
        .all(|v| v.re.is_finite() && v.im.is_finite())
        .then_some(out)
}

fn singular_at(omega: f64) -> Error {
    Error::InvalidArgument {
        argument: "the frequency ω (rad/s)",
        value: omega,
        requirement: "away from the undamped resonances, where the dynamic stiffness is singular",
    }
}

/// The frequency response by a complex LU solve of `Z(ω) H = B` at each ω.
///
/// # Errors
/// [`Error::NonFiniteValue`] for a non-finite frequency, [`Error::InvalidArgument`] where
/// `Z(ω)` is singular.
pub fn frf_direct(
    model: &LinearModel,
    omegas: &[f64],
    kind: FrfKind,
) -> Result<FrequencyResponse, Error> {
    check_frequencies(omegas)?;
    let b = model.input_matrix().map(|v| Complex::new(v, 0.0));
    let mut values = Vec::with_capacity(omegas.len());
    for &w in omegas {
        let h = solve_complex(&dynamic_stiffness(model, w), &b).ok_or_else(|| singular_at(w))?;
        values.push(flatten(&h, kind.factor(w)));
    }
    Ok(FrequencyResponse {
        kind,
        coordinates: model.coordinates().to_vec(),
        inputs: model.inputs().to_vec(),
        frequencies: omegas.to_vec(),
        values,
    })
}

fn flatten(h: &DMatrix<Complex<f64>>, factor: Complex<f64>) -> Vec<[f64; 2]> {
    let mut row = Vec::with_capacity(h.len());
    for i in 0..h.nrows() {
        for j in 0..h.ncols() {
            let v = h[(i, j)] * factor;
            row.push([v.re, v.im]);
        }
    }
    row
}

/// The frequency response by modal superposition of a proportionally damped model,
/// `H(ω) = Σ_r u_r (u_rᵀ B) / (ω_r² − ω² + iω c_r)`; O(n² r) per frequency after the modes.
///
/// # Errors
/// [`Error::DimensionMismatch`] if `input_matrix` does not have n rows,
/// [`Error::NonFiniteValue`] for a non-finite frequency, [`Error::InvalidArgument`] at an
/// undamped resonance.
pub fn frf_modal(
    modes: &ModalSuperposition,
    input_matrix: &DMatrix<f64>,
    input_names: &[String],
    omegas: &[f64],
    kind: FrfKind,
) -> Result<FrequencyResponse, Error> {
    check_frequencies(omegas)?;
    let u = modes.mode_shapes();
    let n = u.nrows();
    if input_matrix.nrows() != n {
        return Err(Error::DimensionMismatch {
            matrix: "input matrix",
            expected: (n, input_matrix.ncols()),
            found: input_matrix.shape(),
        });
    }
    let r = input_matrix.ncols();
    let modal_b = u.transpose() * input_matrix; // n_modes × r
    let k_r = modes.modal_stiffness();
    let c_r = modes.modal_damping();
    let mut values = Vec::with_capacity(omegas.len());
    let mut h = DMatrix::<Complex<f64>>::zeros(n, r);
    for &w in omegas {
        h.fill(Complex::new(0.0, 0.0));
        for m in 0..k_r.len() {
            let den = Complex::new(k_r[m] - w * w, w * c_r[m]);
            if den.norm() == 0.0 {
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
        values.push(flatten(&h, kind.factor(w)));
    }
    let coordinates = modes.coordinates().to_vec();
    Ok(FrequencyResponse {
        kind,
        coordinates,
        inputs: if input_names.len() == r {
            input_names.to_vec()
        } else {
            (0..r).map(|j| format!("u{}", j + 1)).collect()
        },
        frequencies: omegas.to_vec(),
        values,
    })
}

/// Steady-state amplitude `X = Z(ω)⁻¹ Q₀` of the response `q(t) = Re(X e^{iωt})` to the
/// generalized force `Q(t) = Re(Q₀ e^{iωt})`.
///
/// # Errors
/// [`Error::DimensionMismatch`] for `Q₀` of the wrong length, [`Error::InvalidArgument`] at an
/// undamped resonance.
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
    let x =
        solve_complex(&dynamic_stiffness(model, omega), &rhs).ok_or_else(|| singular_at(omega))?;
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
/// # Errors
/// Those of [`LinearModel::complex_modes`] (a defective state matrix, e.g. an undamped
/// rigid-body mode), [`Error::NonFiniteValue`] for a non-finite frequency,
/// [`Error::InvalidArgument`] at an eigenvalue on the imaginary axis.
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
    let mut values = Vec::with_capacity(omegas.len());
    let mut h = DMatrix::<Complex<f64>>::zeros(n, r);
    for &w in omegas {
        h.fill(Complex::new(0.0, 0.0));
        for m in 0..lambda.len() {
            let den = Complex::new(0.0, w) - lambda[m];
            if den.norm() == 0.0 {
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
        values.push(flatten(&h, kind.factor(w)));
    }
    Ok(FrequencyResponse {
        kind,
        coordinates: model.coordinates().to_vec(),
        inputs: model.inputs().to_vec(),
        frequencies: omegas.to_vec(),
        values,
    })
}
