//! The total time derivative in forward mode: `ė = Σ_s ∂e/∂s · ṡ` over the symbols `s` that
//! move (each coordinate with its velocity, time with rate 1), propagated once through the
//! shared expression graph — `(x y)˙ = ẋ y + x ẏ`, `(sin x)˙ = cos x · ẋ`, … — with one result
//! per node.
//!
//! Why not `Σ_j ∂e/∂q_j q̇_j` (one partial derivative per coordinate, as
//! [`Motion::derivative`](crate::symbolic::lower::Motion::derivative) writes it)? For the
//! position of the k-th link of a chain, a product of 2k rotation factors, each partial
//! derivative is a graph as large as the position itself, so the sum costs n times the graph;
//! the forward derivative costs the graph once and mirrors its structure (`(R₁ R₂)˙ = Ṙ₁ R₂ +
//! R₁ Ṙ₂`), which is what keeps the velocities and accelerations of a chain, and the code
//! emitted from them, of size O(n²) rather than O(n³). The two are equal as functions; the
//! property test in `tests.rs` checks it against a finite difference.

use crate::symbolic::sym::{Arena, ExprId, Func, Node, SymbolId};
use rustc_hash::FxHashMap;

/// The rates of the moving symbols, and the derivatives already taken.
pub(crate) struct Rates {
    /// `(s, ṡ)` for each symbol that moves; every other symbol is constant.
    rates: Vec<(SymbolId, ExprId)>,
    memo: FxHashMap<ExprId, ExprId>,
}

impl Rates {
    /// The rates `ṡ` of the symbols `s` in `rates`.
    pub fn new(rates: Vec<(SymbolId, ExprId)>) -> Rates {
        Rates {
            rates,
            memo: FxHashMap::default(),
        }
    }

    /// Whether `e` contains a moving symbol.
    fn moves(&self, a: &Arena, e: ExprId) -> bool {
        self.rates.iter().any(|&(s, _)| a.may_contain(e, s))
    }

    /// `ė`, the total time derivative of `e`.
    pub fn of(&mut self, a: &mut Arena, e: ExprId) -> ExprId {
        if !self.moves(a, e) {
            return a.zero();
        }
        if let Some(&d) = self.memo.get(&e) {
            return d;
        }
        let d = match a.node(e).clone() {
            Node::Number(_) | Node::Pi => a.zero(),
            Node::Undefined => e,
            Node::Symbol(s) => self
                .rates
                .iter()
                .find(|&&(x, _)| x == s)
                .map_or_else(|| a.zero(), |&(_, r)| r),
            Node::Add { terms, .. } => {
                let mut parts = Vec::with_capacity(terms.len());
                for &(t, c) in terms.iter() {
                    let dt = self.of(a, t);
                    if !a.is_zero(dt) {
                        parts.push(a.scale(dt, c));
                    }
                }
                a.add(&parts)
            }
            Node::Mul { coeff, factors } => {
                let mut parts = Vec::with_capacity(factors.len());
                for i in 0..factors.len() {
                    let df = self.of(a, factors[i]);
                    if a.is_zero(df) {
                        continue;
                    }
                    let mut product = Vec::with_capacity(factors.len() + 1);
                    product.push(a.number(coeff));
                    product.extend(
                        factors
                            .iter()
                            .enumerate()
                            .filter(|&(j, _)| j != i)
                            .map(|(_, f)| *f),
                    );
                    product.push(df);
                    parts.push(a.mul(&product));
                }
                a.add(&parts)
            }
            Node::Func(Func::Sin, x) => {
                let dx = self.of(a, x);
                let c = a.func(Func::Cos, x);
                a.mul2(c, dx)
            }
            Node::Func(Func::Cos, x) => {
                let dx = self.of(a, x);
                let s = a.func(Func::Sin, x);
                let minus_s = a.neg(s);
                a.mul2(minus_s, dx)
            }
            // Powers and the other functions: the chain rule through the partial derivatives,
            // which the arena knows for every node.
            _ => {
                let rates = self.rates.clone();
                let mut parts = Vec::with_capacity(rates.len());
                for (s, r) in rates {
                    if a.may_contain(e, s) {
                        let d = a.diff(e, s);
                        parts.push(a.mul2(d, r));
                    }
                }
                a.add(&parts)
            }
        };
        self.memo.insert(e, d);
        d
    }

    /// `ẋ_k` for every component.
    pub fn of_all(&mut self, a: &mut Arena, x: &[ExprId]) -> Vec<ExprId> {
        x.iter().map(|&e| self.of(a, e)).collect()
    }
}
