//! Differentiation `∂e/∂x`, memoized per arena: a node is differentiated once per symbol, and
//! branches free of the symbol are pruned to 0 before any product rule is built.
//!
//! The pruning reads the nodes' 64-bit symbol masks, exact up to 64 symbols. Beyond, a mask
//! bit stands for several symbols, and a sum of n terms differentiated by each of n symbols
//! tests its n terms n times. [`Partials`] holds, once, which terms of a sum contain which
//! symbol: [`Arena::partial`] then differentiates only those (`∂e/∂x` for every x of a model
//! with n coordinates costs the size of e, not n times it).

use super::arena::Arena;
use super::node::{ExprId, Func, Node, SymbolId};
use super::rational::Rational;
use rustc_hash::{FxHashMap, FxHashSet};

/// The symbols of an expression e and, when e is a sum, the terms that contain each: what
/// [`Arena::partial`] reads to take `∂e/∂x` for many x. Building it creates no node.
#[derive(Debug, Clone)]
pub struct Partials {
    root: ExprId,
    /// Whether `root` is a sum (then `terms` lists term positions).
    sum: bool,
    /// Per symbol of `root`, the positions (ascending) of the sum's terms that contain it
    /// (empty when `root` is not a sum).
    terms: FxHashMap<SymbolId, Vec<u32>>,
}

impl Partials {
    /// The expression the partial derivatives are of.
    pub fn root(&self) -> ExprId {
        self.root
    }
    /// Every symbol the expression contains, in no particular order.
    pub fn symbols(&self) -> impl Iterator<Item = SymbolId> + '_ {
        self.terms.keys().copied()
    }
    /// True when the expression contains the symbol `x` (exactly, not by its mask).
    pub fn contains(&self, x: SymbolId) -> bool {
        self.terms.contains_key(&x)
    }
}

impl Arena {
    /// The symbols of `e` and, for a sum, of each of its terms (one walk of each term's DAG),
    /// for [`Arena::partial`].
    pub fn partials(&self, e: ExprId) -> Partials {
        let mut terms: FxHashMap<SymbolId, Vec<u32>> = FxHashMap::default();
        let mut seen = FxHashSet::default();
        let mut stack = Vec::new();
        let mut walk = |root: ExprId, found: &mut dyn FnMut(SymbolId)| {
            seen.clear();
            stack.push(root);
            while let Some(e) = stack.pop() {
                if !seen.insert(e) {
                    continue;
                }
                match self.node(e) {
                    Node::Symbol(x) => found(*x),
                    Node::Add { terms, .. } => stack.extend(terms.iter().map(|(t, _)| *t)),
                    Node::Mul { factors, .. } => stack.extend(factors.iter().copied()),
                    Node::Pow(b, x) => stack.extend([*b, *x]),
                    Node::Func(_, a) => stack.push(*a),
                    Node::Number(_) | Node::Pi | Node::Undefined => {}
                }
            }
        };
        let sum = match self.node(e) {
            Node::Add {
                terms: summands, ..
            } => {
                for (k, &(t, _)) in summands.iter().enumerate() {
                    // Positions fit: a node holds fewer than 2³² references.
                    let k = k as u32;
                    walk(t, &mut |x| terms.entry(x).or_default().push(k));
                }
                true
            }
            _ => {
                walk(e, &mut |x| {
                    terms.entry(x).or_default();
                });
                false
            }
        };
        Partials {
            root: e,
            sum,
            terms,
        }
    }

    /// `∂e/∂x` for the `e` of `p` ([`Arena::partials`]): the same expression as
    /// [`Arena::diff`]`(e, x)`, differentiating only the terms of a sum that contain x.
    pub fn partial(&mut self, p: &Partials, x: SymbolId) -> ExprId {
        self.derivative_calls += 1;
        let e = p.root;
        let Some(positions) = p.terms.get(&x) else {
            return self.zero();
        };
        if !p.sum {
            return self.diff(e, x);
        }
        if let Some(&d) = self.diff_cache.get(&(e, x)) {
            return d;
        }
        let Node::Add { terms, .. } = self.node(e).clone() else {
            unreachable!("`Partials::sum` is set for sums only")
        };
        // `diff`'s sum rule, over the terms that contain x (the others' derivatives are 0).
        let mut parts: smallvec::SmallVec<[ExprId; 8]> =
            smallvec::SmallVec::with_capacity(positions.len());
        for &k in positions {
            let (t, c) = terms[k as usize];
            let dt = self.diff(t, x);
            if !self.is_zero(dt) {
                parts.push(self.scale(dt, c));
            }
        }
        let d = self.add(&parts);
        self.diff_cache.insert((e, x), d);
        d
    }

    /// `∂e/∂x` in canonical form.
    pub fn diff(&mut self, e: ExprId, x: SymbolId) -> ExprId {
        self.derivative_calls += 1;
        if !self.may_contain(e, x) {
            return self.zero();
        }
        if let Some(&d) = self.diff_cache.get(&(e, x)) {
            return d;
        }
        // A node built before the symbol existed cannot contain it (children precede parents).
        if e < self.symbol_expr(x) {
            return self.zero();
        }
        let d = match self.node(e).clone() {
            Node::Number(_) | Node::Pi => self.zero(),
            Node::Undefined => e,
            Node::Symbol(s) => {
                if s == x {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add { terms, .. } => {
                let mut parts: smallvec::SmallVec<[ExprId; 8]> =
                    smallvec::SmallVec::with_capacity(terms.len());
                for &(t, c) in terms.iter() {
                    let dt = self.diff(t, x);
                    if !self.is_zero(dt) {
                        parts.push(self.scale(dt, c));
                    }
                }
                self.add(&parts)
            }
            Node::Mul { coeff, factors } => {
                let mut parts: smallvec::SmallVec<[ExprId; 8]> =
                    smallvec::SmallVec::with_capacity(factors.len());
                for i in 0..factors.len() {
                    let df = self.diff(factors[i], x);
                    if self.is_zero(df) {
                        continue;
                    }
                    let mut product: smallvec::SmallVec<[ExprId; 8]> =
                        smallvec::SmallVec::with_capacity(factors.len() + 1);
                    product.push(self.number(coeff));
                    product.extend(
                        factors
                            .iter()
                            .enumerate()
                            .filter(|&(j, _)| j != i)
                            .map(|(_, f)| *f),
                    );
                    product.push(df);
                    parts.push(self.mul(&product));
                }
                self.add(&parts)
            }
            Node::Pow(b, n) => {
                let db = self.diff(b, x);
                match self.as_number(n) {
                    Some(r) => {
                        // d(b^r) = r b^(r−1) db
                        let lowered = match r.checked_add(Rational::MINUS_ONE) {
                            Some(v) => self.number(v),
                            None => return self.undefined_because("an exact exponent overflowed"),
                        };
                        let p = self.pow(b, lowered);
                        let rr = self.number(r);
                        self.mul(&[rr, p, db])
                    }
                    None => {
                        // d(b^n) = b^n (dn ln b + n db / b)
                        let dn = self.diff(n, x);
                        let lnb = self.func(Func::Ln, b);
                        let t1 = self.mul(&[dn, lnb]);
                        let t2 = self.mul(&[n, db]);
                        let t2 = self.div(t2, b);
                        let s = self.add(&[t1, t2]);
                        self.mul(&[e, s])
                    }
                }
            }
            Node::Func(f, a) => {
                let da = self.diff(a, x);
                let outer = self.func_derivative(f, a);
                self.mul(&[outer, da])
            }
        };
        self.diff_cache.insert((e, x), d);
        d
    }

    /// `f'(a)` for each elementary function.
    fn func_derivative(&mut self, f: Func, a: ExprId) -> ExprId {
        let one = self.one();
        match f {
            Func::Sin => self.func(Func::Cos, a),
            Func::Cos => {
                let s = self.func(Func::Sin, a);
                self.neg(s)
            }
            Func::Tan => {
                // 1 + tan²
                let t = self.func(Func::Tan, a);
                let t2 = self.powi(t, 2);
                self.add(&[one, t2])
            }
            Func::Asin | Func::Acos => {
                // ±1/√(1 − a²)
                let a2 = self.powi(a, 2);
                let d = self.sub(one, a2);
                let minus_half = self.fraction(-1, 2);
                let r = self.pow(d, minus_half);
                if f == Func::Asin { r } else { self.neg(r) }
            }
            Func::Atan => {
                let a2 = self.powi(a, 2);
                let d = self.add(&[one, a2]);
                self.pow(d, self.minus_one())
            }
            Func::Sinh => self.func(Func::Cosh, a),
            Func::Cosh => self.func(Func::Sinh, a),
            Func::Tanh => {
                let t = self.func(Func::Tanh, a);
                let t2 = self.powi(t, 2);
                self.sub(one, t2)
            }
            Func::Exp => self.func(Func::Exp, a),
            Func::Ln => self.pow(a, self.minus_one()),
            Func::Abs => self.undefined_because("the derivative of abs is not defined here"),
        }
    }
}
