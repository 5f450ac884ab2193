//! Errors found in what was derived from a long expression point at the user's own term inside
//! it (at run time: its line and column), not at the whole expression or the attribute.

use eom_core::bridge::RuntimeModel;

/// The message of the error `RuntimeModel::new` gives for `attribute`.
fn message(attribute: &str, parameters: &[&str]) -> String {
    match RuntimeModel::new(attribute, parameters) {
        Ok(_) => panic!("expected an error for {attribute}"),
        Err(e) => e.to_string(),
    }
}

/// "line 1, column c" of the first occurrence of `term` in a one-line `attribute`.
fn location_of(attribute: &str, term: &str) -> String {
    let column = attribute
        .find(term)
        .unwrap_or_else(|| panic!("{term} is not in {attribute}"))
        + 1;
    format!("line 1, column {column}")
}

#[test]
fn a_kinetic_energy_beyond_quadratic_points_at_the_term() {
    let attribute = "coordinates(x, y), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)) + m * l * x.cos() * dot(x) * dot(y) + a * (1.0 + y.sin().powi(2)) * dot(y).powi(4), potential = k / 2.0 * (x.powi(2) + y.powi(2))";
    let msg = message(attribute, &["m", "l", "a", "k"]);
    assert!(msg.contains("at most quadratic in the velocities"), "{msg}");
    // The fourth power of dot(y), not the kinetic energy's first token.
    assert!(
        msg.contains(&location_of(attribute, "dot(y).powi(4)")),
        "{msg}"
    );
}

#[test]
fn an_overflow_in_a_derivative_points_at_the_term() {
    // (3x)^80 has an exact coefficient 3^80 < 2^127; its derivatives' 80·3^80 do not fit.
    let attribute = "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k / 2.0 * x.powi(2) + k * x.cos() * (1.0 + x.sin()) + k * (3.0 * x).powi(80)";
    let msg = message(attribute, &["m", "k"]);
    assert!(msg.contains("undefined value"), "{msg}");
    assert!(msg.contains("overflowed"), "{msg}");
    assert!(
        msg.contains(&location_of(attribute, "(3.0 * x).powi(80)")),
        "{msg}"
    );
}

#[test]
fn an_undefined_value_at_the_equilibrium_points_at_the_term() {
    // ln(x + 1) has no value at x = −1, where the model is linearized.
    let attribute = "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k / 2.0 * (x + 1.0).powi(2) + k * (x + 1.0).powi(3) * (x + 1.0).ln(), equilibrium(x = -1.0)";
    let msg = message(attribute, &["m", "k"]);
    assert!(msg.contains("undefined value"), "{msg}");
    assert!(
        msg.contains(&location_of(attribute, "(x + 1.0).ln()")),
        "{msg}"
    );
}
