//! A mass matrix kept by its nonzero entries reads back whole: the accelerations' tape holds
//! M(q)'s upper triangle row by row, with zeros where the derivation kept no entry.

use eom_core::bridge::RuntimeModel;

/// A coupled M read back through the accelerations' tape is the Hessian of T in the
/// velocities: T = m/2 (ȧ² + ḃ² + ċ²) + m/4 ȧḃ + m/8 ḃċ gives
/// M = [[m, m/4, 0], [m/4, m, m/8], [0, m/8, m]]; with m = 2 the diagonal is 2 and the
/// couplings 0.5 and 0.25.
#[test]
fn a_coupled_mass_matrix_reads_back_through_the_accelerations() {
    let model = RuntimeModel::new(
        "coordinates(a, b, c), kinetic = m / 2.0 * (dot(a).powi(2) + dot(b).powi(2) + dot(c).powi(2)) + m / 4.0 * dot(a) * dot(b) + m / 8.0 * dot(b) * dot(c), potential = k / 2.0 * (a.powi(2) + b.powi(2) + c.powi(2))",
        &["m", "k"],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mass = model
        .nonlinear(&[2.0, 3.0])
        .and_then(|nl| nl.mass_matrix_at(&[0.1, 0.2, 0.3]))
        .unwrap_or_else(|e| panic!("{e}"));
    let expected = [[2.0, 0.5, 0.0], [0.5, 2.0, 0.25], [0.0, 0.25, 2.0]];
    for (i, row) in expected.iter().enumerate() {
        for (j, &want) in row.iter().enumerate() {
            assert!(
                (mass[(i, j)] - want).abs() <= 1e-15,
                "M[{i}][{j}] = {}, expected {want}",
                mass[(i, j)]
            );
        }
    }
}
