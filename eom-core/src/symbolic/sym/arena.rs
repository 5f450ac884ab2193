//! The arena: hash-consed canonical expressions. Every constructor returns the canonical form
//! (flattened, ordered, like terms and powers collected, constants and trigonometry at multiples
//! of π/2 folded), so two expressions equal in that form share one [`ExprId`].

use super::index::NodeKey;
use super::node::{ExprId, Func, Node, SymbolId};
use super::rational::Rational;
use rustc_hash::FxHashMap;
use smallvec::SmallVec;

/// A buffer of terms or factors: on the stack up to 8.
type Buffer<T> = SmallVec<[T; 8]>;

/// Node flag: the node is its own expansion.
const EXPANDED: u8 = 1;
/// Node flag: the node contains `sin` or `cos`.
const HAS_TRIG: u8 = 2;
/// The largest integer power of a sum that `expand` multiplies out.
const MAX_EXPANDED_POWER: i128 = 8;
/// A product with more factors than this is kept whole when it becomes a factor of another
/// product, instead of being flattened into it. The chain rule through a nest of depth d
/// (`sin(sin(…(x)))`) builds the product of d cosines one factor at a time; flattening copies,
/// sorts and hashes every prefix, O(d²) in time and memory, where keeping the large prefixes
/// whole makes it O(d · MAX_FLAT_FACTORS). Only products this long are affected: every product
/// of ordinary models stays flat and canonical.
pub(crate) const MAX_FLAT_FACTORS: usize = 32;
/// `expand` leaves a product of two sums as it is when multiplying them out would make more
/// than this many products (a polynomial nested d deep, squared, has d² of them): the
/// expanded form is for reading, and nothing that large is read.
const MAX_EXPANDED_PRODUCTS: usize = 4096;

/// The bit of symbol `s` in the per-node symbol masks.
pub fn symbol_bit(s: SymbolId) -> u64 {
    1u64 << (s.0 % 64)
}

/// Owner of every expression node and symbol.
#[derive(Debug, Clone)]
pub struct Arena {
    nodes: Vec<Node>,
    /// Per node, the symbols it contains as a 64-bit Bloom mask (bit `s mod 64` for symbol s):
    /// a clear bit proves the symbol absent, so derivatives and substitutions skip the node.
    masks: Vec<u64>,
    /// Per node, [`EXPANDED`] and [`HAS_TRIG`].
    flags: Vec<u8>,
    /// `expand` of every node expanded so far.
    expand_cache: FxHashMap<ExprId, ExprId>,
    /// Every node's id, found by its contents ([`NodeKey`]).
    index: hashbrown::HashTable<ExprId>,
    symbols: Vec<String>,
    symbol_index: FxHashMap<String, SymbolId>,
    symbol_exprs: Vec<ExprId>,
    problems: Vec<String>,
    pub(crate) diff_cache: FxHashMap<(ExprId, SymbolId), ExprId>,
    /// How many times [`Arena::diff`] and [`Arena::partial`] were called (the work of a
    /// derivation, counted; see [`Arena::derivative_calls`]).
    pub(super) derivative_calls: u64,
    /// Whether sums apply the trigonometric identities of [`Arena::simplify_trig`] (off during
    /// ordinary construction: they cost more than they save inside the derivation).
    pub(super) combine_trig: bool,
    zero: ExprId,
    one: ExprId,
    minus_one: ExprId,
    pi: ExprId,
    undefined: ExprId,
}

/// Two arenas are equal when they hold the same symbols and the same nodes in the same order
/// (the same ids for the same expressions); caches do not count.
impl PartialEq for Arena {
    fn eq(&self, other: &Self) -> bool {
        self.symbols == other.symbols && self.nodes == other.nodes
    }
}

impl Default for Arena {
    fn default() -> Self {
        Self::new()
    }
}

impl Arena {
    /// An empty arena (holding only 0, 1, −1, π and the undefined value).
    pub fn new() -> Self {
        const NODES: usize = 1024;
        let mut arena = Arena {
            nodes: Vec::with_capacity(NODES),
            masks: Vec::with_capacity(NODES),
            flags: Vec::with_capacity(NODES),
            expand_cache: FxHashMap::default(),
            index: hashbrown::HashTable::with_capacity(NODES),
            symbols: Vec::new(),
            symbol_index: FxHashMap::default(),
            symbol_exprs: Vec::new(),
            problems: Vec::new(),
            diff_cache: FxHashMap::default(),
            derivative_calls: 0,
            combine_trig: false,
            zero: ExprId(0),
            one: ExprId(0),
            minus_one: ExprId(0),
            pi: ExprId(0),
            undefined: ExprId(0),
        };
        arena.zero = arena.intern(Node::Number(Rational::ZERO));
        arena.one = arena.intern(Node::Number(Rational::ONE));
        arena.minus_one = arena.intern(Node::Number(Rational::MINUS_ONE));
        arena.pi = arena.intern(Node::Pi);
        arena.undefined = arena.intern(Node::Undefined);
        arena
    }

    /// A product with coefficient 1 of canonical factors (at least two, sorted, bases distinct).
    pub(crate) fn intern_product(&mut self, factors: std::sync::Arc<[ExprId]>) -> ExprId {
        self.intern(Node::Mul {
            coeff: Rational::ONE,
            factors,
        })
    }

    fn intern(&mut self, node: Node) -> ExprId {
        let key = NodeKey::of(&node);
        let hash = key.hash();
        match self.find(hash, &key) {
            Some(id) => id,
            None => self.insert(hash, node),
        }
    }

    /// The node with these contents, made (allocating its slice) only if it is new.
    fn intern_key(&mut self, key: NodeKey<'_>) -> ExprId {
        let hash = key.hash();
        match self.find(hash, &key) {
            Some(id) => id,
            None => self.insert(hash, key.to_node()),
        }
    }

    /// The node with these contents when it exists; never creates one.
    pub(super) fn existing(&self, key: NodeKey<'_>) -> Option<ExprId> {
        self.find(key.hash(), &key)
    }

    fn find(&self, hash: u64, key: &NodeKey<'_>) -> Option<ExprId> {
        let nodes = &self.nodes;
        self.index
            .find(hash, |&id| key.matches(&nodes[id.index()]))
            .copied()
    }

    fn insert(&mut self, hash: u64, node: Node) -> ExprId {
        let id = ExprId(self.nodes.len() as u32);
        let mask = self.mask_of(&node);
        self.masks.push(mask);
        let flags = self.flags_of(&node);
        self.flags.push(flags);
        self.nodes.push(node);
        let nodes = &self.nodes;
        self.index
            .insert_unique(hash, id, |&other| NodeKey::of(&nodes[other.index()]).hash());
        id
    }

    fn mask_of(&self, node: &Node) -> u64 {
        let m = |e: &ExprId| self.masks[e.index()];
        match node {
            Node::Symbol(s) => symbol_bit(*s),
            Node::Add { terms, .. } => terms.iter().fold(0, |acc, (t, _)| acc | m(t)),
            Node::Mul { factors, .. } => factors.iter().fold(0, |acc, f| acc | m(f)),
            Node::Pow(b, x) => m(b) | m(x),
            Node::Func(_, a) => m(a),
            Node::Number(_) | Node::Pi | Node::Undefined => 0,
        }
    }

    fn flags_of(&self, node: &Node) -> u8 {
        let f = |e: &ExprId| self.flags[e.index()];
        let is_sum = |e: &ExprId| matches!(self.nodes[e.index()], Node::Add { .. });
        match node {
            Node::Number(_) | Node::Pi | Node::Undefined | Node::Symbol(_) => EXPANDED,
            Node::Add { terms, .. } => terms.iter().fold(EXPANDED, |acc, (t, _)| {
                (acc & f(t) & EXPANDED) | ((acc | f(t)) & HAS_TRIG)
            }),
            Node::Mul { factors, .. } => factors.iter().fold(EXPANDED, |acc, g| {
                let expanded = if is_sum(g) { 0 } else { acc & f(g) & EXPANDED };
                expanded | ((acc | f(g)) & HAS_TRIG)
            }),
            Node::Pow(b, x) => {
                let small_power = is_sum(b)
                    && matches!(self.nodes[x.index()], Node::Number(r) if r.is_integer() && r.numer() > 1 && r.numer() <= MAX_EXPANDED_POWER);
                // `expand` leaves exponents as they are, so they do not count here.
                let expanded = if small_power { 0 } else { f(b) & EXPANDED };
                expanded | ((f(b) | f(x)) & HAS_TRIG)
            }
            Node::Func(func, a) => {
                let trig = if matches!(func, Func::Sin | Func::Cos) {
                    HAS_TRIG
                } else {
                    f(a) & HAS_TRIG
                };
                (f(a) & EXPANDED) | trig
            }
        }
    }

    /// True when `expand(e) = e`: no product of a sum and no small power of a sum inside (outside
    /// exponents, which `expand` leaves as they are).
    pub fn is_expanded(&self, e: ExprId) -> bool {
        self.flags[e.index()] & EXPANDED != 0
    }

    /// True when `e` contains a sine or a cosine.
    pub fn has_trig(&self, e: ExprId) -> bool {
        self.flags[e.index()] & HAS_TRIG != 0
    }

    /// The Bloom mask of the symbols in `e`: bit `s mod 64` for each symbol s it contains.
    pub fn symbol_mask(&self, e: ExprId) -> u64 {
        self.masks[e.index()]
    }

    /// False when `e` certainly does not contain the symbol `x`.
    pub fn may_contain(&self, e: ExprId, x: SymbolId) -> bool {
        self.masks[e.index()] & symbol_bit(x) != 0
    }

    /// The node behind an id.
    pub fn node(&self, e: ExprId) -> &Node {
        &self.nodes[e.index()]
    }
    /// How many nodes the arena holds.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
    /// How many references to other nodes the arena's nodes hold in all (the terms of sums,
    /// the factors of products, bases, exponents and arguments): with [`Arena::len`], the
    /// memory the expressions take, and the work of building them.
    pub fn references(&self) -> usize {
        self.nodes
            .iter()
            .map(|n| match n {
                Node::Add { terms, .. } => terms.len(),
                Node::Mul { factors, .. } => factors.len(),
                Node::Pow(..) => 2,
                Node::Func(..) => 1,
                Node::Number(_) | Node::Pi | Node::Symbol(_) | Node::Undefined => 0,
            })
            .sum()
    }
    /// How many derivatives were asked of the arena ([`Arena::diff`] and [`Arena::partial`]
    /// calls, the recursive ones and those answered from the memo or the symbol masks
    /// included): a count of the derivation's work that does not depend on the machine.
    pub fn derivative_calls(&self) -> u64 {
        self.derivative_calls
    }
    /// True when the arena holds only its five built-in constants.
    pub fn is_empty(&self) -> bool {
        self.nodes.len() <= 5
    }
    /// The name of a symbol.
    pub fn symbol_name(&self, s: SymbolId) -> &str {
        &self.symbols[s.index()]
    }
    /// Every symbol, in creation order.
    pub fn symbols(&self) -> impl Iterator<Item = SymbolId> + '_ {
        (0..self.symbols.len() as u32).map(SymbolId)
    }
    /// Why expressions became undefined (division by zero, coefficient overflow), in order.
    pub fn problems(&self) -> &[String] {
        &self.problems
    }

    /// `0`.
    pub fn zero(&self) -> ExprId {
        self.zero
    }
    /// `1`.
    pub fn one(&self) -> ExprId {
        self.one
    }
    /// `−1`.
    pub fn minus_one(&self) -> ExprId {
        self.minus_one
    }
    /// `π`.
    pub fn pi(&self) -> ExprId {
        self.pi
    }
    /// The undefined value.
    pub fn undefined(&self) -> ExprId {
        self.undefined
    }
    /// True for the undefined value.
    pub fn is_undefined(&self, e: ExprId) -> bool {
        e == self.undefined
    }

    /// Records why a value is undefined and returns it.
    pub fn undefined_because(&mut self, reason: impl Into<String>) -> ExprId {
        let reason = reason.into();
        if !self.problems.contains(&reason) {
            self.problems.push(reason);
        }
        self.undefined
    }

    /// The symbol named `name` (created on first use), as an expression.
    pub fn symbol(&mut self, name: &str) -> ExprId {
        if let Some(&s) = self.symbol_index.get(name) {
            return self.symbol_exprs[s.index()];
        }
        let s = SymbolId(self.symbols.len() as u32);
        self.symbols.push(name.to_string());
        self.symbol_index.insert(name.to_string(), s);
        let e = self.intern(Node::Symbol(s));
        self.symbol_exprs.push(e);
        e
    }
    /// The symbol id of `name`, if it exists.
    pub fn find_symbol(&self, name: &str) -> Option<SymbolId> {
        self.symbol_index.get(name).copied()
    }
    /// The expression of a symbol.
    pub fn symbol_expr(&self, s: SymbolId) -> ExprId {
        self.symbol_exprs[s.index()]
    }
    /// The symbol id of a symbol expression.
    pub fn as_symbol(&self, e: ExprId) -> Option<SymbolId> {
        match self.node(e) {
            Node::Symbol(s) => Some(*s),
            _ => None,
        }
    }

    /// The exact number `r`.
    pub fn number(&mut self, r: Rational) -> ExprId {
        self.intern(Node::Number(r))
    }
    /// The integer `n` (undefined for `i128::MIN`, outside the numbers' symmetric range).
    pub fn integer(&mut self, n: i128) -> ExprId {
        match Rational::checked_integer(n) {
            Some(r) => self.number(r),
            None => self.overflow(),
        }
    }
    /// `num/den`; undefined for `den = 0` (a division by zero) or when the fraction in lowest
    /// terms does not fit (an overflow, not a division by zero).
    pub fn fraction(&mut self, num: i128, den: i128) -> ExprId {
        match Rational::new(num, den) {
            Some(r) => self.number(r),
            None if den == 0 => self.undefined_because("division by zero in a number"),
            None => self.overflow(),
        }
    }
    /// The number behind `e`, if it is one.
    pub fn as_number(&self, e: ExprId) -> Option<Rational> {
        match self.node(e) {
            Node::Number(r) => Some(*r),
            _ => None,
        }
    }
    /// True when `e` is the number zero.
    pub fn is_zero(&self, e: ExprId) -> bool {
        e == self.zero
    }

    fn overflow(&mut self) -> ExprId {
        self.undefined_because("an exact coefficient overflowed 128 bits")
    }

    /// `a + b`.
    pub fn add2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.add(&[a, b])
    }
    /// `a − b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }
    /// `a · b`.
    pub fn mul2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.mul(&[a, b])
    }
    /// `a / b`; undefined when `b` is the number zero.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let inv = self.pow(b, self.minus_one);
        self.mul(&[a, inv])
    }
    /// `−a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        self.scale(a, Rational::MINUS_ONE)
    }

    /// `c · e`, distributing over a sum.
    pub fn scale(&mut self, e: ExprId, c: Rational) -> ExprId {
        if c.is_one() || e == self.zero {
            return e;
        }
        if c.is_zero() && e != self.undefined {
            return self.zero;
        }
        match self.node(e).clone() {
            Node::Undefined => e,
            Node::Number(r) => match r.checked_mul(c) {
                Some(v) => self.number(v),
                None => self.overflow(),
            },
            Node::Mul { coeff, factors } => match coeff.checked_mul(c) {
                Some(k) if k.is_one() && factors.len() == 1 => factors[0],
                Some(k) => self.intern_key(NodeKey::Mul(k, &factors)),
                None => self.overflow(),
            },
            Node::Add { constant, terms } => {
                let Some(constant) = constant.checked_mul(c) else {
                    return self.overflow();
                };
                let mut scaled: Buffer<(ExprId, Rational)> = Buffer::with_capacity(terms.len());
                for &(t, k) in terms.iter() {
                    match k.checked_mul(c) {
                        Some(v) => scaled.push((t, v)),
                        None => return self.overflow(),
                    }
                }
                self.intern_key(NodeKey::Add(constant, &scaled))
            }
            _ => self.intern_key(NodeKey::Mul(c, &[e])),
        }
    }

    /// Splits `e` into `(coefficient, monomial)` with the monomial's coefficient 1 (`None` for a
    /// number).
    fn split_coefficient(&mut self, e: ExprId) -> (Rational, Option<ExprId>) {
        match self.node(e) {
            Node::Number(r) => (*r, None),
            Node::Mul { coeff, factors } => {
                let coeff = *coeff;
                if factors.len() == 1 {
                    (coeff, Some(factors[0]))
                } else {
                    let factors = factors.clone();
                    (
                        coeff,
                        Some(self.intern(Node::Mul {
                            coeff: Rational::ONE,
                            factors,
                        })),
                    )
                }
            }
            _ => (Rational::ONE, Some(e)),
        }
    }

    /// `Σ terms`, canonical: nested sums flattened, like terms collected, constants folded.
    pub fn add(&mut self, terms: &[ExprId]) -> ExprId {
        // Most sums the derivation builds have zeros in them (Jacobian entries, products
        // pruned by the symbol masks); a sum of at most one nonzero term is that term.
        let mut nonzero = terms.iter().filter(|&&t| t != self.zero);
        match (nonzero.next(), nonzero.next()) {
            (None, _) => return self.zero,
            (Some(&t), None) => return t,
            _ => {}
        }
        let mut constant = Rational::ZERO;
        let mut collected: Buffer<(ExprId, Rational)> = Buffer::with_capacity(terms.len());
        for &t in terms {
            match self.node(t) {
                Node::Undefined => return self.undefined,
                Node::Add {
                    constant: k,
                    terms: inner,
                } => {
                    let k = *k;
                    collected.extend(inner.iter().copied());
                    match constant.checked_add(k) {
                        Some(v) => constant = v,
                        None => return self.overflow(),
                    }
                }
                _ => {
                    let (c, m) = self.split_coefficient(t);
                    match m {
                        None => match constant.checked_add(c) {
                            Some(v) => constant = v,
                            None => return self.overflow(),
                        },
                        Some(m) => collected.push((m, c)),
                    }
                }
            }
        }
        collected.sort_unstable_by_key(|&(t, _)| t);
        let mut merged: Buffer<(ExprId, Rational)> = Buffer::with_capacity(collected.len());
        for (t, c) in collected {
            match merged.last_mut() {
                Some((last, k)) if *last == t => match k.checked_add(c) {
                    Some(v) => *k = v,
                    None => return self.overflow(),
                },
                _ => merged.push((t, c)),
            }
        }
        merged.retain(|(_, c)| !c.is_zero());
        if self.combine_trig
            && merged.len() > 1
            && let Some(rewritten) = self.combine_trig_once(&merged)
        {
            let mut parts: Buffer<ExprId> = Buffer::with_capacity(rewritten.len() + 1);
            parts.push(self.number(constant));
            for (t, c) in rewritten {
                parts.push(self.scale(t, c));
            }
            return self.add(&parts);
        }
        match merged.len() {
            0 => self.number(constant),
            1 if constant.is_zero() => {
                let (t, c) = merged[0];
                self.scale(t, c)
            }
            _ => self.intern_key(NodeKey::Add(constant, &merged)),
        }
    }

    /// `Π factors`, canonical: nested products flattened, powers of one base collected, numbers
    /// folded into the coefficient, a number times a sum distributed.
    pub fn mul(&mut self, factors: &[ExprId]) -> ExprId {
        if factors.contains(&self.undefined) {
            return self.undefined;
        }
        if factors.contains(&self.zero) {
            return self.zero;
        }
        let mut others = factors.iter().filter(|&&f| f != self.one);
        match (others.next(), others.next()) {
            (None, _) => return self.one,
            (Some(&f), None) => return f,
            _ => {}
        }
        let mut coeff = Rational::ONE;
        let mut powers: Buffer<(ExprId, ExprId)> = Buffer::with_capacity(factors.len());
        for &f in factors {
            match self.node(f) {
                Node::Undefined => return self.undefined,
                Node::Number(r) => match coeff.checked_mul(*r) {
                    Some(v) => coeff = v,
                    None => return self.overflow(),
                },
                Node::Mul { coeff: k, factors } => {
                    let (k, inner) = (*k, factors.clone());
                    match coeff.checked_mul(k) {
                        Some(v) => coeff = v,
                        None => return self.overflow(),
                    }
                    if inner.len() > MAX_FLAT_FACTORS {
                        // Kept whole (see `MAX_FLAT_FACTORS`), with coefficient 1.
                        let whole = if k.is_one() {
                            f
                        } else {
                            self.intern_product(inner)
                        };
                        powers.push((whole, self.one));
                    } else {
                        for g in inner.iter() {
                            powers.push(self.base_exponent(*g));
                        }
                    }
                }
                _ => powers.push(self.base_exponent(f)),
            }
        }
        if coeff.is_zero() {
            return self.zero;
        }
        powers.sort_unstable_by_key(|&(b, _)| b);
        let mut merged: Buffer<(ExprId, ExprId)> = Buffer::with_capacity(powers.len());
        for (b, e) in powers {
            match merged.last_mut() {
                Some((last, acc)) if *last == b => {
                    let (a, e) = (*acc, e);
                    let sum = self.add(&[a, e]);
                    if let Some((_, acc)) = merged.last_mut() {
                        *acc = sum;
                    }
                }
                _ => merged.push((b, e)),
            }
        }
        let mut out: Buffer<ExprId> = Buffer::with_capacity(merged.len());
        let mut redo = false;
        for (b, e) in merged {
            let p = if e == self.one { b } else { self.pow(b, e) };
            match self.node(p) {
                Node::Undefined => return self.undefined,
                Node::Number(r) => match coeff.checked_mul(*r) {
                    Some(v) => coeff = v,
                    None => return self.overflow(),
                },
                // A power of a product (`(x·y)² = x²·y²`) is flattened again; a large
                // product kept whole stays a factor.
                Node::Mul { factors, .. } if factors.len() <= MAX_FLAT_FACTORS => {
                    redo = true;
                    out.push(p);
                }
                _ => out.push(p),
            }
        }
        if coeff.is_zero() {
            return self.zero;
        }
        if redo {
            let c = self.number(coeff);
            out.push(c);
            return self.mul(&out);
        }
        out.sort_unstable();
        match out.len() {
            0 => self.number(coeff),
            1 => {
                let f = out[0];
                if coeff.is_one() {
                    f
                } else {
                    self.scale(f, coeff)
                }
            }
            _ => self.intern_key(NodeKey::Mul(coeff, &out)),
        }
    }

    fn base_exponent(&self, f: ExprId) -> (ExprId, ExprId) {
        match self.node(f) {
            Node::Pow(b, e) if self.as_number(*e).is_some() => (*b, *e),
            _ => (f, self.one),
        }
    }

    /// `base ^ exponent`, canonical: `x^0 = 1`, `x^1 = x`, exact rational powers of numbers
    /// (`4^(1/2) = 2`), `(x^a)^n = x^(a·n)` and `(x·y)^n = x^n·y^n` for integer `n`;
    /// `0^(negative)` is undefined (division by zero).
    pub fn pow(&mut self, base: ExprId, exponent: ExprId) -> ExprId {
        if base == self.undefined || exponent == self.undefined {
            return self.undefined;
        }
        let Some(r) = self.as_number(exponent) else {
            if base == self.one {
                return self.one;
            }
            return self.intern(Node::Pow(base, exponent));
        };
        if r.is_zero() {
            return self.one;
        }
        if r.is_one() {
            return base;
        }
        match self.node(base).clone() {
            Node::Number(x) => {
                if x.is_zero() {
                    return if r.is_negative() {
                        self.undefined_because("division by zero")
                    } else {
                        self.zero
                    };
                }
                if x.is_one() {
                    return self.one;
                }
                if r.is_integer() {
                    return match x.checked_pow(r.numer()) {
                        Some(v) => self.number(v),
                        None => self.overflow(),
                    };
                }
                if let Some(root) = x.exact_root(r.denom())
                    && let Some(v) = root.checked_pow(r.numer())
                {
                    return self.number(v);
                }
                self.intern(Node::Pow(base, exponent))
            }
            Node::Pow(b, e) if r.is_integer() => match self.as_number(e) {
                Some(a) => match a.checked_mul(r) {
                    Some(v) => {
                        let ex = self.number(v);
                        self.pow(b, ex)
                    }
                    None => self.overflow(),
                },
                None => {
                    let ex = self.mul(&[e, exponent]);
                    self.pow(b, ex)
                }
            },
            Node::Mul { coeff, factors } if r.is_integer() && factors.len() > MAX_FLAT_FACTORS => {
                // A large product stays whole (see `MAX_FLAT_FACTORS`): `(c·P)^n = cⁿ·Pⁿ`.
                let scale = match coeff.checked_pow(r.numer()) {
                    Some(v) => self.number(v),
                    None => return self.overflow(),
                };
                let whole = if coeff.is_one() {
                    base
                } else {
                    self.intern_product(factors)
                };
                let p = self.intern(Node::Pow(whole, exponent));
                self.mul(&[scale, p])
            }
            Node::Mul { coeff, factors } if r.is_integer() => {
                let mut parts: Buffer<ExprId> = Buffer::with_capacity(factors.len() + 1);
                match coeff.checked_pow(r.numer()) {
                    Some(v) => parts.push(self.number(v)),
                    None => return self.overflow(),
                }
                for &f in factors.iter() {
                    parts.push(self.pow(f, exponent));
                }
                self.mul(&parts)
            }
            _ => self.intern(Node::Pow(base, exponent)),
        }
    }

    /// `x^n` for an integer `n`.
    pub fn powi(&mut self, base: ExprId, n: i128) -> ExprId {
        let e = self.integer(n);
        self.pow(base, e)
    }
    /// `√x = x^(1/2)`.
    pub fn sqrt(&mut self, x: ExprId) -> ExprId {
        let half = self.fraction(1, 2);
        self.pow(x, half)
    }

    /// True when the canonical form of `e` reads with a leading minus: a negative number, a
    /// product with a negative coefficient, or a sum whose first term (in the structural order of printing) has one, so
    /// the choice does not depend on the order of construction.
    pub fn is_negative_form(&self, e: ExprId) -> bool {
        match self.node(e) {
            Node::Number(r) => r.is_negative(),
            Node::Mul { coeff, .. } => coeff.is_negative(),
            Node::Add { terms, .. } => terms
                .iter()
                .min_by(|p, q| self.structural_cmp(p.0, q.0))
                .is_some_and(|(_, c)| c.is_negative()),
            _ => false,
        }
    }

    /// `(r, rest)` with `e = r·π + rest`, when `e` has a π term.
    fn split_pi(&mut self, e: ExprId) -> Option<(Rational, ExprId)> {
        let pi = self.pi;
        match self.node(e).clone() {
            Node::Pi => Some((Rational::ONE, self.zero)),
            Node::Mul { coeff, factors } if factors.len() == 1 && factors[0] == pi => {
                Some((coeff, self.zero))
            }
            Node::Add { constant, terms } => {
                let (_, r) = *terms.iter().find(|(t, _)| *t == pi)?;
                let mut rest: Vec<ExprId> = Vec::with_capacity(terms.len());
                rest.push(self.number(constant));
                for &(t, c) in terms.iter().filter(|(t, _)| *t != pi) {
                    rest.push(self.scale(t, c));
                }
                Some((r, self.add(&rest)))
            }
            _ => None,
        }
    }

    /// `f(x)`, canonical: constants folded (`sin 0 = 0`, `cos 0 = 1`, `exp 0 = 1`, `ln 1 = 0`,
    /// `acos 1 = 0`, …), sine, cosine and tangent of `x + kπ/2` reduced to functions of `x`, odd
    /// functions of a negative argument negated and even ones made positive. `ln 0` and `tan` at
    /// an odd multiple of π/2 are undefined.
    pub fn func(&mut self, f: Func, x: ExprId) -> ExprId {
        if x == self.undefined {
            return x;
        }
        if let Some(r) = self.as_number(x) {
            if r.is_zero() {
                return match f {
                    Func::Cos | Func::Cosh | Func::Exp => self.one,
                    Func::Acos => {
                        let half = self.fraction(1, 2);
                        let pi = self.pi;
                        self.mul(&[half, pi])
                    }
                    Func::Ln => self.undefined_because("logarithm of zero"),
                    _ => self.zero,
                };
            }
            if f == Func::Abs {
                return self.number(r.abs());
            }
            if r.is_one() {
                match f {
                    Func::Ln | Func::Acos => return self.zero,
                    Func::Asin => {
                        let half = self.fraction(1, 2);
                        let pi = self.pi;
                        return self.mul(&[half, pi]);
                    }
                    _ => {}
                }
            }
        }
        if matches!(f, Func::Sin | Func::Cos | Func::Tan)
            && let Some((r, rest)) = self.split_pi(x)
            && let Some(twice) = r.checked_mul(Rational::integer(2))
            && twice.is_integer()
        {
            let k = twice.numer().rem_euclid(4);
            return match (f, k) {
                (Func::Sin, 0) | (Func::Cos, 3) => self.func(Func::Sin, rest),
                (Func::Sin, 2) | (Func::Cos, 1) => {
                    let s = self.func(Func::Sin, rest);
                    self.neg(s)
                }
                (Func::Sin, 1) | (Func::Cos, 0) => self.func(Func::Cos, rest),
                (Func::Sin, _) | (Func::Cos, _) => {
                    let c = self.func(Func::Cos, rest);
                    self.neg(c)
                }
                (_, 0) | (_, 2) => self.func(Func::Tan, rest),
                _ => {
                    // tan(x + π/2) = −1/tan(x); undefined at x = 0.
                    let t = self.func(Func::Tan, rest);
                    let inv = self.pow(t, self.minus_one);
                    self.neg(inv)
                }
            };
        }
        if self.is_negative_form(x) && (f.is_odd() || f.is_even()) {
            let pos = self.neg(x);
            let v = self.func(f, pos);
            return if f.is_odd() { self.neg(v) } else { v };
        }
        if f == Func::Exp
            && let Node::Func(Func::Ln, inner) = *self.node(x)
        {
            return inner;
        }
        self.intern(Node::Func(f, x))
    }

    /// Rebuilds `exprs` with the trigonometric identities of the `trig` module applied to every
    /// sum (`cos²a + sin²a = 1`, `cos a cos b + sin a sin b = cos(a − b)`, …): the compact form of
    /// linkages written in Cartesian velocities.
    pub fn simplify_trig(&mut self, exprs: &[ExprId]) -> Vec<ExprId> {
        let was = self.combine_trig;
        self.combine_trig = true;
        let out = self.substitute_all(exprs, &super::subs::Substitution::default());
        self.combine_trig = was;
        out
    }

    /// Children of a node, in order.
    pub fn children(&self, e: ExprId) -> Vec<ExprId> {
        match self.node(e) {
            Node::Add { terms, .. } => terms.iter().map(|(t, _)| *t).collect(),
            Node::Mul { factors, .. } => factors.to_vec(),
            Node::Pow(b, x) => vec![*b, *x],
            Node::Func(_, a) => vec![*a],
            _ => Vec::new(),
        }
    }

    /// Distributes products over sums and expands positive integer powers of sums (up to the
    /// 8th), collecting like terms: the polynomial normal form used to present the linearized
    /// matrices.
    pub fn expand(&mut self, e: ExprId) -> ExprId {
        if self.is_expanded(e) {
            return e;
        }
        if let Some(&v) = self.expand_cache.get(&e) {
            return v;
        }
        let out = match self.node(e).clone() {
            Node::Add { constant, terms } => {
                let mut parts: Buffer<ExprId> = Buffer::with_capacity(terms.len() + 1);
                parts.push(self.number(constant));
                for &(t, c) in terms.iter() {
                    let x = self.expand(t);
                    parts.push(self.scale(x, c));
                }
                self.add(&parts)
            }
            Node::Mul { coeff, factors } => {
                let mut acc = self.number(coeff);
                for &f in factors.iter() {
                    let x = self.expand(f);
                    acc = self.distribute(acc, x);
                }
                acc
            }
            Node::Pow(b, x) => {
                let b = self.expand(b);
                match self.as_number(x) {
                    Some(r)
                        if r.is_integer() && r.numer() > 1 && r.numer() <= MAX_EXPANDED_POWER =>
                    {
                        let mut acc = b;
                        for _ in 1..r.numer() {
                            acc = self.distribute(acc, b);
                        }
                        acc
                    }
                    _ => self.pow(b, x),
                }
            }
            Node::Func(f, a) => {
                let a = self.expand(a);
                self.func(f, a)
            }
            _ => e,
        };
        self.expand_cache.insert(e, out);
        out
    }

    /// `a · b` with both distributed over their sums.
    fn distribute(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let sum_parts = |arena: &mut Arena, x: ExprId| -> Buffer<ExprId> {
            match arena.node(x).clone() {
                Node::Add { constant, terms } => {
                    let mut v: Buffer<ExprId> = Buffer::with_capacity(terms.len() + 1);
                    if !constant.is_zero() {
                        v.push(arena.number(constant));
                    }
                    for &(t, c) in terms.iter() {
                        v.push(arena.scale(t, c));
                    }
                    v
                }
                _ => smallvec::smallvec![x],
            }
        };
        let pa = sum_parts(self, a);
        let pb = sum_parts(self, b);
        if pa.len() * pb.len() > MAX_EXPANDED_PRODUCTS {
            return self.mul(&[a, b]);
        }
        if pa.len() == 1 && pb.len() == 1 {
            let p = self.mul(&[a, b]);
            return self.reexpand(p);
        }
        let mut products: Buffer<ExprId> = Buffer::with_capacity(pa.len() * pb.len());
        for &x in &pa {
            for &y in &pb {
                let p = self.mul(&[x, y]);
                products.push(self.reexpand(p));
            }
        }
        self.add(&products)
    }

    /// A product that collected powers into a sum (`√s · √s = s`) is expanded again, so that
    /// `expand` is idempotent.
    fn reexpand(&mut self, p: ExprId) -> ExprId {
        let has_sum_factor = match self.node(p) {
            Node::Mul { factors, .. } => factors
                .iter()
                .any(|f| matches!(self.node(*f), Node::Add { .. })),
            _ => false,
        };
        if has_sum_factor { self.expand(p) } else { p }
    }
}
