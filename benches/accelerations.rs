//! `accelerations` of the N-link pendulums (N = 2, 4, 8; scripts/gen_pendulum.py generates their
//! declarations into benches/common/pendulums.rs) against a hand-written Rust implementation of
//! the same equations. Group `accelerations`, functions:
//!   `eom/N`          `#[eom::lagrangian]`'s `accelerations(t, q, q̇, u)` (checks the inputs,
//!                    evaluates M(q) and f, Cholesky with LU fallback, returns a DVector);
//!   `hand/N`         the closed form M_ij = m l² (N − max(i,j)) cos(a_i − a_j), f likewise,
//!                    `sin_cos` of each difference once, in-place Cholesky on `[f64; N*N]`,
//!                    returning a DVector;
//!   `hand_sincos/N`  the same with `sin_cos(a_i)` once per angle and the angle-difference
//!                    identities (N trigonometric calls instead of N(N+1)/2).
//! Before timing, eom and both hand-written versions are asserted to agree within 1e-12
//! (relative, max-norm) at random states.
//!
//! ```text
//! CARGO_TARGET_DIR=/work/target-accel cargo bench --bench accelerations
//! ```

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use eom::Lagrangian;
use std::hint::black_box;
use std::time::Duration;

include!("common/pendulums.rs");

include!("common/hand.rs");
// ---------------------------------------------------------------------------------------------

const M: f64 = 1.25;
const L: f64 = 0.75;
const G: f64 = 9.81;

fn case<P: Lagrangian, const N: usize, const NN: usize>(c: &mut Criterion, model: &P) {
    // Equal work: the three agree at random states (checked once, outside the measurement).
    for seed in 0..16 {
        let (q, dq) = random_state(N, 0x5EED + seed);
        let eom = match model.accelerations(0.0, &q, &dq, &[]) {
            Ok(a) => a,
            Err(e) => panic!("eom accelerations failed: {e}"),
        };
        for trig in [Trig::Differences, Trig::AngleSums] {
            let hand = hand_accelerations::<N, NN>(trig, M, L, G, &q, &dq);
            let r = relative_difference(eom.as_slice(), hand.as_slice());
            assert!(
                r <= 1e-12,
                "N = {N}, {trig:?}, seed {seed}: relative difference {r:e}"
            );
        }
    }
    let (q, dq) = random_state(N, 0x5EED);
    let mut group = c.benchmark_group("accelerations");
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    group.bench_function(BenchmarkId::new("eom", N), |b| {
        b.iter(|| {
            black_box(model).accelerations(
                black_box(0.0),
                black_box(&q),
                black_box(&dq),
                black_box(&[]),
            )
        })
    });
    group.bench_function(BenchmarkId::new("hand", N), |b| {
        b.iter(|| {
            hand_accelerations::<N, NN>(
                Trig::Differences,
                black_box(M),
                black_box(L),
                black_box(G),
                black_box(&q),
                black_box(&dq),
            )
        })
    });
    group.bench_function(BenchmarkId::new("hand_sincos", N), |b| {
        b.iter(|| {
            hand_accelerations::<N, NN>(
                Trig::AngleSums,
                black_box(M),
                black_box(L),
                black_box(G),
                black_box(&q),
                black_box(&dq),
            )
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    case::<_, 2, 4>(c, &Pendulum2 { m: M, l: L, g: G });
    case::<_, 4, 16>(c, &Pendulum4 { m: M, l: L, g: G });
    case::<_, 8, 64>(c, &Pendulum8 { m: M, l: L, g: G });
}

criterion_group!(accelerations, benches);
criterion_main!(accelerations);
