//! Symbolic expressions.
