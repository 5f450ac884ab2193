//! Undamped modes: the generalized symmetric eigenproblem `K u = ω² M u` by Cholesky reduction.
//! The conventions are documented on [`Modes`].
use crate::numeric::LinearModel;
use crate::numeric::display;
use crate::numeric::linalg::{self, Cholesky, Lu};
use crate::numeric::linear::{check_finite, check_symmetry};
use crate::{Error, MatrixKind};
use nalgebra::{DMatrix, DVector};
use std::fmt;
use std::ops::Range;

/// The rounding level of the eigenvalues of `K u = ω² M u`, per degree of freedom and relative
/// to the largest `|ω²|`: an eigenvalue with `|ω²_r| ≤ RIGID_BODY_TOLERANCE · n · max_s |ω²_s|`
/// cannot be told from zero and is a rigid-body mode (see [`Modes`]). It is 8 ε: a
/// backward-stable symmetric eigensolver returns every eigenvalue of the reduced matrix
/// `A = L⁻¹ K L⁻ᵀ` to within a small multiple of `n ε ‖A‖₂ = n ε max|ω²|`, whatever its size
/// (Weyl's theorem); the computed ω² of exact rigid-body modes stay below `0.3 n ε max|ω²|` on
/// free-free chains whose masses span eight decades and stiffnesses ten.
pub const RIGID_BODY_TOLERANCE: f64 = 8.0 * f64::EPSILON;

/// Relative gap under which two neighbouring eigenvalues form a cluster of repeated frequencies:
/// `|ω²_{r+1} − ω²_r| ≤ REPEATED_FREQUENCY_TOLERANCE · max(|ω²_r|, |ω²_{r+1}|)` plus the rounding
/// level `RIGID_BODY_TOLERANCE · n · max_s |ω²_s|` (so that rigid-body modes, all at 0, form one
/// cluster). Judged against the pair itself: two distinct soft modes stay distinct next to a
/// stiff one.
pub const REPEATED_FREQUENCY_TOLERANCE: f64 = 1e-8;

/// Components of magnitude at most `SIGN_TOLERANCE · max_i |u_i|` are treated as zero by the
/// sign rule.
pub const SIGN_TOLERANCE: f64 = 1e-8;

/// The undamped modes of a [`LinearModel`]: solutions of `K u = ω² M u`.
///
/// ```
/// use eom_core::numeric::LinearModel;
/// use nalgebra::dmatrix;
/// // A free-free pair of unit masses on a unit spring: a rigid-body mode and ω = √2.
/// let modes = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![1.0, -1.0; -1.0, 1.0])?
///     .modes()?;
/// assert_eq!(modes.rigid_body_modes(), 1);
/// assert_eq!(modes.eigenvalues()[0], 0.0);
/// assert!((modes.natural_frequencies()[1] - 2f64.sqrt()).abs() < 1e-15);
/// let u = modes.mode_shapes(); // mass-normalized: [1, 1]/√2 and [1, −1]/√2
/// assert!((u[(0, 1)] - 0.5f64.sqrt()).abs() < 1e-15 && (u[(1, 1)] + 0.5f64.sqrt()).abs() < 1e-15);
/// println!("{modes}");
/// # Ok::<(), eom_core::Error>(())
/// ```
///
/// Undamped modes: the generalized symmetric eigenproblem
///
/// ```text
/// K u = ω² M u
/// ```
///
/// solved by Cholesky reduction: `M = L Lᵀ`, the symmetric matrix `A = L⁻¹ K L⁻ᵀ` has the same
/// eigenvalues, `A v = ω² v` with `vᵀ v = 1`, and `u = L⁻ᵀ v` is mass-normalized
/// (`Uᵀ M U = I`, `Uᵀ K U = Ω² = diag(ω²)`).
///
/// Conventions, all deterministic:
/// - **Order**: eigenvalues `ω²` ascending, signed: unstable modes (`ω² < 0`) come first, then
///   rigid-body modes (`ω² = 0`), then the elastic modes.
/// - **Rigid-body modes** are the eigenvalues at the rounding level of the reduced problem:
///   `|ω²_r| ≤ RIGID_BODY_TOLERANCE · n · max_s |ω²_s|` (8 n ε of the largest), where the
///   computed ω² cannot be told from zero; their `ω²` is reported as exactly `0`. Any larger
///   ω² is numerically meaningful and is an elastic (or unstable) mode, however small beside
///   the largest: a stiff link next to soft springs keeps its soft modes. With
///   `K = diag(1, 1e10)` the modes are ω = 1 and 1e5; a ratio of stiffnesses of about
///   `1 / (8 n ε)` (2.8e14 for n = 2) is where the soft mode is lost in the rounding of the
///   stiff one.
/// - **Unstable modes** (`ω² < 0`, an equilibrium that is a maximum of the potential energy in
///   some direction) are kept, with their negative `ω²`; their natural frequency does not exist
///   and is reported as NaN, and [`Modes::divergence_rates`] gives the growth rate `√(−ω²)`.
/// - **Signs**: each mass-normalized shape is flipped so that its first component of magnitude
///   above `SIGN_TOLERANCE · max_i |u_i|` is positive (Hatch's convention).
/// - **Repeated frequencies**: the shapes of a cluster of equal `ω²` (neighbours whose gap is
///   at most `REPEATED_FREQUENCY_TOLERANCE` of their own size, or at the rounding level; see
///   [`Modes::clusters`]) are an M-orthonormal basis of its eigenspace; which basis is the
///   eigensolver's choice, deterministic for a given input.
///
/// The modes are those of the conservative part `M, K`: damping `C`, gyroscopic `G` and
/// circulatory `H` matrices are ignored here (see [`ModalDamping`](crate::numeric::ModalDamping) and
/// [`ComplexModes`](crate::numeric::ComplexModes)).
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    eigenvalues: DVector<f64>,
    shapes: DMatrix<f64>,
    mass: DMatrix<f64>,
    coordinates: Vec<String>,
    unstable: usize,
    rigid_body: usize,
}

impl LinearModel {
    /// The undamped modes: solves `K u = ω² M u` by Cholesky reduction (see [`Modes`]
    /// for the order, sign and tolerance conventions, and an example).
    ///
    /// # Errors
    /// [`Error::NotPositiveDefinite`] if the Cholesky factorization of M fails (a model
    /// validated by the builder passes), [`Error::NoConvergence`] if the eigensolver fails or
    /// its result is not finite (an overflow in the scale of the input).
    pub fn modes(&self) -> Result<Modes, Error> {
        let n = self.dof();
        let factor = MassFactor::new(self)?;
        let a = factor.weighted_lower(self.stiffness());
        let (mut eigenvalues, v) = linalg::symmetric_eigen(a)?;
        check_finite_result("symmetric eigensolver", eigenvalues.as_slice(), n)?;
        let mut shapes = factor.back_transform(v);
        check_finite_result("symmetric eigensolver", shapes.as_slice(), n)?;
        let level = rounding_level(&eigenvalues);
        let mut unstable = 0;
        let mut rigid_body = 0;
        for value in eigenvalues.iter_mut() {
            if value.abs() <= level {
                *value = 0.0;
                rigid_body += 1;
            } else if *value < 0.0 {
                unstable += 1;
            }
        }
        for mut column in shapes.column_iter_mut() {
            let largest = column.amax();
            let first = column
                .iter()
                .copied()
                .find(|x| x.abs() > SIGN_TOLERANCE * largest);
            if first.is_some_and(|x| x < 0.0) {
                column.neg_mut();
            }
        }
        Ok(Modes {
            eigenvalues,
            shapes,
            mass: self.mass().clone(),
            coordinates: self.coordinates().to_vec(),
            unstable,
            rigid_body,
        })
    }

    /// The lower Cholesky factor `L` of the mass matrix, `M = L Lᵀ`.
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::dmatrix;
    /// let model = LinearModel::new(dmatrix![4.0, 2.0; 2.0, 5.0], dmatrix![1.0, 0.0; 0.0, 1.0])?;
    /// assert_eq!(model.mass_cholesky_factor()?, dmatrix![2.0, 0.0; 1.0, 2.0]);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::NotPositiveDefinite`] if M cannot be factored (a validated model's can).
    pub fn mass_cholesky_factor(&self) -> Result<DMatrix<f64>, Error> {
        Ok(MassFactor::new(self)?.lower())
    }

    /// The single symmetric matrix of the eigenproblem, `A = L⁻¹ K L⁻ᵀ` with `M = L Lᵀ`
    /// (Meirovitch §7.11): `A v = ω² v` has the eigenvalues of `K u = ω² M u`, with
    /// `u = L⁻ᵀ v`.
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::dmatrix;
    /// // M = diag(1, 4): A = M^-1/2 K M^-1/2.
    /// let model = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 4.0], dmatrix![2.0, -2.0; -2.0, 8.0])?;
    /// assert_eq!(model.mass_weighted_stiffness()?, dmatrix![2.0, -1.0; -1.0, 2.0]);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::NotPositiveDefinite`] if M cannot be factored (a validated model's can).
    pub fn mass_weighted_stiffness(&self) -> Result<DMatrix<f64>, Error> {
        Ok(MassFactor::new(self)?.weighted(self.stiffness()))
    }

    /// The Rayleigh quotient `R(u) = uᵀ K u / uᵀ M u` of a trial vector; it lies between the
    /// smallest and the largest `ω²` and equals `ω²_r` when `u` is mode r.
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::{dmatrix, dvector};
    /// let model = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![2.0, -1.0; -1.0, 2.0])?;
    /// // The trial vector [1, 1] is the first mode: R = ω₁² = 1.
    /// assert_eq!(model.rayleigh_quotient(&dvector![1.0, 1.0])?, 1.0);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a vector that is not of length n, [`Error::NonFinite`]
    /// for a non-finite entry, [`Error::ZeroVector`] for a zero vector.
    pub fn rayleigh_quotient(&self, trial: &DVector<f64>) -> Result<f64, Error> {
        check_vector("trial vector", trial, self.dof())?;
        let mu = self.mass() * trial;
        let denominator = trial.dot(&mu);
        if denominator == 0.0 {
            return Err(Error::ZeroVector {
                vector: "trial vector",
            });
        }
        Ok(trial.dot(&(self.stiffness() * trial)) / denominator)
    }

    /// The flexibility matrix `A = K⁻¹` of the model's stiffness: see [`flexibility`].
    ///
    /// # Errors
    /// Those of [`flexibility`].
    pub fn flexibility(&self) -> Result<DMatrix<f64>, Error> {
        flexibility(self.stiffness())
    }
}

/// The flexibility matrix `A = K⁻¹` of a stiffness matrix (influence coefficients: `a_ij` is the
/// displacement of coordinate i under a unit force on coordinate j), symmetric by Maxwell's
/// reciprocity. Needs only K: no mass matrix, no model.
///
/// ```
/// use eom_core::numeric::flexibility;
/// use nalgebra::dmatrix;
/// // Two springs k₁ = 2, k₂ = 4 in series from the ground: a₁₁ = 1/k₁, a₂₂ = 1/k₁ + 1/k₂.
/// let a = flexibility(&dmatrix![6.0, -4.0; -4.0, 4.0])?;
/// assert!((a[(0, 0)] - 0.5).abs() < 1e-15 && (a[(1, 1)] - 0.75).abs() < 1e-15);
/// # Ok::<(), eom_core::Error>(())
/// ```
///
/// # Errors
/// [`Error::NotSquare`], [`Error::NonFinite`] or [`Error::NotSymmetric`] for a K that is not a
/// finite symmetric square matrix; [`Error::SingularMatrix`] when K is singular to working
/// precision: when its reciprocal condition number `1 / (‖K‖₁ ‖K⁻¹‖₁)` (estimated from its LU
/// factorization, and reported as the error's `relative_pivot`) is at most
/// `RIGID_BODY_TOLERANCE · n` — the rule that makes a mode a rigid-body mode (see
/// [`RIGID_BODY_TOLERANCE`]): a model with rigid-body modes has no flexibility matrix, a stiff
/// link beside soft springs has one.
pub fn flexibility(stiffness: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    let name = MatrixKind::Stiffness.name();
    let n = stiffness.nrows();
    if stiffness.ncols() != n {
        return Err(Error::NotSquare {
            matrix: name,
            rows: n,
            cols: stiffness.ncols(),
        });
    }
    check_finite(name, stiffness)?;
    check_symmetry(name, stiffness, 1.0)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let lu = Lu::factor(stiffness);
    // The reciprocal condition number 1/κ₁(K); NaN or 0 when K is exactly singular.
    let reciprocal_condition = 1.0 / (linalg::norm1(stiffness) * lu.inverse_norm1());
    if reciprocal_condition.is_nan() || reciprocal_condition <= RIGID_BODY_TOLERANCE * n as f64 {
        return Err(Error::SingularMatrix {
            matrix: name,
            relative_pivot: reciprocal_condition,
        });
    }
    let mut inverse = lu.inverse();
    symmetrize(&mut inverse);
    Ok(inverse)
}

impl Modes {
    /// Number of modes (the number of degrees of freedom).
    pub fn len(&self) -> usize {
        self.eigenvalues.len()
    }

    /// True for a model without degrees of freedom.
    pub fn is_empty(&self) -> bool {
        self.eigenvalues.is_empty()
    }

    /// The eigenvalues `ω²_r` of `K u = ω² M u` (rad²/s²), ascending and signed: negative for
    /// unstable modes, exactly 0 for rigid-body modes.
    pub fn eigenvalues(&self) -> &DVector<f64> {
        &self.eigenvalues
    }

    /// The natural frequencies `ω_r = √(ω²_r)` in rad/s, ascending; 0 for rigid-body modes and
    /// NaN for unstable modes (which have no frequency; see [`Modes::divergence_rates`]).
    pub fn natural_frequencies(&self) -> DVector<f64> {
        self.eigenvalues
            .map(|w2| if w2 < 0.0 { f64::NAN } else { w2.sqrt() })
    }

    /// The natural frequencies `f_r = ω_r / 2π` in Hz (NaN for unstable modes).
    pub fn natural_frequencies_hz(&self) -> DVector<f64> {
        self.natural_frequencies()
            .map(|w| w / (2.0 * std::f64::consts::PI))
    }

    /// The periods `T_r = 2π / ω_r` in s: infinite for rigid-body modes, NaN for unstable ones.
    pub fn periods(&self) -> DVector<f64> {
        self.natural_frequencies().map(|w| {
            if w == 0.0 {
                f64::INFINITY
            } else {
                2.0 * std::f64::consts::PI / w
            }
        })
    }

    /// The growth rates `σ_r = √(−ω²_r)` (1/s) of unstable modes, whose motion grows as
    /// `e^{σ t}`; 0 for the other modes.
    pub fn divergence_rates(&self) -> DVector<f64> {
        self.eigenvalues
            .map(|w2| if w2 < 0.0 { (-w2).sqrt() } else { 0.0 })
    }

    /// The mass-normalized mode shapes as the columns of `U` (`Uᵀ M U = I`,
    /// `Uᵀ K U = diag(ω²)`), in the order of [`Modes::eigenvalues`].
    pub fn mode_shapes(&self) -> &DMatrix<f64> {
        &self.shapes
    }

    /// The mass matrix the shapes are normalized against.
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// The coordinate names (the rows of the shapes).
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }

    /// The number of unstable modes (`ω² < 0`).
    pub fn unstable_modes(&self) -> usize {
        self.unstable
    }

    /// True when no mode is unstable (rigid-body modes count as neutrally stable).
    pub fn is_stable(&self) -> bool {
        self.unstable == 0
    }

    /// The number of rigid-body modes (`ω² = 0` to the rounding level, see
    /// [`RIGID_BODY_TOLERANCE`]).
    pub fn rigid_body_modes(&self) -> usize {
        self.rigid_body
    }

    /// The indices of the rigid-body modes (they follow the unstable ones).
    pub fn rigid_body_indices(&self) -> Range<usize> {
        self.unstable..self.unstable + self.rigid_body
    }

    /// The indices of the elastic modes (`ω² > 0`).
    pub fn elastic_indices(&self) -> Range<usize> {
        self.unstable + self.rigid_body..self.len()
    }

    /// The rigid-body mode shapes as columns (n × number of rigid-body modes).
    pub fn rigid_body_mode_shapes(&self) -> DMatrix<f64> {
        let r = self.rigid_body_indices();
        self.shapes.columns(r.start, r.len()).into_owned()
    }

    /// The clusters of repeated eigenvalues (index ranges of length ≥ 1 covering all modes):
    /// neighbours `ω²_{r−1}, ω²_r` belong together when their gap is at most
    /// [`REPEATED_FREQUENCY_TOLERANCE`] times the larger of the two, plus the rounding level
    /// `RIGID_BODY_TOLERANCE · n · max|ω²|` (so all rigid-body modes form one cluster).
    pub fn clusters(&self) -> Vec<Range<usize>> {
        let floor = rounding_level(&self.eigenvalues);
        let mut clusters = Vec::new();
        let mut start = 0;
        for r in 1..=self.len() {
            if r == self.len() || {
                let (a, b) = (self.eigenvalues[r - 1], self.eigenvalues[r]);
                b - a > REPEATED_FREQUENCY_TOLERANCE * a.abs().max(b.abs()) + floor
            } {
                clusters.push(start..r);
                start = r;
            }
        }
        clusters
    }

    /// The modal participation factors for an influence vector `r` (the displacement of each
    /// coordinate under a unit ground or rigid motion): `Γ_r = u_rᵀ M r / u_rᵀ M u_r = u_rᵀ M r`
    /// (mass-normalized shapes).
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::{dmatrix, dvector};
    /// // Two masses on a shear frame, ground motion along both: Σ m_eff = total mass.
    /// let modes = LinearModel::new(dmatrix![2.0, 0.0; 0.0, 1.0], dmatrix![3.0, -1.0; -1.0, 1.0])?
    ///     .modes()?;
    /// let r = dvector![1.0, 1.0];
    /// let gamma = modes.participation_factors(&r)?;
    /// let meff = modes.effective_modal_masses(&r)?;
    /// assert!((meff.sum() - 3.0).abs() < 1e-14);
    /// assert!((meff[0] - gamma[0] * gamma[0]).abs() < 1e-15);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for an influence vector that is not
    /// n finite numbers.
    pub fn participation_factors(&self, influence: &DVector<f64>) -> Result<DVector<f64>, Error> {
        check_vector("influence vector", influence, self.len())?;
        Ok(self.shapes.tr_mul(&(&self.mass * influence)))
    }

    /// The effective modal masses for an influence vector: `m_eff,r = (u_rᵀ M r)² / u_rᵀ M u_r
    /// = Γ_r²`; they sum to the total mass `rᵀ M r` seen along `r` (example on
    /// [`participation_factors`](Self::participation_factors)).
    ///
    /// # Errors
    /// Those of [`participation_factors`](Self::participation_factors).
    pub fn effective_modal_masses(&self, influence: &DVector<f64>) -> Result<DVector<f64>, Error> {
        Ok(self.participation_factors(influence)?.map(|g| g * g))
    }

    /// The modal (principal) coordinates of a displacement or velocity vector, `η = Uᵀ M q`,
    /// the inverse of `q = U η` (since `Uᵀ M U = I`).
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::{dmatrix, dvector};
    /// let modes = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 2.0], dmatrix![3.0, -1.0; -1.0, 1.0])?
    ///     .modes()?;
    /// let q = dvector![0.3, -1.2];
    /// let eta = modes.modal_coordinates(&q)?;
    /// assert!((modes.mode_shapes() * eta - q).amax() < 1e-15);
    /// // Modal forces p = Uᵀ Q of a unit force on coordinate 1.
    /// let p = modes.modal_forces(&dvector![1.0, 0.0])?;
    /// assert_eq!(p[0], modes.mode_shapes()[(0, 0)]);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for a vector that is not n finite
    /// numbers.
    pub fn modal_coordinates(&self, q: &DVector<f64>) -> Result<DVector<f64>, Error> {
        check_vector("coordinate vector", q, self.len())?;
        Ok(self.shapes.tr_mul(&(&self.mass * q)))
    }

    /// The modal forces of a generalized force vector, `p = Uᵀ Q`: the right-hand sides of the
    /// principal equations `η̈_r + ω_r² η_r = p_r`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for a vector that is not n finite
    /// numbers.
    pub fn modal_forces(&self, force: &DVector<f64>) -> Result<DVector<f64>, Error> {
        check_vector("force vector", force, self.len())?;
        Ok(self.shapes.tr_mul(force))
    }

    /// Replaces the shapes of mode indices `range` by `shapes · q` for an orthogonal `q`
    /// (a rotation inside a cluster of repeated frequencies), then re-applies the sign rule.
    pub(crate) fn rotate_cluster(&mut self, range: Range<usize>, q: &DMatrix<f64>) {
        let block = self.shapes.columns(range.start, range.len()) * q;
        self.shapes
            .columns_mut(range.start, range.len())
            .copy_from(&block);
        for mut column in self
            .shapes
            .columns_mut(range.start, range.len())
            .column_iter_mut()
        {
            let largest = column.amax();
            let first = column
                .iter()
                .copied()
                .find(|x| x.abs() > SIGN_TOLERANCE * largest);
            if first.is_some_and(|x| x < 0.0) {
                column.neg_mut();
            }
        }
    }
}

impl fmt::Display for Modes {
    /// A table of the modes (ω², ω, f, and which are rigid-body or unstable) and the mode shapes
    /// by coordinate, to the formatter's precision in significant digits (6 by default).
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::dmatrix;
    /// let modes = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![1.0, -1.0; -1.0, 1.0])?
    ///     .modes()?;
    /// let text = format!("{modes:.4}");
    /// assert!(text.starts_with("Modes: 2 of 2 coordinates (q1, q2), 1 rigid-body"));
    /// assert!(text.contains("rigid body") && text.contains("0.7071"));
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let digits = display::digits(f);
        writeln!(
            f,
            "Modes: {} of {} ({}), {}, {}",
            self.len(),
            display::count(self.coordinates.len(), "coordinate", "coordinates"),
            self.coordinates.join(", "),
            display::count(self.rigid_body, "rigid-body", "rigid-body"),
            display::count(self.unstable, "unstable", "unstable"),
        )?;
        let w = self.natural_frequencies();
        let hz = self.natural_frequencies_hz();
        let rigid = self.rigid_body_indices();
        let rows: Vec<(String, Vec<String>)> = (0..self.len())
            .map(|r| {
                let kind = if rigid.contains(&r) {
                    "rigid body"
                } else if self.eigenvalues[r] < 0.0 {
                    "unstable"
                } else {
                    ""
                };
                let cells = vec![
                    display::number(self.eigenvalues[r], digits),
                    display::number(w[r], digits),
                    display::number(hz[r], digits),
                    kind.to_string(),
                ];
                (format!("{}", r + 1), cells)
            })
            .collect();
        let header = ["ω² (rad²/s²)", "ω (rad/s)", "f (Hz)", ""].map(String::from);
        display::table(f, &header, &rows)?;
        let columns: Vec<String> = (1..=self.len()).map(|r| format!("mode {r}")).collect();
        display::matrix(
            f,
            "Mode shapes U (Uᵀ M U = I)",
            &self.shapes,
            &self.coordinates,
            &columns,
        )
    }
}

/// The Cholesky factor of M, with a fast path for a diagonal M.
pub(crate) enum MassFactor {
    /// `M = diag(m) = diag(d)²`.
    Diagonal {
        /// The square roots `d` of the diagonal.
        root: DVector<f64>,
        /// The diagonal `m` itself (`M⁻¹ x` divides by it, one rounding instead of two).
        diagonal: DVector<f64>,
    },
    /// `M = L Lᵀ`.
    Dense(Cholesky),
}

impl MassFactor {
    /// Factors the model's mass matrix, `M = L Lᵀ`.
    pub(crate) fn new(model: &LinearModel) -> Result<Self, Error> {
        let m = model.mass();
        let n = m.nrows();
        let diagonal = (0..n).all(|j| (0..n).all(|i| i == j || m[(i, j)] == 0.0));
        // The model's coordinate names are one per row of M (checked by the builder).
        let not_pd = |index: usize, pivot: f64| Error::NotPositiveDefinite {
            matrix: "mass",
            coordinate: model.coordinates()[index].clone(),
            pivot,
        };
        if diagonal {
            let d = m.diagonal();
            if let Some(i) = d.iter().position(|x| *x <= 0.0) {
                return Err(not_pd(i, d[i]));
            }
            return Ok(MassFactor::Diagonal {
                root: d.map(f64::sqrt),
                diagonal: d,
            });
        }
        Cholesky::factor(m)
            .map(MassFactor::Dense)
            .map_err(|p| not_pd(p.index, p.pivot))
    }

    /// `L` as a matrix.
    pub(crate) fn lower(&self) -> DMatrix<f64> {
        match self {
            MassFactor::Diagonal { root, .. } => DMatrix::from_diagonal(root),
            MassFactor::Dense(l) => l.lower().clone(),
        }
    }

    /// `L⁻¹ X L⁻ᵀ` for a symmetric X (symmetrized exactly).
    pub(crate) fn weighted(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let mut a = self.weighted_lower(x);
        if let MassFactor::Dense(_) = self {
            for j in 0..a.ncols() {
                for i in (j + 1)..a.nrows() {
                    a[(j, i)] = a[(i, j)];
                }
            }
        }
        a
    }

    /// [`MassFactor::weighted`] where only the lower triangle is needed (the symmetric
    /// eigensolver reads no other): with a dense factor the upper triangle is left as X's.
    pub(crate) fn weighted_lower(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let mut a = match self {
            MassFactor::Diagonal { root: d, .. } => {
                DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] / (d[i] * d[j]))
            }
            MassFactor::Dense(l) => {
                let mut y = x.clone();
                l.reduce_to_standard(&mut y); // lower triangle: L⁻¹ X L⁻ᵀ
                return y;
            }
        };
        symmetrize(&mut a);
        a
    }

    /// `L⁻ᵀ V` (the mass-normalized shapes from the orthonormal eigenvectors of the weighted
    /// matrix).
    pub(crate) fn back_transform(&self, mut v: DMatrix<f64>) -> DMatrix<f64> {
        match self {
            MassFactor::Diagonal { root: d, .. } => {
                for j in 0..v.ncols() {
                    for i in 0..v.nrows() {
                        v[(i, j)] /= d[i];
                    }
                }
            }
            MassFactor::Dense(l) => l.solve_lower_transpose_in_place(&mut v),
        }
        v
    }

    /// `M⁻¹ X = L⁻ᵀ L⁻¹ X` for any X with n rows.
    pub(crate) fn solve(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        match self {
            MassFactor::Diagonal { diagonal, .. } => {
                DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] / diagonal[i])
            }
            MassFactor::Dense(l) => {
                let mut y = x.clone();
                l.solve_in_place(&mut y);
                y
            }
        }
    }
}

/// The rounding level of computed eigenvalues `ω²` of `K u = ω² M u`:
/// `RIGID_BODY_TOLERANCE · n · max|ω²|`, below which an eigenvalue cannot be told from zero.
pub(crate) fn rounding_level(eigenvalues: &DVector<f64>) -> f64 {
    RIGID_BODY_TOLERANCE * eigenvalues.len() as f64 * eigenvalues.amax()
}

/// `A ← (A + Aᵀ) / 2`.
pub(crate) fn symmetrize(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for j in 0..n {
        for i in (j + 1)..n {
            let mean = 0.5 * (a[(i, j)] + a[(j, i)]);
            a[(i, j)] = mean;
            a[(j, i)] = mean;
        }
    }
}

/// A vector of length `n` with finite entries.
pub(crate) fn check_vector(name: &'static str, v: &DVector<f64>, n: usize) -> Result<(), Error> {
    if v.len() != n {
        return Err(Error::DimensionMismatch {
            matrix: name,
            expected: (n, 1),
            found: (v.len(), 1),
        });
    }
    if let Some(row) = v.iter().position(|x| !x.is_finite()) {
        return Err(Error::NonFinite {
            matrix: name,
            row,
            col: 0,
            value: v[row],
        });
    }
    Ok(())
}

/// A decomposition whose values are not all finite did not converge (overflow in the input's
/// scale): reported as [`Error::NoConvergence`] rather than returned.
pub(crate) fn check_finite_result(
    method: &'static str,
    values: &[f64],
    n: usize,
) -> Result<(), Error> {
    match values.iter().find(|x| !x.is_finite()) {
        None => Ok(()),
        Some(bad) => Err(Error::NoConvergence {
            method,
            iterations: 30 * n.max(1),
            residual: *bad,
        }),
    }
}
