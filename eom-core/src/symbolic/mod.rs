//! The symbolic part: [`sym`] (expressions: arena, canonical construction, differentiation,
//! substitution, evaluation, printing, code emission) and the model pipeline — the attribute's
//! keys ([`spec`], [`keyword`]; the runtime's direct reader [`text_parser`]), lowering
//! ([`lower`]), the derivation ([`derive`](mod@derive)), compiled tapes ([`program`]), emission
//! ([`emit`]) and the canonical text ([`SymbolicText`]). Never depends on nalgebra or on the numeric
//! part.

pub mod derive;
pub mod emit;
pub mod keyword;
pub mod lower;
pub mod program;
pub mod spec;
pub mod sym;
mod text;
pub mod text_parser;

pub use derive::{Derivation, ExprMatrix, LinearizedMatrices};
pub use spec::ModelSpec;
pub use text::{SymbolicText, TextMatrix};
