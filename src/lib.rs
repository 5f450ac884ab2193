#![doc = include_str!("../README.md")]
//! eom: equations of motion from energies.
pub use eom_core::*;
pub use eom_macros::lagrangian;
pub use nalgebra;
