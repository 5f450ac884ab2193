//! Symbolic expressions: an arena of hash-consed canonical expressions.
//!
//! - [`Arena`]: construction (canonical: sums and products flattened, ordered, like terms and
//!   powers collected, exact rational coefficients, constants and trigonometry at multiples of
//!   π/2 folded), expansion;
//! - differentiation ([`Arena::diff`], memoized), substitution ([`Arena::substitute`]);
//! - [`Tape`]: evaluation and Rust code emission from one compiled form;
//! - printing ([`Arena::to_text`]), deterministic and independent of construction order.

mod arena;
mod diff;
mod encoded;
mod index;
mod node;
mod print;
mod rational;
mod subs;
mod tape;
mod trig;

pub use arena::Arena;
pub(crate) use arena::symbol_bit;
pub use diff::Partials;
pub use encoded::{EncodedTape, eval_encoded};
pub use node::{ExprId, Func, Node, SymbolId};
pub use rational::Rational;
pub use subs::Substitution;
pub use tape::{Op, Operand, Tape, float_literal};

#[cfg(test)]
mod tests;
