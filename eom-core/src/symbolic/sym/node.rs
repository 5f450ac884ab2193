//! The nodes of the expression arena.

use super::rational::Rational;
use std::sync::Arc;

/// Handle of an expression in an [`Arena`](super::Arena). Children always have smaller ids
/// than their parents, so the id order is an evaluation order.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct ExprId(pub(crate) u32);

impl ExprId {
    /// The position in the arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Handle of a symbol (a name) in an arena.
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct SymbolId(pub(crate) u32);

impl SymbolId {
    /// The position in the arena's symbol table.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The elementary functions of the expression language (and `abs`, used internally for
/// magnitudes; users cannot write it).
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
#[allow(missing_docs)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Ln,
    Abs,
}

impl Func {
    /// Every function a user may write, with its name in the language.
    pub const USER: [(Func, &'static str); 11] = [
        (Func::Sin, "sin"),
        (Func::Cos, "cos"),
        (Func::Tan, "tan"),
        (Func::Asin, "asin"),
        (Func::Acos, "acos"),
        (Func::Atan, "atan"),
        (Func::Sinh, "sinh"),
        (Func::Cosh, "cosh"),
        (Func::Tanh, "tanh"),
        (Func::Exp, "exp"),
        (Func::Ln, "ln"),
    ];

    /// The name in the language (and the Rust method that evaluates it).
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Atan => "atan",
            Func::Sinh => "sinh",
            Func::Cosh => "cosh",
            Func::Tanh => "tanh",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
        }
    }

    /// Evaluates the function.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Sinh => x.sinh(),
            Func::Cosh => x.cosh(),
            Func::Tanh => x.tanh(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Abs => x.abs(),
        }
    }

    /// `f(−x) = −f(x)`.
    pub fn is_odd(self) -> bool {
        matches!(
            self,
            Func::Sin | Func::Tan | Func::Asin | Func::Atan | Func::Sinh | Func::Tanh
        )
    }
    /// `f(−x) = f(x)`.
    pub fn is_even(self) -> bool {
        matches!(self, Func::Cos | Func::Cosh | Func::Abs)
    }
}

/// One canonical node. Invariants (kept by the arena's constructors, the only way to make one):
/// - `Add`: at least one term (or a constant and a term); terms are neither numbers, sums, nor
///   products with a coefficient other than 1; each term once (like terms collected), sorted by
///   id; no zero coefficient.
/// - `Mul`: factors are neither numbers nor products (except products of more than
///   `MAX_FLAT_FACTORS` factors with coefficient 1, kept whole so that deep chain rules stay
///   linear); each base once (powers collected), sorted by id; the coefficient is not zero; a lone factor has a coefficient other than 1; a lone sum is
///   never scaled (the coefficient is distributed over it).
/// - `Pow`: the exponent is not 0 or 1, the base not 0 or 1.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// An exact rational number.
    Number(Rational),
    /// The constant π.
    Pi,
    /// A named symbol.
    Symbol(SymbolId),
    /// `constant + Σ coefficient · term`.
    Add {
        /// The constant term.
        constant: Rational,
        /// `(term, coefficient)` pairs.
        terms: Arc<[(ExprId, Rational)]>,
    },
    /// `coefficient · Π factor`.
    Mul {
        /// The numeric coefficient.
        coeff: Rational,
        /// The factors.
        factors: Arc<[ExprId]>,
    },
    /// `base ^ exponent`.
    Pow(ExprId, ExprId),
    /// `f(argument)`.
    Func(Func, ExprId),
    /// An undefined value (division by zero, overflow of an exact coefficient); it absorbs every
    /// expression it enters, and the derivation reports it.
    Undefined,
}
