//! The runtime entry point's two readers of the attribute text: the direct reader (the fast
//! path) builds the very arena the general parser (the macro's `syn` path) builds — same
//! nodes, same order, same ids — and each path has its limits of nesting.

use eom_core::bridge::__private::derive_general;
use eom_core::bridge::RuntimeModel;
use eom_core::symbolic::lower::MAX_NESTING;
use eom_core::symbolic::text_parser;

/// The test models of the facade's `tests/models`, as attribute text with their parameters.
const MODELS: [(&[&str], &str); 10] = [
    (
        &["m", "l1", "l2", "g"],
        "coordinates(theta1, theta2), inputs(f),
         kinetic = m / 2.0 * (l1.powi(2) * dot(theta1).powi(2)
             + l1 * l2 * dot(theta1) * dot(theta2) * (theta2 - theta1).cos()
             + l2.powi(2) / 3.0 * dot(theta2).powi(2)),
         potential = m * g * (l1 * (1.0 - theta1.cos()) + l2 / 2.0 * (1.0 - theta2.cos())),
         force(f, along = l1 * theta1.sin() + l2 * theta2.sin()),",
    ),
    (
        &["m", "k"],
        "coordinates(q1, q2, q3),
         kinetic = m / 2.0 * dot(q1).powi(2) + m / 2.0 * dot(q2).powi(2) + 2.0 * m / 2.0 * dot(q3).powi(2),
         potential = k / 2.0 * q1.powi(2) + k / 2.0 * (q2 - q1).powi(2) + 2.0 * k / 2.0 * (q3 - q2).powi(2),",
    ),
    (
        &["i1", "i2", "i3", "k1", "k2"],
        "coordinates(th1, th2, th3),
         kinetic = 0.5 * (i1 * dot(th1).powi(2) + i2 * dot(th2).powi(2) + i3 * dot(th3).powi(2)),
         potential = 0.5 * (k1 * (th2 - th1).powi(2) + k2 * (th3 - th2).powi(2)),",
    ),
    (
        &["m", "omega", "kx", "ky"],
        "coordinates(x, y),
         kinetic = m / 2.0 * ((dot(x) - omega * y).powi(2) + (dot(y) + omega * x).powi(2)),
         potential = kx / 2.0 * x.powi(2) + ky / 2.0 * y.powi(2),",
    ),
    (
        &["m", "l", "g"],
        "coordinates(theta),
         kinetic = m / 2.0 * l.powi(2) * dot(theta).powi(2),
         potential = -m * g * l * theta.cos(),
         equilibrium(theta = PI),",
    ),
    (
        &["m", "k", "g", "c"],
        "coordinates(x), inputs(y),
         kinetic = m / 2.0 * dot(x).powi(2),
         potential = k / 2.0 * (x - y).powi(2) - m * g * x,
         dissipation = c / 2.0 * dot(x).powi(2),
         equilibrium(x = m * g / k),",
    ),
    (
        &["m", "k", "p"],
        "coordinates(q1, q2),
         kinetic = m / 2.0 * (dot(q1).powi(2) + dot(q2).powi(2)),
         potential = k / 2.0 * (q1.powi(2) + q2.powi(2)),
         generalized_force(q1 = p * q2),",
    ),
    (
        &["m", "k", "l0", "g"],
        "coordinates(r, theta),
         kinetic = m / 2.0 * (dot(r).powi(2) + r.powi(2) * dot(theta).powi(2)),
         potential = k / 2.0 * (r - l0).powi(2) - m * g * r * theta.cos(),
         equilibrium(solve(r = 0.1 * l0, theta = 0.3)),",
    ),
    (
        &["mc", "mp", "l", "g"],
        "coordinates(x, theta), inputs(f),
         kinetic = (mc + mp) / 2.0 * dot(x).powi(2)
             + mp * l * dot(x) * dot(theta) * theta.cos()
             + mp / 2.0 * l.powi(2) * dot(theta).powi(2),
         potential = -mp * g * l * theta.cos(),
         force(f, along = x),
         equilibrium(theta = PI),",
    ),
    (
        &["m", "l", "g"],
        "coordinates(a1, a2, a3, a4, a5),
         kinetic = m / 2.0
             * ((l * a1.cos() * dot(a1)).powi(2)
                 + (l * a1.sin() * dot(a1)).powi(2)
                 + (l * a1.cos() * dot(a1) + l * a2.cos() * dot(a2)).powi(2)
                 + (l * a1.sin() * dot(a1) + l * a2.sin() * dot(a2)).powi(2)
                 + (l * a1.cos() * dot(a1) + l * a2.cos() * dot(a2) + l * a3.cos() * dot(a3)).powi(2)
                 + (l * a1.sin() * dot(a1) + l * a2.sin() * dot(a2) + l * a3.sin() * dot(a3)).powi(2)
                 + (l * a1.cos() * dot(a1) + l * a2.cos() * dot(a2) + l * a3.cos() * dot(a3)
                     + l * a4.cos() * dot(a4)).powi(2)
                 + (l * a1.sin() * dot(a1) + l * a2.sin() * dot(a2) + l * a3.sin() * dot(a3)
                     + l * a4.sin() * dot(a4)).powi(2)
                 + (l * a1.cos() * dot(a1) + l * a2.cos() * dot(a2) + l * a3.cos() * dot(a3)
                     + l * a4.cos() * dot(a4) + l * a5.cos() * dot(a5)).powi(2)
                 + (l * a1.sin() * dot(a1) + l * a2.sin() * dot(a2) + l * a3.sin() * dot(a3)
                     + l * a4.sin() * dot(a4) + l * a5.sin() * dot(a5)).powi(2)),
         potential =
             -m * g * l * (5.0 * a1.cos() + 4.0 * a2.cos() + 3.0 * a3.cos() + 2.0 * a4.cos() + a5.cos()),",
    ),
];

/// The runtime's direct reader of the attribute text builds the very arena the general parser
/// (the macro's `syn` path) builds: same nodes, same order, same ids.
fn same_arena_both_ways(parameters: &[&str], text: &str) {
    let params: Vec<String> = parameters.iter().map(|p| p.to_string()).collect();
    let direct = text_parser::derive(text, &params)
        .unwrap_or_else(|| panic!("the direct reader declined {text}"));
    let general = derive_general(text, &params).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(direct.arena().len(), general.arena().len(), "{text}");
    assert!(direct == general, "{text}: the two derivations differ");
}

#[test]
fn direct_reader_builds_the_general_parsers_arena() {
    for (parameters, text) in MODELS {
        same_arena_both_ways(parameters, text);
    }
}

#[test]
fn direct_reader_takes_deep_models_up_to_its_limit_and_no_further() {
    let params = ["m".to_string()];
    // Nested 90 deep in parentheses and calls: read directly, derived on this (test) thread,
    // and identical to the general path.
    let mut potential = "x".to_string();
    for _ in 0..45 {
        potential = format!("(m * {potential}).sin()");
    }
    let text =
        format!("coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = {potential}");
    let direct = text_parser::derive(&text, &params)
        .unwrap_or_else(|| panic!("the direct reader declined a 90-deep model"));
    let general = derive_general(&text, &params).unwrap_or_else(|e| panic!("{e}"));
    assert!(direct == general);
    // Deeper than the reader's limit: left to the general path, which still derives it.
    let deep = format!(
        "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = {}x{}",
        "(".repeat(text_parser::MAX_DEPTH + 1),
        ")".repeat(text_parser::MAX_DEPTH + 1)
    );
    assert!(text_parser::derive(&deep, &params).is_none());
    assert!(RuntimeModel::new(&deep, &["m"]).is_ok());
}

#[test]
fn deeper_than_the_limit_is_an_error_not_an_overflow() {
    let n = MAX_NESTING + 10;
    let nested = format!("{}x{}", "(".repeat(n), ")".repeat(n));
    let msg = match RuntimeModel::new(
        &format!("coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = {nested}"),
        &["m", "k"],
    ) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    };
    assert!(msg.contains("nested deeper than"), "{msg}");
}
