//! `LinearModel` validation of large banded models: the verdict and the error of the
//! positive-definiteness check do not depend on the structure-following route it takes (the
//! envelope Cholesky for a band, the dense one otherwise). Expected pivots come from an
//! independent construction, `M = L D Lᵀ` with a unit lower bidiagonal L: its Cholesky pivots
//! are exactly the entries of D.

use eom_core::Error;
use eom_core::numeric::LinearModel;
use nalgebra::DMatrix;
use proptest::prelude::*;

/// `L D Lᵀ`, `L` unit lower bidiagonal with subdiagonal `sub` (cycled).
fn ldlt(d: &[f64], sub: &[f64]) -> DMatrix<f64> {
    let n = d.len();
    let mut l = DMatrix::<f64>::identity(n, n);
    for i in 1..n {
        l[(i, i - 1)] = sub[i % sub.len()];
    }
    let dm = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(d));
    let m = &l * dm * l.transpose();
    // Exactly symmetric (the product rounds both triangles alike, but say so).
    (&m + m.transpose()) * 0.5
}

fn names(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("x{i}")).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// A tridiagonal M whose D has a non-positive entry at `bad`: the error names coordinate
    /// `bad` and reports D's entry there as the pivot; without it the model is valid.
    #[test]
    fn a_banded_mass_matrix_fails_at_the_coordinate_of_its_pivot(
        n in 64usize..400,
        d in proptest::collection::vec(0.5f64..4.0, 1..16),
        sub in proptest::collection::vec(-0.9f64..0.9, 1..16),
        bad in 0usize..400,
        bad_pivot in prop_oneof![Just(0.0f64), -3.0f64..-0.01],
    ) {
        let mut pivots: Vec<f64> = (0..n).map(|i| d[i % d.len()]).collect();
        let k = DMatrix::<f64>::identity(n, n);
        let valid = LinearModel::new(ldlt(&pivots, &sub), k.clone());
        prop_assert!(valid.is_ok(), "{valid:?}");
        let bad = bad % n;
        pivots[bad] = bad_pivot;
        let err = LinearModel::builder(ldlt(&pivots, &sub), k)
            .coordinates(names(n))
            .build();
        match err {
            Err(Error::NotPositiveDefinite { matrix, coordinate, pivot }) => {
                prop_assert_eq!(matrix, "mass");
                prop_assert_eq!(coordinate, format!("x{bad}"));
                let scale = pivots.iter().fold(0.0f64, |m, p| m.max(p.abs())) * 4.0;
                prop_assert!((pivot - bad_pivot).abs() <= 1e-12 * scale, "{pivot} vs {bad_pivot}");
            }
            other => prop_assert!(false, "{other:?}"),
        }
    }
}

/// The free-free chain's mass-like matrix `tridiag(−1, 2, −1)` with 1 at both ends is singular
/// (its null vector is the rigid-body mode): its LDLᵀ pivots are 1, 1, …, 1 and then exactly 0,
/// so the error names the last coordinate with the pivot 0.
#[test]
fn singular_chain_mass_reports_the_textbook_pivot() {
    let n = 300;
    let mut m = DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        m[(i, i)] = if i == 0 || i + 1 == n { 1.0 } else { 2.0 };
        if i + 1 < n {
            m[(i, i + 1)] = -1.0;
            m[(i + 1, i)] = -1.0;
        }
    }
    let err = LinearModel::builder(m, DMatrix::identity(n, n))
        .coordinates(names(n))
        .build();
    match err {
        Err(Error::NotPositiveDefinite {
            coordinate, pivot, ..
        }) => {
            assert_eq!(coordinate, format!("x{}", n - 1));
            assert_eq!(pivot.to_bits(), 0.0f64.to_bits());
        }
        other => panic!("{other:?}"),
    }
}
