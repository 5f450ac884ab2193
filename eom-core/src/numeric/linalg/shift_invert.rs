//! The eigenvalues of the state matrix nearest a shift, by shift-invert Krylov–Schur, with the
//! shift-invert applied through the second-order structure.
//!
//! For `M q̈ + C̃ q̇ + K̃ q = 0` (`C̃ = C + G`, `K̃ = K + H`) the state matrix
//! `A = [[0, I], [−M⁻¹K̃, −M⁻¹C̃]]` has the eigenvalues λ of `P(λ) u = 0`,
//! `P(λ) = λ² M + λ C̃ + K̃`, with eigenvectors `x = [u; λu]`. The eigenvalues nearest a shift σ
//! are the largest θ of the shift-inverted operator `(A − σI)⁻¹`, `λ = σ + 1/θ`, and
//! `[q; v] = (A − σI)⁻¹ [a; b]` needs only one n × n factorization:
//!
//! ```text
//! P(σ) q = −(M (b + σ a) + C̃ a),   v = a + σ q.
//! ```
//!
//! `P(σ)` is factored once per call — banded LU when the model's matrices are banded (a shaft
//! of beam elements numbered node by node), faer's dense LU otherwise — in real arithmetic for
//! a real shift and complex arithmetic for a complex one; M and C̃ are applied as compressed
//! columns (finite-element matrices are sparse). The largest θ are found by faer's
//! Krylov–Schur method (`faer::matrix_free::eigen::partial_eigen`), started from a given vector
//! (the previous solution's eigenvectors in a sweep) or a fixed pseudo-random one.

use crate::Error;
use crate::MatrixKind;
use crate::numeric::LinearModel;
use crate::numeric::linalg::banded_lu::BandedLu;
use crate::numeric::linalg::scalar::Scalar;
use crate::numeric::stored_matrix::StoredMatrix;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::matrix_free::LinOp;
use faer::matrix_free::eigen::{PartialEigenParams, partial_eigen, partial_eigen_scratch};
use faer::{Mat, MatMut, MatRef, Par};
use nalgebra::{Complex, DMatrix};

type C64 = Complex<f64>;

/// Krylov–Schur locks a Ritz pair when its residual `‖(A − σI)⁻¹ x − θ x‖` is at most this
/// times the estimated largest `|θ|`; that makes the eigenvalues accurate to about
/// `PARTIAL_TOLERANCE · |λ_k − σ| / |λ_1 − σ|` relative (λ_1 nearest the shift, λ_k farthest).
pub const PARTIAL_TOLERANCE: f64 = 1e-13;

/// The Krylov–Schur restart budget.
pub(crate) const MAX_RESTARTS: usize = 300;

/// The shifted dynamic stiffness `P(σ)` is reported singular when its smallest LU pivot is at
/// most this times its largest entry.
pub(crate) const SINGULAR_SHIFT: f64 = 1e-14;

/// Banded factorization is used when the band `2 kl + ku + 1` is at most this fraction of n.
const BANDED_FRACTION: usize = 4;

/// The second-order pencil `P(λ) = λ² M + λ C̃ + K̃` as compressed columns, with its band.
///
/// Built once per model from the stored matrices: a matrix that came as structural entries is
/// read from them, a dense one column by column, and `C̃ = C + G`, `K̃ = K + H` are summed column
/// by column (the same sums, entry for entry, as the dense `C + G`, `K + H`), so neither sum
/// is formed dense and no matrix is read twice.
#[derive(Debug, Clone)]
pub(crate) struct SparsePencil {
    n: usize,
    /// M (symmetric positive definite).
    mass: SparseColumns,
    /// `C̃ = C + G`.
    velocity: SparseColumns,
    /// `K̃ = K + H`.
    displacement: SparseColumns,
    /// The lower and upper bandwidths of the union of the three patterns.
    kl: usize,
    ku: usize,
}

impl SparsePencil {
    /// The pencil of `M`, `C + G`, `K + H`.
    pub(crate) fn new(
        mass: &StoredMatrix,
        [damping, gyroscopic]: [&StoredMatrix; 2],
        [stiffness, circulatory]: [&StoredMatrix; 2],
    ) -> Self {
        let n = mass.shape().0;
        let mass = SparseColumns::sum(n, [mass]);
        let velocity = SparseColumns::sum(n, [damping, gyroscopic]);
        let displacement = SparseColumns::sum(n, [stiffness, circulatory]);
        let (mut kl, mut ku) = (0, 0);
        for m in [&mass, &velocity, &displacement] {
            let (l, u) = m.bandwidths();
            kl = kl.max(l);
            ku = ku.max(u);
        }
        SparsePencil {
            n,
            mass,
            velocity,
            displacement,
            kl,
            ku,
        }
    }

    /// The pencil of a model: `M`, `C + G`, `K + H`.
    pub(crate) fn of(model: &LinearModel) -> Self {
        let m = &model.matrices;
        SparsePencil::new(
            &m[MatrixKind::Mass],
            [&m[MatrixKind::Damping], &m[MatrixKind::Gyroscopic]],
            [&m[MatrixKind::Stiffness], &m[MatrixKind::Circulatory]],
        )
    }

    /// The lower and upper bandwidths `(kl, ku)`: `P(λ)_ij ≠ 0` only for `−ku ≤ i − j ≤ kl`.
    pub(crate) fn bandwidths(&self) -> (usize, usize) {
        (self.kl, self.ku)
    }

    /// `(M, C̃, K̃)` at every position, column-major.
    fn dense_entries(&self) -> Vec<[f64; 3]> {
        let n = self.n;
        let mut entries = vec![[0.0; 3]; n * n];
        for (part, m) in [&self.mass, &self.velocity, &self.displacement]
            .into_iter()
            .enumerate()
        {
            for j in 0..n {
                for k in m.starts[j]..m.starts[j + 1] {
                    entries[j * n + m.rows[k]][part] = m.values[k];
                }
            }
        }
        entries
    }

    /// `(M, C̃, K̃)` at every position of the band `−ku ≤ i − j ≤ kl` (zeros where a matrix has
    /// no entry), column j at `j · (kl + ku + 1)`, row i at offset `i + ku − j`.
    fn band_entries(&self, kl: usize, ku: usize) -> Vec<[f64; 3]> {
        let width = kl + ku + 1;
        let mut entries = vec![[0.0; 3]; width * self.n];
        for (part, m) in [&self.mass, &self.velocity, &self.displacement]
            .into_iter()
            .enumerate()
        {
            for j in 0..self.n {
                for k in m.starts[j]..m.starts[j + 1] {
                    entries[j * width + m.rows[k] + ku - j][part] = m.values[k];
                }
            }
        }
        entries
    }
}

/// A real matrix as compressed columns (exact zeros skipped).
#[derive(Debug, Clone)]
struct SparseColumns {
    starts: Vec<usize>,
    rows: Vec<usize>,
    values: Vec<f64>,
    /// The Frobenius norm.
    norm: f64,
}

/// The nonzeros of column j of a stored matrix, in row order, appended to `out`; `cursor`
/// walks a matrix given as column-major entries.
fn column_of(m: &StoredMatrix, j: usize, cursor: &mut usize, out: &mut Vec<(usize, f64)>) {
    match m.entries() {
        Some(entries) => {
            while let Some(&(i, jj, v)) = entries.get(*cursor) {
                if jj != j {
                    break;
                }
                if v != 0.0 {
                    out.push((i, v));
                }
                *cursor += 1;
            }
        }
        None => {
            let dense = m.get();
            let n = dense.nrows();
            let column = &dense.as_slice()[j * n..(j + 1) * n];
            out.extend(
                column
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(i, v)| (i, *v)),
            );
        }
    }
}

impl SparseColumns {
    /// The sum of one or two stored n × n matrices, column by column (a matrix given as
    /// entries is not made dense).
    fn sum<const K: usize>(n: usize, parts: [&StoredMatrix; K]) -> Self {
        let mut starts = Vec::with_capacity(n + 1);
        let (mut rows, mut values) = (Vec::new(), Vec::new());
        let mut cursors = [0_usize; K];
        let (mut a, mut b) = (Vec::new(), Vec::new());
        starts.push(0);
        for j in 0..n {
            a.clear();
            b.clear();
            // Entries of columns before j that a cursor has not passed (none in sorted input).
            for (part, cursor) in parts.iter().zip(cursors.iter_mut()) {
                if let Some(entries) = part.entries() {
                    while entries.get(*cursor).is_some_and(|e| e.1 < j) {
                        *cursor += 1;
                    }
                }
            }
            column_of(parts[0], j, &mut cursors[0], &mut a);
            if K > 1 {
                column_of(parts[1], j, &mut cursors[1], &mut b);
            }
            // Merge by row: `a_ij + b_ij` where both have an entry, as the dense sum.
            let (mut p, mut q) = (0, 0);
            while p < a.len() || q < b.len() {
                let (i, v) = match (a.get(p), b.get(q)) {
                    (Some(&(ia, va)), Some(&(ib, vb))) if ia == ib => {
                        p += 1;
                        q += 1;
                        (ia, va + vb)
                    }
                    (Some(&(ia, va)), Some(&(ib, _))) if ia < ib => {
                        p += 1;
                        (ia, va)
                    }
                    (Some(&(ia, va)), None) => {
                        p += 1;
                        (ia, va)
                    }
                    (_, Some(&(ib, vb))) => {
                        q += 1;
                        (ib, vb)
                    }
                    (None, None) => break,
                };
                if v != 0.0 {
                    rows.push(i);
                    values.push(v);
                }
            }
            starts.push(rows.len());
        }
        let norm = values.iter().map(|v| v * v).sum::<f64>().sqrt();
        SparseColumns {
            starts,
            rows,
            values,
            norm,
        }
    }

    /// The lower and upper bandwidths of the pattern.
    fn bandwidths(&self) -> (usize, usize) {
        let (mut kl, mut ku) = (0, 0);
        for j in 0..self.starts.len().saturating_sub(1) {
            let (first, last) = (self.starts[j], self.starts[j + 1]);
            if first < last {
                ku = ku.max(j.saturating_sub(self.rows[first]));
                kl = kl.max(self.rows[last - 1].saturating_sub(j));
            }
        }
        (kl, ku)
    }

    /// `y += α A x`.
    fn mul_add<T: Scalar>(&self, alpha: T, x: &[T], y: &mut [T]) {
        for (j, &xj) in x.iter().enumerate() {
            if xj == T::NULL {
                continue;
            }
            let s = alpha * xj;
            for k in self.starts[j]..self.starts[j + 1] {
                y[self.rows[k]] += s * T::real(self.values[k]);
            }
        }
    }
}

/// The factors of `P(σ)`.
#[derive(Debug)]
enum Factor<T> {
    Banded(BandedLu<T>),
    Dense(PartialPivLu<T>),
}

/// `(A − σI)⁻¹` applied through `P(σ)` (see the module documentation).
#[derive(Debug)]
pub(crate) struct ShiftInvertOperator<T> {
    n: usize,
    shift: T,
    factor: Factor<T>,
    mass: SparseColumns,
    velocity: SparseColumns,
    displacement: SparseColumns,
}

impl<T: Scalar> ShiftInvertOperator<T> {
    /// Factors `P(σ) = σ² M + σ C̃ + K̃`.
    ///
    /// # Errors
    /// [`Error::SingularMatrix`] when `P(σ)` is singular (σ is an eigenvalue, e.g. σ = 0
    /// with rigid-body modes).
    pub(crate) fn new(pencil: &SparsePencil, shift: T) -> Result<Self, Error> {
        let n = pencil.n;
        let (kl, ku) = pencil.bandwidths();
        let banded = BANDED_FRACTION * (2 * kl + ku + 1) <= n;
        // (M, C̃, K̃) on the band of P(σ), or at every position for the dense factorization
        // (column-major, `kl = ku = n − 1` would store twice as much).
        let (entries, offset, width) = if banded {
            (pencil.band_entries(kl, ku), ku, kl + ku + 1)
        } else {
            (pencil.dense_entries(), 0, n)
        };
        let entry = |i: usize, j: usize| {
            let [m, c, k] = entries[j * width + i + offset - j * usize::from(banded)];
            shift * shift * T::real(m) + shift * T::real(c) + T::real(k)
        };
        let (factor, relative_pivot) = if banded {
            let (lu, relative) = BandedLu::factor(n, kl, ku, entry);
            (Factor::Banded(lu), relative)
        } else {
            let p = Mat::<T>::from_fn(n, n, entry);
            let scale = (0..n)
                .flat_map(|j| (0..n).map(move |i| (i, j)))
                .fold(0.0_f64, |m, (i, j)| m.max(p[(i, j)].size()));
            let lu = p.partial_piv_lu();
            let smallest = (0..n).fold(f64::INFINITY, |m, i| m.min(lu.U()[(i, i)].size()));
            let relative = if n == 0 {
                1.0
            } else if scale > 0.0 {
                smallest / scale
            } else {
                0.0
            };
            (Factor::Dense(lu), relative)
        };
        if relative_pivot.is_nan() || relative_pivot <= SINGULAR_SHIFT {
            return Err(Error::SingularMatrix {
                matrix: "shifted dynamic stiffness σ²M + σ(C + G) + K + H",
                relative_pivot,
            });
        }
        Ok(ShiftInvertOperator {
            n,
            shift,
            factor,
            mass: pencil.mass.clone(),
            velocity: pencil.velocity.clone(),
            displacement: pencil.displacement.clone(),
        })
    }

    /// `out = (A − σI)⁻¹ x` for one state vector (length 2n).
    fn apply_one(&self, x: &[T], out: &mut [T]) {
        let n = self.n;
        let (a, b) = x.split_at(n);
        let (q, v) = out.split_at_mut(n);
        // w = M (b + σ a) + C̃ a, then q = −P(σ)⁻¹ w.
        let mut bs: Vec<T> = b
            .iter()
            .zip(a)
            .map(|(&bi, &ai)| bi + self.shift * ai)
            .collect();
        q.fill(T::NULL);
        self.mass.mul_add(T::real(-1.0), &bs, q);
        self.velocity.mul_add(T::real(-1.0), a, q);
        match &self.factor {
            Factor::Banded(lu) => lu.solve_in_place(q),
            Factor::Dense(lu) => {
                bs.copy_from_slice(q);
                let col = faer::ColMut::from_slice_mut(&mut bs);
                lu.solve_in_place(col.as_mat_mut());
                q.copy_from_slice(&bs);
            }
        }
        for i in 0..n {
            v[i] = a[i] + self.shift * q[i];
        }
    }

    /// The backward error of the eigenpair (λ, u) of `P(λ) u = 0`:
    /// `‖P(λ) u‖ / ((|λ|² ‖M‖ + |λ| ‖C̃‖ + ‖K̃‖) ‖u‖)` (Frobenius norms).
    fn backward_error(&self, lambda: C64, u: &[C64]) -> f64 {
        let mut r = vec![C64::new(0.0, 0.0); self.n];
        self.mass.mul_add(lambda * lambda, u, &mut r);
        self.velocity.mul_add(lambda, u, &mut r);
        self.displacement.mul_add(C64::new(1.0, 0.0), u, &mut r);
        let norm = |v: &[C64]| v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let l = lambda.norm();
        let scale =
            (l * l * self.mass.norm + l * self.velocity.norm + self.displacement.norm) * norm(u);
        if scale > 0.0 { norm(&r) / scale } else { 0.0 }
    }
}

impl<T: Scalar> LinOp<T> for ShiftInvertOperator<T> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> faer::dyn_stack::StackReq {
        faer::dyn_stack::StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        2 * self.n
    }
    fn ncols(&self) -> usize {
        2 * self.n
    }
    fn apply(&self, mut out: MatMut<'_, T>, rhs: MatRef<'_, T>, _par: Par, _stack: &mut MemStack) {
        let size = 2 * self.n;
        let mut x = vec![T::NULL; size];
        let mut y = vec![T::NULL; size];
        for j in 0..rhs.ncols() {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = rhs[(i, j)];
            }
            self.apply_one(&x, &mut y);
            for (i, yi) in y.iter().enumerate() {
                out[(i, j)] = *yi;
            }
        }
    }
    fn conj_apply(
        &self,
        mut out: MatMut<'_, T>,
        rhs: MatRef<'_, T>,
        par: Par,
        stack: &mut MemStack,
    ) {
        // conj(Op) x = conj(Op conj(x)).
        let conj = Mat::<T>::from_fn(rhs.nrows(), rhs.ncols(), |i, j| rhs[(i, j)].conjugate());
        self.apply(out.rb_mut(), conj.as_ref(), par, stack);
        for j in 0..out.ncols() {
            for i in 0..out.nrows() {
                let v = out[(i, j)].conjugate();
                out[(i, j)] = v;
            }
        }
    }
}

use faer::reborrow::ReborrowMut;

/// The eigenpairs of the state matrix nearest a shift.
#[derive(Debug, Clone)]
pub(crate) struct Nearest {
    /// λ, nearest σ first.
    pub values: Vec<C64>,
    /// The state eigenvectors `[u; λu]` (2n × k), unit 2-norm, largest component real positive.
    pub vectors: DMatrix<C64>,
    /// The backward error of each pair in `P(λ) u = 0`.
    pub backward_errors: Vec<f64>,
}

/// The `count` eigenvalues of the state matrix of `pencil` nearest `shift`, with their state
/// eigenvectors; `start`, when given, holds vectors whose span should be close to the wanted
/// eigenvectors (a neighbouring solution), combined into the Krylov start vector.
///
/// # Errors
/// [`Error::SingularMatrix`] for a shift at an eigenvalue, [`Error::NoConvergence`]
/// when Krylov–Schur does not lock `count` pairs within [`MAX_RESTARTS`] restarts.
pub(crate) fn nearest_eigenpairs(
    pencil: &SparsePencil,
    shift: C64,
    count: usize,
    start: Option<&DMatrix<C64>>,
) -> Result<Nearest, Error> {
    if shift.im == 0.0 {
        solve::<f64>(pencil, shift, count, start)
    } else {
        solve::<C64>(pencil, shift, count, start)
    }
}

/// A fixed pseudo-random vector in [−1, 1] (xorshift64*), the cold start.
fn pseudo_random(len: usize) -> Vec<f64> {
    let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
    (0..len)
        .map(|_| {
            seed ^= seed >> 12;
            seed ^= seed << 25;
            seed ^= seed >> 27;
            let bits = seed.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
            2.0 * (bits as f64 / (1u64 << 53) as f64) - 1.0
        })
        .collect()
}

fn solve<T: Scalar>(
    pencil: &SparsePencil,
    shift: C64,
    count: usize,
    start: Option<&DMatrix<C64>>,
) -> Result<Nearest, Error> {
    let n = pencil.n;
    let size = 2 * n;
    let count = count.min(size);
    if count == 0 {
        return Ok(Nearest {
            values: Vec::new(),
            vectors: DMatrix::zeros(size, 0),
            backward_errors: Vec::new(),
        });
    }
    let op = ShiftInvertOperator::<T>::new(pencil, T::from_complex(shift))?;
    // Start vector: the neighbouring eigenvectors, weighted unequally so that none cancels,
    // plus a little of the cold start so that no wanted direction is missing.
    let random = pseudo_random(size);
    let mut v0: Vec<T> = random.iter().map(|&r| T::real(r)).collect();
    if let Some(vectors) = start.filter(|v| v.nrows() == size && v.ncols() > 0) {
        let mut warm = vec![T::NULL; size];
        for (j, column) in vectors.column_iter().enumerate() {
            let w = 1.0 / (1.0 + 0.37 * j as f64);
            for (i, z) in column.iter().enumerate() {
                // In real arithmetic the real and imaginary parts span the pair's plane.
                let zz = if T::IS_REAL {
                    C64::new(z.re + z.im, 0.0)
                } else {
                    *z
                };
                warm[i] += T::from_complex(zz * w);
            }
        }
        let norm = |v: &[T]| {
            v.iter()
                .map(|z| z.to_complex().norm_sqr())
                .sum::<f64>()
                .sqrt()
        };
        let (wn, rn) = (norm(&warm), norm(&v0));
        if wn > 0.0 {
            for (w, r) in warm.iter_mut().zip(&v0) {
                *w += *r * T::real(1e-3 * wn / rn);
            }
            v0 = warm;
        }
    }
    // The scale of θ: three power steps from the start vector.
    let mut y = v0.clone();
    let mut z = vec![T::NULL; size];
    let mut largest = 0.0_f64;
    for _ in 0..3 {
        let norm = y
            .iter()
            .map(|v| v.to_complex().norm_sqr())
            .sum::<f64>()
            .sqrt();
        for v in y.iter_mut() {
            *v *= T::real(1.0 / norm);
        }
        op.apply_one(&y, &mut z);
        largest = z
            .iter()
            .map(|v| v.to_complex().norm_sqr())
            .sum::<f64>()
            .sqrt();
        std::mem::swap(&mut y, &mut z);
    }
    let tolerance = PARTIAL_TOLERANCE * largest;
    let params = PartialEigenParams {
        max_restarts: MAX_RESTARTS,
        ..Default::default()
    };
    let par = Par::Seq;
    let mut buf = MemBuffer::new(partial_eigen_scratch(&op, count, par, params));
    let mut vectors = Mat::<C64>::zeros(size, count);
    let mut thetas = vec![C64::new(0.0, 0.0); count];
    let start = faer::ColRef::from_slice(&v0);
    let info = partial_eigen(
        vectors.as_mut(),
        &mut thetas,
        &op,
        start,
        tolerance,
        par,
        MemStack::new(&mut buf),
        params,
    );
    if info.n_converged_eigen < count {
        return Err(Error::NoConvergence {
            method: "shift-invert Krylov–Schur eigensolver",
            iterations: MAX_RESTARTS,
            residual: tolerance,
        });
    }
    let mut pairs: Vec<(C64, Vec<C64>)> = (0..count)
        .map(|j| {
            let lambda = shift + C64::new(1.0, 0.0) / thetas[j];
            let mut x: Vec<C64> = (0..size).map(|i| vectors[(i, j)]).collect();
            normalize(&mut x);
            (lambda, x)
        })
        .collect();
    pairs.sort_by(|(a, _), (b, _)| {
        (a - shift)
            .norm()
            .total_cmp(&(b - shift).norm())
            .then(a.re.total_cmp(&b.re))
            .then(b.im.total_cmp(&a.im))
    });
    if let Some((bad, _)) = pairs.iter().find(|(l, x)| {
        !(l.re.is_finite() && l.im.is_finite()) || x.iter().any(|z| !z.re.is_finite())
    }) {
        return Err(Error::NoConvergence {
            method: "shift-invert Krylov–Schur eigensolver",
            iterations: MAX_RESTARTS,
            residual: bad.norm(),
        });
    }
    let backward_errors = pairs
        .iter()
        .map(|(l, x)| op.backward_error(*l, &x[..n]))
        .collect();
    let values = pairs.iter().map(|(l, _)| *l).collect();
    let vectors = DMatrix::from_fn(size, count, |i, j| pairs[j].1[i]);
    Ok(Nearest {
        values,
        vectors,
        backward_errors,
    })
}

/// Unit 2-norm, largest-magnitude component real and positive (the first such on ties).
pub(crate) fn normalize(x: &mut [C64]) {
    let squares = x.iter().map(|z| z.norm_sqr());
    let norm = squares.clone().sum::<f64>().sqrt();
    if norm == 0.0 {
        return;
    }
    // Compared as squares (no square root per component): |z| ≥ (1 − 10⁻⁸) max |z|.
    let largest = squares.fold(0.0_f64, f64::max);
    let threshold = (1.0 - 1e-8) * (1.0 - 1e-8) * largest;
    let pivot = x
        .iter()
        .copied()
        .find(|z| z.norm_sqr() >= threshold)
        .unwrap_or(C64::new(1.0, 0.0));
    let phase = pivot.conj() / pivot.norm() / C64::new(norm, 0.0);
    for z in x.iter_mut() {
        *z *= phase;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::linalg::banded_lu::bandwidths;
    use crate::numeric::stored_matrix::column_major_unique;
    use proptest::prelude::*;

    /// A matrix of `n × n` with the given nonzeros (the rest zero), dense.
    fn dense(n: usize, entries: &[(usize, usize, f64)]) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(n, n);
        for &(i, j, v) in entries {
            m[(i, j)] = v;
        }
        m
    }

    /// The same matrix stored dense or as column-major entries.
    fn stored(n: usize, entries: &[(usize, usize, f64)], as_entries: bool) -> StoredMatrix {
        if as_entries {
            let unique = column_major_unique(
                dense(n, entries)
                    .column_iter()
                    .enumerate()
                    .flat_map(|(j, c)| {
                        c.iter()
                            .enumerate()
                            .map(move |(i, &v)| (i, j, v))
                            .collect::<Vec<_>>()
                    })
                    .filter(|&(_, _, v)| v != 0.0)
                    .collect(),
            );
            StoredMatrix::from_entries((n, n), unique)
        } else {
            StoredMatrix::dense(dense(n, entries))
        }
    }

    fn to_dense(n: usize, m: &SparseColumns) -> DMatrix<f64> {
        let mut d = DMatrix::zeros(n, n);
        for j in 0..n {
            for k in m.starts[j]..m.starts[j + 1] {
                d[(m.rows[k], j)] = m.values[k];
            }
        }
        d
    }

    fn entries(n: usize) -> impl Strategy<Value = Vec<(usize, usize, f64)>> {
        // Small integers, so that some sums cancel to an exact zero.
        prop::collection::vec((0..n, 0..n, -2i32..=2), 0..3 * n).prop_map(|v| {
            v.into_iter()
                .map(|(i, j, x)| (i, j, f64::from(x)))
                .collect()
        })
    }

    proptest! {
        /// The compressed columns of `A + B` (each stored dense or as entries) hold exactly the
        /// nonzeros of the dense sum, and the pencil's band is `bandwidths` of the dense M,
        /// C + G, K + H.
        #[test]
        fn compressed_sums_and_band_match_the_dense_sums(
            (n, parts) in (1usize..9).prop_flat_map(|n| (Just(n), prop::collection::vec(entries(n), 5))),
            forms in prop::collection::vec(any::<bool>(), 5),
        ) {
            let s: Vec<StoredMatrix> =
                parts.iter().zip(&forms).map(|(p, &f)| stored(n, p, f)).collect();
            let pencil = SparsePencil::new(&s[0], [&s[1], &s[2]], [&s[3], &s[4]]);
            let d: Vec<DMatrix<f64>> = parts.iter().map(|p| dense(n, p)).collect();
            let (m, c, k) = (d[0].clone(), &d[1] + &d[2], &d[3] + &d[4]);
            prop_assert_eq!(to_dense(n, &pencil.mass), m.clone());
            prop_assert_eq!(to_dense(n, &pencil.velocity), c.clone());
            prop_assert_eq!(to_dense(n, &pencil.displacement), k.clone());
            for (sparse, full) in [(&pencil.mass, &m), (&pencil.velocity, &c), (&pencil.displacement, &k)] {
                prop_assert!(sparse.values.iter().all(|v| *v != 0.0));
                // Equal exactly (a zero matrix's norm may be −0 on one side).
                prop_assert!(sparse.norm - full.norm() == 0.0, "{} vs {}", sparse.norm, full.norm());
            }
            prop_assert_eq!(pencil.bandwidths(), bandwidths(n, [&m, &c, &k]));
        }
    }

    /// The band entries read back the three matrices inside the band.
    #[test]
    fn band_entries_hold_the_matrices_inside_the_band() {
        let n = 5;
        let m = [
            (0, 0, 1.0),
            (1, 1, 2.0),
            (2, 2, 3.0),
            (3, 3, 4.0),
            (4, 4, 5.0),
        ];
        let c = [(1, 0, 0.5), (0, 1, -0.5), (4, 3, 0.25)];
        let k = [(0, 0, 7.0), (2, 0, -1.0), (0, 2, -1.0), (4, 4, 9.0)];
        let zero = StoredMatrix::zeros(n, n);
        let pencil = SparsePencil::new(
            &stored(n, &m, true),
            [&stored(n, &c, false), &zero],
            [&zero, &stored(n, &k, true)],
        );
        let (kl, ku) = pencil.bandwidths();
        assert_eq!((kl, ku), (2, 2));
        let band = pencil.band_entries(kl, ku);
        let full = pencil.dense_entries();
        let (dm, dc, dk) = (dense(n, &m), dense(n, &c), dense(n, &k));
        for j in 0..n {
            for i in 0..n {
                let bits = |e: [f64; 3]| e.map(f64::to_bits);
                let want = bits([dm[(i, j)], dc[(i, j)], dk[(i, j)]]);
                assert_eq!(bits(full[j * n + i]), want);
                if i + ku >= j && i <= j + kl {
                    assert_eq!(bits(band[j * (kl + ku + 1) + i + ku - j]), want);
                }
            }
        }
    }
}
