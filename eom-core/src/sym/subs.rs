//! Substitution `e[x := v]` of symbols by expressions, rebuilt through the canonical
//! constructors (so `cos(θ)[θ := π] = −1`).

use super::arena::Arena;
use super::node::{ExprId, Node, SymbolId};
use rustc_hash::FxHashMap;

/// A set of replacements `symbol → expression`, applied simultaneously.
pub type Substitution = FxHashMap<SymbolId, ExprId>;

impl Arena {
    /// `e` with every symbol in `map` replaced, simultaneously.
    pub fn substitute(&mut self, e: ExprId, map: &Substitution) -> ExprId {
        let mut memo = FxHashMap::default();
        self.substitute_memo(e, map, &mut memo)
    }

    /// Substitutes into many expressions, sharing the work between them.
    pub fn substitute_all(&mut self, exprs: &[ExprId], map: &Substitution) -> Vec<ExprId> {
        let mut memo = FxHashMap::default();
        exprs
            .iter()
            .map(|&e| self.substitute_memo(e, map, &mut memo))
            .collect()
    }

    fn substitute_memo(
        &mut self,
        e: ExprId,
        map: &Substitution,
        memo: &mut FxHashMap<ExprId, ExprId>,
    ) -> ExprId {
        if let Some(&v) = memo.get(&e) {
            return v;
        }
        let out = match self.node(e).clone() {
            Node::Symbol(s) => map.get(&s).copied().unwrap_or(e),
            Node::Number(_) | Node::Pi | Node::Undefined => e,
            Node::Add { constant, terms } => {
                let mut parts = Vec::with_capacity(terms.len() + 1);
                parts.push(self.number(constant));
                for &(t, c) in terms.iter() {
                    let x = self.substitute_memo(t, map, memo);
                    parts.push(self.scale(x, c));
                }
                self.add(&parts)
            }
            Node::Mul { coeff, factors } => {
                let mut parts = Vec::with_capacity(factors.len() + 1);
                parts.push(self.number(coeff));
                for &f in factors.iter() {
                    parts.push(self.substitute_memo(f, map, memo));
                }
                self.mul(&parts)
            }
            Node::Pow(b, x) => {
                let b = self.substitute_memo(b, map, memo);
                let x = self.substitute_memo(x, map, memo);
                self.pow(b, x)
            }
            Node::Func(f, a) => {
                let a = self.substitute_memo(a, map, memo);
                self.func(f, a)
            }
        };
        memo.insert(e, out);
        out
    }
}
