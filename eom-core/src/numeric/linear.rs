//! The linear model every solver works on, `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu`. The
//! conventions are documented on [`LinearModel`].
use crate::numeric::display;
use crate::numeric::linalg::Cholesky;
use crate::{Error, Matrices, MatrixKind};
use nalgebra::DMatrix;
use std::fmt;

/// Relative tolerance of the symmetry checks: `|A_ij − A_ji| ≤ SYMMETRY_TOLERANCE · max|A|`.
pub const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// A linear(ized) mechanical model `M q̈ + (C + G) q̇ + (K + H) q = B u`.
///
/// The linear model every solver works on:
///
/// ```text
/// M δq̈ + (C + G) δq̇ + (K + H) δq = B δu
/// ```
///
/// with M symmetric positive definite (mass), C symmetric (damping), G skew (gyroscopic),
/// K symmetric (stiffness), H skew (circulatory) and B the input matrix (n × r): the generalized
/// force of the inputs u is `Q = B u`. `#[lagrangian]` builds one by linearizing a model; by hand,
/// [`LinearModel::builder`] takes the matrices and names and validates them.
///
/// ```
/// use eom_core::numeric::LinearModel;
/// use nalgebra::dmatrix;
/// // Two masses on springs, k₁ = 2 to the ground and k₂ = 1 between them, a force on mass 2.
/// let model = LinearModel::builder(dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![3.0, -1.0; -1.0, 1.0])
///     .damping(dmatrix![0.1, 0.0; 0.0, 0.1])
///     .input_matrix(dmatrix![0.0; 1.0])
///     .coordinates(["x1", "x2"])
///     .inputs(["F"])
///     .build()?;
/// assert_eq!(model.dof(), 2);
/// assert_eq!(model.inputs(), ["F"]);
/// assert!(!model.is_undamped());
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    pub(crate) matrices: Matrices<DMatrix<f64>>,
    pub(crate) coordinates: Vec<String>,
    pub(crate) inputs: Vec<String>,
}

impl LinearModel {
    /// Starts a model built by hand from its mass and stiffness matrices; the other matrices
    /// default to zero (no inputs), the coordinates to `q1, q2, …`. Validation happens in
    /// [`LinearModelBuilder::build`].
    pub fn builder(mass: DMatrix<f64>, stiffness: DMatrix<f64>) -> LinearModelBuilder {
        LinearModelBuilder {
            mass,
            stiffness,
            others: Matrices::default(),
            coordinates: None,
            inputs: None,
        }
    }

    /// An undamped model `M q̈ + K q = 0` from plain matrices (validated as in
    /// [`LinearModelBuilder::build`]), without inputs.
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::dmatrix;
    /// let model = LinearModel::new(dmatrix![2.0], dmatrix![8.0])?;
    /// assert_eq!(model.coordinates(), ["q1"]);
    /// assert!((model.modes()?.natural_frequencies()[0] - 2.0).abs() < 1e-15);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    ///
    /// # Errors
    /// Those of [`LinearModelBuilder::build`].
    pub fn new(mass: DMatrix<f64>, stiffness: DMatrix<f64>) -> Result<Self, Error> {
        Self::builder(mass, stiffness).build()
    }

    /// Number of degrees of freedom n.
    pub fn dof(&self) -> usize {
        self.mass().nrows()
    }
    /// The matrix of the given kind (B is n × r, the others n × n).
    pub fn matrix(&self, kind: MatrixKind) -> &DMatrix<f64> {
        &self.matrices[kind]
    }
    /// All six matrices, indexed by [`MatrixKind`].
    pub fn matrices(&self) -> &Matrices<DMatrix<f64>> {
        &self.matrices
    }
    /// The mass matrix M (n × n, symmetric positive definite).
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Mass]
    }
    /// The damping matrix C (n × n, symmetric).
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Damping]
    }
    /// The gyroscopic matrix G (n × n, skew-symmetric).
    pub fn gyroscopic(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Gyroscopic]
    }
    /// The stiffness matrix K (n × n, symmetric).
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Stiffness]
    }
    /// The circulatory matrix H (n × n, skew-symmetric).
    pub fn circulatory(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Circulatory]
    }
    /// The input matrix B (n × r).
    pub fn input_matrix(&self) -> &DMatrix<f64> {
        &self.matrices[MatrixKind::Input]
    }
    /// The names of the coordinates, in order.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }
    /// The names of the inputs, in order.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// `C + G`, the whole velocity matrix.
    pub fn velocity_matrix(&self) -> DMatrix<f64> {
        self.damping() + self.gyroscopic()
    }
    /// `K + H`, the whole displacement matrix.
    pub fn displacement_matrix(&self) -> DMatrix<f64> {
        self.stiffness() + self.circulatory()
    }
    /// True when C, G and H are all zero (an undamped conservative model).
    pub fn is_undamped(&self) -> bool {
        let zero = |m: &DMatrix<f64>| m.iter().all(|v| *v == 0.0);
        zero(self.damping()) && zero(self.gyroscopic()) && zero(self.circulatory())
    }
}

impl fmt::Display for LinearModel {
    /// The model as its names and matrices, zero matrices on one line (`C = 0`); entries to the
    /// formatter's precision in significant digits (`{:.3}`), 6 by default.
    ///
    /// ```
    /// use eom_core::numeric::LinearModel;
    /// use nalgebra::dmatrix;
    /// let model = LinearModel::builder(dmatrix![2.0, 0.0; 0.0, 1.0], dmatrix![3.0, -1.0; -1.0, 1.0])
    ///     .coordinates(["x", "theta"])
    ///     .input_matrix(dmatrix![1.0; 0.0])
    ///     .inputs(["F"])
    ///     .build()?;
    /// let text = model.to_string();
    /// assert!(text.starts_with("LinearModel: 2 coordinates (x, theta), 1 input (F)"));
    /// assert!(text.contains("C = 0"));
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (coordinates, inputs) = (&self.coordinates, &self.inputs);
        writeln!(
            f,
            "LinearModel: {} ({}), {}{}",
            display::count(coordinates.len(), "coordinate", "coordinates"),
            coordinates.join(", "),
            display::count(inputs.len(), "input", "inputs"),
            if inputs.is_empty() {
                String::new()
            } else {
                format!(" ({})", inputs.join(", "))
            }
        )?;
        for kind in MatrixKind::ALL {
            let m = self.matrix(kind);
            if kind == MatrixKind::Input && m.ncols() == 0 {
                continue;
            }
            let columns = if kind == MatrixKind::Input {
                inputs
            } else {
                coordinates
            };
            display::matrix(f, kind.symbol(), m, coordinates, columns)?;
        }
        Ok(())
    }
}

/// Builds a [`LinearModel`] from plain matrices, validating them: start with
/// [`LinearModel::builder`]`(M, K)`, add C, G, H, B and names, finish with
/// [`build`](Self::build). The example on [`LinearModel`] shows it.
#[derive(Debug, Clone)]
pub struct LinearModelBuilder {
    /// M and K, always given.
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    /// C, G, H and B as given so far (the M and K slots are unused); `None` defaults to zero
    /// (B: n × 0).
    others: Matrices<Option<DMatrix<f64>>>,
    coordinates: Option<Vec<String>>,
    inputs: Option<Vec<String>>,
}

impl LinearModelBuilder {
    /// Sets the matrix of the given kind (replacing an earlier one).
    pub fn matrix(mut self, kind: MatrixKind, matrix: DMatrix<f64>) -> Self {
        match kind {
            MatrixKind::Mass => self.mass = matrix,
            MatrixKind::Stiffness => self.stiffness = matrix,
            _ => self.others[kind] = Some(matrix),
        }
        self
    }
    /// Sets the (symmetric) damping matrix C.
    pub fn damping(self, damping: DMatrix<f64>) -> Self {
        self.matrix(MatrixKind::Damping, damping)
    }
    /// Sets the (skew-symmetric) gyroscopic matrix G.
    pub fn gyroscopic(self, gyroscopic: DMatrix<f64>) -> Self {
        self.matrix(MatrixKind::Gyroscopic, gyroscopic)
    }
    /// Sets the (skew-symmetric) circulatory matrix H.
    pub fn circulatory(self, circulatory: DMatrix<f64>) -> Self {
        self.matrix(MatrixKind::Circulatory, circulatory)
    }
    /// Sets the input matrix B (n × r).
    pub fn input_matrix(self, input_matrix: DMatrix<f64>) -> Self {
        self.matrix(MatrixKind::Input, input_matrix)
    }
    /// Names the coordinates (n names).
    pub fn coordinates<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.coordinates = Some(names.into_iter().map(Into::into).collect());
        self
    }
    /// Names the inputs (r names, one per column of B).
    pub fn inputs<S: Into<String>>(mut self, names: impl IntoIterator<Item = S>) -> Self {
        self.inputs = Some(names.into_iter().map(Into::into).collect());
        self
    }

    /// Validates and builds the model. Checks, in order, naming the matrix at fault: every matrix
    /// square (B: n rows) and of the mass matrix's size, with at least one coordinate; every entry finite; M, C, K symmetric and
    /// G, H skew-symmetric (relative tolerance [`SYMMETRY_TOLERANCE`]); M positive definite
    /// (the error names the coordinate whose Cholesky pivot fails); names of the right count.
    ///
    /// Cost: one read of each matrix given (those left at their zero default are not read),
    /// and a Cholesky factorization of M that follows its structure — inside M's envelope
    /// (O(n w²) for a band of half-width w) when M is banded or sparse-profiled, dense
    /// otherwise; the verdict and the errors are the same either way.
    ///
    /// # Errors
    /// [`Error::NotSquare`] or [`Error::DimensionMismatch`] for a matrix or a name list of the
    /// wrong size, [`Error::InvalidArgument`] for an empty (0 × 0) model, [`Error::NonFinite`] for a NaN or infinite entry, [`Error::NotSymmetric`]
    /// for a matrix that is not (skew-)symmetric, [`Error::NotPositiveDefinite`] for a mass
    /// matrix that is not positive definite.
    pub fn build(self) -> Result<LinearModel, Error> {
        let mut given = self.others;
        given[MatrixKind::Stiffness] = Some(self.stiffness);
        let mass = self.mass;
        let n = mass.nrows();
        if mass.ncols() != n {
            return Err(Error::NotSquare {
                matrix: MatrixKind::Mass.name(),
                rows: n,
                cols: mass.ncols(),
            });
        }
        if n == 0 {
            return Err(Error::InvalidArgument {
                argument: "the number of coordinates (the order of M)",
                value: 0.0,
                requirement: "at least 1",
            });
        }
        let mut matrices = Matrices::default();
        matrices[MatrixKind::Mass] = mass;
        // The matrices left at their zero default need no checks.
        let mut defaulted = [false; 6];
        // Shapes, in the order K, C, G, H, then B.
        for kind in [
            MatrixKind::Stiffness,
            MatrixKind::Damping,
            MatrixKind::Gyroscopic,
            MatrixKind::Circulatory,
        ] {
            let m = given[kind].take().unwrap_or_else(|| {
                defaulted[kind.index()] = true;
                DMatrix::zeros(n, n)
            });
            if m.nrows() != m.ncols() {
                return Err(Error::NotSquare {
                    matrix: kind.name(),
                    rows: m.nrows(),
                    cols: m.ncols(),
                });
            }
            if m.nrows() != n {
                return Err(Error::DimensionMismatch {
                    matrix: kind.name(),
                    expected: (n, n),
                    found: m.shape(),
                });
            }
            matrices[kind] = m;
        }
        let input_matrix = given[MatrixKind::Input]
            .take()
            .unwrap_or_else(|| DMatrix::zeros(n, 0));
        if input_matrix.nrows() != n {
            return Err(Error::DimensionMismatch {
                matrix: MatrixKind::Input.name(),
                expected: (n, input_matrix.ncols()),
                found: input_matrix.shape(),
            });
        }
        matrices[MatrixKind::Input] = input_matrix;
        // One pass over each given square matrix finds whether all is well; the checks that
        // name the first bad entry run only when something is not.
        let surveys = SQUARE_KINDS.map(|kind| {
            (!defaulted[kind.index()])
                .then(|| Survey::of(&matrices[kind], f64::from(kind.symmetry())))
        });
        if !surveys.iter().flatten().all(|s| s.finite) || !all_finite(&matrices[MatrixKind::Input])
        {
            for (kind, m) in matrices.iter() {
                check_finite(kind.name(), m)?;
            }
        }
        if !surveys.iter().flatten().all(Survey::symmetric) {
            for kind in SQUARE_KINDS {
                check_symmetry(kind.name(), &matrices[kind], f64::from(kind.symmetry()))?;
            }
        }
        let coordinates = self
            .coordinates
            .unwrap_or_else(|| (1..=n).map(|i| format!("q{i}")).collect());
        if coordinates.len() != n {
            return Err(Error::DimensionMismatch {
                matrix: "coordinate names",
                expected: (n, 1),
                found: (coordinates.len(), 1),
            });
        }
        let r = matrices[MatrixKind::Input].ncols();
        let inputs = self
            .inputs
            .unwrap_or_else(|| (1..=r).map(|i| format!("u{i}")).collect());
        if inputs.len() != r {
            return Err(Error::DimensionMismatch {
                matrix: "input names",
                expected: (r, 1),
                found: (inputs.len(), 1),
            });
        }
        check_positive_definite(
            MatrixKind::Mass.name(),
            &matrices[MatrixKind::Mass],
            &coordinates,
        )?;
        Ok(LinearModel {
            matrices,
            coordinates,
            inputs,
        })
    }
}

/// The square matrices and the order of their symmetry checks.
const SQUARE_KINDS: [MatrixKind; 5] = [
    MatrixKind::Mass,
    MatrixKind::Damping,
    MatrixKind::Stiffness,
    MatrixKind::Gyroscopic,
    MatrixKind::Circulatory,
];

/// Side of the square tiles [`Survey::of`] compares with their mirror images.
const SURVEY_TILE: usize = 32;

/// What one read of a square matrix finds: whether every entry is finite, and the two numbers
/// [`check_symmetry`] decides on, the largest `|a_ij|` and the largest gap
/// `|a_ij − sign · a_ji|` over `i ≤ j` (computed from the same entries, so the verdict is the
/// same; the error itself, naming the worst entry, comes from [`check_symmetry`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Survey {
    pub(crate) finite: bool,
    largest: f64,
    worst_gap: f64,
}

impl Survey {
    /// Reads `a` once, tile by tile: each tile above the diagonal with its mirror image below,
    /// copied transposed into a buffer so that both are read along columns.
    pub(crate) fn of(a: &DMatrix<f64>, sign: f64) -> Survey {
        let n = a.nrows();
        let data = a.as_slice();
        let mut lanes = Lanes::default();
        let mut mirror = [0.0_f64; SURVEY_TILE * SURVEY_TILE];
        for jb in (0..n).step_by(SURVEY_TILE) {
            let jw = SURVEY_TILE.min(n - jb);
            for ib in (0..=jb).step_by(SURVEY_TILE) {
                let iw = SURVEY_TILE.min(n - ib);
                // mirror[(j − jb) · TILE + (i − ib)] = a_ji: rows jb.., columns ib.. of A.
                for i in 0..iw {
                    let column = &data[(ib + i) * n + jb..(ib + i) * n + jb + jw];
                    for (j, &value) in column.iter().enumerate() {
                        mirror[j * SURVEY_TILE + i] = value;
                    }
                }
                for j in 0..jw {
                    // Only i ≤ j in the diagonal tile; the whole tile above it.
                    let rows = if ib == jb { j + 1 } else { iw };
                    let upper = &data[(jb + j) * n + ib..(jb + j) * n + ib + rows];
                    let lower = &mirror[j * SURVEY_TILE..j * SURVEY_TILE + rows];
                    lanes.add(upper, lower, sign);
                }
            }
        }
        lanes.finish()
    }

    /// The verdict of [`check_symmetry`] (for a finite matrix).
    pub(crate) fn symmetric(&self) -> bool {
        self.worst_gap <= SYMMETRY_TOLERANCE * self.largest
    }
}

/// Width of the accumulators of [`Lanes`].
const LANES: usize = 8;

/// The survey's running sums, kept in [`LANES`] independent lanes so that the loop vectorizes:
/// `Σ 0 · a` (NaN exactly when some entry is not finite), the largest `|a|`, the largest gap.
#[derive(Default)]
struct Lanes {
    poison: [f64; LANES],
    largest: [f64; LANES],
    worst_gap: [f64; LANES],
}

impl Lanes {
    /// Takes in the pairs `(u_k, l_k)` of entries `a_ij`, `a_ji`.
    fn add(&mut self, upper: &[f64], lower: &[f64], sign: f64) {
        let mut one = |lane: usize, u: f64, l: f64| {
            self.poison[lane] += 0.0 * u + 0.0 * l;
            // Plain comparisons (not `f64::max`, whose NaN rule keeps the loop from
            // vectorizing): a NaN is caught by `poison` instead.
            let size = if u.abs() > l.abs() { u.abs() } else { l.abs() };
            if size > self.largest[lane] {
                self.largest[lane] = size;
            }
            let gap = (u - sign * l).abs();
            if gap > self.worst_gap[lane] {
                self.worst_gap[lane] = gap;
            }
        };
        let (u_chunks, l_chunks) = (upper.chunks_exact(LANES), lower.chunks_exact(LANES));
        let (u_rest, l_rest) = (u_chunks.remainder(), l_chunks.remainder());
        for (u, l) in u_chunks.zip(l_chunks) {
            for lane in 0..LANES {
                one(lane, u[lane], l[lane]);
            }
        }
        for (lane, (&u, &l)) in u_rest.iter().zip(l_rest).enumerate() {
            one(lane, u, l);
        }
    }

    fn finish(&self) -> Survey {
        let fold = |v: &[f64; LANES]| v.iter().fold(0.0_f64, |m, &x| if x > m { x } else { m });
        Survey {
            finite: self.poison.iter().sum::<f64>() == 0.0,
            largest: fold(&self.largest),
            worst_gap: fold(&self.worst_gap),
        }
    }
}

/// Every entry of `m` finite.
fn all_finite(m: &DMatrix<f64>) -> bool {
    m.iter().fold(0.0_f64, |poison, v| poison + 0.0 * v) == 0.0
}

/// Every entry of `m` finite, or the first that is not.
pub(crate) fn check_finite(matrix: &'static str, m: &DMatrix<f64>) -> Result<(), Error> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let value = m[(i, j)];
            if !value.is_finite() {
                return Err(Error::NonFinite {
                    matrix,
                    row: i,
                    col: j,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// `A = sign · Aᵀ` within [`SYMMETRY_TOLERANCE`] relative to the largest entry; reports the worst
/// entry otherwise (`sign = 1` symmetric, `-1` skew).
pub(crate) fn check_symmetry(
    matrix: &'static str,
    a: &DMatrix<f64>,
    sign: f64,
) -> Result<(), Error> {
    let scale = a.amax();
    let mut worst = (0.0, 0, 0);
    for j in 0..a.ncols() {
        for i in 0..=j {
            let gap = (a[(i, j)] - sign * a[(j, i)]).abs();
            if gap > worst.0 {
                worst = (gap, i, j);
            }
        }
    }
    if worst.0 > SYMMETRY_TOLERANCE * scale {
        let (_, i, j) = worst;
        return Err(Error::NotSymmetric {
            matrix,
            row: i,
            col: j,
            value: a[(i, j)],
            transposed: a[(j, i)],
        });
    }
    Ok(())
}

/// `A = L Lᵀ` (the linear-algebra layer's Cholesky, inside A's envelope when A is banded or
/// sparse-profiled, see `Cholesky::check`); the first pivot `≤ n ε max|A_ii|` names its
/// coordinate (`coordinates` holds one name per row of A).
pub(crate) fn check_positive_definite(
    matrix: &'static str,
    a: &DMatrix<f64>,
    coordinates: &[String],
) -> Result<(), Error> {
    match Cholesky::check(a) {
        Ok(_) => Ok(()),
        Err(failure) => Err(Error::NotPositiveDefinite {
            matrix,
            coordinate: coordinates[failure.index].clone(),
            pivot: failure.pivot,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn builds_a_valid_model_with_defaults() {
        let model = LinearModel::new(dmatrix![1.0, 0.0; 0.0, 2.0], dmatrix![2.0, -1.0; -1.0, 3.0]);
        let model = model.unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(model.dof(), 2);
        assert_eq!(model.coordinates(), ["q1", "q2"]);
        assert_eq!(model.input_matrix().shape(), (2, 0));
        assert!(model.is_undamped());
    }

    #[test]
    fn names_the_matrix_that_is_not_square() {
        let err = LinearModel::new(DMatrix::identity(2, 3), DMatrix::identity(2, 2));
        assert_eq!(
            err,
            Err(Error::NotSquare {
                matrix: "mass",
                rows: 2,
                cols: 3
            })
        );
    }

    #[test]
    fn names_the_matrix_of_the_wrong_size() {
        let err = LinearModel::builder(DMatrix::identity(2, 2), DMatrix::identity(2, 2))
            .damping(DMatrix::identity(3, 3))
            .build();
        assert!(matches!(
            err,
            Err(Error::DimensionMismatch {
                matrix: "damping",
                ..
            })
        ));
        let err = LinearModel::builder(DMatrix::identity(2, 2), DMatrix::identity(2, 2))
            .input_matrix(DMatrix::identity(3, 1))
            .build();
        assert!(matches!(
            err,
            Err(Error::DimensionMismatch {
                matrix: "input matrix",
                ..
            })
        ));
    }

    #[test]
    fn names_the_non_finite_entry() {
        let err = LinearModel::new(
            DMatrix::identity(2, 2),
            dmatrix![1.0, f64::NAN; f64::NAN, 1.0],
        );
        assert!(matches!(
            err,
            Err(Error::NonFinite {
                matrix: "stiffness",
                row: 1,
                col: 0,
                ..
            })
        ));
    }

    #[test]
    fn rejects_asymmetric_stiffness_and_symmetric_gyroscopic() {
        let err = LinearModel::new(DMatrix::identity(2, 2), dmatrix![1.0, 2.0; 0.0, 1.0]);
        assert!(matches!(
            err,
            Err(Error::NotSymmetric {
                matrix: "stiffness",
                row: 0,
                col: 1,
                ..
            })
        ));
        let err = LinearModel::builder(DMatrix::identity(2, 2), DMatrix::identity(2, 2))
            .gyroscopic(dmatrix![0.0, 1.0; 1.0, 0.0])
            .build();
        let err = err.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(
            err.contains("gyroscopic matrix is not skew-symmetric"),
            "{err}"
        );
    }

    #[test]
    fn names_the_coordinate_where_mass_is_not_positive_definite() {
        let err = LinearModel::builder(dmatrix![1.0, 0.0; 0.0, 0.0], DMatrix::identity(2, 2))
            .coordinates(["x", "theta"])
            .build();
        assert!(
            matches!(&err, Err(Error::NotPositiveDefinite { matrix: "mass", coordinate, .. }) if coordinate == "theta"),
            "{err:?}"
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(128))]
        /// The one-pass survey decides as `check_finite` and `check_symmetry` do: random
        /// (skew-)symmetric matrices across tile boundaries, with a perturbation around the
        /// tolerance and sometimes a NaN or an infinity.
        #[test]
        fn survey_decides_as_the_checks(
            n in 1usize..80,
            sign in proptest::prop_oneof![proptest::prelude::Just(1.0f64), proptest::prelude::Just(-1.0)],
            values in proptest::collection::vec(-1e3f64..1e3, 1..64),
            at in (0usize..80, 0usize..80),
            perturbation in proptest::prop_oneof![
                proptest::prelude::Just(0.0f64),
                1e-12f64..1e-6,
                proptest::prelude::Just(f64::NAN),
                proptest::prelude::Just(f64::INFINITY),
            ],
        ) {
            let mut next = values.iter().cycle();
            let mut a = DMatrix::<f64>::zeros(n, n);
            for j in 0..n {
                for i in 0..=j {
                    let v = *next.next().unwrap_or(&0.0);
                    a[(i, j)] = v;
                    a[(j, i)] = if i == j && sign < 0.0 { 0.0 } else { sign * v };
                }
            }
            if sign < 0.0 {
                for i in 0..n {
                    a[(i, i)] = 0.0;
                }
            }
            let (i, j) = (at.0 % n, at.1 % n);
            a[(i, j)] += perturbation * a.amax().max(1.0);
            let survey = Survey::of(&a, sign);
            proptest::prop_assert_eq!(survey.finite, check_finite("m", &a).is_ok());
            if survey.finite {
                proptest::prop_assert_eq!(survey.symmetric(), check_symmetry("m", &a, sign).is_ok());
            }
        }
    }
}
