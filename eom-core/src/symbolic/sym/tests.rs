//! One-line tests of the engine: input ⇒ canonical text.

use super::*;
use crate::symbolic::lower::{Name, NameKind, Scope, lower};
use rustc_hash::FxHashMap;

const NAMES: [&str; 8] = ["x", "y", "z", "a", "b", "m", "l1", "l2"];

fn parse(arena: &mut Arena, text: &str) -> ExprId {
    let mut names = FxHashMap::default();
    for n in NAMES {
        let e = arena.symbol(n);
        names.insert(
            n.to_string(),
            Name {
                expr: e,
                kind: NameKind::Parameter,
            },
        );
    }
    let q = arena.symbol("q");
    let dq = arena.symbol("dot(q)");
    names.insert(
        "q".to_string(),
        Name {
            expr: q,
            kind: NameKind::Coordinate { velocity: dq },
        },
    );
    let scope = Scope {
        names: &names,
        what: "a test",
        velocities: true,
        inputs: true,
        time: true,
        coordinates: true,
    };
    let expr: syn::Expr = match syn::parse_str(text) {
        Ok(e) => e,
        Err(e) => panic!("test input {text:?} does not parse: {e}"),
    };
    let mut errors = Vec::new();
    let e = lower(arena, &expr, &scope, &mut errors);
    assert!(
        errors.is_empty(),
        "{text}: {:?}",
        errors.iter().map(|e| &e.message).collect::<Vec<_>>()
    );
    e
}

fn canon(text: &str) -> String {
    let mut a = Arena::new();
    let e = parse(&mut a, text);
    a.to_text(e)
}

fn deriv(text: &str, x: &str) -> String {
    let mut a = Arena::new();
    let e = parse(&mut a, text);
    let s = a.find_symbol(x).unwrap_or_else(|| panic!("no symbol {x}"));
    let d = a.diff(e, s);
    a.to_text(d)
}

#[test]
fn construction_canonicalizes() {
    assert_eq!(canon("x + y - x"), "y");
    assert_eq!(canon("y + x"), "x + y");
    assert_eq!(canon("x * y * x"), "x^2*y");
    assert_eq!(canon("2.0 * x + 3.0 * x"), "5*x");
    assert_eq!(canon("x / x"), "1");
    assert_eq!(canon("0.5 * x"), "x/2");
    assert_eq!(canon("9.81 * m"), "981*m/100");
    assert_eq!(canon("2.0 * (x + y)"), "2*x + 2*y");
    assert_eq!(canon("(x * y).powi(2)"), "x^2*y^2");
    assert_eq!(canon("x.powi(2).powi(3)"), "x^6");
    assert_eq!(canon("4.0.sqrt()"), "2");
    assert_eq!(canon("x.sqrt() * x.sqrt()"), "x");
    assert_eq!(canon("(x + 1.0) - (1.0 + x)"), "0");
    assert_eq!(canon("m / 2.0 * l1 * l2"), "l1*l2*m/2");
    assert_eq!(canon("1.0 - x.cos()"), "1 - cos(x)");
    assert_eq!(canon("x / (2.0 * y)"), "x/(2*y)");
    assert_eq!(canon("-x"), "-x");
    assert_eq!(canon("exp(ln(x))"), "x");
}

#[test]
fn trigonometry_folds_at_multiples_of_half_pi() {
    assert_eq!(canon("sin(0.0)"), "0");
    assert_eq!(canon("cos(0.0)"), "1");
    assert_eq!(canon("PI.cos()"), "-1");
    assert_eq!(canon("PI.sin()"), "0");
    assert_eq!(canon("(PI / 2.0).sin()"), "1");
    assert_eq!(canon("(x + PI).sin()"), "-sin(x)");
    assert_eq!(canon("(x - PI / 2.0).cos()"), "sin(x)");
    assert_eq!(canon("(x + 2.0 * PI).cos()"), "cos(x)");
    assert_eq!(canon("(x + PI).tan()"), "tan(x)");
    assert_eq!(canon("(-x).sin()"), "-sin(x)");
    assert_eq!(canon("(-x).cos()"), "cos(x)");
}

#[test]
fn canonical_form_does_not_depend_on_construction_order() {
    assert_eq!(canon("a*x + b*y + x*a"), canon("y*b + 2.0*a*x"));
    assert_eq!(canon("(x - y).cos()"), canon("(y - x).cos()"));
    assert_eq!(canon("l2 * l1 + m"), canon("m + l1 * l2"));
}

#[test]
fn derivatives() {
    assert_eq!(deriv("x.powi(3)", "x"), "3*x^2");
    assert_eq!(deriv("x.sin()", "x"), "cos(x)");
    assert_eq!(deriv("(a * x).cos()", "x"), "-a*sin(a*x)");
    assert_eq!(deriv("x * y", "x"), "y");
    assert_eq!(deriv("x.ln()", "x"), "1/x");
    assert_eq!(deriv("x.exp()", "x"), "exp(x)");
    assert_eq!(deriv("x.sqrt()", "x"), "1/(2*sqrt(x))");
    assert_eq!(deriv("y", "x"), "0");
    assert_eq!(deriv("x.powf(y)", "y"), "x^y*ln(x)");
    assert_eq!(deriv("m / 2.0 * dot(q).powi(2)", "dot(q)"), "dot(q)*m");
}

#[test]
fn substitution_rebuilds_canonically() {
    let mut a = Arena::new();
    let e = parse(&mut a, "m * x.cos() + y * x");
    let x = a.find_symbol("x").unwrap_or_else(|| panic!("x"));
    let pi = a.pi();
    let mut map = Substitution::default();
    map.insert(x, pi);
    let s = a.substitute(e, &map);
    assert_eq!(a.to_text(s), "PI*y - m");
}

#[test]
fn division_by_a_symbolic_zero_is_an_error() {
    let mut a = Arena::new();
    let names = FxHashMap::default();
    let scope = Scope {
        names: &names,
        what: "a test",
        velocities: true,
        inputs: true,
        time: true,
        coordinates: true,
    };
    for text in ["1.0 / (2.0 - 2.0)", "(3.0 - 3.0).powi(-1)", "ln(0.0)"] {
        let expr: syn::Expr = syn::parse_str(text).unwrap_or_else(|e| panic!("{e}"));
        let mut errors = Vec::new();
        let e = lower(&mut a, &expr, &scope, &mut errors);
        assert!(a.is_undefined(e), "{text}");
        assert_eq!(errors.len(), 1, "{text}");
    }
}

#[test]
fn tape_evaluates_and_emits_the_same_operations() {
    let mut a = Arena::new();
    let e = parse(
        &mut a,
        "m * x.cos().powi(2) + (x * y).sqrt() / l1 - 3.0 * y",
    );
    let tape = Tape::new(&a, &[e]);
    let mut values = vec![f64::NAN; a.symbols().count()];
    for (name, v) in [("m", 2.0), ("x", 0.3), ("y", 1.7), ("l1", 0.4)] {
        let s = a.find_symbol(name).unwrap_or_else(|| panic!("{name}"));
        values[s.index()] = v;
    }
    let got = tape.eval_vec(&values)[0];
    let expected = 2.0 * 0.3f64.cos().powi(2) + (0.3f64 * 1.7).sqrt() / 0.4 - 3.0 * 1.7;
    assert!((got - expected).abs() < 1e-14, "{got} vs {expected}");
    let (code, roots) = tape.emit_rust("t", &|s| format!("v[{s}]"));
    assert_eq!(roots.len(), 1);
    assert!(
        code.contains(".cos()") && code.contains(".sqrt()"),
        "{code}"
    );
}

fn trig(text: &str) -> String {
    let mut a = Arena::new();
    let e = parse(&mut a, text);
    let e = a.expand(e);
    let s = a.simplify_trig(&[e]);
    a.to_text(s[0])
}

#[test]
fn trigonometric_identities() {
    assert_eq!(trig("x.cos().powi(2) + x.sin().powi(2)"), "1");
    assert_eq!(
        trig("3.0 * m * x.cos().powi(2) + 3.0 * m * x.sin().powi(2)"),
        "3*m"
    );
    assert_eq!(
        trig("5.0 * x.cos().powi(2) + 2.0 * x.sin().powi(2)"),
        "2 + 3*cos(x)^2"
    );
    assert_eq!(trig("x.cos() * y.cos() + x.sin() * y.sin()"), "cos(x - y)");
    assert_eq!(trig("x.cos() * y.cos() - x.sin() * y.sin()"), "cos(x + y)");
    assert_eq!(
        trig("m * (x.sin() * y.cos() - x.cos() * y.sin())"),
        "m*sin(x - y)"
    );
    assert_eq!(trig("x.sin() * y.cos() + x.cos() * y.sin()"), "sin(x + y)");
    assert_eq!(
        trig("(l1 * x.cos() + l2 * y.cos()).powi(2) + (l1 * x.sin() + l2 * y.sin()).powi(2)"),
        "2*l1*l2*cos(x - y) + l1^2 + l2^2"
    );
}

#[test]
fn an_overflowing_fraction_is_an_overflow_not_a_division_by_zero() {
    let mut a = Arena::new();
    // 3 / i128::MIN in lowest terms needs the negation of i128::MIN.
    let e = a.fraction(3, i128::MIN);
    assert!(a.is_undefined(e));
    assert_eq!(a.problems(), ["an exact coefficient overflowed 128 bits"]);
    let z = a.fraction(1, 0);
    assert!(a.is_undefined(z));
    assert_eq!(
        a.problems().last().map(String::as_str),
        Some("division by zero in a number")
    );
}

/// `K = d²(½ e²)/dx²` at x = 0 for a nest `e` of depth d built by `level` from `x` (the route of
/// the derivation: the force `−∂V/∂x`, its derivative, the operating point substituted), as
/// text, with the arena's node and reference counts: the work of building it.
fn deep_stiffness(
    d: usize,
    level: fn(&mut Arena, ExprId, ExprId, usize) -> ExprId,
) -> (String, usize, usize) {
    let mut a = Arena::new();
    let x = a.symbol("x");
    let Some(s) = a.as_symbol(x) else {
        unreachable!("a symbol's expression is a symbol")
    };
    let mut e = x;
    for k in 0..d {
        e = level(&mut a, e, x, k);
    }
    let half = a.fraction(1, 2);
    let e2 = a.powi(e, 2);
    let v = a.mul2(half, e2);
    let dv = a.diff(v, s);
    let force = a.neg(dv);
    let df = a.diff(force, s);
    let k = a.neg(df);
    let mut at = Substitution::default();
    at.insert(s, a.zero());
    let k0 = a.substitute(k, &at);
    (a.to_text(k0), a.len(), a.references())
}

fn sine_level(a: &mut Arena, e: ExprId, _x: ExprId, _k: usize) -> ExprId {
    a.func(Func::Sin, e)
}

/// `sin(e)·cos(k x)` (distinct factors too), alternating with `tanh(e)`: slope 1 at 0.
fn mixed_level(a: &mut Arena, e: ExprId, x: ExprId, k: usize) -> ExprId {
    if k % 2 == 0 {
        let s = a.func(Func::Sin, e);
        let kx = a.scale(x, Rational::integer(k as i64 + 1));
        let c = a.func(Func::Cos, kx);
        a.mul2(s, c)
    } else {
        a.func(Func::Tanh, e)
    }
}

#[test]
fn deep_nests_are_derived_in_linear_work() {
    // d²(½ e²)/dx² = e'² + e e'' = 1 at 0 for each nest. Flattening the chain rule's product of
    // d cosines at every level held d²/2 references (8·10⁶ at d = 4 000); linear work holds a
    // bounded number per level.
    for level in [
        sine_level as fn(&mut Arena, ExprId, ExprId, usize) -> ExprId,
        mixed_level,
    ] {
        let counts: Vec<(usize, usize)> = [1000, 2000, 4000]
            .into_iter()
            .map(|d| {
                let (k, nodes, references) = deep_stiffness(d, level);
                assert_eq!(k, "1", "depth {d}");
                (nodes, references)
            })
            .collect();
        eprintln!("{counts:?}");
        for (&(nodes, references), d) in counts.iter().zip([1000, 2000, 4000]) {
            assert!(nodes <= 60 * d, "depth {d}: {nodes} nodes");
            assert!(references <= 200 * d, "depth {d}: {references} references");
        }
        // Doubling the depth twice: ×4 for linear work, ×16 for quadratic.
        assert!(counts[2].1 <= 5 * counts[0].1, "{counts:?}");
    }
}

/// Products sharing a pair of factors compute it once: `x y z` and `x y w` cost three
/// multiplications (`p = x y`, `p z`, `p w`), not four; the values are unchanged.
#[test]
fn a_pair_of_factors_shared_by_two_products_is_computed_once() {
    let mut a = Arena::new();
    let (x, y, z, w) = (a.symbol("x"), a.symbol("y"), a.symbol("z"), a.symbol("w"));
    let xyz = a.mul(&[x, y, z]);
    let xyw = a.mul(&[x, y, w]);
    let tape = Tape::new(&a, &[xyz, xyw]);
    assert_eq!(tape.arithmetic_operations(), 3);
    assert_eq!(tape.eval_vec(&[2.0, 3.0, 5.0, 7.0]), [30.0, 42.0]);
    // Alone, a product is not regrouped.
    assert_eq!(Tape::new(&a, &[xyz]).arithmetic_operations(), 2);
}

/// Products read only as halves in sums take the half onto a factor they share:
/// `u + ½ l sin s` and `v − ½ l cos s` cost `h = ½ l`, `h sin s`, `h cos s` and the two sums
/// (with `sin`, `cos`: 7 operations), not two products, two scalings and two sums (8), and
/// the values are the same bits as `u + 0.5 (l sin s)`. A scaling that is not a power of two
/// (⅓) is left where it is, since moving it would round differently.
#[test]
fn a_half_shared_by_products_in_sums_is_taken_once_onto_their_common_factor() {
    let mut a = Arena::new();
    let (u, v, l, s) = (a.symbol("u"), a.symbol("v"), a.symbol("l"), a.symbol("s"));
    let (sin, cos) = (a.func(Func::Sin, s), a.func(Func::Cos, s));
    let scaled_sums = |a: &mut Arena, den: i128| -> [ExprId; 2] {
        let c = Rational::new(1, den).unwrap_or_else(|| panic!("1/{den}"));
        let k = a.number(c);
        let first = a.mul(&[k, l, sin]);
        let second = a.mul(&[k, l, cos]);
        [a.add2(u, first), a.sub(v, second)]
    };
    let halves = scaled_sums(&mut a, 2);
    let tape = Tape::new(&a, &halves);
    assert_eq!(tape.arithmetic_operations(), 7);
    let (uv, vv, lv, sv) = (0.3f64, -1.7f64, 0.9f64, 0.41f64);
    let values = tape.eval_vec(&[uv, vv, lv, sv]);
    let expected = [uv + 0.5 * (lv * sv.sin()), vv - 0.5 * (lv * sv.cos())];
    for (got, want) in values.iter().zip(expected) {
        assert_eq!(got.to_bits(), want.to_bits(), "{got} against {want}");
    }
    let thirds = scaled_sums(&mut a, 3);
    assert_eq!(Tape::new(&a, &thirds).arithmetic_operations(), 8);
}

/// Terms of one sum sharing a coefficient share its multiplication: `x + ½ sin s + ½ cos s`
/// as `x + ½ (sin s + cos s)` (sin, cos, two additions and one scaling: 5 operations, not
/// 6), with the value of the sum as written (to rounding); `x + ½ sin s + ⅓ cos s` keeps its
/// two scalings.
#[test]
fn terms_sharing_a_coefficient_in_a_sum_are_scaled_once() {
    let mut a = Arena::new();
    let (x, s) = (a.symbol("x"), a.symbol("s"));
    let (sin, cos) = (a.func(Func::Sin, s), a.func(Func::Cos, s));
    let sum = |a: &mut Arena, den: i128| -> ExprId {
        let half = a.number(Rational::new(1, 2).unwrap_or_else(|| panic!("1/2")));
        let other = a.number(Rational::new(1, den).unwrap_or_else(|| panic!("1/{den}")));
        let first = a.mul2(half, sin);
        let second = a.mul2(other, cos);
        a.add(&[x, first, second])
    };
    let halves = sum(&mut a, 2);
    let tape = Tape::new(&a, &[halves]);
    assert_eq!(tape.arithmetic_operations(), 5);
    let (xv, sv) = (0.7f64, 1.3f64);
    let got = tape.eval_vec(&[xv, sv])[0];
    let want = xv + 0.5 * sv.sin() + 0.5 * sv.cos();
    assert!(
        (got - want).abs() <= 1e-15 * want.abs(),
        "{got} against {want}"
    );
    let mixed = sum(&mut a, 3);
    assert_eq!(Tape::new(&a, &[mixed]).arithmetic_operations(), 6);
}

/// `partial` by way of `partials` is `diff`, term for term, also where the symbol masks
/// collide (200 symbols share 64 bits): a sum of products, powers and functions of pairs of
/// neighbours, and one expression that is not a sum.
#[test]
fn partial_is_diff() {
    let mut a = Arena::new();
    let xs: Vec<ExprId> = (0..200).map(|i| a.symbol(&format!("x{i}"))).collect();
    let mut terms = Vec::new();
    for w in xs.windows(2) {
        let s = a.func(Func::Sin, w[0]);
        let p = a.mul2(s, w[1]);
        terms.push(p);
        let d = a.sub(w[1], w[0]);
        terms.push(a.powi(d, 3));
    }
    let sum = a.add(&terms);
    let product = a.mul2(terms[0], terms[3]);
    let one = a.one();
    // Differentiated apart (a fresh memo each), compared as text.
    let mut b = a.clone();
    for e in [sum, product, xs[7], one] {
        let p = a.partials(e);
        for &x in &xs {
            let Some(s) = a.as_symbol(x) else {
                panic!("a symbol")
            };
            let by_partials = a.partial(&p, s);
            let by_diff = b.diff(e, s);
            assert_eq!(a.to_text(by_partials), b.to_text(by_diff));
        }
    }
}

/// The encoded form of a tape (the data the generated code holds for a large, rarely called
/// method) evaluates to the tape's own numbers, bit for bit, over every kind of operation.
#[test]
fn encoded_tapes_evaluate_as_the_tape_bit_for_bit() {
    let mut a = Arena::new();
    let texts = [
        "x.sin() * y.cos() + 3.0 * x * y - z.powi(3) / (a + 1.5) - 2.0",
        "(x * x + y * y).sqrt() + 1.0 / (x * x + y * y).sqrt() + x.powf(y) + b.exp().ln()",
        "l1.tanh() * l2.atan() - (x * y * z) / 7.0 + (a - b).powi(-2) + m.cosh() * q.sinh()",
        "dot(q).powi(2) * m / 2.0 + l1 * l2 * q.cos() * q.sin() - z.tan() + 0.25 * x.asin() + y.acos()",
    ];
    let roots: Vec<ExprId> = texts.iter().map(|t| parse(&mut a, t)).collect();
    let tape = Tape::new(&a, &roots);
    let encoded = tape
        .encode()
        .unwrap_or_else(|| panic!("a small tape fits the encoding"));
    for seed in 0..20u32 {
        let values: Vec<f64> = (0..a.symbols().count())
            .map(|i| (0.37 * f64::from(seed) + 0.61 * i as f64).sin() * 0.9)
            .collect();
        let expected = tape.eval_vec(&values);
        let symbols: Vec<f64> = encoded.symbols.iter().map(|&s| values[s]).collect();
        let mut out = vec![0.0; roots.len()];
        eval_encoded(
            &encoded.code_bytes(),
            &encoded.constant_bytes(),
            &encoded.root_bytes(),
            &symbols,
            &mut out,
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&out), bits(&expected), "at {values:?}");
    }
}
