//! The tape against the expression graph it is compiled from: random expressions over four
//! symbols, built with the sharing, negations (`a − b` beside `b − a`) and scalings (`c·x` in
//! several sums) the derivations produce, evaluated at random points.

use super::{Tape, float_literal};
use crate::symbolic::sym::{Arena, ExprId, Func, Node};
use proptest::prelude::*;
use rustc_hash::FxHashMap;

#[test]
fn literals_are_typed_and_read_back_exactly() {
    assert_eq!(float_literal(0.25), "0.25f64");
    assert_eq!(float_literal(1.0), "1.0f64");
    assert_eq!(float_literal(-2.5), "(-2.5f64)");
    assert_eq!(float_literal(1e-300), "1e-300f64");
    assert_eq!(float_literal(std::f64::consts::PI), "3.141592653589793f64");
    assert_eq!(float_literal(f64::NAN), "f64::NAN");
    for c in [0.1, 1.0 / 3.0, 6.02e23, 5e-324, f64::MAX, -0.0] {
        let text = float_literal(c);
        let digits = text.trim_start_matches("(-").trim_end_matches(')');
        let back: f64 = digits
            .trim_end_matches("f64")
            .parse()
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        assert_eq!(back.to_bits(), c.abs().to_bits(), "{text}");
    }
}

/// One construction step: `kind` picks the operation, `i` and `j` its operands among the
/// expressions built so far (modulo their number), `c` a small coefficient.
type Step = (u8, usize, usize, i8);

/// The coefficients the steps scale by: ±1 (plain sums and differences) and others (shared
/// scalings such as `0.25·x`, `2·x`).
const COEFFICIENTS: [(i128, i128); 6] = [(1, 1), (-1, 1), (2, 1), (-1, 4), (3, 2), (-2, 1)];

/// The expressions of `steps` over the symbols x, y, z, w; the last `roots` of them are the
/// roots (the earlier ones stay shared subexpressions).
fn build(steps: &[Step], roots: usize) -> (Arena, Vec<ExprId>) {
    let mut a = Arena::new();
    let mut pool: Vec<ExprId> = ["x", "y", "z", "w"].iter().map(|s| a.symbol(s)).collect();
    for &(kind, i, j, c) in steps {
        let (x, y) = (pool[i % pool.len()], pool[j % pool.len()]);
        let (n, d) = COEFFICIENTS[c.unsigned_abs() as usize % COEFFICIENTS.len()];
        let k = a.fraction(n, d);
        let e = match kind % 9 {
            0 => a.sub(x, y),
            1 => a.sub(y, x),
            2 => {
                let ky = a.mul2(k, y);
                a.add2(x, ky)
            }
            3 => a.mul(&[k, x, y]),
            4 => a.neg(x),
            5 => a.powi(x, if c % 2 == 0 { 2 } else { 3 }),
            6 => a.func(if c % 2 == 0 { Func::Sin } else { Func::Cos }, x),
            7 => {
                // 1/(1 + x²): a reciprocal, of something away from zero.
                let x2 = a.powi(x, 2);
                let one = a.one();
                let s = a.add2(one, x2);
                a.powi(s, -1)
            }
            _ => a.mul2(k, x),
        };
        pool.push(e);
    }
    let roots = pool[pool.len().saturating_sub(roots)..].to_vec();
    (a, roots)
}

/// The value of `e` and a bound on the magnitudes its rounding errors scale with (`Σ|c x|` of
/// a sum, `Π|x|` of a product, as in the usual forward error analysis), evaluated on the
/// graph node by node with `symbols[i]` the value of symbol `i`.
fn tree_value(
    a: &Arena,
    e: ExprId,
    symbols: &[f64],
    memo: &mut FxHashMap<ExprId, (f64, f64)>,
) -> (f64, f64) {
    if let Some(&v) = memo.get(&e) {
        return v;
    }
    let v = match a.node(e) {
        Node::Number(r) => (r.to_f64(), r.to_f64().abs()),
        Node::Symbol(s) => (symbols[s.index()], symbols[s.index()].abs()),
        Node::Add { constant, terms } => {
            let terms = terms.clone();
            let (mut v, mut m) = (constant.to_f64(), constant.to_f64().abs());
            for &(t, c) in terms.iter() {
                let (x, mx) = tree_value(a, t, symbols, memo);
                v += c.to_f64() * x;
                m += c.to_f64().abs() * mx;
            }
            (v, m)
        }
        Node::Mul { coeff, factors } => {
            let factors = factors.clone();
            let (mut v, mut m) = (coeff.to_f64(), coeff.to_f64().abs());
            for &f in factors.iter() {
                let (x, mx) = tree_value(a, f, symbols, memo);
                v *= x;
                m *= mx;
            }
            (v, m)
        }
        Node::Pow(b, n) => {
            let (b, n) = (*b, *n);
            let n = a.as_number(n).map_or(f64::NAN, |r| r.to_f64());
            let (x, mx) = tree_value(a, b, symbols, memo);
            // |d(x^n)| ≤ |n x^(n−1)| |dx|, and |dx| scales with mx.
            (
                x.powf(n),
                (n * x.powf(n - 1.0)).abs() * mx + x.powf(n).abs(),
            )
        }
        Node::Func(f, x) => {
            let (f, x) = (*f, *x);
            let (x, mx) = tree_value(a, x, symbols, memo);
            // sin and cos: |f'| ≤ 1.
            (f.apply(x), mx + 1.0)
        }
        Node::Pi => (std::f64::consts::PI, std::f64::consts::PI),
        Node::Undefined => (f64::NAN, f64::NAN),
    };
    memo.insert(e, v);
    v
}

/// Equal, the sign of a zero aside (the negations' rewriting may flip it), NaN equal to NaN.
fn same(x: f64, y: f64) -> bool {
    x == y || (x.is_nan() && y.is_nan())
}

proptest! {
    /// The rewrites documented as exact (repeated operations once, negations of earlier
    /// operations and shared scalings reused, dead operations dropped) give the values of the
    /// tape as compiled bit for bit, and never more operations; the full tape (with the
    /// products regrouped by shared pairs) agrees with the graph evaluated node by node to
    /// rounding.
    #[test]
    fn the_tape_computes_the_graphs_values(
        steps in prop::collection::vec((0u8..9, 0usize..64, 0usize..64, -6i8..6), 1..40),
        roots in 1usize..8,
        point in prop::collection::vec(-2.0f64..2.0, 4),
    ) {
        let (a, roots) = build(&steps, roots);
        let mut symbols = vec![f64::NAN; a.symbols().count()];
        for (name, &v) in ["x", "y", "z", "w"].iter().zip(&point) {
            let s = a.find_symbol(name).unwrap_or_else(|| panic!("{name}"));
            symbols[s.index()] = v;
        }
        let compiled = Tape::compiled(&a, &roots);
        let exact = compiled
            .clone()
            .without_repeated_operations()
            .without_dead_operations()
            .with_negations_shared()
            .with_shared_scalings()
            .without_dead_operations();
        let full = Tape::new(&a, &roots);
        let (want, got) = (compiled.eval_vec(&symbols), exact.eval_vec(&symbols));
        for (k, (w, g)) in want.iter().zip(&got).enumerate() {
            prop_assert!(same(*w, *g), "root {k}: {g:e} rewritten, {w:e} as compiled");
        }
        let live = compiled.without_dead_operations();
        let ops = live.arithmetic_operations();
        let text = |t: &Tape| t.emit_rust("s", &|i| format!("v{i}"));
        prop_assert!(exact.arithmetic_operations() <= ops, "{:?}\n{:?}", text(&live), text(&exact));
        prop_assert!(full.arithmetic_operations() <= ops, "{:?}\n{:?}", text(&live), text(&full));
        let mut memo = FxHashMap::default();
        for (k, (&r, v)) in roots.iter().zip(full.eval_vec(&symbols)).enumerate() {
            let (tree, magnitude) = tree_value(&a, r, &symbols, &mut memo);
            prop_assert!(
                same(v, tree) || (v - tree).abs() <= 1e-12 * magnitude,
                "root {k}: tape {v:e}, graph {tree:e} (magnitude {magnitude:e})"
            );
        }
    }
}
