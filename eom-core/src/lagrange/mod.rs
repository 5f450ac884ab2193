//! From energies to equations of motion: the attribute's keys ([`spec`]), their one list
//! ([`keyword`]), and the derivation ([`derive`](mod@derive)); the runtime entry point's direct
//! reader of the attribute text ([`text_parser`]).

pub mod derive;
pub mod emit;
pub mod keyword;
pub mod program;
#[cfg(feature = "numeric")]
pub mod runtime;
pub mod spec;
pub mod text;
pub mod text_parser;
#[cfg(feature = "numeric")]
pub mod worker;

pub use derive::{Derivation, ExprMatrix, LinearizedMatrices};
pub use spec::ModelSpec;
pub use text::SymbolicText;
