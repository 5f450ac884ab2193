//! The front end: the attribute, whether the macro's tokens or the runtime's text, becomes one
//! model tree ([`tree`]) that goes through one key stage ([`keys`]) and one lowering
//! ([`lower`](crate::symbolic::lower)).
//!
//! ```text
//! tokens ──syn──▶ tokens::ModelSpec ─┐
//!                                    ├─▶ Tree ──keys──▶ Keys ──lower, derive──▶ Derivation
//! text ──text_parser (fast path) ────┘
//! ```
//!
//! Two readers build the tree: [`tokens`], with `syn` (the macro, and the runtime's general
//! path), and [`text_parser`], the runtime's fast direct reader of the common subset, which
//! builds exactly the tree `syn`'s reader would and leaves everything else to it. Problems are
//! [`Diagnostic`]s at [`Spot`]s of the tree; the reader that built it turns them into errors at
//! what the user wrote.

pub(crate) mod keys;
pub(crate) mod keyword;
mod spot;
pub mod text_parser;
pub(crate) mod tokens;
mod tree;

pub(crate) use spot::{Diagnostic, Part, Spot};
pub use tokens::{LowerError, ModelSpec};
pub(crate) use tree::{Node, NodeId, NumberKind, Operator, Tree};

#[cfg(test)]
mod tests;
