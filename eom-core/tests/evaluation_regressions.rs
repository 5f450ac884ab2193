//! Regressions of issue 17 ("never a silent wrong number") on how the derived expressions are
//! evaluated by the runtime: each case used to return a plausible but wrong number, a panic or
//! an abort, and must now be right or a named error.

// A failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use eom_core::bridge::RuntimeModel;

const QUARTIC: &str = "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), \
                       potential = k / 4.0 * (x - a).powi(4)";

/// `m ẍ = −k (x − a)³` at `x = a + d`, where `x − a` is exact (d a power of two, a an integer
/// far below 2⁵³·d): the forcing evaluated from monomials of size `k a³` lost every digit.
#[test]
fn a_shifted_quartic_spring_gives_accurate_accelerations() {
    let model = RuntimeModel::new(QUARTIC, &["m", "k", "a"]).unwrap();
    for a in [1e3, 1e5, 1e7] {
        let d = 1.0 / 128.0;
        let nonlinear = model.nonlinear(&[1.0, 1.0, a]).unwrap();
        let acc = nonlinear.accelerations(0.0, &[a + d], &[0.0], &[]).unwrap();
        let exact = -d * d * d;
        assert!(
            ((acc[0] - exact) / exact).abs() < 1e-14,
            "a = {a}: {} instead of {exact}",
            acc[0]
        );
        // The stiffness there, 3 k (x − a)², is what Newton's method steps with.
        let point = nonlinear.linearize_at(&[a + d], &[]).unwrap();
        let k = point.model.stiffness()[(0, 0)];
        assert!(
            ((k - 3.0 * d * d) / (3.0 * d * d)).abs() < 1e-14,
            "a = {a}: K = {k}"
        );
        assert!(((point.residual[0] - exact) / exact).abs() < 1e-14);
    }
}

/// The residual force Newton's method drives to zero, beside the equilibrium x = a of a shifted
/// stiffening spring.
#[test]
fn the_residual_of_a_shifted_stiff_spring_is_accurate() {
    let text = "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), \
                potential = k / 2.0 * (x - a).powi(2) + k / 4.0 * (x - a).powi(4), \
                equilibrium(solve(x = a + 0.5))";
    let model = RuntimeModel::new(text, &["m", "k", "a"]).unwrap();
    let a = 1e6;
    let nonlinear = model.nonlinear(&[1.0, 1.0, a]).unwrap();
    // f = −k (x − a) − k (x − a)³ at x = a + 2⁻¹⁰: exactly representable steps.
    let d = 1.0 / 1024.0;
    let point = nonlinear.linearize_at(&[a + d], &[]).unwrap();
    let exact = -d - d * d * d;
    assert!(
        ((point.residual[0] - exact) / exact).abs() < 1e-14,
        "{}",
        point.residual[0]
    );
}
