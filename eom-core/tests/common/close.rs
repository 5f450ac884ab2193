//! The comparisons of the test suites, one set for both test trees (eom-core's and the facade's,
//! which includes this file): predicates `within*` for use inside conditions, and asserting
//! `close*` forms that name what was compared and print both values in full.
#![allow(dead_code)]

use nalgebra::{Complex, DMatrix};

/// `|found − expected| ≤ tol`.
pub fn within(found: f64, expected: f64, tol: f64) -> bool {
    (found - expected).abs() <= tol
}

/// `|found − expected| ≤ tol · |expected|` for complex values (an exactly zero `expected` is
/// compared against the smallest normal number instead).
pub fn within_relative(found: Complex<f64>, expected: Complex<f64>, tol: f64) -> bool {
    (found - expected).norm() <= tol * expected.norm().max(f64::MIN_POSITIVE)
}

/// Asserts `|found − expected| ≤ tol`, naming `what`.
pub fn close(found: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        within(found, expected, tol),
        "{what}: found {found:.16e}, expected {expected:.16e} (tolerance {tol:e})"
    );
}

/// Asserts `|found − expected| ≤ tol · |expected|`, naming `what`.
pub fn close_relative(found: f64, expected: f64, tol: f64, what: &str) {
    close(
        found,
        expected,
        tol * expected.abs().max(f64::MIN_POSITIVE),
        what,
    );
}

/// Asserts that two matrices have the same shape and agree entry by entry within `tol`.
pub fn close_matrix(found: &DMatrix<f64>, expected: &DMatrix<f64>, tol: f64, what: &str) {
    assert_eq!(found.shape(), expected.shape(), "{what}: shape");
    for i in 0..found.nrows() {
        for j in 0..found.ncols() {
            close(
                found[(i, j)],
                expected[(i, j)],
                tol,
                &format!("{what}[{i},{j}]"),
            );
        }
    }
}

/// Asserts that two complex matrices have the same shape and that their largest entrywise gap
/// `|found_ij − expected_ij|` is at most `tol`.
pub fn close_complex_matrix(
    found: &DMatrix<Complex<f64>>,
    expected: &DMatrix<Complex<f64>>,
    tol: f64,
    what: &str,
) {
    assert_eq!(found.shape(), expected.shape(), "{what}: shape");
    let gap = (found - expected)
        .iter()
        .fold(0.0_f64, |m, z| m.max(z.norm()));
    assert!(gap <= tol, "{what}: largest gap {gap:e} > {tol:e}");
}
