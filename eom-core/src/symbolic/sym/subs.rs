//! Substitution `e[x := v]` of symbols by expressions, rebuilt through the canonical
//! constructors (so `cos(θ)[θ := π] = −1`).

use super::arena::{Arena, symbol_bit};
use super::node::{ExprId, Node, SymbolId};
use rustc_hash::FxHashMap;

/// A set of replacements `symbol → expression`, applied simultaneously.
pub type Substitution = FxHashMap<SymbolId, ExprId>;

impl Arena {
    /// `e` with every symbol in `map` replaced, simultaneously.
    pub fn substitute(&mut self, e: ExprId, map: &Substitution) -> ExprId {
        let mut memo = FxHashMap::default();
        let mask = substitution_mask(map);
        self.substitute_memo(e, map, mask, &mut memo)
    }

    /// Substitutes into many expressions, sharing the work between them.
    pub fn substitute_all(&mut self, exprs: &[ExprId], map: &Substitution) -> Vec<ExprId> {
        let mut memo = FxHashMap::default();
        let mask = substitution_mask(map);
        exprs
            .iter()
            .map(|&e| self.substitute_memo(e, map, mask, &mut memo))
            .collect()
    }

    fn substitute_memo(
        &mut self,
        e: ExprId,
        map: &Substitution,
        mask: u64,
        memo: &mut FxHashMap<ExprId, ExprId>,
    ) -> ExprId {
        // Nothing to replace below `e`; and the rebuild of `simplify_trig` (the empty map with
        // the identities on) changes only what holds a sine or a cosine.
        if self.symbol_mask(e) & mask == 0 || (self.combine_trig && !self.has_trig(e)) {
            return e;
        }
        if let Some(&v) = memo.get(&e) {
            return v;
        }
        let out = match self.node(e).clone() {
            Node::Symbol(s) => map.get(&s).copied().unwrap_or(e),
            Node::Number(_) | Node::Pi | Node::Undefined => e,
            Node::Add { constant, terms } => {
                let mut parts: smallvec::SmallVec<[ExprId; 8]> =
                    smallvec::SmallVec::with_capacity(terms.len() + 1);
                parts.push(self.number(constant));
                for &(t, c) in terms.iter() {
                    let x = self.substitute_memo(t, map, mask, memo);
                    parts.push(self.scale(x, c));
                }
                self.add(&parts)
            }
            Node::Mul { coeff, factors } => {
                let mut parts: smallvec::SmallVec<[ExprId; 8]> =
                    smallvec::SmallVec::with_capacity(factors.len() + 1);
                parts.push(self.number(coeff));
                for &f in factors.iter() {
                    parts.push(self.substitute_memo(f, map, mask, memo));
                }
                self.mul(&parts)
            }
            Node::Pow(b, x) => {
                let b = self.substitute_memo(b, map, mask, memo);
                let x = self.substitute_memo(x, map, mask, memo);
                self.pow(b, x)
            }
            Node::Func(f, a) => {
                let a = self.substitute_memo(a, map, mask, memo);
                self.func(f, a)
            }
        };
        memo.insert(e, out);
        out
    }
}

/// The mask of the symbols a substitution replaces; every bit when it replaces nothing (the
/// empty map of [`Arena::simplify_trig`] rebuilds every node with the identities).
fn substitution_mask(map: &Substitution) -> u64 {
    if map.is_empty() {
        return u64::MAX;
    }
    map.keys().fold(0, |acc, &s| acc | symbol_bit(s))
}
