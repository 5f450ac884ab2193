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
use crate::numeric::linalg::banded_lu::{BandedLu, bandwidths};
use crate::numeric::linalg::scalar::Scalar;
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

/// The second-order pencil `P(λ) = λ² M + λ C̃ + K̃` as borrowed dense matrices.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pencil<'a> {
    /// M (symmetric positive definite).
    pub mass: &'a DMatrix<f64>,
    /// `C̃ = C + G`.
    pub velocity: &'a DMatrix<f64>,
    /// `K̃ = K + H`.
    pub displacement: &'a DMatrix<f64>,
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

impl SparseColumns {
    fn new(m: &DMatrix<f64>) -> Self {
        let mut starts = Vec::with_capacity(m.ncols() + 1);
        let (mut rows, mut values) = (Vec::new(), Vec::new());
        starts.push(0);
        for column in m.as_slice().chunks_exact(m.nrows().max(1)).take(m.ncols()) {
            for (i, &v) in column.iter().enumerate() {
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
    pub(crate) fn new(pencil: Pencil<'_>, shift: T) -> Result<Self, Error> {
        let n = pencil.mass.nrows();
        let entry = |i: usize, j: usize| {
            shift * shift * T::real(pencil.mass[(i, j)])
                + shift * T::real(pencil.velocity[(i, j)])
                + T::real(pencil.displacement[(i, j)])
        };
        let (kl, ku) = bandwidths(n, [pencil.mass, pencil.velocity, pencil.displacement]);
        let (factor, relative_pivot) = if BANDED_FRACTION * (2 * kl + ku + 1) <= n {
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
            mass: SparseColumns::new(pencil.mass),
            velocity: SparseColumns::new(pencil.velocity),
            displacement: SparseColumns::new(pencil.displacement),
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
    pencil: Pencil<'_>,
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
    pencil: Pencil<'_>,
    shift: C64,
    count: usize,
    start: Option<&DMatrix<C64>>,
) -> Result<Nearest, Error> {
    let n = pencil.mass.nrows();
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
    let norm = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    if norm == 0.0 {
        return;
    }
    let largest = x.iter().fold(0.0_f64, |m, z| m.max(z.norm()));
    let pivot = x
        .iter()
        .copied()
        .find(|z| z.norm() >= (1.0 - 1e-8) * largest)
        .unwrap_or(C64::new(1.0, 0.0));
    let phase = pivot.conj() / pivot.norm() / C64::new(norm, 0.0);
    for z in x.iter_mut() {
        *z *= phase;
    }
}
