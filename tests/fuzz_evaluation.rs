//! The generated code's evaluation against a high-precision reference (issue 17): a fixed
//! family of `#[lagrangian]` models (shifted polynomial and trigonometric potentials,
//! `eom-core/tests/common/shifted.rs`) with random coefficients, shifts from 1 to 1e7 and states
//! beside them. Accelerations and forcing must be within a few ulps of the size of the factored
//! terms of a double-double reference, and bit-identical to the runtime's on the same text.
//!
//! `cargo test --test fuzz_evaluation` runs a short pass; `EOM_FUZZ_CASES=1000000 cargo test
//! --release --test fuzz_evaluation -- --nocapture` a long one, printing the states checked;
//! `EOM_FUZZ_SECONDS=600` repeats passes for ten minutes.

#[allow(unused_imports)]
mod common;

use common::shifted::{Shape, Term, reference, within_rounding};
use eom::{Lagrangian, RuntimeModel};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

macro_rules! model {
    ($name:ident, $text:ident, [$($field:ident),*], $($attr:tt)*) => {
        #[eom::lagrangian($($attr)*)]
        #[derive(Debug, Clone, Copy)]
        struct $name { $($field: f64),* }
        const $text: &str = stringify!($($attr)*);
    };
}

model!(
    Shifted,
    SHIFTED,
    [a, b, k1, k2, k3, k4, k5],
    coordinates(x, y),
    kinetic = 0.5 * (dot(x).powi(2) + dot(y).powi(2)),
    potential = k1 * (x - a).powi(4)
        + k2 * (x - a).powi(3) * (y - b)
        + k3 * (x - a).powi(2) * (y - b).powi(2)
        + k4 * (x - a).cos() * (y - b).powi(2)
        + k5 * (x - a).sin(),
    equilibrium(x = a, y = b),
);

/// The potential of [`Shifted`] as terms, for the reference.
fn terms(k: [f64; 5]) -> Vec<Term> {
    let term = |value: f64, p, r, shape| Term {
        coefficient: "k".to_string(),
        value,
        p,
        r,
        shape,
    };
    vec![
        term(k[0], 4, 0, Shape::One),
        term(k[1], 3, 1, Shape::One),
        term(k[2], 2, 2, Shape::One),
        term(k[3], 0, 2, Shape::Cos),
        term(k[4], 0, 0, Shape::Sin),
    ]
}

fn magnitude(low: i32, high: i32) -> impl Strategy<Value = f64> {
    (low..high, -1.0f64..1.0).prop_map(|(e, m)| m * 10f64.powi(e))
}

#[test]
fn generated_accelerations_match_a_double_double_reference() {
    let cases = std::env::var("EOM_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256);
    let runtime = RuntimeModel::new(SHIFTED, &["a", "b", "k1", "k2", "k3", "k4", "k5"])
        .unwrap_or_else(|e| panic!("{e}"));
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config.clone());
    let strategy = (
        prop::array::uniform5(magnitude(-2, 3)),
        magnitude(0, 8),
        magnitude(0, 8),
        magnitude(-6, 1),
        magnitude(-6, 1),
    );
    let checked = std::sync::atomic::AtomicU64::new(0);
    // EOM_FUZZ_SECONDS: repeat passes of `cases` until that much time has passed.
    let seconds: u64 = std::env::var("EOM_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let start = std::time::Instant::now();
    let mut result = Ok(());
    while result.is_ok() {
        result = runner.run(&strategy, |(k, a, b, dx, dy)| {
        let model = Shifted {
            a,
            b,
            k1: k[0],
            k2: k[1],
            k3: k[2],
            k4: k[3],
            k5: k[4],
        };
        let (x, y) = (a + dx, b + dy);
        let (exact, size) = reference(&terms(k), a, b, x, y);
        let acc = model
            .accelerations(0.0, &[x, y], &[0.0, 0.0], &[])
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let f = model
            .forcing_at(0.0, &[x, y], &[0.0, 0.0], &[])
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let nonlinear = runtime
            .nonlinear(&model.parameter_values())
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let same = nonlinear
            .accelerations(0.0, &[x, y], &[0.0, 0.0], &[])
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        for i in 0..2 {
            prop_assert!(
                within_rounding(acc[i], exact[i], size[i]) && within_rounding(f[i], exact[i], size[i]),
                "{model:?} at x = {x:e}, y = {y:e}: acceleration {i} = {:e}, forcing {:e}, reference {:e} (terms of size {:e})",
                acc[i],
                f[i],
                exact[i],
                size[i]
            );
            prop_assert_eq!(acc[i].to_bits(), same[i].to_bits());
        }
        checked.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Ok(())
    });
        if start.elapsed().as_secs() >= seconds {
            break;
        }
        // A runner stops at `cases` successes: each pass takes a new one (a new random seed).
        runner = TestRunner::new(config.clone());
    }
    println!(
        "fuzz_evaluation (generated): {} states checked",
        checked.load(std::sync::atomic::Ordering::Relaxed)
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}
