//! Property tests of the engine over random expressions: derivatives against central finite
//! differences, canonical construction idempotent, evaluation of the canonical form against a
//! direct interpretation of the source, deterministic printing.

use eom_core::symbolic::lower::{Name, NameKind, Scope, lower};
use eom_core::symbolic::sym::{Arena, ExprId, Substitution, Tape};
use proptest::prelude::*;
use rustc_hash::FxHashMap;
use syn::{BinOp, Expr, Lit, UnOp};

const VARS: [&str; 3] = ["x", "y", "z"];

/// Random expressions over x, y, z that are smooth and finite on [-1, 1]³.
fn expression() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        prop::sample::select(VARS.to_vec()).prop_map(str::to_string),
        (1u32..9).prop_map(|n| format!("{n}.0")),
        (1u32..9).prop_map(|n| format!("0.{n}")),
        Just("PI".to_string()),
    ];
    leaf.prop_recursive(5, 40, 3, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} + {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} - {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a} * {b})")),
            (inner.clone(), inner.clone())
                .prop_map(|(a, b)| format!("({a} / (1.5 + ({b}).sin()))")),
            inner.clone().prop_map(|a| format!("(-{a})")),
            inner.clone().prop_map(|a| format!("({a}).sin()")),
            inner.clone().prop_map(|a| format!("({a}).cos()")),
            inner.clone().prop_map(|a| format!("(({a}).sin()).exp()")),
            inner
                .clone()
                .prop_map(|a| format!("(({a}).powi(2) + 1.0).sqrt()")),
            inner
                .clone()
                .prop_map(|a| format!("(({a}).powi(2) + 1.0).ln()")),
            inner.clone().prop_map(|a| format!("(({a}).cos()).atan()")),
            (inner.clone(), 0i32..4).prop_map(|(a, n)| format!("({a}).powi({n})")),
            inner.prop_map(|a| format!("(({a}).powi(2) + 0.5).powf(0.3)")),
        ]
    })
}

struct Parsed {
    arena: Arena,
    expr: ExprId,
    source: Expr,
}

fn parse(text: &str) -> Parsed {
    let mut arena = Arena::new();
    let mut names = FxHashMap::default();
    for v in VARS {
        let e = arena.symbol(v);
        names.insert(
            v.to_string(),
            Name {
                expr: e,
                kind: NameKind::Parameter,
            },
        );
    }
    let scope = Scope {
        names: &names,
        what: "a test",
        velocities: false,
        inputs: false,
        time: false,
        coordinates: true,
    };
    let source: Expr = syn::parse_str(text).unwrap_or_else(|e| panic!("{text}: {e}"));
    let mut errors = Vec::new();
    let expr = lower(&mut arena, &source, &scope, &mut errors);
    assert!(
        errors.is_empty(),
        "{text}: {}",
        errors
            .iter()
            .map(|e| e.message.clone())
            .collect::<Vec<_>>()
            .join("; ")
    );
    Parsed {
        arena,
        expr,
        source,
    }
}

/// Interprets the source directly in f64, as Rust would.
fn interpret(e: &Expr, at: &[f64; 3]) -> f64 {
    match e {
        Expr::Paren(p) => interpret(&p.expr, at),
        Expr::Lit(l) => match &l.lit {
            Lit::Float(f) => f.base10_parse().unwrap_or(f64::NAN),
            Lit::Int(i) => i.base10_parse().unwrap_or(f64::NAN),
            _ => f64::NAN,
        },
        Expr::Path(p) => {
            let name = p.path.segments[0].ident.to_string();
            match name.as_str() {
                "PI" => std::f64::consts::PI,
                _ => VARS
                    .iter()
                    .position(|v| *v == name)
                    .map_or(f64::NAN, |i| at[i]),
            }
        }
        Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => -interpret(&u.expr, at),
        Expr::Binary(b) => {
            let (l, r) = (interpret(&b.left, at), interpret(&b.right, at));
            match b.op {
                BinOp::Add(_) => l + r,
                BinOp::Sub(_) => l - r,
                BinOp::Mul(_) => l * r,
                BinOp::Div(_) => l / r,
                _ => f64::NAN,
            }
        }
        Expr::MethodCall(m) => {
            let x = interpret(&m.receiver, at);
            let arg = m.args.first();
            match m.method.to_string().as_str() {
                "sin" => x.sin(),
                "cos" => x.cos(),
                "exp" => x.exp(),
                "sqrt" => x.sqrt(),
                "ln" => x.ln(),
                "atan" => x.atan(),
                "powi" => x.powi(arg.map_or(f64::NAN, |a| interpret(a, at)) as i32),
                "powf" => x.powf(arg.map_or(f64::NAN, |a| interpret(a, at))),
                _ => f64::NAN,
            }
        }
        _ => f64::NAN,
    }
}

fn evaluate(arena: &Arena, e: ExprId, at: &[f64; 3]) -> f64 {
    let tape = Tape::new(arena, &[e]);
    let mut values = vec![f64::NAN; arena.symbols().count()];
    for (i, v) in VARS.iter().enumerate() {
        if let Some(s) = arena.find_symbol(v) {
            values[s.index()] = at[i];
        }
    }
    tape.eval_vec(&values)[0]
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0]
}

fn near(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= abs + rel * a.abs().max(b.abs())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn canonical_form_evaluates_like_the_source(text in expression(), at in point()) {
        let p = parse(&text);
        let direct = interpret(&p.source, &at);
        let canonical = evaluate(&p.arena, p.expr, &at);
        prop_assume!(direct.is_finite() && direct.abs() < 1e6);
        prop_assert!(near(direct, canonical, 1e-9, 1e-9), "{text}: source {direct}, canonical {canonical} ({})", p.arena.to_text(p.expr));
    }

    #[test]
    fn derivative_matches_central_differences(text in expression(), at in point(), var in 0usize..3) {
        let mut p = parse(&text);
        let Some(s) = p.arena.find_symbol(VARS[var]) else { return Ok(()) };
        let d = p.arena.diff(p.expr, s);
        let exact = evaluate(&p.arena, d, &at);
        let h = 1e-5;
        let (mut hi, mut lo) = (at, at);
        hi[var] += h;
        lo[var] -= h;
        let f_hi = evaluate(&p.arena, p.expr, &hi);
        let f_lo = evaluate(&p.arena, p.expr, &lo);
        let fd = (f_hi - f_lo) / (2.0 * h);
        prop_assume!(exact.is_finite() && fd.is_finite() && exact.abs() < 1e4 && f_hi.abs() < 1e4);
        prop_assert!(near(exact, fd, 1e-5, 1e-5), "{text}: d/d{} exact {exact}, central difference {fd}", VARS[var]);
    }

    #[test]
    fn canonical_construction_is_idempotent(text in expression()) {
        let mut p = parse(&text);
        // Rebuilding every node through the constructors (an empty substitution) returns the
        // same node: the canonical form is a fixed point.
        let again = p.arena.substitute(p.expr, &Substitution::default());
        prop_assert_eq!(again, p.expr);
        let expanded = p.arena.expand(p.expr);
        let twice = p.arena.expand(expanded);
        prop_assert_eq!(expanded, twice);
    }

    #[test]
    fn expansion_preserves_value(text in expression(), at in point()) {
        let mut p = parse(&text);
        let expanded = p.arena.expand(p.expr);
        let a = evaluate(&p.arena, p.expr, &at);
        let b = evaluate(&p.arena, expanded, &at);
        prop_assume!(a.is_finite() && a.abs() < 1e6);
        prop_assert!(near(a, b, 1e-9, 1e-9), "{text}: {a} vs expanded {b}");
    }

    #[test]
    fn print_then_parse_gives_the_same_expression(text in expression()) {
        let mut p = parse(&text);
        let source = p.arena.to_source(p.expr);
        let reparsed: Expr = syn::parse_str(&source).unwrap_or_else(|e| panic!("{source}: {e}"));
        let mut names = FxHashMap::default();
        for v in VARS {
            let e = p.arena.symbol(v);
            names.insert(v.to_string(), Name { expr: e, kind: NameKind::Parameter });
        }
        let scope = Scope { names: &names, what: "a test", velocities: false, inputs: false, time: false, coordinates: true };
        let mut errors = Vec::new();
        let again = lower(&mut p.arena, &reparsed, &scope, &mut errors);
        prop_assert!(errors.is_empty(), "{source}");
        prop_assert_eq!(again, p.expr, "{} reprinted as {}", text, source);
    }

    #[test]
    fn trigonometric_simplification_preserves_value(text in expression(), at in point()) {
        let mut p = parse(&text);
        let expanded = p.arena.expand(p.expr);
        let simplified = p.arena.simplify_trig(&[expanded])[0];
        let a = evaluate(&p.arena, p.expr, &at);
        let b = evaluate(&p.arena, simplified, &at);
        prop_assume!(a.is_finite() && a.abs() < 1e6);
        prop_assert!(near(a, b, 1e-9, 1e-9), "{text}: {a} vs simplified {b} ({})", p.arena.to_text(simplified));
        // A fixed point: simplifying again changes nothing.
        prop_assert_eq!(p.arena.simplify_trig(&[simplified])[0], simplified);
    }

    #[test]
    fn printing_is_deterministic(text in expression()) {
        let first = { let p = parse(&text); p.arena.to_text(p.expr) };
        let second = { let p = parse(&text); p.arena.to_text(p.expr) };
        prop_assert_eq!(first, second);
    }

    #[test]
    fn expanded_flag_means_expand_changes_nothing(text in expression()) {
        let mut p = parse(&text);
        let mut nodes = vec![p.expr];
        let mut k = 0;
        while k < nodes.len() {
            let children = p.arena.children(nodes[k]);
            nodes.extend(children);
            k += 1;
        }
        for e in nodes {
            if p.arena.is_expanded(e) {
                // Rebuilt without the flag's shortcut: the full expansion of every child.
                let again = p.arena.substitute(e, &Substitution::default());
                prop_assert_eq!(again, e);
                let expanded = p.arena.expand(e);
                prop_assert_eq!(expanded, e, "{} is flagged expanded", p.arena.to_text(e));
            }
        }
        let expanded = p.arena.expand(p.expr);
        prop_assert!(p.arena.is_expanded(expanded), "the expansion of {text} is not flagged expanded: {}", p.arena.to_text(expanded));
    }

    #[test]
    fn symbol_masks_hold_every_symbol_of_a_node(text in expression()) {
        let mut p = parse(&text);
        let expanded = p.arena.expand(p.expr);
        for root in [p.expr, expanded] {
            let mut stack = vec![root];
            let mut symbols = Vec::new();
            while let Some(e) = stack.pop() {
                if let Some(s) = p.arena.as_symbol(e) {
                    symbols.push(s);
                }
                stack.extend(p.arena.children(e));
            }
            for s in symbols {
                prop_assert!(p.arena.may_contain(root, s), "{}: mask misses {}", text, p.arena.symbol_name(s));
            }
        }
        // A symbol that is absent: its derivative is 0 and the mask may say so.
        let absent = p.arena.symbol("absent_symbol");
        let s = p.arena.as_symbol(absent).unwrap_or_else(|| panic!("a symbol"));
        prop_assert_eq!(p.arena.diff(p.expr, s), p.arena.zero());
    }
}

/// Found by the proptests above: `√s · √s` collapses to the sum `s` inside a product, which
/// the expansion must then distribute too (it was not idempotent).
#[test]
fn expansion_is_idempotent_when_roots_square_into_sums() {
    let mut p = parse("((x - ((PI).powi(2) + 1.0).sqrt())).powi(3)");
    let once = p.arena.expand(p.expr);
    assert_eq!(p.arena.expand(once), once);
    assert!(p.arena.is_expanded(once), "{}", p.arena.to_text(once));
    let at = [0.3, -0.2, 0.9];
    let (a, b) = (
        evaluate(&p.arena, p.expr, &at),
        evaluate(&p.arena, once, &at),
    );
    assert!(near(a, b, 1e-12, 1e-12), "{a} vs {b}");
}

/// Found by the fuzz test of the runtime entry point: an exponent that is a product with a sum
/// stays as it is under `expand`, so it must not make the power count as unexpanded (the
/// expansion of the product around it recursed without end).
#[test]
fn expansion_leaves_exponents_and_terminates() {
    let mut p = parse("x * (PI.powf(PI.ln() * (0.5 + x.powi(2)) / y)).sin()");
    let once = p.arena.expand(p.expr);
    assert_eq!(once, p.expr, "{}", p.arena.to_text(once));
    assert!(p.arena.is_expanded(once));
}

/// Deep expressions: a chain of 40 to 160 levels around `x`, each a function of the level below
/// (with y and z mixed in): chain rules through products longer than the arena flattens, and
/// products of many distinct factors.
fn deep_expression() -> impl Strategy<Value = String> {
    prop::collection::vec((0u8..8, 1u32..9), 40..160).prop_map(|levels| {
        levels
            .into_iter()
            .fold("x".to_string(), |a, (op, k)| match op {
                0 => format!("({a}).sin()"),
                1 => format!("({a}).cos()"),
                2 => format!("({a} * (x + 0.{k}).cos())"),
                3 => format!("(0.{k} * y + {a})"),
                4 => format!("(({a}).powi(2) + 0.{k}).sqrt()"),
                5 => format!("({a} * (0.{k} * z).cos()).sin()"),
                6 => format!("(({a}).sin()).exp()"),
                _ => format!("(1.0 / (1.5 + ({a}).sin()))"),
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn deep_expressions_evaluate_like_the_source(text in deep_expression(), at in point()) {
        let p = parse(&text);
        let direct = interpret(&p.source, &at);
        let canonical = evaluate(&p.arena, p.expr, &at);
        prop_assume!(direct.is_finite() && direct.abs() < 1e6);
        prop_assert!(near(direct, canonical, 1e-9, 1e-9), "source {direct}, canonical {canonical}");
    }

    #[test]
    fn deep_derivatives_match_central_differences(text in deep_expression(), at in point(), var in 0usize..3) {
        let mut p = parse(&text);
        let Some(s) = p.arena.find_symbol(VARS[var]) else { return Ok(()) };
        let d = p.arena.diff(p.expr, s);
        // The second derivative too: the product rule over the products kept whole.
        let dd = p.arena.diff(d, s);
        let h = 1e-5;
        let (mut hi, mut lo) = (at, at);
        hi[var] += h;
        lo[var] -= h;
        for (f, df) in [(p.expr, d), (d, dd)] {
            let exact = evaluate(&p.arena, df, &at);
            let fd = (evaluate(&p.arena, f, &hi) - evaluate(&p.arena, f, &lo)) / (2.0 * h);
            prop_assume!(exact.is_finite() && fd.is_finite() && exact.abs() < 1e4);
            prop_assert!(near(exact, fd, 1e-4, 1e-5), "d/d{}: exact {exact}, central difference {fd}", VARS[var]);
        }
    }
}
