//! A few complex modes: the eigenvalues of the state matrix nearest a shift, without the dense
//! solve of all 2n. The conventions are documented on [`NearestModes`].
use crate::Error;
use crate::numeric::LinearModel;
use crate::numeric::linalg::shift_invert::{self, SparsePencil};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

pub use crate::numeric::linalg::shift_invert::PARTIAL_TOLERANCE;

/// The `count` complex modes of a model nearest a shift σ: eigenvalues of the state matrix
/// `A = [[0, I], [−M⁻¹(K + H), −M⁻¹(C + G)]]` and their right eigenvectors.
///
/// The eigenvalues are those of the quadratic eigenproblem
///
/// ```text
/// (λ² M + λ (C + G) + K + H) u = 0,   x = [u; λu]   (A x = λ x),
/// ```
///
/// nearest σ: the largest eigenvalues θ of the shift-inverted operator `(A − σI)⁻¹`,
/// `λ = σ + 1/θ`, found by Krylov–Schur. `(A − σI)⁻¹` is applied through the second-order
/// structure, `P(σ) q = −(M (b + σa) + (C + G) a)`, `v = a + σq` for `[q; v] = (A − σI)⁻¹ [a; b]`,
/// with one n × n factorization of `P(σ) = σ²M + σ(C + G) + K + H` (banded when the model's
/// matrices are, real for a real σ). The full dense solve ([`ComplexModes`](crate::numeric::ComplexModes))
/// stays the reference: the tests compare both.
///
/// Conventions:
/// - **Order**: ascending `|λ − σ|`, ties by ascending `Re λ`, then descending `Im λ`.
/// - **Normalization**: each eigenvector `x = [u; λu]` has unit 2-norm and its
///   largest-magnitude component real and positive (as in `ComplexModes`).
/// - **Accuracy**: a pair is accepted when its Krylov residual is at most
///   [`PARTIAL_TOLERANCE`] times the largest `|θ|`; [`NearestModes::backward_errors`] reports
///   each pair's backward error in the quadratic problem.
/// - A real σ keeps the arithmetic real and finds complex-conjugate pairs together; choose σ
///   away from eigenvalues (σ = 0 is singular for a model with rigid-body modes).
#[derive(Debug, Clone, PartialEq)]
pub struct NearestModes {
    shift: C64,
    eigenvalues: DVector<C64>,
    right: DMatrix<C64>,
    backward_errors: DVector<f64>,
}

impl LinearModel {
    /// The `count` eigenvalues of the state matrix nearest `shift`, with their right
    /// eigenvectors (see [`NearestModes`]).
    ///
    /// # Errors
    /// [`Error::SingularMatrix`] when `shift` is an eigenvalue (σ = 0 with rigid-body
    /// modes), [`Error::NoConvergence`] when Krylov–Schur does not converge,
    /// [`Error::NonFiniteValue`] for a non-finite shift.
    pub fn eigenvalues_near(&self, shift: C64, count: usize) -> Result<NearestModes, Error> {
        nearest_modes(self, shift, count, None)
    }
}

/// [`LinearModel::eigenvalues_near`] with a warm start: `start` holds state vectors close to
/// the wanted ones (a neighbouring parameter value's eigenvectors).
pub(crate) fn nearest_modes(
    model: &LinearModel,
    shift: C64,
    count: usize,
    start: Option<&DMatrix<C64>>,
) -> Result<NearestModes, Error> {
    nearest_modes_of(&SparsePencil::of(model), shift, count, start)
}

/// As [`nearest_modes`], for the pencil of a model already read into compressed columns.
///
/// # Errors
/// As [`nearest_modes`].
pub(crate) fn nearest_modes_of(
    pencil: &SparsePencil,
    shift: C64,
    count: usize,
    start: Option<&DMatrix<C64>>,
) -> Result<NearestModes, Error> {
    if !(shift.re.is_finite() && shift.im.is_finite()) {
        return Err(Error::NonFiniteValue {
            name: "the shift".into(),
            value: if shift.re.is_finite() {
                shift.im
            } else {
                shift.re
            },
        });
    }
    let found = shift_invert::nearest_eigenpairs(pencil, shift, count, start)?;
    Ok(NearestModes {
        shift,
        eigenvalues: DVector::from_vec(found.values),
        right: found.vectors,
        backward_errors: DVector::from_vec(found.backward_errors),
    })
}

impl NearestModes {
    /// The number of modes found.
    pub fn len(&self) -> usize {
        self.eigenvalues.len()
    }

    /// True when none was asked for.
    pub fn is_empty(&self) -> bool {
        self.eigenvalues.is_empty()
    }

    /// The shift σ.
    pub fn shift(&self) -> C64 {
        self.shift
    }

    /// The eigenvalues λ, nearest σ first.
    pub fn eigenvalues(&self) -> &DVector<C64> {
        &self.eigenvalues
    }

    /// The right eigenvectors `x = [u; λu]` of the state matrix (columns, 2n × count).
    pub fn right_eigenvectors(&self) -> &DMatrix<C64> {
        &self.right
    }

    /// The natural frequencies `|λ|` (rad/s).
    pub fn natural_frequencies(&self) -> DVector<f64> {
        self.eigenvalues.map(|z| z.norm())
    }

    /// The damped frequencies `Im λ` (rad/s).
    pub fn damped_frequencies(&self) -> DVector<f64> {
        self.eigenvalues.map(|z| z.im)
    }

    /// The damping ratios `ζ = −Re λ / |λ|`.
    pub fn damping_ratios(&self) -> DVector<f64> {
        self.eigenvalues.map(|z| -z.re / z.norm())
    }

    /// The backward error of each pair in `P(λ) u = 0`:
    /// `‖P(λ) u‖ / ((|λ|² ‖M‖ + |λ| ‖C + G‖ + ‖K + H‖) ‖u‖)` (Frobenius norms).
    pub fn backward_errors(&self) -> &DVector<f64> {
        &self.backward_errors
    }
}
