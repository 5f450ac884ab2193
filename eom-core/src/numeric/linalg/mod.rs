//! The linear-algebra layer of the numeric part: nalgebra at the API, faer inside
//! ([`backend`]), and eom's own symmetric tridiagonal eigensolver ([`tridiagonal_eigen`]).

pub(crate) mod backend;
mod tridiagonal_eigen;
