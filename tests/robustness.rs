//! The runtime entry point on hostile input: deep nesting, huge sums, extreme literals, symbolic
//! division by zero. Each gives a result or a named error — never a panic or a stack overflow.

use eom::{Error, RuntimeModel};

fn derive(attribute: &str) -> Result<RuntimeModel, Error> {
    RuntimeModel::new(attribute, &["m", "k"])
}

fn message(r: Result<RuntimeModel, Error>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn expressions_nested_ten_thousand_deep() {
    // k/2 x² written as x·(x·(…)) would be a polynomial of degree 10 000; a sum nested to the
    // right 10 000 deep is (10 000 k/2) x².
    let n = 10_000;
    let nested = format!(
        "{}0.0{}",
        "(k / 2.0 * x.powi(2) + ".repeat(n),
        ")".repeat(n)
    );
    let model = derive(&format!(
        "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = {nested}"
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(model.symbolic().stiffness(), &[["10000*k"]]);
    let sin_nest = format!("{}x{}", "sin(".repeat(n), ")".repeat(n));
    let model = derive(&format!(
        "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), generalized_force(x = k * {sin_nest})"
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    // d/dx sin∘…∘sin at 0 is 1: the generalized force −k·(that) is a stiffness of −k.
    let lin = model
        .linearize(&[1.0, 3.0])
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        (lin.stiffness()[(0, 0)] + 3.0).abs() < 1e-12,
        "{}",
        lin.stiffness()
    );
}

#[test]
fn a_sum_of_a_hundred_thousand_terms() {
    let terms: Vec<String> = (0..100_000)
        .map(|i| format!("k * (x - {}.0).powi(2) / 200000.0", i % 7))
        .collect();
    let model = derive(&format!(
        "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = {}, equilibrium(x = {})",
        terms.join(" + "),
        // The minimum of Σ (x − c_i)² is the mean of the c_i.
        {
            let sum: u64 = (0..100_000u64).map(|i| i % 7).sum();
            format!("{sum}.0 / 100000.0")
        }
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(model.symbolic().stiffness(), &[["k"]]);
    assert!(model.linearize(&[1.0, 2.0]).is_ok());
}

#[test]
fn huge_and_tiny_literals_are_named_errors_or_exact() {
    for literal in [
        "1e300",
        "1e-300",
        "123456789012345678901234567890123456789012.5",
    ] {
        let msg = message(derive(&format!(
            "coordinates(x), kinetic = m * dot(x).powi(2) * {literal}"
        )));
        assert!(
            msg.contains("cannot be represented exactly") && msg.contains(literal),
            "{literal}: {msg}"
        );
    }
    // Within 128 bits the literal is exact.
    let model = derive("coordinates(x), kinetic = 1e30 * m / 2.0 * dot(x).powi(2), potential = 1e-30 * k / 2.0 * x.powi(2)")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        model.symbolic().mass(),
        &[["1000000000000000000000000000000*m"]]
    );
    assert_eq!(
        model.symbolic().stiffness(),
        &[["k/1000000000000000000000000000000"]]
    );
}

#[test]
fn division_by_a_symbolic_zero_is_an_error() {
    for expr in [
        "k / (x - x)",
        "k * (x - x).powi(-2)",
        "k / (2.0 - 2.0)",
        "(m - m).ln()",
    ] {
        let msg = message(derive(&format!(
            "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = {expr}"
        )));
        assert!(
            msg.contains("division by zero") || msg.contains("logarithm of zero"),
            "{expr}: {msg}"
        );
    }
}

#[test]
fn syntax_errors_are_errors() {
    for attribute in [
        "coordinates(x), kinetic = ",
        "coordinates(x), kinetic = m * (",
        "coordinates(x) kinetic = m",
        "",
        "kinetic = m * dot(x).powi(2)",
        "coordinates(), kinetic = m",
        "coordinates(x), kinetic = m * dot(y)",
        "coordinates(x), kinetic = m * dot(x, x)",
        "coordinates(x), kinetic = m * dot(x).powi(2), equilibrium(y = 1.0)",
    ] {
        let r = derive(attribute);
        assert!(r.is_err(), "{attribute:?} was accepted");
    }
}

#[test]
fn a_power_whose_exponent_is_a_product_with_a_sum_derives() {
    // Found by the fuzz test: the expansion of m·sin(π^(ln π · (m² + 1/2)/k)) recursed without
    // end while it treated the (unexpanded) exponent as something still to expand.
    let text = "coordinates(x), inputs(u), kinetic = m / 2.0 * dot(x).powi(2) * (2.0 + ((PI).powf(x)).sin()), potential = u * x + ((0.5 / 0.5)).powi(1), equilibrium(x = (((m).powi(2) + 0.5) * ((PI).ln() / k)))";
    let model = derive(text).unwrap_or_else(|e| panic!("{e}"));
    let linear = model
        .linearize(&[1.0, 2.0])
        .unwrap_or_else(|e| panic!("{e}"));
    // M = m (2 + sin(π^x)) at x = (m² + 1/2) ln π / k.
    let x = (1.0f64 + 0.5) * std::f64::consts::PI.ln() / 2.0;
    let expected = 2.0 + std::f64::consts::PI.powf(x).sin();
    assert!((linear.mass()[(0, 0)] - expected).abs() <= 1e-12 * expected);
}
