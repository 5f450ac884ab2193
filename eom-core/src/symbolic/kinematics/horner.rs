//! A sum of products in a greedy multivariate Horner form: a factor shared by several terms is
//! taken out, `x a + x b + c → x (a + b) + c`, and the same is done inside and outside the
//! parentheses, until no factor is shared. An integer power counts as its base repeated
//! (`x² a + x b → x (x a + b)`). Which shared factor goes first is the [`Order`]'s choice: the
//! most shared one, or any factor that is not a symbol before the symbols.
//!
//! The expanded, trigonometrically simplified M(q) and f of a small mechanism are sums of many
//! monomials in the sines and cosines of the angles; evaluated as they stand, each monomial
//! costs its own products, while the nested form shares them. The value is the same
//! expression; only the order of the operations (and so the rounding) differs, and taking a
//! factor out of terms adds no cancellation.

use crate::symbolic::sym::{Arena, ExprId, Node, Rational};
use rustc_hash::FxHashMap;

/// One term: its coefficient and its factors (integer powers as repeated bases).
type Term = (Rational, Vec<ExprId>);

/// Which shared factor a sum's nesting takes out first.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum Order {
    /// The factor shared by the most terms; on a tie a factor that is not a symbol (a sine, a
    /// cosine, a sum) before a symbol, then the earliest made.
    MostShared,
    /// Any shared factor that is not a symbol before every symbol, each group in the order of
    /// [`Order::MostShared`]: the velocities and parameters of f are taken out last, inside
    /// the groups of the trigonometric factors they multiply, which products of several
    /// entries share.
    SymbolsLast,
}

/// `e` in the nested form (unchanged unless it is a sum of at least two products).
pub(crate) fn nested(a: &mut Arena, e: ExprId, order: Order) -> ExprId {
    let Node::Add { constant, terms } = a.node(e).clone() else {
        return e;
    };
    let mut split: Vec<Term> = Vec::with_capacity(terms.len());
    for &(t, c) in terms.iter() {
        let (k, factors) = factors_of(a, t);
        // A coefficient that would overflow keeps the term whole.
        split.push(match c.checked_mul(k) {
            Some(ck) => (ck, factors),
            None => (c, vec![t]),
        });
    }
    let body = build(a, split, order);
    let constant = a.number(constant);
    a.add(&[constant, body])
}

/// The factors of `t` with its coefficient (integer powers ≥ 2 as repeated bases).
fn factors_of(a: &Arena, t: ExprId) -> (Rational, Vec<ExprId>) {
    let mut out = Vec::new();
    let (coeff, factors): (Rational, Vec<ExprId>) = match a.node(t) {
        Node::Mul { coeff, factors } => (*coeff, factors.to_vec()),
        _ => (Rational::ONE, vec![t]),
    };
    for f in factors {
        match a.node(f) {
            Node::Pow(b, n) => match a.as_number(*n) {
                Some(r) if r.is_integer() && (2..=8).contains(&r.numer()) => {
                    out.extend(std::iter::repeat_n(*b, r.numer() as usize));
                }
                _ => out.push(f),
            },
            _ => out.push(f),
        }
    }
    (coeff, out)
}

/// `Σ c_k Π f_k` of `terms`, nested.
fn build(a: &mut Arena, terms: Vec<Term>, order: Order) -> ExprId {
    if terms.len() < 2 {
        return plain(a, terms);
    }
    // Each term's distinct factors, all in one list sorted by id: a factor's run length is the
    // number of terms it occurs in.
    let mut occurrences: Vec<ExprId> = Vec::with_capacity(terms.iter().map(|t| t.1.len()).sum());
    for (_, factors) in &terms {
        let start = occurrences.len();
        for &f in factors {
            if !occurrences[start..].contains(&f) {
                occurrences.push(f);
            }
        }
    }
    occurrences.sort_unstable();
    // The first factor in `order`; on a tie the earliest made (deterministic).
    let not_symbol = |f: ExprId| usize::from(!matches!(a.node(f), Node::Symbol(_)));
    let best = occurrences
        .chunk_by(|x, y| x == y)
        .map(|run| (run.len(), run[0]))
        .filter(|&(k, _)| k >= 2)
        .max_by_key(|&(k, f)| {
            let rank = match order {
                Order::MostShared => (0, k, not_symbol(f)),
                Order::SymbolsLast => (not_symbol(f), k, 0),
            };
            (rank, std::cmp::Reverse(f))
        })
        .map(|(_, f)| f);
    let Some(best) = best else {
        return plain(a, terms);
    };
    let (mut with, without): (Vec<Term>, Vec<Term>) =
        terms.into_iter().partition(|(_, fs)| fs.contains(&best));
    for (_, fs) in &mut with {
        if let Some(k) = fs.iter().position(|&f| f == best) {
            fs.remove(k);
        }
    }
    let inner = build(a, with, order);
    let taken = a.mul2(best, inner);
    let rest = build(a, without, order);
    a.add2(taken, rest)
}

/// `Σ c_k Π f_k` as it stands.
fn plain(a: &mut Arena, terms: Vec<Term>) -> ExprId {
    let parts: Vec<ExprId> = terms
        .into_iter()
        .map(|(c, fs)| {
            let p = a.mul(&fs);
            a.scale(p, c)
        })
        .collect();
    a.add(&parts)
}

/// Every sum reachable from `roots` in the nested form (children first, each node once).
pub(crate) fn nested_all(a: &mut Arena, roots: &[ExprId], order: Order) -> Vec<ExprId> {
    let mut memo: FxHashMap<ExprId, ExprId> = FxHashMap::default();
    roots
        .iter()
        .map(|&e| nested_deep(a, e, order, &mut memo))
        .collect()
}

fn nested_deep(
    a: &mut Arena,
    e: ExprId,
    order: Order,
    memo: &mut FxHashMap<ExprId, ExprId>,
) -> ExprId {
    if let Some(&d) = memo.get(&e) {
        return d;
    }
    let rebuilt = match a.node(e).clone() {
        Node::Add { constant, terms } => {
            let mut parts = Vec::with_capacity(terms.len() + 1);
            parts.push(a.number(constant));
            for &(t, c) in terms.iter() {
                let t = nested_deep(a, t, order, memo);
                parts.push(a.scale(t, c));
            }
            let sum = a.add(&parts);
            nested(a, sum, order)
        }
        Node::Mul { coeff, factors } => {
            let mut parts = Vec::with_capacity(factors.len() + 1);
            parts.push(a.number(coeff));
            for &f in factors.iter() {
                parts.push(nested_deep(a, f, order, memo));
            }
            a.mul(&parts)
        }
        Node::Pow(b, x) => {
            let b = nested_deep(a, b, order, memo);
            let x = nested_deep(a, x, order, memo);
            a.pow(b, x)
        }
        Node::Func(f, x) => {
            let x = nested_deep(a, x, order, memo);
            a.func(f, x)
        }
        _ => e,
    };
    memo.insert(e, rebuilt);
    rebuilt
}
