//! The symbolic part: [`sym`] (expressions: arena, canonical construction, differentiation,
//! substitution, evaluation, printing, code emission) and the model pipeline — one front end
//! (the attribute, macro tokens or runtime text, becomes one model tree: [`ModelSpec`] reads
//! tokens, [`text_parser`] is the runtime's fast direct reader), one lowering ([`lower`]), the
//! derivation ([`Derivation`]), compiled tapes, emission ([`emit`]) and the canonical text
//! ([`SymbolicText`]). Never depends on nalgebra or on the numeric part.

pub mod constraints;
mod derive;
pub mod emit;
mod front;
pub(crate) mod kinematics;
pub mod lower;
pub mod program;
pub mod sym;
mod text;

pub use derive::{Derivation, ExprMatrix, LinearizedMatrices};
pub use front::text_parser;
pub use front::{LowerError, ModelSpec};
pub use text::{SymbolicText, TextMatrix};
