//! The linear-algebra layer of the numeric part: nalgebra at the API, faer inside
//! ([`backend`]), and eom's own symmetric tridiagonal eigensolver ([`tridiagonal_eigen`]).

pub(crate) mod backend;
pub(crate) mod banded_lu;
pub(crate) mod scalar;
pub(crate) mod shift_invert;
mod tridiagonal_eigen;
