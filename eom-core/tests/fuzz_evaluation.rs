//! The runtime's evaluation against a high-precision reference (issue 17): random shifted
//! polynomial and trigonometric potentials (`common/shifted.rs`), random shifts from 1 to 1e7
//! and states beside them; the accelerations, the forcing at rest (the residual of
//! `linearize_at`, which Newton's method drives to zero) must be within a few ulps of the size
//! of the factored terms of the exact value. The expanded form the derivation prints loses
//! every digit here (terms of size a³ cancelling to d³).
//!
//! `cargo test -p eom-core --test fuzz_evaluation` runs a short pass; `EOM_FUZZ_CASES=1000000
//! cargo test -p eom-core --release --test fuzz_evaluation -- --nocapture` a long one, printing
//! the models and states checked; `EOM_FUZZ_SECONDS=600` repeats passes for ten minutes.

mod common;

use common::shifted::{Shape, Term, attribute, reference, within_rounding};
use eom_core::bridge::RuntimeModel;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::sync::atomic::{AtomicU64, Ordering};

static MODELS: AtomicU64 = AtomicU64::new(0);
static STATES: AtomicU64 = AtomicU64::new(0);

fn term() -> impl Strategy<Value = Term> {
    (
        -6i32..7,
        any::<bool>(),
        0u32..6,
        0u32..4,
        prop::sample::select(vec![Shape::One, Shape::One, Shape::Sin, Shape::Cos]),
    )
        .prop_map(|(n, with_k, p, r, shape)| {
            let n = if n == 0 { 1 } else { n };
            let (coefficient, value) = if with_k {
                (format!("{n}.0 * k"), f64::from(n) * K)
            } else {
                (format!("{n}.0"), f64::from(n))
            };
            Term {
                coefficient,
                value,
                p,
                r,
                shape,
            }
        })
}

/// The stiffness parameter's value (a power of two: `n · k` is exact).
const K: f64 = 0.25;

fn shift() -> impl Strategy<Value = f64> {
    (0i32..8, -1.0f64..1.0).prop_map(|(e, m)| m * 10f64.powi(e))
}

fn offset() -> impl Strategy<Value = f64> {
    (-6i32..1, -1.0f64..1.0).prop_map(|(e, m)| m * 10f64.powi(e))
}

fn check(terms: &[Term], states: &[(f64, f64, f64, f64)]) -> Result<(), TestCaseError> {
    let text = attribute(terms);
    let model = RuntimeModel::new(&text, &["a", "b", "k"])
        .map_err(|e| TestCaseError::fail(format!("{text}: {e}")))?;
    MODELS.fetch_add(1, Ordering::Relaxed);
    for &(a, b, dx, dy) in states {
        let (x, y) = (a + dx, b + dy);
        let nonlinear = model
            .nonlinear(&[a, b, K])
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let (exact, size) = reference(terms, a, b, x, y);
        let Ok(acc) = nonlinear.accelerations(0.0, &[x, y], &[0.0, 0.0], &[]) else {
            // Only an overflow of the reference's own terms may fail.
            prop_assert!(
                !size.iter().all(|s| s.is_finite()),
                "{text} at a = {a}, b = {b}, x = {x}, y = {y}"
            );
            continue;
        };
        let point = nonlinear
            .linearize_at(&[x, y], &[])
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        STATES.fetch_add(1, Ordering::Relaxed);
        for i in 0..2 {
            prop_assert!(
                within_rounding(acc[i], exact[i], size[i]),
                "{text}\nat a = {a:e}, b = {b:e}, x = {x:e}, y = {y:e}: acceleration {i} = {:e}, reference {:e} (terms of size {:e})",
                acc[i],
                exact[i],
                size[i]
            );
            prop_assert!(
                within_rounding(point.residual[i], exact[i], size[i]),
                "{text}: residual {i} = {:e}, reference {:e}",
                point.residual[i],
                exact[i]
            );
        }
    }
    Ok(())
}

#[test]
fn runtime_accelerations_match_a_double_double_reference() {
    let cases = std::env::var("EOM_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(128);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config.clone());
    let strategy = (
        prop::collection::vec(term(), 1..5),
        prop::collection::vec((shift(), shift(), offset(), offset()), 1..6),
    );
    // EOM_FUZZ_SECONDS: repeat passes of `cases` until that much time has passed.
    let seconds: u64 = std::env::var("EOM_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let start = std::time::Instant::now();
    let result = loop {
        let result = runner.run(&strategy, |(terms, states)| check(&terms, &states));
        if result.is_err() || start.elapsed().as_secs() >= seconds {
            break result;
        }
        // A runner stops at `cases` successes: each pass takes a new one (a new random seed).
        runner = TestRunner::new(config.clone());
    };
    println!(
        "fuzz_evaluation: {} models, {} states checked",
        MODELS.load(Ordering::Relaxed),
        STATES.load(Ordering::Relaxed)
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}
