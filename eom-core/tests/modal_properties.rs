//! Property tests of the eigensolvers on random models: residuals, M-orthonormality,
//! biorthonormality and recomposition of the state matrix.

// Index loops mirror the subscripts of the formulas.
#![allow(clippy::needless_range_loop)]

use eom_core::numeric::LinearModel;
use nalgebra::{Complex, DMatrix, DVector};
use proptest::prelude::*;

/// A random SPD matrix `GᵀG/n + shift·I` from entries in [−1, 1].
fn spd(n: usize, entries: &[f64], shift: f64) -> DMatrix<f64> {
    let g = DMatrix::from_fn(n, n, |i, j| entries[(i * n + j) % entries.len()]);
    let mut a = g.transpose() * &g / n as f64;
    for i in 0..n {
        a[(i, i)] += shift;
    }
    a
}

/// An orthogonal matrix from the QR factorization of a random matrix.
fn orthogonal(n: usize, entries: &[f64]) -> DMatrix<f64> {
    let g = DMatrix::from_fn(n, n, |i, j| {
        entries[(i * n + j) % entries.len()] + if i == j { 2.0 } else { 0.0 }
    });
    g.qr().q()
}

fn check_modes(model: &LinearModel) -> Result<(), TestCaseError> {
    let modes = model
        .modes()
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let (m, k) = (model.mass(), model.stiffness());
    let u = modes.mode_shapes();
    let omega2 = DMatrix::from_diagonal(modes.eigenvalues());
    let residual = (k * u - m * u * &omega2).norm() / k.norm().max(f64::MIN_POSITIVE);
    prop_assert!(residual <= 1e-12, "‖KU − MUΩ²‖/‖K‖ = {residual:e}");
    let orthonormality = (u.transpose() * m * u - DMatrix::identity(u.ncols(), u.ncols())).amax();
    prop_assert!(orthonormality <= 1e-12, "‖UᵀMU − I‖ = {orthonormality:e}");
    // Ascending, and the sign rule: first non-negligible component positive.
    for r in 1..modes.len() {
        prop_assert!(modes.eigenvalues()[r] >= modes.eigenvalues()[r - 1]);
    }
    for col in u.column_iter() {
        let big = col.amax();
        let first = col.iter().find(|x| x.abs() > 1e-8 * big);
        prop_assert!(first.is_none_or(|x| *x > 0.0));
    }
    Ok(())
}

/// Builds `K = L Q diag(λ) Qᵀ Lᵀ` with `M = L Lᵀ` (so that the eigenvalues of `K u = ω² M u`
/// are exactly `λ`), checks the modes and compares the eigenvalues with `λ` sorted, to
/// `tolerance · max(|λ|, 1)`.
fn check_known_spectrum(
    m: DMatrix<f64>,
    q: &DMatrix<f64>,
    lambda: &DVector<f64>,
    tolerance: f64,
) -> Result<(), TestCaseError> {
    let l = m
        .clone()
        .cholesky()
        .map(|c| c.l())
        .ok_or_else(|| TestCaseError::fail("M"))?;
    let mut k = &l * q * DMatrix::from_diagonal(lambda) * q.transpose() * l.transpose();
    k = (&k + k.transpose()) * 0.5;
    let model = LinearModel::new(m, k).map_err(|e| TestCaseError::fail(e.to_string()))?;
    check_modes(&model)?;
    let modes = model
        .modes()
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let mut expected: Vec<f64> = lambda.iter().copied().collect();
    expected.sort_by(f64::total_cmp);
    for (found, want) in modes.eigenvalues().iter().zip(expected) {
        prop_assert!(
            (found - want).abs() <= tolerance * want.abs().max(1.0),
            "{found} vs {want}"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_spd_pairs(n in 1usize..=12, entries in prop::collection::vec(-1.0f64..1.0, 144..=288)) {
        let m = spd(n, &entries, 0.5);
        let k = spd(n, &entries[7..], 0.1);
        let model = LinearModel::new(m, k).map_err(|e| TestCaseError::fail(e.to_string()))?;
        check_modes(&model)?;
    }

    #[test]
    fn near_repeated_frequencies(
        n in 2usize..=10,
        entries in prop::collection::vec(-1.0f64..1.0, 100..=200),
        base in 0.5f64..5.0,
        split in prop::sample::select(vec![0.0, 1e-14, 1e-10, 1e-7]),
    ) {
        // K = L Q diag(λ) Qᵀ Lᵀ with M = L Lᵀ: eigenvalues λ exactly, with a cluster
        // {base, base(1 + split), base(1 + 2 split)}.
        let m = spd(n, &entries, 0.5);
        let q = orthogonal(n, &entries[3..]);
        let lambda = DVector::from_fn(n, |i, _| {
            if i < 3 { base * (1.0 + split * i as f64) } else { base + 1.0 + i as f64 }
        });
        check_known_spectrum(m, &q, &lambda, 1e-12)?;
    }

    #[test]
    fn free_free_spring_chains(
        masses in prop::collection::vec(0.1f64..10.0, 2..=15),
        springs in prop::collection::vec(0.1f64..10.0, 14),
    ) {
        let n = masses.len();
        let mut k = DMatrix::zeros(n, n);
        for i in 0..n - 1 {
            let s = springs[i];
            k[(i, i)] += s;
            k[(i + 1, i + 1)] += s;
            k[(i, i + 1)] -= s;
            k[(i + 1, i)] -= s;
        }
        let model = LinearModel::new(DMatrix::from_diagonal(&DVector::from_vec(masses.clone())), k)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        check_modes(&model)?;
        let modes = model.modes().map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(modes.rigid_body_modes(), 1);
        // Snapped to exactly zero by design (RIGID_BODY_TOLERANCE).
        prop_assert_eq!(modes.eigenvalues()[0].to_bits(), 0.0_f64.to_bits());
        // The rigid-body mode is a uniform translation, normalized by the total mass.
        let total: f64 = masses.iter().sum();
        for x in modes.mode_shapes().column(0).iter() {
            prop_assert!((x - 1.0 / total.sqrt()).abs() <= 1e-10);
        }
        // Effective modal masses along the translation sum to the total mass, all in mode 1.
        let meff = modes.effective_modal_masses(&DVector::from_element(n, 1.0))
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!((meff.sum() - total).abs() <= 1e-10 * total);
        prop_assert!((meff[0] - total).abs() <= 1e-10 * total);
        // The reduction removes exactly the rigid-body mode.
        let reduction = model.rigid_body_reduction().map_err(|e| TestCaseError::fail(e.to_string()))?;
        let reduced = reduction.model().modes().map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(reduced.rigid_body_modes(), 0);
        let scale = modes.eigenvalues().amax();
        for r in 0..n - 1 {
            let gap = (reduced.eigenvalues()[r] - modes.eigenvalues()[r + 1]).abs();
            prop_assert!(gap <= 1e-10 * scale, "reduced ω² {r}: gap {gap:e}");
        }
    }

    #[test]
    fn complex_modes_recompose_the_state_matrix(
        n in 1usize..=8,
        entries in prop::collection::vec(-1.0f64..1.0, 64..=128),
        gyro in 0.0f64..2.0,
    ) {
        let m = spd(n, &entries, 0.5);
        let k = spd(n, &entries[5..], 0.2);
        let c = spd(n, &entries[11..], 0.0) * 0.3;
        let g0 = DMatrix::from_fn(n, n, |i, j| entries[(3 * i + 5 * j) % entries.len()]);
        let g = (&g0 - g0.transpose()) * gyro;
        let model = LinearModel::builder(m, k).damping(c).gyroscopic(g).build()
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let ss = model.state_space().map_err(|e| TestCaseError::fail(e.to_string()))?;
        let modes = ss.complex_modes().map_err(|e| TestCaseError::fail(e.to_string()))?;
        let a = ss.a().map(|v| Complex::new(v, 0.0));
        let x = modes.right_eigenvectors();
        let y = modes.left_eigenvectors();
        let lambda = DMatrix::from_diagonal(modes.eigenvalues());
        let size = 2 * n;
        let biorthogonality = (y.transpose() * x - DMatrix::<Complex<f64>>::identity(size, size))
            .iter().fold(0.0_f64, |acc, z| acc.max(z.norm()));
        let kappa = modes.condition_numbers().max();
        prop_assert!(biorthogonality <= 1e-12 * kappa.max(1.0), "‖YᵀX − I‖ = {biorthogonality:e}, κ = {kappa:e}");
        let scale = ss.a().amax();
        let recomposition = (x * &lambda * y.transpose() - &a)
            .iter().fold(0.0_f64, |acc, z| acc.max(z.norm())) / scale;
        prop_assert!(recomposition <= 1e-12 * kappa.max(1.0), "‖XΛYᵀ − A‖/‖A‖ = {recomposition:e}, κ = {kappa:e}");
        // Ordering: ascending |λ|; pairs adjacent with the positive imaginary part first.
        let w = modes.natural_frequencies();
        for r in 1..size {
            prop_assert!(w[r] >= w[r - 1]);
        }
        let mut r = 0;
        while r < size {
            let l = modes.eigenvalues()[r];
            if l.im != 0.0 {
                prop_assert!(l.im > 0.0);
                prop_assert_eq!(modes.eigenvalues()[r + 1], l.conj());
                r += 2;
            } else {
                r += 1;
            }
        }
    }
}

/// `n` pseudo-random entries in [−1, 1) from a seed (an LCG; the large cases below would need
/// proptest vectors of tens of thousands of entries).
fn entries_from_seed(seed: u64, n: usize) -> Vec<f64> {
    let mut state = seed | 1;
    (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64) / ((1u64 << 52) as f64) - 1.0
        })
        .collect()
}

// Sizes above the divide-and-conquer leaf (32 rows): these exercise the merges, the secular
// equation and both kinds of deflation of eom's tridiagonal eigensolver.
proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn random_spd_pairs_above_the_leaf_size(n in 49usize..=160, seed in any::<u64>()) {
        let entries = entries_from_seed(seed, 2 * n * n);
        let m = spd(n, &entries[..n * n], 0.5);
        let k = spd(n, &entries[n * n..], 0.1);
        let model = LinearModel::new(m, k).map_err(|e| TestCaseError::fail(e.to_string()))?;
        check_modes(&model)?;
    }

    #[test]
    fn clustered_spectra_above_the_leaf_size(
        n in 60usize..=130,
        seed in any::<u64>(),
        cluster in 2usize..=7,
        split in prop::sample::select(vec![0.0, 1e-14, 1e-10, 1e-7]),
    ) {
        // K = L Q diag(λ) Qᵀ Lᵀ with M = L Lᵀ and λ in clusters of `cluster` members
        // {b, b(1 + split), b(1 + 2 split), …}: heavy deflation by equal values.
        let entries = entries_from_seed(seed, 2 * n * n);
        let m = spd(n, &entries[..n * n], 0.5);
        let q = orthogonal(n, &entries[n * n..]);
        let lambda = DVector::from_fn(n, |i, _| {
            let base = 1.0 + (i / cluster) as f64;
            base * (1.0 + split * (i % cluster) as f64)
        });
        check_known_spectrum(m, &q, &lambda, 1e-11)?;
    }

    #[test]
    fn free_free_chains_above_the_leaf_size(n in 49usize..=220, seed in any::<u64>()) {
        // Diagonal M: the reduced stiffness is tridiagonal and goes to the divide and conquer
        // without the Householder reduction.
        let entries = entries_from_seed(seed, 2 * n);
        let masses: Vec<f64> = entries[..n].iter().map(|x| 1.0 + 0.9 * x).collect();
        let mut k = DMatrix::zeros(n, n);
        for i in 0..n - 1 {
            let s = 1.0 + 0.9 * entries[n + i];
            k[(i, i)] += s;
            k[(i + 1, i + 1)] += s;
            k[(i, i + 1)] -= s;
            k[(i + 1, i)] -= s;
        }
        let model = LinearModel::new(DMatrix::from_diagonal(&DVector::from_vec(masses)), k)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        check_modes(&model)?;
        let modes = model.modes().map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(modes.rigid_body_modes(), 1);
    }
}
