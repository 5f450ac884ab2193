//! Undamped modes: the generalized symmetric eigenproblem `K u = ω² M u` by Cholesky reduction.
//! The conventions are documented on [`Modes`].
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::linalg::{self, Cholesky, Lu};
use nalgebra::{DMatrix, DVector};
use std::ops::Range;

/// Relative tolerance for rigid-body modes: `|ω²_r| ≤ RIGID_BODY_TOLERANCE · max_s |ω²_s|`.
pub const RIGID_BODY_TOLERANCE: f64 = 1e-9;

/// Relative gap under which two eigenvalues form a cluster of repeated frequencies:
/// `|ω²_{r+1} − ω²_r| ≤ REPEATED_FREQUENCY_TOLERANCE · max_s |ω²_s|`.
pub const REPEATED_FREQUENCY_TOLERANCE: f64 = 1e-8;

/// Components of magnitude at most `SIGN_TOLERANCE · max_i |u_i|` are treated as zero by the
/// sign rule.
pub const SIGN_TOLERANCE: f64 = 1e-8;

/// The undamped modes of a [`LinearModel`]: solutions of `K u = ω² M u`.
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
/// - **Rigid-body modes**: `|ω²_r| ≤ RIGID_BODY_TOLERANCE · max_s |ω²_s|` counts as a
///   rigid-body mode, and its `ω²` is reported as exactly `0`.
/// - **Unstable modes** (`ω² < 0`, an equilibrium that is a maximum of the potential energy in
///   some direction) are kept, with their negative `ω²`; their natural frequency does not exist
///   and is reported as NaN, and [`Modes::divergence_rates`] gives the growth rate `√(−ω²)`.
/// - **Signs**: each mass-normalized shape is flipped so that its first component of magnitude
///   above `SIGN_TOLERANCE · max_i |u_i|` is positive (Hatch's convention).
/// - **Repeated frequencies**: the shapes of a cluster of equal `ω²` (relative gap
///   `≤ REPEATED_FREQUENCY_TOLERANCE`) are an M-orthonormal basis of its eigenspace; which basis
///   is the eigensolver's choice, deterministic for a given input.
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
    /// for the order, sign and tolerance conventions).
    ///
    /// Errors: [`Error::NotPositiveDefinite`] if the Cholesky factorization of M fails (a model
    /// validated by the builder passes), [`Error::NoConvergence`] if the eigensolver fails.
    pub fn modes(&self) -> Result<Modes, Error> {
        let n = self.dof();
        let factor = MassFactor::new(self)?;
        let a = factor.weighted_lower(self.stiffness());
        let (mut eigenvalues, v) = linalg::symmetric_eigen(a)?;
        check_finite_result("symmetric eigensolver", eigenvalues.as_slice(), n)?;
        let mut shapes = factor.back_transform(v);
        check_finite_result("symmetric eigensolver", shapes.as_slice(), n)?;
        let scale = eigenvalues.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let mut unstable = 0;
        let mut rigid_body = 0;
        for value in eigenvalues.iter_mut() {
            if value.abs() <= RIGID_BODY_TOLERANCE * scale {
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
    pub fn mass_cholesky_factor(&self) -> Result<DMatrix<f64>, Error> {
        Ok(MassFactor::new(self)?.lower())
    }

    /// The single symmetric matrix of the eigenproblem, `A = L⁻¹ K L⁻ᵀ` with `M = L Lᵀ`
    /// (Meirovitch §7.11): `A v = ω² v` has the eigenvalues of `K u = ω² M u`, with
    /// `u = L⁻ᵀ v`.
    pub fn mass_weighted_stiffness(&self) -> Result<DMatrix<f64>, Error> {
        Ok(MassFactor::new(self)?.weighted(self.stiffness()))
    }

    /// The Rayleigh quotient `R(u) = uᵀ K u / uᵀ M u` of a trial vector; it lies between the
    /// smallest and the largest `ω²` and equals `ω²_r` when `u` is mode r.
    ///
    /// Errors: wrong length, non-finite entries, or a zero vector.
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

    /// The flexibility matrix `A = K⁻¹` (influence coefficients: `a_ij` is the displacement of
    /// coordinate i under a unit force on coordinate j), symmetric by Maxwell's reciprocity.
    ///
    /// Errors: [`Error::SingularMatrix`] when K is singular, i.e. when the smallest pivot of its
    /// partially pivoted LU factorization is at most [`RIGID_BODY_TOLERANCE`] times the largest
    /// (a model with rigid-body modes has no flexibility matrix).
    pub fn flexibility(&self) -> Result<DMatrix<f64>, Error> {
        let k = self.stiffness();
        let n = self.dof();
        if n == 0 {
            return Ok(DMatrix::zeros(0, 0));
        }
        let lu = Lu::factor(k);
        let relative_pivot = lu.pivot_ratio();
        if relative_pivot <= RIGID_BODY_TOLERANCE {
            return Err(Error::SingularMatrix {
                matrix: "stiffness",
                relative_pivot,
            });
        }
        let mut inverse = lu.inverse();
        symmetrize(&mut inverse);
        Ok(inverse)
    }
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

    /// The number of rigid-body modes (`ω² = 0` within [`RIGID_BODY_TOLERANCE`]).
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

    /// The clusters of repeated eigenvalues (index ranges of length ≥ 1 covering all modes),
    /// grouped with [`REPEATED_FREQUENCY_TOLERANCE`].
    pub fn clusters(&self) -> Vec<Range<usize>> {
        let scale = self.eigenvalues.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let mut clusters = Vec::new();
        let mut start = 0;
        for r in 1..=self.len() {
            if r == self.len()
                || self.eigenvalues[r] - self.eigenvalues[r - 1]
                    > REPEATED_FREQUENCY_TOLERANCE * scale
            {
                clusters.push(start..r);
                start = r;
            }
        }
        clusters
    }

    /// The modal participation factors for an influence vector `r` (the displacement of each
    /// coordinate under a unit ground or rigid motion): `Γ_r = u_rᵀ M r / u_rᵀ M u_r = u_rᵀ M r`
    /// (mass-normalized shapes).
    pub fn participation_factors(&self, influence: &DVector<f64>) -> Result<DVector<f64>, Error> {
        check_vector("influence vector", influence, self.len())?;
        Ok(self.shapes.tr_mul(&(&self.mass * influence)))
    }

    /// The effective modal masses for an influence vector: `m_eff,r = (u_rᵀ M r)² / u_rᵀ M u_r
    /// = Γ_r²`; they sum to the total mass `rᵀ M r` seen along `r`.
    pub fn effective_modal_masses(&self, influence: &DVector<f64>) -> Result<DVector<f64>, Error> {
        Ok(self.participation_factors(influence)?.map(|g| g * g))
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

/// The Cholesky factor of M, with a fast path for a diagonal M.
pub(crate) enum MassFactor {
    /// `M = diag(d)²`: the square roots of the diagonal.
    Diagonal(DVector<f64>),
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
            return Ok(MassFactor::Diagonal(d.map(f64::sqrt)));
        }
        Cholesky::factor(m)
            .map(MassFactor::Dense)
            .map_err(|p| not_pd(p.index, p.pivot))
    }

    /// `L` as a matrix.
    pub(crate) fn lower(&self) -> DMatrix<f64> {
        match self {
            MassFactor::Diagonal(d) => DMatrix::from_diagonal(d),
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
            MassFactor::Diagonal(d) => {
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
            MassFactor::Diagonal(d) => {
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
            MassFactor::Diagonal(d) => {
                DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] / (d[i] * d[i]))
            }
            MassFactor::Dense(l) => {
                let mut y = x.clone();
                l.solve_in_place(&mut y);
                y
            }
        }
    }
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
