//! A fuzz run of the runtime entry point (cargo fuzz needs a nightly toolchain, which this
//! project's machines lack, so this is a long proptest run): random and mutated attribute texts,
//! then random parameter values and states. Nothing may panic; every rejection is an `Error`;
//! the runtime's direct reader of the text and the general parser derive the same models.
//!
//! `cargo test -p eom-core --test fuzz_runtime` runs a short pass; `EOM_FUZZ_CASES=2000000
//! cargo test -p eom-core --release --test fuzz_runtime -- --nocapture` runs a long one and
//! prints the executions.

use eom_core::Error;
use eom_core::bridge::RuntimeModel;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::sync::atomic::{AtomicU64, Ordering};

static EXECUTIONS: AtomicU64 = AtomicU64::new(0);
static DERIVED: AtomicU64 = AtomicU64::new(0);

fn name() -> impl Strategy<Value = String> {
    prop::sample::select(vec!["x", "y", "m", "k", "t", "PI", "u", "q", "dot", "self"])
        .prop_map(str::to_string)
}

fn literal() -> impl Strategy<Value = String> {
    prop_oneof![
        (0u32..100).prop_map(|n| format!("{n}.0")),
        (0u32..100).prop_map(|n| n.to_string()),
        Just("1e300".to_string()),
        Just("1e-300".to_string()),
        Just("0.0".to_string()),
        Just("2.5f32".to_string()),
        Just("170141183460469231731687303715884105727".to_string()),
        Just("0.000000000000000000000000000000000001".to_string()),
    ]
}

fn expression() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![name(), literal(), name().prop_map(|n| format!("dot({n})"))];
    leaf.prop_recursive(6, 64, 4, |inner| {
        let op = prop::sample::select(vec!["+", "-", "*", "/", "%", "^", "==", "&&"]);
        let func = prop::sample::select(vec![
            "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "ln",
            "sqrt", "abs", "floor",
        ]);
        prop_oneof![
            (inner.clone(), op, inner.clone()).prop_map(|(a, o, b)| format!("({a} {o} {b})")),
            inner.clone().prop_map(|a| format!("-{a}")),
            (inner.clone(), func.clone()).prop_map(|(a, f)| format!("({a}).{f}()")),
            (inner.clone(), func).prop_map(|(a, f)| format!("{f}({a})")),
            (inner.clone(), -4i32..5).prop_map(|(a, n)| format!("({a}).powi({n})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a}).powf({b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("dot({a}, {b})")),
            inner.clone().prop_map(|a| format!("[{a}][0]")),
            inner.prop_map(|a| format!("if {a} {{ 1.0 }} else {{ 2.0 }}")),
        ]
    })
}

fn attribute() -> impl Strategy<Value = String> {
    let coordinates = prop::sample::select(vec![
        "coordinates(x)",
        "coordinates(x, y)",
        "coordinates(x, x)",
        "coordinates()",
        "coordinates(m)",
        "",
    ]);
    let inputs = prop::sample::select(vec!["", "inputs(u)", "inputs(x)"]);
    (
        coordinates,
        inputs,
        expression(),
        prop::option::of(expression()),
        prop::option::of(expression()),
        prop::option::of((expression(), expression())),
        prop::option::of(expression()),
        prop::option::of(expression()),
    )
        .prop_map(|(c, i, t, v, d, f, g, e)| {
            let mut parts = vec![c.to_string(), i.to_string(), format!("kinetic = {t}")];
            if let Some(v) = v {
                parts.push(format!("potential = {v}"));
            }
            if let Some(d) = d {
                parts.push(format!("dissipation = {d}"));
            }
            if let Some((f, x)) = f {
                parts.push(format!("force({f}, along = {x})"));
            }
            if let Some(g) = g {
                parts.push(format!("generalized_force(x = {g})"));
            }
            if let Some(e) = e {
                parts.push(format!("equilibrium(x = {e})"));
            }
            parts.retain(|p| !p.is_empty());
            parts.join(", ")
        })
}

/// Expressions that are valid in a one-coordinate model (x, dot(x), m, k, t).
fn valid_expression(velocities: bool) -> BoxedStrategy<String> {
    let mut leaves = vec!["x", "m", "k", "PI", "2.0", "0.5", "3.0"];
    if velocities {
        leaves.push("dot(x)");
    }
    let leaf = prop::sample::select(leaves).prop_map(str::to_string);
    leaf.prop_recursive(5, 40, 3, |inner| {
        let func = prop::sample::select(vec![
            "sin", "cos", "tan", "atan", "exp", "sqrt", "ln", "sinh", "cosh", "tanh", "asin",
        ]);
        prop_oneof![
            (
                inner.clone(),
                prop::sample::select(vec!["+", "-", "*", "/"]),
                inner.clone()
            )
                .prop_map(|(a, o, b)| format!("({a} {o} {b})")),
            (inner.clone(), func).prop_map(|(a, f)| format!("({a}).{f}()")),
            (inner.clone(), -3i32..4).prop_map(|(a, n)| format!("({a}).powi({n})")),
            (inner.clone(), inner).prop_map(|(a, b)| format!("({a}).powf({b})")),
        ]
    })
    .boxed()
}

/// Models that mostly derive: a kinetic energy with a velocity, and valid other keys.
fn valid_attribute() -> impl Strategy<Value = String> {
    (valid_expression(true), valid_expression(false), prop::option::of(valid_expression(true)), prop::option::of(valid_expression(false)))
        .prop_map(|(t, v, d, e)| {
            let mut text = format!("coordinates(x), inputs(u), kinetic = m / 2.0 * dot(x).powi(2) * (2.0 + ({t}).sin()), potential = u * x + {v}");
            if let Some(d) = d {
                text.push_str(&format!(", dissipation = {d}"));
            }
            if let Some(e) = e {
                text.push_str(&format!(", equilibrium(x = {})", e.replace('x', "k")));
            }
            text
        })
}

/// Mutations of a text: deletions and insertions of syntax characters.
fn mutated() -> impl Strategy<Value = String> {
    (
        prop_oneof![attribute(), valid_attribute()],
        prop::collection::vec(
            (
                any::<prop::sample::Index>(),
                prop::sample::select(vec![
                    "", "(", ")", ",", "=", "+", "*", ".", "x", "0", " ", "dot", "\"", "'", "#",
                    "{", "}",
                ]),
            ),
            0..4,
        ),
    )
        .prop_map(|(mut text, edits)| {
            for (at, insert) in edits {
                let mut i = at.index(text.len() + 1);
                while !text.is_char_boundary(i) {
                    i -= 1;
                }
                if insert.is_empty() && i < text.len() {
                    let mut j = i + 1;
                    while !text.is_char_boundary(j) {
                        j += 1;
                    }
                    text.replace_range(i..j, "");
                } else {
                    text.insert_str(i, insert);
                }
            }
            text
        })
}

fn values() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(
        prop_oneof![
            -10.0f64..10.0,
            Just(0.0),
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(1e300),
            Just(-1e-300)
        ],
        0..4,
    )
}

static READ_DIRECTLY: AtomicU64 = AtomicU64::new(0);

/// The runtime's direct reader and the general parser agree: when the reader derives a model,
/// the general path derives the very same one (same arena, same ids); when the general path
/// rejects a text, so does the reader.
fn same_derivation_both_ways(text: &str) {
    let params = ["m".to_string(), "k".to_string()];
    let Some(direct) = eom_core::symbolic::text_parser::derive(text, &params) else {
        return;
    };
    READ_DIRECTLY.fetch_add(1, Ordering::Relaxed);
    match eom_core::bridge::__private::derive_general(text, &params) {
        Ok(general) => assert!(direct == general, "{text}: the two derivations differ"),
        Err(e) => panic!("{text}: the direct reader derived what the general path rejects: {e}"),
    }
}

fn exercise(text: &str, params: &[f64], state: &[f64]) {
    EXECUTIONS.fetch_add(1, Ordering::Relaxed);
    same_derivation_both_ways(text);
    let model = match RuntimeModel::new(text, &["m", "k"]) {
        Ok(m) => m,
        Err(Error::Derivation { message }) => {
            assert!(!message.contains("panicked"), "{text}: {message}");
            return;
        }
        Err(_) => return,
    };
    DERIVED.fetch_add(1, Ordering::Relaxed);
    let _ = model.symbolic().to_string();
    let p = [
        params.first().copied().unwrap_or(1.0),
        params.get(1).copied().unwrap_or(2.0),
    ];
    let _ = model.linearize(&p);
    let _ = model.linearize(params);
    if let Ok(nonlinear) = model.nonlinear(&p) {
        let n = model.coordinates().len();
        let r = model.inputs().len();
        let pick = |k: usize| state.get(k).copied().unwrap_or(0.3);
        let q: Vec<f64> = (0..n).map(pick).collect();
        let dq: Vec<f64> = (0..n).map(|i| pick(i + n)).collect();
        let u: Vec<f64> = (0..r).map(|i| pick(i + 2 * n)).collect();
        let _ = nonlinear.accelerations(0.0, &q, &dq, &u);
        let _ = nonlinear.energy(&q, &dq);
        let _ = nonlinear.linearize_at(&q, &u);
        let _ = nonlinear.accelerations(0.0, state, state, state);
    }
}

#[test]
fn runtime_entry_point_never_panics() {
    let cases = std::env::var("EOM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let start = std::time::Instant::now();
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = (
        prop_oneof![attribute(), valid_attribute(), valid_attribute(), mutated()],
        values(),
        values(),
    );
    let result = runner.run(&strategy, |(text, params, state)| {
        exercise(&text, &params, &state);
        Ok(())
    });
    println!(
        "fuzz: {} executions ({} derived a model, {} by the direct reader) in {:.1} s",
        EXECUTIONS.load(Ordering::Relaxed),
        DERIVED.load(Ordering::Relaxed),
        READ_DIRECTLY.load(Ordering::Relaxed),
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    // The comparison above compared something: most valid models take the direct reader.
    assert!(
        READ_DIRECTLY.load(Ordering::Relaxed) * 4 >= DERIVED.load(Ordering::Relaxed),
        "the direct reader took too few of the derived models"
    );
}
