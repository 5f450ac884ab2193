//! Lagrange derivation.
