//! Criterion benchmarks of the response solvers: Dormand–Prince on the damped 3-DOF chain,
//! modal exact stepping of a 100-DOF chain, and the FRF of a 50-DOF chain (direct and modal).
//! The side-by-side comparison with SciPy is `scripts/bench_response.py`.

// A benchmark binary has no caller to hand an error to: a failed setup aborts it.
#![allow(clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use eom::nalgebra::{DMatrix, DVector};
use eom::{DormandPrince, FrfKind, LinearModel, frf_direct};
use eom::{Hold, ModalStepper, ModalSuperposition};
use std::hint::black_box;

fn chain(n: usize) -> LinearModel {
    let m = DMatrix::identity(n, n);
    let k = DMatrix::from_fn(n, n, |i, j| match (i, j) {
        _ if i == j && i + 1 < n => 2.0,
        _ if i == j => 1.0,
        _ if i.abs_diff(j) == 1 => -1.0,
        _ => 0.0,
    });
    let c = &m * 0.01 + &k * 0.01;
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    LinearModel::builder(m, k)
        .damping(c)
        .input_matrix(b)
        .build()
        .expect("valid chain")
}

fn benches(c: &mut Criterion) {
    let m = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 2.0]));
    let k = DMatrix::from_row_slice(3, 3, &[2.0, -1.0, 0.0, -1.0, 3.0, -2.0, 0.0, -2.0, 2.0]);
    let damping = &m * 0.05 + &k * 0.02;
    let model = LinearModel::builder(m, k)
        .damping(damping)
        .build()
        .expect("valid chain");
    let a = model.state_space().expect("state space").a().clone();
    let solver = DormandPrince::new().rtol(1e-8).atol(1e-10);
    c.bench_function("dopri_chain3_rtol1e-8_10s", |bench| {
        bench.iter(|| {
            solver
                .solve(
                    |_t, x, dx| {
                        for (i, d) in dx.iter_mut().enumerate() {
                            *d = (0..6).map(|j| a[(i, j)] * x[j]).sum();
                        }
                    },
                    0.0,
                    black_box(&[1.0, 2.0, 3.0, 0.0, 0.0, 0.0]),
                    10.0,
                    &[],
                )
                .expect("integrates")
        })
    });

    let chain100 = chain(100);
    let mut stepper = ModalStepper::new(&chain100, 0.01, Hold::Zero).expect("diagonalizable");
    c.bench_function("modal_step_chain100_1000_steps", |bench| {
        bench.iter(|| {
            for k in 0..1000 {
                let u = [k as f64 * 1e-3];
                stepper.advance(black_box(&u), &u).expect("one input");
            }
        })
    });

    let chain50 = chain(50);
    let omegas: Vec<f64> = (0..100).map(|i| 0.01 + 0.02 * i as f64).collect();
    c.bench_function("frf_direct_chain50_100_freqs", |bench| {
        bench.iter(|| frf_direct(&chain50, black_box(&omegas), FrfKind::Receptance).expect("frf"))
    });
    let modes = ModalSuperposition::new(&chain50).expect("proportional");
    c.bench_function("frf_modal_chain50_100_freqs", |bench| {
        bench.iter(|| {
            modes
                .frequency_response(black_box(&omegas), FrfKind::Receptance)
                .expect("frf")
        })
    });
}

criterion_group!(response, benches);
criterion_main!(response);
