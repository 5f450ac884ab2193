//! The linear model every solver works on, `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu`. The
//! conventions are documented on [`LinearModel`].
use crate::numeric::display;
use crate::numeric::linalg::Cholesky;
use crate::numeric::stored_matrix::{StoredMatrix, Triplet, column_major_unique};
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
///
/// Storage follows the structure: a model from a linearization keeps the structural nonzeros
/// of each matrix and makes a matrix dense the first time it is read (a matrix left at its
/// zero default is not allocated until then either); what the accessors return is the same
/// dense matrix either way.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    pub(crate) matrices: Matrices<StoredMatrix>,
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
        self.matrices[MatrixKind::Mass].shape().0
    }
    /// The matrix of the given kind (B is n × r, the others n × n).
    pub fn matrix(&self, kind: MatrixKind) -> &DMatrix<f64> {
        self.matrices[kind].get()
    }
    /// All six matrices, indexed by [`MatrixKind`].
    pub fn matrices(&self) -> Matrices<&DMatrix<f64>> {
        Matrices::from_fn(|kind| self.matrix(kind))
    }
    /// Whether the matrix of the given kind is zero, answered from its structural entries
    /// when the model came from a linearization (without making the matrix dense).
    pub fn is_zero(&self, kind: MatrixKind) -> bool {
        self.matrices[kind].is_zero()
    }
    /// The mass matrix M (n × n, symmetric positive definite).
    pub fn mass(&self) -> &DMatrix<f64> {
        self.matrix(MatrixKind::Mass)
    }
    /// The damping matrix C (n × n, symmetric).
    pub fn damping(&self) -> &DMatrix<f64> {
        self.matrix(MatrixKind::Damping)
    }
    /// The gyroscopic matrix G (n × n, skew-symmetric).
    pub fn gyroscopic(&self) -> &DMatrix<f64> {
        self.matrix(MatrixKind::Gyroscopic)
    }
    /// The stiffness matrix K (n × n, symmetric).
    pub fn stiffness(&self) -> &DMatrix<f64> {
        self.matrix(MatrixKind::Stiffness)
    }
    /// The circulatory matrix H (n × n, skew-symmetric).
    pub fn circulatory(&self) -> &DMatrix<f64> {
        self.matrix(MatrixKind::Circulatory)
    }
    /// The input matrix B (n × r).
    pub fn input_matrix(&self) -> &DMatrix<f64> {
        self.matrix(MatrixKind::Input)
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
        [
            MatrixKind::Damping,
            MatrixKind::Gyroscopic,
            MatrixKind::Circulatory,
        ]
        .into_iter()
        .all(|kind| self.is_zero(kind))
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
            if kind == MatrixKind::Input && inputs.is_empty() {
                continue;
            }
            if self.is_zero(kind) {
                // What `display::matrix` prints for a zero matrix, without making it dense.
                writeln!(f, "{} = 0", kind.symbol())?;
                continue;
            }
            let m = self.matrix(kind);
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
        given[MatrixKind::Mass] = Some(self.mass);
        let n = given[MatrixKind::Mass].as_ref().map_or(0, DMatrix::nrows);
        check_order(
            given[MatrixKind::Mass]
                .as_ref()
                .map_or((0, 0), DMatrix::shape),
        )?;
        // Shapes, in the order K, C, G, H, then B; the matrices left at their zero default
        // (`None`) need no checks.
        for kind in [
            MatrixKind::Stiffness,
            MatrixKind::Damping,
            MatrixKind::Gyroscopic,
            MatrixKind::Circulatory,
        ] {
            let Some(m) = &given[kind] else { continue };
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
        }
        let input_matrix = given[MatrixKind::Input].get_or_insert_with(|| DMatrix::zeros(n, 0));
        if input_matrix.nrows() != n {
            return Err(Error::DimensionMismatch {
                matrix: MatrixKind::Input.name(),
                expected: (n, input_matrix.ncols()),
                found: input_matrix.shape(),
            });
        }
        let r = input_matrix.ncols();
        // One pass over each given square matrix finds whether all is well; the checks that
        // name the first bad entry run only when something is not.
        let surveys = SQUARE_KINDS.map(|kind| {
            given[kind]
                .as_ref()
                .map(|m| Survey::of(m, f64::from(kind.symmetry())))
        });
        let input_finite = given[MatrixKind::Input].as_ref().is_none_or(all_finite);
        if !surveys.iter().flatten().all(|s| s.finite) || !input_finite {
            for kind in MatrixKind::ALL {
                if let Some(m) = &given[kind] {
                    check_finite(kind.name(), m)?;
                }
            }
        }
        if !surveys.iter().flatten().all(Survey::symmetric) {
            for kind in SQUARE_KINDS {
                if let Some(m) = &given[kind] {
                    check_symmetry(kind.name(), m, f64::from(kind.symmetry()))?;
                }
            }
        }
        let (coordinates, inputs) = names(self.coordinates, self.inputs, n, r)?;
        let matrices = Matrices::from_fn(|kind| match given[kind].take() {
            Some(m) => StoredMatrix::dense(m),
            None => {
                let (rows, cols) = kind.shape(n, r);
                StoredMatrix::zeros(rows, cols)
            }
        });
        check_positive_definite(
            MatrixKind::Mass.name(),
            matrices[MatrixKind::Mass].get(),
            &coordinates,
        )?;
        Ok(LinearModel {
            matrices,
            coordinates,
            inputs,
        })
    }
}

impl LinearModel {
    /// The model whose matrix entries are `values[k]` at `entries[k] = (kind, row, column)`
    /// and zero elsewhere (a position given twice keeps the last value), M, C, G, K, H n × n
    /// and B n × r for these n coordinate and r input names: what a linearization hands over.
    /// Validated exactly as [`LinearModelBuilder::build`] validates the dense matrices, with
    /// the same verdicts and errors, at the cost of the entries (M positive definite inside
    /// its envelope when that is narrow); no matrix is made dense until it is read.
    ///
    /// Every entry must lie inside its matrix (the linearization's entry table does).
    ///
    /// # Errors
    /// Those of [`LinearModelBuilder::build`]: [`Error::InvalidArgument`] for no coordinates,
    /// [`Error::NonFinite`], [`Error::NotSymmetric`], [`Error::NotPositiveDefinite`].
    pub(crate) fn from_entries(
        entries: &[(MatrixKind, usize, usize)],
        values: &[f64],
        coordinates: Vec<String>,
        inputs: Vec<String>,
    ) -> Result<LinearModel, Error> {
        debug_assert_eq!(entries.len(), values.len(), "one value per entry");
        let (n, r) = (coordinates.len(), inputs.len());
        check_order((n, n))?;
        let mut lists: Matrices<Vec<Triplet>> = Matrices::default();
        for (&(kind, i, j), &v) in entries.iter().zip(values) {
            lists[kind].push((i, j, v));
        }
        let lists = lists.map(|_, list| column_major_unique(list));
        // The first non-finite entry, in the order of `check_finite` (kind, then column-major).
        for (kind, list) in lists.iter() {
            check_finite_entries(kind.name(), list)?;
        }
        for kind in SQUARE_KINDS {
            check_symmetry_of_entries(kind.name(), &lists[kind], f64::from(kind.symmetry()))?;
        }
        let matrices = lists.map(|kind, list| StoredMatrix::from_entries(kind.shape(n, r), list));
        check_positive_definite_stored(&matrices[MatrixKind::Mass], &coordinates)?;
        Ok(LinearModel {
            matrices,
            coordinates,
            inputs,
        })
    }
}

/// M of this shape is square and not empty.
fn check_order((rows, cols): (usize, usize)) -> Result<(), Error> {
    if cols != rows {
        return Err(Error::NotSquare {
            matrix: MatrixKind::Mass.name(),
            rows,
            cols,
        });
    }
    if rows == 0 {
        return Err(Error::InvalidArgument {
            argument: "the number of coordinates (the order of M)",
            value: 0.0,
            requirement: "at least 1",
        });
    }
    Ok(())
}

/// The coordinate and input names, given or by default (`q1, …`, `u1, …`), checked against
/// n coordinates and r inputs.
fn names(
    coordinates: Option<Vec<String>>,
    inputs: Option<Vec<String>>,
    n: usize,
    r: usize,
) -> Result<(Vec<String>, Vec<String>), Error> {
    let coordinates = coordinates.unwrap_or_else(|| (1..=n).map(|i| format!("q{i}")).collect());
    if coordinates.len() != n {
        return Err(Error::DimensionMismatch {
            matrix: "coordinate names",
            expected: (n, 1),
            found: (coordinates.len(), 1),
        });
    }
    let inputs = inputs.unwrap_or_else(|| (1..=r).map(|i| format!("u{i}")).collect());
    if inputs.len() != r {
        return Err(Error::DimensionMismatch {
            matrix: "input names",
            expected: (r, 1),
            found: (inputs.len(), 1),
        });
    }
    Ok((coordinates, inputs))
}

/// [`check_symmetry`] of the matrix with these structural entries (column-major, each
/// position once, zeros elsewhere): the same scale, the same worst entry (the first largest
/// gap in column-major order over `i ≤ j`) and the same error, from the entries alone.
pub(crate) fn check_symmetry_of_entries(
    matrix: &'static str,
    entries: &[Triplet],
    sign: f64,
) -> Result<(), Error> {
    let at = |i: usize, j: usize| {
        entries
            .binary_search_by_key(&(j, i), |&(row, col, _)| (col, row))
            .map_or(0.0, |k| entries[k].2)
    };
    let scale = entries.iter().fold(0.0_f64, |m, &(_, _, v)| m.max(v.abs()));
    // The positions of the upper triangle that hold an entry on either side; elsewhere both
    // sides are zero and so is the gap.
    let mut pairs: Vec<(usize, usize)> = entries
        .iter()
        .map(|&(i, j, _)| (i.min(j), i.max(j)))
        .collect();
    pairs.sort_unstable_by_key(|&(i, j)| (j, i));
    pairs.dedup();
    let mut worst = (0.0, 0, 0);
    for (i, j) in pairs {
        let gap = (at(i, j) - sign * at(j, i)).abs();
        if gap > worst.0 {
            worst = (gap, i, j);
        }
    }
    if worst.0 > SYMMETRY_TOLERANCE * scale {
        let (_, i, j) = worst;
        return Err(Error::NotSymmetric {
            matrix,
            row: i,
            col: j,
            value: at(i, j),
            transposed: at(j, i),
        });
    }
    Ok(())
}

/// [`check_finite`] of the matrix with these entries (column-major, each position once):
/// the first non-finite entry in column-major order, from the entries alone.
pub(crate) fn check_finite_entries(matrix: &'static str, entries: &[Triplet]) -> Result<(), Error> {
    match entries.iter().find(|(_, _, v)| !v.is_finite()) {
        Some(&(row, col, value)) => Err(Error::NonFinite {
            matrix,
            row,
            col,
            value,
        }),
        None => Ok(()),
    }
}

/// [`check_positive_definite`] of a stored mass matrix `M = L Lᵀ`, inside its envelope when
/// it is kept as entries (`coordinates` holds one name per row).
pub(crate) fn check_positive_definite_stored(
    mass: &StoredMatrix,
    coordinates: &[String],
) -> Result<(), Error> {
    let n = coordinates.len();
    match Cholesky::check_entries(n, mass.entries().unwrap_or_default(), || mass.get()) {
        Ok(_) => Ok(()),
        Err(failure) => Err(Error::NotPositiveDefinite {
            matrix: MatrixKind::Mass.name(),
            coordinate: coordinates[failure.index].clone(),
            pivot: failure.pivot,
        }),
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

    /// The dense matrices with `values[k]` at `entries[k]` (the last value per position), as
    /// the builder gets them.
    fn dense_of(
        entries: &[(MatrixKind, usize, usize)],
        values: &[f64],
        n: usize,
        r: usize,
    ) -> Matrices<DMatrix<f64>> {
        let mut m = Matrices::from_fn(|kind| {
            let (rows, cols) = kind.shape(n, r);
            DMatrix::zeros(rows, cols)
        });
        for (&(kind, i, j), &v) in entries.iter().zip(values) {
            m[kind][(i, j)] = v;
        }
        m
    }

    fn from_dense(m: Matrices<DMatrix<f64>>, n: usize, r: usize) -> Result<LinearModel, Error> {
        let [mass, damping, gyroscopic, stiffness, circulatory, input] = m.into_array();
        LinearModel::builder(mass, stiffness)
            .damping(damping)
            .gyroscopic(gyroscopic)
            .circulatory(circulatory)
            .input_matrix(input)
            .coordinates((0..n).map(|i| format!("x{i}")))
            .inputs((0..r).map(|i| format!("u{i}")))
            .build()
    }

    #[test]
    fn entries_are_validated_as_the_dense_matrices() {
        // A tridiagonal chain of 100 (the envelope route), a skew G with a wrong sign, and
        // a mass matrix that stops being positive definite at coordinate 70.
        let (n, r) = (100, 1);
        let mut entries = Vec::new();
        let mut values = Vec::new();
        for i in 0..n {
            for (kind, v) in [(MatrixKind::Mass, 1.0), (MatrixKind::Stiffness, 2.0)] {
                entries.push((kind, i, i));
                values.push(v);
            }
            if i > 0 {
                entries.extend([
                    (MatrixKind::Stiffness, i, i - 1),
                    (MatrixKind::Stiffness, i - 1, i),
                ]);
                values.extend([-1.0, -1.0]);
            }
        }
        entries.push((MatrixKind::Input, n - 1, 0));
        values.push(1.0);
        let names = |k: usize, p: &str| (0..k).map(|i| format!("{p}{i}")).collect::<Vec<_>>();
        let built = LinearModel::from_entries(&entries, &values, names(n, "x"), names(r, "u"));
        let dense = from_dense(dense_of(&entries, &values, n, r), n, r);
        assert_eq!(built, dense);
        let built = built.unwrap_or_else(|e| panic!("{e}"));
        assert!(built.is_zero(MatrixKind::Damping) && !built.is_zero(MatrixKind::Stiffness));
        assert!(built.matrices[MatrixKind::Gyroscopic].entries() == Some(&[]));

        let mut bad = (entries.clone(), values.clone());
        bad.0.extend([
            (MatrixKind::Gyroscopic, 3, 4),
            (MatrixKind::Gyroscopic, 4, 3),
        ]);
        bad.1.extend([2.0, 2.0]);
        let err = LinearModel::from_entries(&bad.0, &bad.1, names(n, "x"), names(r, "u"));
        assert_eq!(err, from_dense(dense_of(&bad.0, &bad.1, n, r), n, r));
        assert!(matches!(
            err,
            Err(Error::NotSymmetric {
                matrix: "gyroscopic",
                row: 3,
                col: 4,
                ..
            })
        ));

        let mut singular = (entries, values);
        singular.0.push((MatrixKind::Mass, 70, 70));
        singular.1.push(-1.0);
        let err = LinearModel::from_entries(&singular.0, &singular.1, names(n, "x"), names(r, "u"));
        assert_eq!(
            err,
            from_dense(dense_of(&singular.0, &singular.1, n, r), n, r)
        );
        assert!(
            matches!(&err, Err(Error::NotPositiveDefinite { coordinate, .. }) if coordinate == "x70")
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(96))]
        /// A model from entries and the same model from dense matrices: the same verdict, the
        /// same error, the same matrices. Random banded symmetric M (sometimes indefinite, so
        /// the envelope and the dense routes both decide), random symmetric, skew and
        /// asymmetric entries near the tolerance, positions given twice, NaNs and infinities.
        #[test]
        fn entries_decide_as_the_builder(
            n in 1usize..90,
            r in 0usize..3,
            band in 0usize..4,
            mass_shift in proptest::prop_oneof![proptest::prelude::Just(10.0f64), -1.0f64..3.0],
            raw in proptest::collection::vec((0usize..6, 0usize..90, 0usize..90, -1e3f64..1e3), 0..60),
            perturbation in proptest::prop_oneof![
                3 => proptest::prelude::Just(0.0f64),
                1 => 1e-12f64..1e-6,
                1 => proptest::prelude::Just(f64::NAN),
                1 => proptest::prelude::Just(f64::INFINITY),
            ],
        ) {
            let mut entries = Vec::new();
            let mut values = Vec::new();
            // M: shift on the diagonal, a band of ±0.3 coupling.
            for i in 0..n {
                entries.push((MatrixKind::Mass, i, i));
                values.push(mass_shift + 0.1 * i as f64);
                for d in 1..=band.min(i) {
                    entries.extend([(MatrixKind::Mass, i, i - d), (MatrixKind::Mass, i - d, i)]);
                    let v = 0.3 / d as f64;
                    values.extend([v, v]);
                }
            }
            for (k, &(kind, i, j, v)) in raw.iter().enumerate() {
                let kind = MatrixKind::ALL[kind];
                let (rows, cols) = kind.shape(n, r);
                if cols == 0 {
                    continue;
                }
                let (i, j) = (i % rows, j % cols);
                entries.push((kind, i, j));
                values.push(v);
                if kind != MatrixKind::Input {
                    // Mostly the mirror entry too, with the kind's sign, sometimes perturbed.
                    let sign = f64::from(kind.symmetry());
                    let mirror = if k == 0 { sign * v + perturbation * v.abs().max(1.0) } else { sign * v };
                    if k % 7 != 3 {
                        entries.push((kind, j, i));
                        values.push(if i == j { v } else { mirror });
                    }
                }
            }
            let names = |k: usize, p: &str| (0..k).map(|i| format!("{p}{i}")).collect::<Vec<_>>();
            let built = LinearModel::from_entries(&entries, &values, names(n, "x"), names(r, "u"));
            let dense = from_dense(dense_of(&entries, &values, n, r), n, r);
            // NaN entries make `PartialEq` false on both sides; compare the errors' text then.
            match (&built, &dense) {
                (Err(a), Err(b)) => proptest::prop_assert_eq!(format!("{a:?}"), format!("{b:?}")),
                _ => proptest::prop_assert_eq!(&built, &dense),
            }
        }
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
