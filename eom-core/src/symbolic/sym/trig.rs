//! Trigonometric identities applied when a sum is built, so that the energies of linkages written
//! in Cartesian velocities come out in the compact form a person would write:
//!
//! ```text
//! c·R·cos²a + c·R·sin²a           = c·R                 (Pythagoras; unequal coefficients
//!                                                         keep the difference on one term)
//! c·R·cos a·cos b + c·R·sin a·sin b = c·R·cos(a − b)
//! c·R·cos a·cos b − c·R·sin a·sin b = c·R·cos(a + b)
//! c·R·sin a·cos b − c·R·cos a·sin b = c·R·sin(a − b)
//! c·R·sin a·cos b + c·R·cos a·sin b = c·R·sin(a + b)
//! ```
//!
//! Each rewrite removes trigonometric factors, so applying them until none fits terminates, and
//! the result is a fixed point (canonical construction stays idempotent).

use super::arena::Arena;
use super::index::NodeKey;
use super::node::{ExprId, Func, Node};
use super::rational::Rational;

/// A trigonometric factor of a monomial.
#[derive(Copy, Clone, PartialEq, Eq)]
struct TrigFactor {
    func: Func,
    argument: ExprId,
    /// 1 or 2.
    power: u8,
    /// The factor's node (`sin a` or `sin² a`).
    node: ExprId,
}

impl Arena {
    fn trig_factors(&self, monomial: ExprId) -> Vec<TrigFactor> {
        let classify = |f: ExprId| -> Option<TrigFactor> {
            match self.node(f) {
                Node::Func(func @ (Func::Sin | Func::Cos), a) => Some(TrigFactor {
                    func: *func,
                    argument: *a,
                    power: 1,
                    node: f,
                }),
                Node::Pow(b, x) if self.as_number(*x) == Some(Rational::integer(2)) => {
                    match self.node(*b) {
                        Node::Func(func @ (Func::Sin | Func::Cos), a) => Some(TrigFactor {
                            func: *func,
                            argument: *a,
                            power: 2,
                            node: f,
                        }),
                        _ => None,
                    }
                }
                _ => None,
            }
        };
        match self.node(monomial) {
            Node::Mul { factors, .. } => factors.iter().filter_map(|&f| classify(f)).collect(),
            _ => classify(monomial).into_iter().collect(),
        }
    }

    /// Whether the product `monomial / Π remove · Π put` can be a node of the arena, found
    /// without creating any: `false` only when it is not (then no sum holds it as a term, and
    /// the search for a partner moves on without building the candidate, its rest and its
    /// factors). `true` when it exists, or when the product is not one this lookup
    /// canonicalizes (a monomial of one factor or of more than
    /// [`MAX_FLAT_FACTORS`](super::arena::MAX_FLAT_FACTORS), a factor of `put` missing from the
    /// arena's lookup or sharing its base with a factor kept): the caller then builds the
    /// partner as before. `put` holds the keys of the new factors (`sin a`, `sin² a`).
    fn partner_may_exist(
        &self,
        monomial: ExprId,
        remove: &[ExprId],
        put: &[(Func, ExprId, u8)],
    ) -> bool {
        let Node::Mul { coeff, factors } = self.node(monomial) else {
            return true;
        };
        if !coeff.is_one() || factors.len() > super::arena::MAX_FLAT_FACTORS {
            return true;
        }
        let mut out: smallvec::SmallVec<[ExprId; 16]> = factors
            .iter()
            .copied()
            .filter(|f| !remove.contains(f))
            .collect();
        if out.len() + remove.len() != factors.len() {
            return true;
        }
        let base = |f: ExprId| match self.node(f) {
            Node::Pow(b, x) if self.as_number(*x).is_some() => *b,
            _ => f,
        };
        for &(func, argument, power) in put {
            // A factor that does not exist yet cannot be a factor of an existing product.
            let Some(single) = self.existing(NodeKey::Func(func, argument)) else {
                return false;
            };
            let factor = if power == 1 {
                single
            } else {
                let Some(two) = self.existing(NodeKey::Number(Rational::integer(2))) else {
                    return false;
                };
                match self.existing(NodeKey::Pow(single, two)) {
                    Some(p) => p,
                    None => return false,
                }
            };
            if out.iter().any(|&f| base(f) == single) {
                return true;
            }
            out.push(factor);
        }
        out.sort_unstable();
        self.existing(NodeKey::Mul(Rational::ONE, &out)).is_some()
    }

    /// The monomial without the given factor nodes.
    fn without(&mut self, monomial: ExprId, remove: &[ExprId]) -> ExprId {
        let factors: Vec<ExprId> = match self.node(monomial) {
            Node::Mul { factors, .. } => factors.to_vec(),
            _ => vec![monomial],
        };
        let mut kept = Vec::with_capacity(factors.len());
        let mut removed = vec![false; remove.len()];
        for f in factors {
            match remove
                .iter()
                .enumerate()
                .position(|(k, r)| *r == f && !removed[k])
            {
                Some(k) => removed[k] = true,
                None => kept.push(f),
            }
        }
        self.mul(&kept)
    }

    /// One pass of the identities above over `terms` (sorted by id, like terms merged): every
    /// term, in order, is rewritten with the first partner it has among the terms not yet
    /// rewritten in this pass; `None` when no identity applies. The caller rebuilds the sum and
    /// applies the next pass, until none applies.
    pub(crate) fn combine_trig_once(
        &mut self,
        terms: &[(ExprId, Rational)],
    ) -> Option<Vec<(ExprId, Rational)>> {
        let find = |terms: &[(ExprId, Rational)], m: ExprId| {
            terms.binary_search_by_key(&m, |&(t, _)| t).ok()
        };
        // The trigonometric factors of every term, and which sines appear at all: a rewrite needs
        // a partner with a sine, so most sums are dismissed without building anything.
        let factors: Vec<Vec<TrigFactor>> =
            terms.iter().map(|&(m, _)| self.trig_factors(m)).collect();
        let mut sines: Vec<(ExprId, u8)> = factors
            .iter()
            .flatten()
            .filter(|f| f.func == Func::Sin)
            .map(|f| (f.argument, f.power))
            .collect();
        if sines.is_empty() {
            return None;
        }
        sines.sort_unstable();
        let has_sine = |a: ExprId, power: u8| sines.binary_search(&(a, power)).is_ok();
        let mut used = vec![false; terms.len()];
        let mut out: Vec<(ExprId, Rational)> = Vec::new();
        'terms: for (index, &(monomial, c)) in terms.iter().enumerate() {
            let trig = &factors[index];
            if trig.is_empty() || used[index] {
                continue;
            }
            // Pythagoras: R·cos²a with R·sin²a.
            for f in trig
                .iter()
                .filter(|f| f.power == 2 && f.func == Func::Cos && has_sine(f.argument, 2))
            {
                if !self.partner_may_exist(monomial, &[f.node], &[(Func::Sin, f.argument, 2)]) {
                    continue;
                }
                let rest = self.without(monomial, &[f.node]);
                let sin = self.func(Func::Sin, f.argument);
                let sin2 = self.powi(sin, 2);
                let partner = self.mul2(rest, sin2);
                let Some(j) = find(terms, partner) else {
                    continue;
                };
                if used[j] {
                    continue;
                }
                let c2 = terms[j].1;
                // c·R cos² + c2·R sin² = m·R + (c − m)·R cos² + (c2 − m)·R sin², m the coefficient
                // of smaller magnitude (so one of the two vanishes).
                let common = if c.checked_mul(c2).is_some_and(|p| !p.is_negative()) {
                    if c.abs() <= c2.abs() { c } else { c2 }
                } else {
                    continue;
                };
                let left = c.checked_add(-common)?;
                let right = c2.checked_add(-common)?;
                used[index] = true;
                used[j] = true;
                out.push((rest, common));
                if !left.is_zero() {
                    out.push((monomial, left));
                }
                if !right.is_zero() {
                    out.push((partner, right));
                }
                continue 'terms;
            }
            // Products of two first powers: cos a·cos b, sin a·cos b.
            let singles: Vec<TrigFactor> = trig.iter().copied().filter(|f| f.power == 1).collect();
            for x in 0..singles.len() {
                for y in 0..singles.len() {
                    if x == y {
                        continue;
                    }
                    let (f, g) = (singles[x], singles[y]);
                    if f.argument == g.argument {
                        continue;
                    }
                    // The partner has sin a (cos·cos case) or sin b (sin·cos case).
                    let needed = if f.func == Func::Cos {
                        f.argument
                    } else {
                        g.argument
                    };
                    if !has_sine(needed, 1) {
                        continue;
                    }
                    let (partner_funcs, sum_func) = match (f.func, g.func) {
                        // cos a cos b pairs with sin a sin b.
                        (Func::Cos, Func::Cos) if f.argument < g.argument => {
                            ((Func::Sin, Func::Sin), Func::Cos)
                        }
                        // sin a cos b pairs with cos a sin b.
                        (Func::Sin, Func::Cos) => ((Func::Cos, Func::Sin), Func::Sin),
                        _ => continue,
                    };
                    if !self.partner_may_exist(
                        monomial,
                        &[f.node, g.node],
                        &[
                            (partner_funcs.0, f.argument, 1),
                            (partner_funcs.1, g.argument, 1),
                        ],
                    ) {
                        continue;
                    }
                    let rest = self.without(monomial, &[f.node, g.node]);
                    let p1 = self.func(partner_funcs.0, f.argument);
                    let p2 = self.func(partner_funcs.1, g.argument);
                    let partner = self.mul(&[rest, p1, p2]);
                    let Some(j) = find(terms, partner) else {
                        continue;
                    };
                    if used[j] {
                        continue;
                    }
                    let c2 = terms[j].1;
                    let same = c2 == c;
                    let opposite = -c2 == c;
                    if !same && !opposite {
                        continue;
                    }
                    // cos: same sign → cos(a − b), opposite → cos(a + b);
                    // sin: same sign → sin(a + b), opposite → sin(a − b).
                    let difference = (sum_func == Func::Cos) == same;
                    let angle = if difference {
                        self.sub(f.argument, g.argument)
                    } else {
                        self.add2(f.argument, g.argument)
                    };
                    let combined = self.func(sum_func, angle);
                    let term = self.mul2(rest, combined);
                    let (ct, mt) = match self.node(term) {
                        Node::Mul { coeff, factors } if factors.len() > 1 => {
                            let factors = factors.clone();
                            (*coeff, self.intern_product(factors))
                        }
                        Node::Mul { coeff, factors } => (*coeff, factors[0]),
                        Node::Number(r) => (*r, self.one()),
                        _ => (Rational::ONE, term),
                    };
                    used[index] = true;
                    used[j] = true;
                    out.push((mt, c.checked_mul(ct)?));
                    continue 'terms;
                }
            }
        }
        if !used.contains(&true) {
            return None;
        }
        out.extend(
            terms
                .iter()
                .zip(&used)
                .filter(|&(_, &u)| !u)
                .map(|(t, _)| *t),
        );
        Some(out)
    }
}

impl Arena {
    /// Rewrites sines and cosines of sums and differences of angles into products of the sines
    /// and cosines of the angles (`cos(a − b) = cos a cos b + sin a sin b`, …): the form that
    /// evaluates fastest, each angle's sine and cosine computed once. Used on the expressions the
    /// generated code evaluates, not on those shown to people.
    pub fn expand_trig_arguments(&mut self, exprs: &[ExprId]) -> Vec<ExprId> {
        let mut memo = rustc_hash::FxHashMap::default();
        exprs
            .iter()
            .map(|&e| self.expand_trig_memo(e, &mut memo))
            .collect()
    }

    fn expand_trig_memo(
        &mut self,
        e: ExprId,
        memo: &mut rustc_hash::FxHashMap<ExprId, ExprId>,
    ) -> ExprId {
        if let Some(&v) = memo.get(&e) {
            return v;
        }
        let out = match self.node(e).clone() {
            Node::Add { constant, terms } => {
                let mut parts = vec![self.number(constant)];
                for &(t, c) in terms.iter() {
                    let x = self.expand_trig_memo(t, memo);
                    parts.push(self.scale(x, c));
                }
                self.add(&parts)
            }
            Node::Mul { coeff, factors } => {
                let mut parts = vec![self.number(coeff)];
                for &f in factors.iter() {
                    parts.push(self.expand_trig_memo(f, memo));
                }
                self.mul(&parts)
            }
            Node::Pow(b, x) => {
                let b = self.expand_trig_memo(b, memo);
                let x = self.expand_trig_memo(x, memo);
                self.pow(b, x)
            }
            Node::Func(f @ (Func::Sin | Func::Cos), a) => {
                // Split the argument a = first + rest at its first term (no constant part).
                match self.node(a).clone() {
                    Node::Add { constant, terms } if constant.is_zero() && terms.len() >= 2 => {
                        let (t0, c0) = terms[0];
                        let first = self.scale(t0, c0);
                        let rest: Vec<ExprId> =
                            terms[1..].iter().map(|&(t, c)| self.scale(t, c)).collect();
                        let rest = self.add(&rest);
                        let (s1, c1) = (self.func(Func::Sin, first), self.func(Func::Cos, first));
                        let (s2, c2) = (self.func(Func::Sin, rest), self.func(Func::Cos, rest));
                        let combined = if f == Func::Cos {
                            // cos(x + y) = cos x cos y − sin x sin y
                            let p = self.mul2(c1, c2);
                            let q = self.mul2(s1, s2);
                            self.sub(p, q)
                        } else {
                            // sin(x + y) = sin x cos y + cos x sin y
                            let p = self.mul2(s1, c2);
                            let q = self.mul2(c1, s2);
                            self.add2(p, q)
                        };
                        self.expand_trig_memo(combined, memo)
                    }
                    _ => {
                        let a = self.expand_trig_memo(a, memo);
                        self.func(f, a)
                    }
                }
            }
            Node::Func(f, a) => {
                let a = self.expand_trig_memo(a, memo);
                self.func(f, a)
            }
            _ => e,
        };
        memo.insert(e, out);
        out
    }
}
