//! The linear-algebra layer of the numeric part: every dense factorization the solvers use goes
//! through here, one file and one entry point per factorization, nalgebra matrices at the
//! boundary and faer (or eom's own code) inside:
//!
//! | factorization | entry point | equation |
//! |---|---|---|
//! | Cholesky | [`Cholesky::factor`] | `A = L Lᵀ`, then `A X = B`, `L⁻¹ A L⁻ᵀ` |
//! | Cholesky inside the envelope | [`Cholesky::check`] | `A = L Lᵀ` for a banded or sparse-profiled A (positive definiteness only) |
//! | LU, partial pivoting (real or complex) | [`Lu::factor`] | `P A = L U`, then `A X = B`, `A⁻¹`, `‖A⁻¹‖₁` |
//! | symmetric eigen | [`symmetric_eigen`] | `A V = V diag(λ)`, `Vᵀ V = I` |
//! | general real eigen | [`general_eigen`] | `A X = X Λ`, `Uᴴ A = Λ Uᴴ` |
//! | singular values | [`singular_values`] | `A = U Σ Vᵀ` (Σ only) |
//! | QR, column pivoting | [`PivotedQr::factor`] | `A P = Q R`, rank, least squares |
//!
//! The solvers never call nalgebra's or faer's decompositions themselves. The faer views and the
//! dense products live in [`backend`]; the symmetric eigensolver's tridiagonal stage is eom's own
//! divide and conquer ([`tridiagonal_eigen`]). Everything runs single-threaded.

pub(crate) mod backend;
pub(crate) mod banded_lu;
mod cholesky;
mod envelope_cholesky;
mod general_eigen;
mod lu;
mod pivoted_qr;
pub(crate) mod scalar;
pub(crate) mod shift_invert;
mod singular_values;
mod symmetric_eigen;
mod tridiagonal_eigen;

pub(crate) use backend::{matmul, matmul_tn};
pub(crate) use cholesky::Cholesky;
pub(crate) use general_eigen::{general_eigen, general_eigen_right};
pub(crate) use lu::{Lu, norm1};
pub(crate) use pivoted_qr::PivotedQr;
pub(crate) use singular_values::singular_values;
pub(crate) use symmetric_eigen::symmetric_eigen;
