//! The shift-invert Krylov–Schur eigensolver against the full dense solve of the state matrix.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::Complex;
use std::time::Instant;

mod common;

use common::rotors::{Rng, chain_rotor};

#[test]
fn nearest_eigenvalues_equal_the_dense_ones() {
    let mut rng = Rng(7);
    let model = chain_rotor(25, 30.0, &mut rng);
    let t = Instant::now();
    let dense = model.complex_modes().unwrap();
    let dense_time = t.elapsed();
    for shift in [
        Complex::new(0.0, 0.0),
        Complex::new(0.0, 40.0),
        Complex::new(-1.0, 10.0),
    ] {
        let t = Instant::now();
        let near = model.eigenvalues_near(shift, 16).unwrap();
        let near_time = t.elapsed();
        eprintln!("shift {shift}: dense {dense_time:?}, nearest {near_time:?}");
        let mut reference: Vec<Complex<f64>> = dense.eigenvalues().iter().copied().collect();
        reference.sort_by(|a, b| (a - shift).norm().total_cmp(&(b - shift).norm()));
        for (k, l) in near.eigenvalues().iter().enumerate() {
            let nearest = reference
                .iter()
                .map(|r| (r - l).norm() / r.norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest <= 1e-10, "shift {shift}, λ{k} = {l}: {nearest:e}");
            assert!(
                near.backward_errors()[k] < 1e-12,
                "{}",
                near.backward_errors()[k]
            );
        }
        // They are the 16 nearest.
        let farthest = (near.eigenvalues()[15] - shift).norm();
        assert!(farthest <= (reference[15] - shift).norm() * (1.0 + 1e-9));
    }
}
