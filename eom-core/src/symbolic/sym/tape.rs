//! A tape: the nodes reachable from a set of roots, in evaluation order, with every shared
//! subexpression computed once. The same tape is evaluated at run time ([`Tape::eval`]) and
//! printed as Rust ([`Tape::emit_rust`]), operation for operation, so the code the macro generates
//! and the runtime entry point compute the same numbers.

// Coefficients are compared exactly with ±1 on purpose: they are exact rationals converted to f64,
// and the tape must make the same choice as the emitted code.
#![allow(clippy::float_cmp)]

use super::arena::Arena;
use super::node::{ExprId, Func, Node};
use proc_macro2::{Delimiter, Group, Ident, Literal, Span, TokenStream, TokenTree};
use quote::{ToTokens, quote};
use rustc_hash::FxHashMap;
use std::fmt::Write;

/// Where an operand comes from.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Operand {
    /// A constant.
    Const(f64),
    /// A symbol's value (by symbol index).
    Symbol(usize),
    /// The result of an earlier operation (by slot).
    Slot(usize),
}

/// One operation of the tape.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    /// `constant ± Σ c_k · x_k`, left to right (`c = ±1` adds or subtracts `x`).
    Add(f64, Vec<(f64, Operand)>),
    /// `coefficient · Π x_k`, left to right (coefficient 1 omitted, −1 a negation).
    Mul(f64, Vec<Operand>),
    /// `x^n`, integer `n` (`powi`).
    Powi(Operand, i32),
    /// `1 / x`.
    Recip(Operand),
    /// `√x`.
    Sqrt(Operand),
    /// `1 / √x`.
    RecipSqrt(Operand),
    /// `x^y` (`powf`).
    Powf(Operand, Operand),
    /// `f(x)`.
    Func(Func, Operand),
}

impl Op {
    /// Calls `f` on each operand it reads, in order.
    fn for_each_operand(&self, mut f: impl FnMut(Operand)) {
        match self {
            Op::Add(_, terms) => terms.iter().for_each(|&(_, x)| f(x)),
            Op::Mul(_, factors) => factors.iter().for_each(|&x| f(x)),
            Op::Powi(x, _) | Op::Recip(x) | Op::Sqrt(x) | Op::RecipSqrt(x) | Op::Func(_, x) => {
                f(*x)
            }
            Op::Powf(x, y) => {
                f(*x);
                f(*y);
            }
        }
    }

    /// The operation and its operands as words, equal exactly when the operations are.
    fn key(&self) -> OpKey {
        let operand = |o: &Operand| match *o {
            Operand::Const(c) => [0, c.to_bits()],
            Operand::Symbol(s) => [1, s as u64],
            Operand::Slot(k) => [2, k as u64],
        };
        let mut key = OpKey::new();
        match self {
            Op::Add(c, terms) => {
                key.extend([0, c.to_bits()]);
                for (k, x) in terms {
                    key.push(k.to_bits());
                    key.extend(operand(x));
                }
            }
            Op::Mul(c, factors) => {
                key.extend([1, c.to_bits()]);
                for x in factors {
                    key.extend(operand(x));
                }
            }
            Op::Powi(x, n) => {
                key.extend([2, *n as u64]);
                key.extend(operand(x));
            }
            Op::Recip(x) => {
                key.push(3);
                key.extend(operand(x));
            }
            Op::Sqrt(x) => {
                key.push(4);
                key.extend(operand(x));
            }
            Op::RecipSqrt(x) => {
                key.push(5);
                key.extend(operand(x));
            }
            Op::Powf(x, y) => {
                key.push(6);
                key.extend(operand(x));
                key.extend(operand(y));
            }
            Op::Func(f, x) => {
                key.extend([7, *f as u64]);
                key.extend(operand(x));
            }
        }
        key
    }

    /// The operation whose result is this one's negated, when it is one of the same kind: a sum
    /// with every coefficient and the constant negated, a product with its coefficient negated.
    fn negated(&self) -> Option<Op> {
        let minus = |c: f64| if c == 0.0 { 0.0 } else { -c };
        match self {
            Op::Add(c, terms) => Some(Op::Add(
                minus(*c),
                terms.iter().map(|&(k, x)| (-k, x)).collect(),
            )),
            Op::Mul(c, factors) => Some(Op::Mul(-c, factors.clone())),
            _ => None,
        }
    }

    /// The same operation on operands mapped by `f`.
    fn map_operands(self, f: impl Fn(Operand) -> Operand) -> Op {
        match self {
            Op::Add(c, terms) => Op::Add(c, terms.into_iter().map(|(k, x)| (k, f(x))).collect()),
            Op::Mul(c, factors) => Op::Mul(c, factors.into_iter().map(f).collect()),
            Op::Powi(x, n) => Op::Powi(f(x), n),
            Op::Recip(x) => Op::Recip(f(x)),
            Op::Sqrt(x) => Op::Sqrt(f(x)),
            Op::RecipSqrt(x) => Op::RecipSqrt(f(x)),
            Op::Powf(x, y) => Op::Powf(f(x), f(y)),
            Op::Func(g, x) => Op::Func(g, f(x)),
        }
    }
}

/// An operation as words ([`Op::key`]): most fit inline, without an allocation.
type OpKey = smallvec::SmallVec<[u64; 12]>;

/// The compiled form of a set of expressions.
#[derive(Clone, Debug, PartialEq)]
pub struct Tape {
    ops: Vec<Op>,
    roots: Vec<Operand>,
}

impl Tape {
    /// Compiles `roots` (in order) from `arena`, then rewrites the tape: repeated operations
    /// once, negations of earlier operations reused, pairs of factors and scalings shared by
    /// several operations computed once, dead operations dropped, and once more the operations
    /// those rewritings made equal (two sums of the same two shared products) computed once.
    pub fn new(arena: &Arena, roots: &[ExprId]) -> Tape {
        Tape::compiled(arena, roots)
            .without_repeated_operations()
            .without_dead_operations()
            .with_negations_shared()
            .with_shared_pairs()
            .with_shared_scalings()
            .with_scalings_on_shared_factors()
            .with_scalings_out_of_sums()
            .without_repeated_operations()
            .without_dead_operations()
    }

    /// The nodes reachable from `roots`, one operation each (a sum with a common factor as
    /// [`factored_sum`] writes it), in evaluation order: no rewriting.
    fn compiled(arena: &Arena, roots: &[ExprId]) -> Tape {
        // Reachable nodes, then sorted by id: children have smaller ids, so that is an order of
        // evaluation.
        let mut seen = rustc_hash::FxHashSet::default();
        let mut stack: Vec<ExprId> = roots.to_vec();
        let mut reachable = Vec::new();
        while let Some(e) = stack.pop() {
            if !seen.insert(e) {
                continue;
            }
            reachable.push(e);
            match arena.node(e) {
                Node::Add { terms, .. } => stack.extend(terms.iter().map(|&(t, _)| t)),
                Node::Mul { factors, .. } => stack.extend(factors.iter().copied()),
                Node::Pow(b, x) => stack.extend([*b, *x]),
                Node::Func(_, a) => stack.push(*a),
                _ => {}
            }
        }
        reachable.sort_unstable();
        let mut slot_of: FxHashMap<ExprId, Operand> = FxHashMap::default();
        let mut ops = Vec::new();
        for e in reachable {
            let operand = |x: &ExprId, slot_of: &FxHashMap<ExprId, Operand>| -> Operand {
                #[allow(
                    clippy::expect_used,
                    reason = "children have smaller ids, so they are compiled first"
                )]
                *slot_of
                    .get(x)
                    .expect("a child is compiled before its parent")
            };
            let op = match arena.node(e) {
                Node::Number(r) => {
                    slot_of.insert(e, Operand::Const(r.to_f64()));
                    continue;
                }
                Node::Pi => {
                    slot_of.insert(e, Operand::Const(std::f64::consts::PI));
                    continue;
                }
                Node::Undefined => {
                    slot_of.insert(e, Operand::Const(f64::NAN));
                    continue;
                }
                Node::Symbol(s) => {
                    slot_of.insert(e, Operand::Symbol(s.index()));
                    continue;
                }
                Node::Add { constant, terms } => {
                    match factored_sum(arena, terms, &slot_of, &mut ops) {
                        Some(op) if constant.is_zero() => op,
                        _ => Op::Add(
                            constant.to_f64(),
                            terms
                                .iter()
                                .map(|(t, c)| (c.to_f64(), operand(t, &slot_of)))
                                .collect(),
                        ),
                    }
                }
                Node::Mul { coeff, factors } => Op::Mul(
                    coeff.to_f64(),
                    factors.iter().map(|f| operand(f, &slot_of)).collect(),
                ),
                Node::Pow(b, x) => {
                    let base = operand(b, &slot_of);
                    match arena.as_number(*x) {
                        Some(r) if r.is_integer() && r.numer() == -1 => Op::Recip(base),
                        Some(r) if r.is_integer() && i32::try_from(r.numer()).is_ok() => {
                            Op::Powi(base, r.numer() as i32)
                        }
                        Some(r) if r.numer() == 1 && r.denom() == 2 => Op::Sqrt(base),
                        Some(r) if r.numer() == -1 && r.denom() == 2 => Op::RecipSqrt(base),
                        _ => Op::Powf(base, operand(x, &slot_of)),
                    }
                }
                Node::Func(f, a) => Op::Func(*f, operand(a, &slot_of)),
            };
            slot_of.insert(e, Operand::Slot(ops.len()));
            ops.push(op);
        }
        #[allow(
            clippy::expect_used,
            reason = "every root is reachable from itself, so it is compiled"
        )]
        let roots = roots
            .iter()
            .map(|r| *slot_of.get(r).expect("every root is compiled"))
            .collect();
        Tape { ops, roots }
    }

    /// The tape with every pair of factors that occurs in two or more products computed once:
    /// `a·b·c` and `a·b·d` become `p = a·b`, `p·c`, `p·d` (the products of trigonometric
    /// factors of nested rotations share most of their pairs). Pairs are taken most frequent
    /// first; each new product is placed just before its first use. Only products are
    /// regrouped: a product's rounding error stays a few units in the last place whatever its
    /// order, unlike a sum's.
    fn with_shared_pairs(self) -> Tape {
        type Key = (u8, u64);
        let key = |o: Operand| -> Key {
            match o {
                Operand::Const(c) => (0, c.to_bits()),
                Operand::Symbol(s) => (1, s as u64),
                Operand::Slot(k) => (2, k as u64),
            }
        };
        let pair = |x: Operand, y: Operand| {
            let (kx, ky) = (key(x), key(y));
            if kx <= ky { (kx, ky) } else { (ky, kx) }
        };
        let Tape { ops, roots } = self;
        let mut count: FxHashMap<(Key, Key), usize> = FxHashMap::default();
        for op in &ops {
            if let Op::Mul(_, factors) = op
                && factors.len() >= 2
            {
                let mut seen: Vec<(Key, Key)> = Vec::new();
                for i in 0..factors.len() {
                    for j in i + 1..factors.len() {
                        let p = pair(factors[i], factors[j]);
                        if !seen.contains(&p) {
                            seen.push(p);
                            *count.entry(p).or_insert(0) += 1;
                        }
                    }
                }
            }
        }
        count.retain(|_, c| *c >= 2);
        if count.is_empty() {
            return Tape { ops, roots };
        }
        let mut new_slot = vec![0usize; ops.len()];
        let mut made: FxHashMap<(Key, Key), usize> = FxHashMap::default();
        let mut out: Vec<Op> = Vec::with_capacity(ops.len());
        let remap = |o: Operand, new_slot: &[usize]| match o {
            Operand::Slot(k) => Operand::Slot(new_slot[k]),
            other => other,
        };
        // The pairs are counted, looked up and made by the operands' old slots (`old`), the
        // products written with the new ones.
        for (k, op) in ops.into_iter().enumerate() {
            let Op::Mul(coeff, old) = op else {
                new_slot[k] = out.len();
                out.push(op.map_operands(|o| remap(o, &new_slot)));
                continue;
            };
            let mut factors: Vec<(Operand, Operand)> =
                old.into_iter().map(|o| (o, remap(o, &new_slot))).collect();
            if factors.len() == 2 && coeff == 1.0 {
                let p = pair(factors[0].0, factors[1].0);
                if let Some(&slot) = made.get(&p) {
                    new_slot[k] = slot;
                } else {
                    if count.contains_key(&p) {
                        made.insert(p, out.len());
                    }
                    new_slot[k] = out.len();
                    out.push(Op::Mul(coeff, vec![factors[0].1, factors[1].1]));
                }
                continue;
            }
            // Replace the most frequent shared pair while one is left.
            while factors.len() >= 2 {
                let mut best: Option<(usize, usize, usize)> = None;
                for i in 0..factors.len() {
                    for j in i + 1..factors.len() {
                        if let Some(&c) = count.get(&pair(factors[i].0, factors[j].0))
                            && best.is_none_or(|(_, _, b)| c > b)
                        {
                            best = Some((i, j, c));
                        }
                    }
                }
                let Some((i, j, _)) = best else {
                    break;
                };
                if factors.len() == 2 && coeff == 1.0 {
                    break;
                }
                let p = pair(factors[i].0, factors[j].0);
                let slot = match made.get(&p) {
                    Some(&slot) => slot,
                    None => {
                        out.push(Op::Mul(1.0, vec![factors[i].1, factors[j].1]));
                        made.insert(p, out.len() - 1);
                        out.len() - 1
                    }
                };
                factors.remove(j);
                factors.remove(i);
                // A made product is in no counted pair: its old name is one no slot has.
                factors.insert(0, (Operand::Slot(usize::MAX), Operand::Slot(slot)));
                if factors.len() == 1 {
                    break;
                }
            }
            new_slot[k] = out.len();
            out.push(Op::Mul(
                coeff,
                factors.into_iter().map(|(_, o)| o).collect(),
            ));
        }
        let roots = roots.into_iter().map(|o| remap(o, &new_slot)).collect();
        Tape { ops: out, roots }
    }

    /// The tape with every scaled operand `c·x` (`|c| ≠ 1`) that two or more sums or products
    /// use computed once, `p = |c|·x`, and each use `±p`: `0.25·(m l²)` in four entries of a
    /// mass matrix, `2·(m l²)` beside `m l²`. Each new product is placed just before its first
    /// use. The values are the same bit for bit: `s + c·x` rounds `c·x` once either way, and
    /// `−(|c|·x)` is `c·x` exactly.
    fn with_shared_scalings(self) -> Tape {
        type Key = (u64, u8, u64);
        let key = |c: f64, o: Operand| -> Key {
            let c = c.abs().to_bits();
            match o {
                Operand::Const(v) => (c, 0, v.to_bits()),
                Operand::Symbol(s) => (c, 1, s as u64),
                Operand::Slot(k) => (c, 2, k as u64),
            }
        };
        let scaled = |c: f64| c != 1.0 && c != -1.0 && c != 0.0 && c.is_finite();
        let Tape { ops, roots } = self;
        let mut count: FxHashMap<Key, usize> = FxHashMap::default();
        for op in &ops {
            match op {
                Op::Add(constant, terms) => {
                    for (i, &(c, x)) in terms.iter().enumerate() {
                        // A leading negative term would become a negation: no saving.
                        let leading_negative = i == 0 && *constant == 0.0 && c < 0.0;
                        if scaled(c) && !leading_negative && !matches!(x, Operand::Const(_)) {
                            *count.entry(key(c, x)).or_insert(0) += 1;
                        }
                    }
                }
                Op::Mul(c, factors)
                    if factors.len() == 1
                        && scaled(*c)
                        && *c > 0.0
                        && !matches!(factors[0], Operand::Const(_)) =>
                {
                    *count.entry(key(*c, factors[0])).or_insert(0) += 1;
                }
                _ => {}
            }
        }
        count.retain(|_, c| *c >= 2);
        if count.is_empty() {
            return Tape { ops, roots };
        }
        let mut new_slot = vec![0usize; ops.len()];
        let mut made: FxHashMap<Key, usize> = FxHashMap::default();
        let mut out: Vec<Op> = Vec::with_capacity(ops.len());
        let remap = |o: Operand, new_slot: &[usize]| match o {
            Operand::Slot(k) => Operand::Slot(new_slot[k]),
            other => other,
        };
        // The scalings are counted, looked up and made by their operands' old slots, the
        // operations written with the new ones.
        for (k, op) in ops.into_iter().enumerate() {
            match op {
                Op::Add(constant, terms) => {
                    let mut new_terms = Vec::with_capacity(terms.len());
                    for (i, &(c, x)) in terms.iter().enumerate() {
                        let leading_negative = i == 0 && constant == 0.0 && c < 0.0;
                        let kx = key(c, x);
                        if !scaled(c) || leading_negative || !count.contains_key(&kx) {
                            new_terms.push((c, remap(x, &new_slot)));
                            continue;
                        }
                        let slot = *made.entry(kx).or_insert_with(|| {
                            out.push(Op::Mul(c.abs(), vec![remap(x, &new_slot)]));
                            out.len() - 1
                        });
                        new_terms.push((c.signum(), Operand::Slot(slot)));
                    }
                    new_slot[k] = out.len();
                    out.push(Op::Add(constant, new_terms));
                }
                Op::Mul(c, factors)
                    if factors.len() == 1
                        && c > 0.0
                        && scaled(c)
                        && count.contains_key(&key(c, factors[0])) =>
                {
                    let kx = key(c, factors[0]);
                    let x = remap(factors[0], &new_slot);
                    let slot = *made.entry(kx).or_insert_with(|| {
                        out.push(Op::Mul(c, vec![x]));
                        out.len() - 1
                    });
                    new_slot[k] = slot;
                }
                other => {
                    new_slot[k] = out.len();
                    out.push(other.map_operands(|o| remap(o, &new_slot)));
                }
            }
        }
        let roots = roots.into_iter().map(|o| remap(o, &new_slot)).collect();
        Tape { ops: out, roots }
    }

    /// The tape with the scaling `c` of several products moved onto a factor they share:
    /// products `x·y`, `x·z`, … each scaled by `c` (`|c|` the same power of two, ≠ 1) become
    /// `h·y`, `h·z`, … with `h = |c|·x` computed once. A product is scaled either where it is
    /// read (only as terms `±c·(x·y)` of sums, which become `±(h·y)`), or through a factor
    /// `s = c·w` read only by products (`x·s` becomes `h·w`, and its sums' terms change sign
    /// when `c < 0`; `s` goes when nothing reads it any more): `0.5·(l₂·a) + 0.5·(l₂·b)` (half
    /// a link's length in two positions) as `h = 0.5·l₂` and `h·a + h·b`, one multiplication
    /// instead of two. The values are the same bit for bit (a power of two scales exactly,
    /// wherever in a product it is applied, short of overflow and underflow). Kept only when it
    /// has fewer operations than the tape it rewrites.
    fn with_scalings_on_shared_factors(self) -> Tape {
        let moved = self
            .clone()
            .scalings_on_shared_factors()
            .without_dead_operations();
        if moved.arithmetic_operations() < self.arithmetic_operations() {
            moved
        } else {
            self
        }
    }

    /// (See [`Tape::with_scalings_on_shared_factors`].)
    fn scalings_on_shared_factors(self) -> Tape {
        let Tape { ops, roots } = self;
        let power_of_two = |c: f64| {
            let c = c.abs();
            c != 1.0 && c.is_normal() && c.to_bits() & ((1u64 << 52) - 1) == 0
        };
        // How each slot is read: `in_sums[k]` the magnitude of the coefficient of every term
        // that reads it, while all its readers are sums' terms of one magnitude (`Some(None)`
        // before the first reader); `sums_only[k]` whether every reader is a sum's term;
        // `products_only[k]` whether every reader is a product of coefficient 1.
        let n = ops.len();
        let mut in_sums: Vec<Option<Option<f64>>> = vec![Some(None); n];
        let mut sums_only = vec![true; n];
        let mut products_only = vec![true; n];
        for op in &ops {
            match op {
                Op::Add(_, terms) => {
                    for &(c, x) in terms {
                        if let Operand::Slot(k) = x {
                            products_only[k] = false;
                            in_sums[k] = match in_sums[k] {
                                Some(None) if power_of_two(c) => Some(Some(c.abs())),
                                Some(Some(old)) if old.to_bits() == c.abs().to_bits() => {
                                    Some(Some(old))
                                }
                                _ => None,
                            };
                        }
                    }
                }
                other => {
                    let in_a_product = matches!(other, Op::Mul(m, _) if *m == 1.0);
                    other.for_each_operand(|x| {
                        if let Operand::Slot(k) = x {
                            in_sums[k] = None;
                            sums_only[k] = false;
                            products_only[k] &= in_a_product;
                        }
                    });
                }
            }
        }
        for &r in &roots {
            if let Operand::Slot(k) = r {
                in_sums[k] = None;
                sums_only[k] = false;
                products_only[k] = false;
            }
        }
        // `c·w` of each slot that is a power-of-two scaling read only by products.
        let scaling_of = |o: Operand| -> Option<(f64, Operand)> {
            let Operand::Slot(s) = o else { return None };
            match &ops[s] {
                Op::Mul(c, w) if w.len() == 1 && power_of_two(*c) && products_only[s] => {
                    Some((*c, w[0]))
                }
                _ => None,
            }
        };
        // The products of coefficient 1 that carry a scaling, grouped by (|c|, factor).
        #[derive(Clone, Copy)]
        enum Scaled {
            /// Read as terms `±c·p`.
            WhereRead,
            /// Through the factor at this position (`c·w`), and whether `c < 0`.
            Through(usize, Operand, bool),
        }
        type Key = (u64, u8, u64);
        let key = |c: f64, o: Operand| -> Option<Key> {
            match o {
                Operand::Const(_) => None,
                Operand::Symbol(s) => Some((c.to_bits(), 1, s as u64)),
                Operand::Slot(k) => Some((c.to_bits(), 2, k as u64)),
            }
        };
        let mut scaled: Vec<Option<Scaled>> = vec![None; n];
        let mut groups: FxHashMap<Key, Vec<usize>> = FxHashMap::default();
        for (k, op) in ops.iter().enumerate() {
            let Op::Mul(m, factors) = op else { continue };
            if *m != 1.0 || factors.len() < 2 {
                continue;
            }
            let (c, how) = if let Some(Some(c)) = in_sums[k] {
                (c, Scaled::WhereRead)
            } else if let Some((i, (c, w))) = factors
                .iter()
                .enumerate()
                .find_map(|(i, &f)| scaling_of(f).map(|cw| (i, cw)))
                .filter(|&(_, (c, _))| c > 0.0 || sums_only[k])
            {
                (c.abs(), Scaled::Through(i, w, c < 0.0))
            } else {
                continue;
            };
            scaled[k] = Some(how);
            for (i, &f) in factors.iter().enumerate() {
                if matches!(how, Scaled::Through(j, _, _) if j == i) {
                    continue;
                }
                if let Some(g) = key(c, f) {
                    let members = groups.entry(g).or_default();
                    if members.last() != Some(&k) {
                        members.push(k);
                    }
                }
            }
        }
        // The largest groups first (then by key, for a choice that does not depend on the
        // map's order); each product in one group, a group kept with two members or more.
        let mut order: Vec<(Key, Vec<usize>)> = groups.into_iter().collect();
        order.sort_by(|(ka, a), (kb, b)| b.len().cmp(&a.len()).then(ka.cmp(kb)));
        let mut assigned: Vec<Option<usize>> = vec![None; n];
        let mut chosen: Vec<(f64, Operand)> = Vec::new();
        for ((c, kind, x), members) in order {
            let free: Vec<usize> = members
                .into_iter()
                .filter(|&k| assigned[k].is_none())
                .collect();
            if free.len() < 2 {
                continue;
            }
            let factor = if kind == 1 {
                Operand::Symbol(x as usize)
            } else {
                Operand::Slot(x as usize)
            };
            for &k in &free {
                assigned[k] = Some(chosen.len());
            }
            chosen.push((f64::from_bits(c), factor));
        }
        if chosen.is_empty() {
            return Tape { ops, roots };
        }
        let mut new_slot = vec![0usize; n];
        let mut made: Vec<Option<usize>> = vec![None; chosen.len()];
        let mut out: Vec<Op> = Vec::with_capacity(n + chosen.len());
        let remap = |o: Operand, new_slot: &[usize]| match o {
            Operand::Slot(k) => Operand::Slot(new_slot[k]),
            other => other,
        };
        // The coefficient a sum's term reading slot `j` takes.
        let term = |c: f64, j: usize| match (assigned[j], scaled[j]) {
            (Some(_), Some(Scaled::WhereRead)) => c.signum(),
            (Some(_), Some(Scaled::Through(_, _, true))) => -c,
            _ => c,
        };
        for (k, op) in ops.iter().enumerate() {
            let op = match (op, assigned[k], scaled[k]) {
                (Op::Mul(m, factors), Some(g), Some(how)) => {
                    let (c, factor) = chosen[g];
                    let h = *made[g].get_or_insert_with(|| {
                        out.push(Op::Mul(c, vec![remap(factor, &new_slot)]));
                        out.len() - 1
                    });
                    let mut replaced = false;
                    let factors = factors
                        .iter()
                        .enumerate()
                        .map(|(i, &f)| match how {
                            Scaled::Through(j, w, _) if j == i => remap(w, &new_slot),
                            _ if !replaced && f == factor => {
                                replaced = true;
                                Operand::Slot(h)
                            }
                            _ => remap(f, &new_slot),
                        })
                        .collect();
                    Op::Mul(*m, factors)
                }
                (Op::Add(constant, terms), _, _) => Op::Add(
                    *constant,
                    terms
                        .iter()
                        .map(|&(c, x)| match x {
                            Operand::Slot(j) => (term(c, j), remap(x, &new_slot)),
                            _ => (c, x),
                        })
                        .collect(),
                ),
                (other, _, _) => other.clone().map_operands(|o| remap(o, &new_slot)),
            };
            new_slot[k] = out.len();
            out.push(op);
        }
        let roots = roots.into_iter().map(|o| remap(o, &new_slot)).collect();
        Tape { ops: out, roots }
    }

    /// The tape with a coefficient that several terms of one sum share taken out of them:
    /// `x + ½·a + ½·b` as `x + ½·(a + b)`, `−2·a + 2·b − y` as `2·(b − a) − y` — k terms of
    /// one coefficient magnitude cost one multiplication instead of k. The value may differ in
    /// the last bits (the terms are added in another order), as with any rearranged sum. Kept
    /// only when it has fewer operations than the tape it rewrites.
    fn with_scalings_out_of_sums(self) -> Tape {
        let moved = self.clone().scalings_out_of_sums();
        if moved.arithmetic_operations() < self.arithmetic_operations() {
            moved
        } else {
            self
        }
    }

    /// (See [`Tape::with_scalings_out_of_sums`].)
    fn scalings_out_of_sums(self) -> Tape {
        let scaled = |c: f64| c != 1.0 && c != -1.0 && c != 0.0 && c.is_finite();
        let Tape { ops, roots } = self;
        let mut new_slot = vec![0usize; ops.len()];
        let mut out: Vec<Op> = Vec::with_capacity(ops.len());
        let remap = |o: Operand, new_slot: &[usize]| match o {
            Operand::Slot(k) => Operand::Slot(new_slot[k]),
            other => other,
        };
        for (k, op) in ops.into_iter().enumerate() {
            let op = op.map_operands(|o| remap(o, &new_slot));
            let Op::Add(constant, terms) = op else {
                new_slot[k] = out.len();
                out.push(op);
                continue;
            };
            // The magnitudes that two or more non-constant terms share, in order of first use.
            let mut magnitudes: Vec<(u64, usize)> = Vec::new();
            for &(c, x) in &terms {
                if !scaled(c) || matches!(x, Operand::Const(_)) {
                    continue;
                }
                let bits = c.abs().to_bits();
                match magnitudes.iter_mut().find(|(b, _)| *b == bits) {
                    Some((_, n)) => *n += 1,
                    None => magnitudes.push((bits, 1)),
                }
            }
            magnitudes.retain(|&(_, n)| n >= 2);
            if magnitudes.is_empty() {
                new_slot[k] = out.len();
                out.push(Op::Add(constant, terms));
                continue;
            }
            let mut outer: Vec<(f64, Operand)> = Vec::with_capacity(terms.len());
            let mut placed = vec![false; magnitudes.len()];
            for &(c, x) in &terms {
                let group = (scaled(c) && !matches!(x, Operand::Const(_)))
                    .then(|| magnitudes.iter().position(|&(b, _)| b == c.abs().to_bits()))
                    .flatten();
                let Some(g) = group else {
                    outer.push((c, x));
                    continue;
                };
                if placed[g] {
                    continue;
                }
                placed[g] = true;
                let magnitude = f64::from_bits(magnitudes[g].0);
                let mut inner: Vec<(f64, Operand)> = terms
                    .iter()
                    .filter(|&&(ci, xi)| {
                        ci.abs().to_bits() == magnitudes[g].0 && !matches!(xi, Operand::Const(_))
                    })
                    .map(|&(ci, xi)| (ci.signum(), xi))
                    .collect();
                // A positive term first (no leading negation); all negative: the sign outside.
                let sign = if inner.iter().all(|&(ci, _)| ci < 0.0) {
                    for t in &mut inner {
                        t.0 = -t.0;
                    }
                    -1.0
                } else {
                    1.0
                };
                inner.sort_by(|a, b| b.0.total_cmp(&a.0));
                out.push(Op::Add(0.0, inner));
                outer.push((sign * magnitude, Operand::Slot(out.len() - 1)));
            }
            new_slot[k] = out.len();
            out.push(Op::Add(constant, outer));
        }
        let roots = roots.into_iter().map(|o| remap(o, &new_slot)).collect();
        Tape { ops: out, roots }
    }

    /// The tape with each operation that is the negation of an earlier one (`b − a` beside
    /// `a − b`, `−x·y` beside `x·y`, `−x`) replaced by the earlier one, its sign carried into
    /// what uses it: a sum's term changes sign, a product its coefficient, an odd power or a
    /// reciprocal its own sign; anything else (a root, a function's argument) reads one
    /// negation, computed once. The values are the same bit for bit (but for the sign of a
    /// zero): IEEE rounding is symmetric, so `(−a) + b` is `−(a − b)` and `(−x)·y` is `−(x·y)`
    /// exactly. Kept only when it has no more operations than the tape it rewrites (a sum
    /// turned into its negation saves its leading `−`, but each reader that cannot carry the
    /// sign — a function, a root — pays one negation).
    fn with_negations_shared(self) -> Tape {
        let shared = self.clone().negations_reused();
        if shared.arithmetic_operations() <= self.arithmetic_operations() {
            shared
        } else {
            self
        }
    }

    /// (See [`Tape::with_negations_shared`].)
    fn negations_reused(self) -> Tape {
        let Tape { ops, roots } = self;
        // Old slot → (new operand, negated).
        let mut map: Vec<(Operand, bool)> = Vec::with_capacity(ops.len());
        let mut first: FxHashMap<OpKey, usize> = FxHashMap::default();
        let mut out: Vec<Op> = Vec::with_capacity(ops.len());
        let resolve = |o: Operand, map: &[(Operand, bool)]| match o {
            Operand::Slot(k) => map[k],
            other => (other, false),
        };
        for op in ops {
            // The operation on the new operands, and whether its result is to be negated.
            let (op, negated) = match op {
                Op::Add(constant, terms) => {
                    let terms = terms
                        .into_iter()
                        .map(|(c, x)| match resolve(x, &map) {
                            (y, true) => (-c, y),
                            (y, false) => (c, y),
                        })
                        .collect::<Vec<_>>();
                    // A sum led by a negated term is kept as its negation (`−a + b` as
                    // `−(a − b)`): one operation fewer, the sign carried on. (A leading
                    // `−3·a` is one multiplication either way: kept.)
                    if constant == 0.0 && terms.first().is_some_and(|&(c, _)| c == -1.0) {
                        let terms = terms.into_iter().map(|(c, x)| (-c, x)).collect();
                        (Op::Add(0.0, terms), true)
                    } else {
                        (Op::Add(constant, terms), false)
                    }
                }
                Op::Mul(coeff, factors) => {
                    let mut coeff = coeff;
                    let mut new_factors = Vec::with_capacity(factors.len());
                    for x in factors {
                        let (y, neg) = resolve(x, &map);
                        if neg {
                            coeff = -coeff;
                        }
                        new_factors.push(y);
                    }
                    if let [y] = new_factors[..]
                        && (coeff == 1.0 || coeff == -1.0)
                    {
                        // `±y` itself.
                        map.push((y, coeff == -1.0));
                        continue;
                    }
                    // A negated product is kept as its negation (`−x·y` as `−(x·y)`: no more
                    // operations, whatever reads it). (`−3·x·y` is one multiplication more
                    // either way: kept.)
                    if coeff == -1.0 {
                        (Op::Mul(-coeff, new_factors), true)
                    } else {
                        (Op::Mul(coeff, new_factors), false)
                    }
                }
                Op::Powi(x, n) => {
                    let (y, neg) = resolve(x, &map);
                    (Op::Powi(y, n), neg && n % 2 != 0)
                }
                Op::Recip(x) => {
                    let (y, neg) = resolve(x, &map);
                    (Op::Recip(y), neg)
                }
                Op::Sqrt(x) => (
                    Op::Sqrt(materialized(resolve(x, &map), &mut out, &mut first)),
                    false,
                ),
                Op::RecipSqrt(x) => (
                    Op::RecipSqrt(materialized(resolve(x, &map), &mut out, &mut first)),
                    false,
                ),
                Op::Powf(x, y) => {
                    let x = materialized(resolve(x, &map), &mut out, &mut first);
                    let y = materialized(resolve(y, &map), &mut out, &mut first);
                    (Op::Powf(x, y), false)
                }
                Op::Func(f, x) => (
                    Op::Func(f, materialized(resolve(x, &map), &mut out, &mut first)),
                    false,
                ),
            };
            let key = op.key();
            if let Some(&slot) = first.get(&key) {
                map.push((Operand::Slot(slot), negated));
                continue;
            }
            if let Some(minus) = op.negated()
                && let Some(&slot) = first.get(&minus.key())
            {
                map.push((Operand::Slot(slot), !negated));
                continue;
            }
            first.insert(key, out.len());
            out.push(op);
            map.push((Operand::Slot(out.len() - 1), negated));
        }
        let roots = roots
            .into_iter()
            .map(|o| {
                let r = resolve(o, &map);
                materialized(r, &mut out, &mut first)
            })
            .collect();
        Tape { ops: out, roots }
    }

    /// The tape with each operation that repeats an earlier one (the same operation on the same
    /// operands, in the same order) replaced by the earlier one's result: the hash-consed arena
    /// never builds a node twice, but the reduced terms of factored sums are built per sum
    /// (`cos a · sin b` in two sums that share it). The values are the same bit for bit.
    fn without_repeated_operations(self) -> Tape {
        let Tape { mut ops, roots } = self;
        let mut first: FxHashMap<OpKey, usize> = FxHashMap::default();
        let mut same_as: Vec<usize> = (0..ops.len()).collect();
        let remap = |o: Operand, same_as: &[usize]| match o {
            Operand::Slot(k) => Operand::Slot(same_as[k]),
            other => other,
        };
        for k in 0..ops.len() {
            let op = std::mem::replace(&mut ops[k], Op::Recip(Operand::Const(0.0)));
            let op = op.map_operands(|o| remap(o, &same_as));
            match first.entry(op.key()) {
                std::collections::hash_map::Entry::Occupied(e) => same_as[k] = *e.get(),
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(k);
                }
            }
            ops[k] = op;
        }
        let roots = roots.into_iter().map(|o| remap(o, &same_as)).collect();
        Tape { ops, roots }
    }

    /// The tape without the operations no root needs (the products a factored sum replaced).
    fn without_dead_operations(self) -> Tape {
        let Tape { ops, roots } = self;
        let mut live = vec![false; ops.len()];
        let mark = |o: &Operand, live: &mut Vec<bool>| {
            if let Operand::Slot(k) = o {
                live[*k] = true;
            }
        };
        for r in &roots {
            mark(r, &mut live);
        }
        for k in (0..ops.len()).rev() {
            if live[k] {
                ops[k].for_each_operand(|o| mark(&o, &mut live));
            }
        }
        if live.iter().all(|&l| l) {
            return Tape { ops, roots };
        }
        let mut new_slot = vec![usize::MAX; ops.len()];
        let mut kept = Vec::with_capacity(ops.len());
        let remap = |o: Operand, new_slot: &[usize]| match o {
            Operand::Slot(k) => Operand::Slot(new_slot[k]),
            other => other,
        };
        for (k, op) in ops.into_iter().enumerate() {
            if live[k] {
                new_slot[k] = kept.len();
                kept.push(op.map_operands(|o| remap(o, &new_slot)));
            }
        }
        let roots = roots.into_iter().map(|o| remap(o, &new_slot)).collect();
        Tape { ops: kept, roots }
    }

    /// The operations, in order of evaluation.
    pub fn operations(&self) -> &[Op] {
        &self.ops
    }

    /// The roots, as operands.
    pub fn root_operands(&self) -> &[Operand] {
        &self.roots
    }

    /// Number of operations (shared subexpressions count once).
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// The number of arithmetic operations as SymPy's `count_ops` counts them on a `cse`d
    /// expression: an n-ary sum or product of k operands is k − 1 binary operations, a
    /// coefficient other than ±1 one multiplication more, a constant term one addition more,
    /// a negation one, every power, reciprocal, root and function one (`1/√x` two).
    pub fn arithmetic_operations(&self) -> usize {
        let unit = |c: f64| usize::from(c != 1.0 && c != -1.0);
        self.ops
            .iter()
            .map(|op| match op {
                Op::Add(constant, terms) => {
                    terms.len().saturating_sub(1)
                        + usize::from(*constant != 0.0)
                        + terms.iter().map(|(c, _)| unit(*c)).sum::<usize>()
                        + usize::from(terms.first().is_some_and(|(c, _)| *c == -1.0))
                }
                Op::Mul(coefficient, factors) => {
                    factors.len().saturating_sub(1)
                        + unit(*coefficient)
                        + usize::from(*coefficient == -1.0)
                }
                Op::RecipSqrt(_) => 2,
                _ => 1,
            })
            .sum()
    }
    /// True when no operation is needed (every root is a constant or a symbol).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }
    /// Number of roots.
    pub fn roots(&self) -> usize {
        self.roots.len()
    }

    /// Evaluates every root with `symbols[i]` the value of symbol `i`; `scratch` is reused
    /// between calls. Writes `out[k]` for root `k`.
    pub fn eval(&self, symbols: &[f64], scratch: &mut Vec<f64>, out: &mut [f64]) {
        scratch.clear();
        scratch.reserve(self.ops.len());
        let get = |o: Operand, scratch: &[f64]| -> f64 {
            match o {
                Operand::Const(c) => c,
                Operand::Symbol(s) => symbols.get(s).copied().unwrap_or(f64::NAN),
                // A slot names an earlier operation, whose value is already pushed.
                Operand::Slot(k) => scratch[k],
            }
        };
        for op in &self.ops {
            let v = match op {
                Op::Add(constant, terms) => {
                    let mut iter = terms.iter();
                    let mut acc = if *constant == 0.0 {
                        match iter.next() {
                            Some(&(c, x)) => scaled(c, get(x, scratch)),
                            None => 0.0,
                        }
                    } else {
                        *constant
                    };
                    for &(c, x) in iter {
                        acc = add_scaled(acc, c, get(x, scratch));
                    }
                    acc
                }
                Op::Mul(coeff, factors) => {
                    let mut iter = factors.iter();
                    let mut acc = match iter.next() {
                        Some(&x) => get(x, scratch),
                        None => 1.0,
                    };
                    for &x in iter {
                        acc *= get(x, scratch);
                    }
                    scaled(*coeff, acc)
                }
                Op::Powi(x, n) => get(*x, scratch).powi(*n),
                Op::Recip(x) => 1.0 / get(*x, scratch),
                Op::Sqrt(x) => get(*x, scratch).sqrt(),
                Op::RecipSqrt(x) => 1.0 / get(*x, scratch).sqrt(),
                Op::Powf(x, y) => get(*x, scratch).powf(get(*y, scratch)),
                Op::Func(f, x) => f.apply(get(*x, scratch)),
            };
            scratch.push(v);
        }
        for (o, r) in out.iter_mut().zip(&self.roots) {
            *o = get(*r, scratch);
        }
    }

    /// Evaluates into a new vector (convenience for tests and one-off use).
    pub fn eval_vec(&self, symbols: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.roots.len()];
        self.eval(symbols, &mut Vec::new(), &mut out);
        out
    }

    /// Prints the tape as Rust statements `let {prefix}{k}: f64 = …;`, naming symbol `i` by
    /// `symbol(i)`, and returns them with the Rust expression of each root. Each operation is
    /// the same as in [`Tape::eval`].
    pub fn emit_rust(
        &self,
        prefix: &str,
        symbol: &dyn Fn(usize) -> String,
    ) -> (String, Vec<String>) {
        let name = |o: Operand| -> String {
            match o {
                Operand::Const(c) => float_literal(c),
                Operand::Symbol(s) => symbol(s),
                Operand::Slot(k) => format!("{prefix}{k}"),
            }
        };
        let mut code = String::new();
        for (k, op) in self.ops.iter().enumerate() {
            let rhs = match op {
                Op::Add(constant, terms) => {
                    let mut s = String::new();
                    let mut iter = terms.iter();
                    if *constant == 0.0 {
                        if let Some(&(c, x)) = iter.next() {
                            s.push_str(&scaled_text(c, &name(x)));
                        }
                    } else {
                        s.push_str(&float_literal(*constant));
                    }
                    for &(c, x) in iter {
                        let x = name(x);
                        if c == 1.0 {
                            let _ = write!(s, " + {x}");
                        } else if c == -1.0 {
                            let _ = write!(s, " - {x}");
                        } else if c < 0.0 {
                            let _ = write!(s, " - {} * {x}", float_literal(-c));
                        } else {
                            let _ = write!(s, " + {} * {x}", float_literal(c));
                        }
                    }
                    s
                }
                Op::Mul(coeff, factors) => {
                    let product = factors
                        .iter()
                        .map(|&x| name(x))
                        .collect::<Vec<_>>()
                        .join(" * ");
                    if factors.len() > 1 && *coeff != 1.0 {
                        scaled_text(*coeff, &format!("({product})"))
                    } else {
                        scaled_text(*coeff, &product)
                    }
                }
                Op::Powi(x, n) => format!("{}.powi({n})", paren(&name(*x))),
                Op::Recip(x) => format!("{} / {}", float_literal(1.0), paren(&name(*x))),
                Op::Sqrt(x) => format!("{}.sqrt()", paren(&name(*x))),
                Op::RecipSqrt(x) => {
                    format!("{} / {}.sqrt()", float_literal(1.0), paren(&name(*x)))
                }
                Op::Powf(x, y) => format!("{}.powf({})", paren(&name(*x)), name(*y)),
                Op::Func(f, x) => format!("{}.{}()", paren(&name(*x)), f.name()),
            };
            let _ = writeln!(code, "let {prefix}{k}: f64 = {rhs};");
        }
        let roots = self.roots.iter().map(|&r| name(r)).collect();
        (code, roots)
    }
}

impl Tape {
    /// The arithmetic operations of the expressions `roots` as [`Tape::arithmetic_operations`]
    /// counts them, but on the expression graph itself (each shared node once), before the tape's
    /// rewriting: no common factors taken out of sums, no repeated operations or pairs of factors
    /// shared. One walk of the graph, without compiling it: a quick estimate for ranking forms of
    /// the same expressions, of which only the close ones need compiling.
    pub fn estimated_operations(arena: &Arena, roots: &[ExprId]) -> usize {
        estimated_operations(arena, roots)
    }
}

/// (See [`Tape::estimated_operations`].)
fn estimated_operations(arena: &Arena, roots: &[ExprId]) -> usize {
    let unit = |c: super::Rational| usize::from(!c.abs().is_one());
    let mut seen = rustc_hash::FxHashSet::default();
    let mut stack: Vec<ExprId> = roots.to_vec();
    let mut count = 0;
    while let Some(e) = stack.pop() {
        if !seen.insert(e) {
            continue;
        }
        match arena.node(e) {
            Node::Add { constant, terms } => {
                count += terms.len().saturating_sub(1)
                    + usize::from(!constant.is_zero())
                    + terms.iter().map(|&(_, c)| unit(c)).sum::<usize>()
                    + usize::from(
                        terms
                            .first()
                            .is_some_and(|(_, c)| c.is_negative() && c.abs().is_one()),
                    );
                stack.extend(terms.iter().map(|&(t, _)| t));
            }
            Node::Mul { coeff, factors } => {
                count += factors.len().saturating_sub(1)
                    + unit(*coeff)
                    + usize::from(coeff.is_negative() && coeff.abs().is_one());
                stack.extend(factors.iter().copied());
            }
            Node::Pow(b, x) => {
                count += 1;
                stack.push(*b);
                stack.push(*x);
            }
            Node::Func(_, x) => {
                count += 1;
                stack.push(*x);
            }
            Node::Number(_) | Node::Pi | Node::Undefined | Node::Symbol(_) => {}
        }
    }
    count
}

/// The operand `±o` of a resolved `(o, negated)`: `o`, a constant negated, or one negation
/// `−o` (computed once: it is keyed in `first`).
fn materialized(
    (o, negated): (Operand, bool),
    out: &mut Vec<Op>,
    first: &mut FxHashMap<OpKey, usize>,
) -> Operand {
    if !negated {
        return o;
    }
    if let Operand::Const(c) = o {
        return Operand::Const(-c);
    }
    let op = Op::Mul(-1.0, vec![o]);
    let slot = *first.entry(op.key()).or_insert_with(|| {
        out.push(op);
        out.len() - 1
    });
    Operand::Slot(slot)
}

/// The factors of a term of a sum (a product's, or the term itself).
fn term_factors(arena: &Arena, t: ExprId) -> Vec<ExprId> {
    match arena.node(t) {
        Node::Mul { coeff, factors } if coeff.is_one() => factors.to_vec(),
        _ => vec![t],
    }
}

/// `Σ c_k t_k` with the factors common to every term and a common coefficient magnitude taken
/// out, `g · Π f · Σ ±(c_k/g) (t_k / Π f)`, as the derivation produced it before the canonical
/// construction distributed it: `k (x − a)` is built as `k x − k a`, whose rounding error is that
/// of `k x` (the size of x), not of `x − a`; the factored form subtracts first. Pushes the
/// operations of the reduced terms and the inner sum, and returns the outer product; `None` when
/// the sum has a single term or its terms share nothing (it is then evaluated as it stands).
fn factored_sum(
    arena: &Arena,
    terms: &[(ExprId, super::Rational)],
    slot_of: &FxHashMap<ExprId, Operand>,
    ops: &mut Vec<Op>,
) -> Option<Op> {
    if terms.len() < 2 {
        return None;
    }
    let factors: Vec<Vec<ExprId>> = terms.iter().map(|&(t, _)| term_factors(arena, t)).collect();
    let common: Vec<ExprId> = factors[0]
        .iter()
        .copied()
        .filter(|f| factors[1..].iter().all(|g| g.contains(f)))
        .collect();
    let magnitude = terms[0].1.abs();
    let same_magnitude = terms.iter().all(|(_, c)| c.abs() == magnitude);
    if common.is_empty() && (!same_magnitude || magnitude.is_one()) {
        return None;
    }
    let g = if same_magnitude {
        magnitude
    } else {
        super::Rational::ONE
    };
    let get = |x: &ExprId| slot_of.get(x).copied();
    let mut inner = Vec::with_capacity(terms.len());
    for ((_, c), fs) in terms.iter().zip(&factors) {
        let rest: Vec<Operand> = fs
            .iter()
            .filter(|f| !common.contains(f))
            .map(get)
            .collect::<Option<_>>()?;
        let operand = match rest.len() {
            0 => Operand::Const(1.0),
            1 => rest[0],
            _ => {
                ops.push(Op::Mul(1.0, rest));
                Operand::Slot(ops.len() - 1)
            }
        };
        let c = if same_magnitude {
            if c.is_negative() { -1.0 } else { 1.0 }
        } else {
            c.to_f64()
        };
        inner.push((c, operand));
    }
    ops.push(Op::Add(0.0, inner));
    let mut outer: Vec<Operand> = common.iter().map(get).collect::<Option<_>>()?;
    outer.push(Operand::Slot(ops.len() - 1));
    Some(Op::Mul(g.to_f64(), outer))
}

impl Tape {
    /// The expression of each root as tokens: the local `{prefix}{k}` of a slot, `symbol(i)` for
    /// symbol `i`, or a typed literal.
    pub fn root_tokens(
        &self,
        prefix: &str,
        symbol: &dyn Fn(usize) -> TokenStream,
    ) -> Vec<TokenStream> {
        self.roots
            .iter()
            .map(|&r| operand_tokens(r, prefix, symbol))
            .collect()
    }

    /// True when root `k` is the constant zero (a matrix entry the generated code skips).
    pub fn is_zero_root(&self, k: usize) -> bool {
        matches!(self.roots.get(k), Some(Operand::Const(c)) if *c == 0.0)
    }
}

fn operand_tokens(o: Operand, prefix: &str, symbol: &dyn Fn(usize) -> TokenStream) -> TokenStream {
    match o {
        Operand::Const(c) => float_tokens(c),
        Operand::Symbol(s) => symbol(s),
        Operand::Slot(k) => {
            Ident::new(&format!("{prefix}{k}"), Span::call_site()).into_token_stream()
        }
    }
}

/// [`float_literal`] as tokens: `0.25f64`, `(-0.25f64)`, `f64::NAN`.
pub fn float_tokens(c: f64) -> TokenStream {
    if c.is_nan() {
        quote!(f64::NAN)
    } else if c.is_infinite() {
        if c > 0.0 {
            quote!(f64::INFINITY)
        } else {
            quote!(f64::NEG_INFINITY)
        }
    } else {
        let literal = Literal::f64_suffixed(c.abs());
        if c.is_sign_negative() {
            TokenTree::Group(Group::new(Delimiter::Parenthesis, quote!(-#literal))).into()
        } else {
            literal.into_token_stream()
        }
    }
}

/// `c · x` as evaluated by the tape: `x`, `−x` or a product.
pub(super) fn scaled(c: f64, x: f64) -> f64 {
    if c == 1.0 {
        x
    } else if c == -1.0 {
        -x
    } else {
        c * x
    }
}

/// `acc + c · x` as evaluated by the tape: an addition or a subtraction of `x`, of `|c| · x`
/// when `c < 0`, else of `c · x` (the one rule [`Tape::eval`] and the encoded tapes share,
/// so that both give the same bits).
#[inline]
pub(super) fn add_scaled(acc: f64, c: f64, x: f64) -> f64 {
    if c == 1.0 {
        acc + x
    } else if c == -1.0 {
        acc - x
    } else if c < 0.0 {
        acc - (-c) * x
    } else {
        acc + c * x
    }
}

fn scaled_text(c: f64, x: &str) -> String {
    if c == 1.0 {
        x.to_string()
    } else if c == -1.0 {
        format!("-{}", paren(x))
    } else {
        format!("{} * {}", float_literal(c), paren(x))
    }
}

/// Parenthesizes anything but a plain name or a non-negative literal.
fn paren(x: &str) -> String {
    if x.chars()
        .all(|c| c.is_alphanumeric() || c == '_' || c == '.' || c == '[' || c == ']')
        && !x.starts_with('-')
    {
        x.to_string()
    } else {
        format!("({x})")
    }
}

/// A Rust `f64` literal that reads back as exactly `c`, typed (`0.25f64`): an untyped literal
/// is a `{float}` of no type yet, and a method call on it (`0.25.cos()`, which a literal
/// equilibrium or a constant such as `PI * PI` produce) does not compile. Negative values are
/// parenthesized, non-finite ones are `f64::NAN` and `f64::INFINITY`.
pub fn float_literal(c: f64) -> String {
    if c.is_nan() {
        "f64::NAN".to_string()
    } else if c.is_infinite() {
        if c > 0.0 {
            "f64::INFINITY"
        } else {
            "f64::NEG_INFINITY"
        }
        .to_string()
    } else {
        // `Debug` prints the shortest text that reads back as `c`, with a `.` or an exponent.
        let s = format!("{:?}f64", c.abs());
        if c.is_sign_negative() {
            format!("(-{s})")
        } else {
            s
        }
    }
}

#[cfg(test)]
mod tests;
