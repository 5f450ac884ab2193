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

// ---------------------------------------------------------------------------------------------
// The hand-written reference (the same text in benches/accelerations.rs and
// examples/accelerations_timing.rs). Equal masses m and links l, 0-based i, j:
//   M_ij = m l² (N − max(i,j)) cos(a_i − a_j)
//   f_i  = −Σ_j m l² (N − max(i,j)) sin(a_i − a_j) ȧ_j² − m g l (N − i) sin a_i
// and M q̈ = f solved by an in-place Cholesky on a stack array (the algorithm of
// eom-core's `solve_mass`, without its LU fallback: M is positive definite here).

/// Which trigonometry the hand-written version uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trig {
    /// `sin_cos(a_i − a_j)` once per pair i > j, `sin a_i` once per angle: N(N−1)/2 + N calls.
    Differences,
    /// `sin_cos(a_i)` once per angle, then cos(a_i − a_j) = c_i c_j + s_i s_j and
    /// sin(a_i − a_j) = s_i c_j − c_i s_j: N calls.
    AngleSums,
}

/// q̈ of the N-link pendulum (`NN` = N·N, the stack matrix's length).
#[inline]
pub fn hand_accelerations<const N: usize, const NN: usize>(
    trig: Trig,
    m: f64,
    l: f64,
    g: f64,
    q: &[f64],
    dq: &[f64],
) -> eom::nalgebra::DVector<f64> {
    assert!(NN == N * N && q.len() == N && dq.len() == N, "dimensions");
    let ml2 = m * l * l;
    let mgl = m * g * l;
    let mut mass = [0.0f64; NN]; // row-major; only the lower triangle is used
    let mut rhs = [0.0f64; N];
    let mut w2 = [0.0f64; N];
    let mut s = [0.0f64; N];
    let mut c = [0.0f64; N];
    for i in 0..N {
        w2[i] = dq[i] * dq[i];
        let weight = (N - i) as f64;
        mass[i * N + i] = ml2 * weight;
        match trig {
            Trig::Differences => s[i] = q[i].sin(),
            Trig::AngleSums => (s[i], c[i]) = q[i].sin_cos(),
        }
        rhs[i] = -mgl * weight * s[i];
    }
    for i in 1..N {
        let w = ml2 * (N - i) as f64; // max(i, j) = i for j < i
        for j in 0..i {
            let (sij, cij) = match trig {
                Trig::Differences => (q[i] - q[j]).sin_cos(),
                Trig::AngleSums => (s[i] * c[j] - c[i] * s[j], c[i] * c[j] + s[i] * s[j]),
            };
            mass[i * N + j] = w * cij;
            let ws = w * sij;
            rhs[i] -= ws * w2[j]; // sin(a_i − a_j)
            rhs[j] += ws * w2[i]; // sin(a_j − a_i) = −sin(a_i − a_j)
        }
    }
    // Cholesky M = L Lᵀ in place (lower triangle).
    for j in 0..N {
        let mut d = mass[j * N + j];
        for k in 0..j {
            d -= mass[j * N + k] * mass[j * N + k];
        }
        let d = d.sqrt();
        mass[j * N + j] = d;
        for i in (j + 1)..N {
            let mut sum = mass[i * N + j];
            for k in 0..j {
                sum -= mass[i * N + k] * mass[j * N + k];
            }
            mass[i * N + j] = sum / d;
        }
    }
    // L y = f, then Lᵀ x = y.
    for i in 0..N {
        let mut sum = rhs[i];
        for k in 0..i {
            sum -= mass[i * N + k] * rhs[k];
        }
        rhs[i] = sum / mass[i * N + i];
    }
    for i in (0..N).rev() {
        let mut sum = rhs[i];
        for k in (i + 1)..N {
            sum -= mass[k * N + i] * rhs[k];
        }
        rhs[i] = sum / mass[i * N + i];
    }
    eom::nalgebra::DVector::from_column_slice(&rhs)
}

/// A reproducible random state (SplitMix64): q ∈ [−π, π), q̇ ∈ [−2, 2).
pub fn random_state(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut x = seed;
    let mut next = move || {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let q = (0..n)
        .map(|_| std::f64::consts::PI * (2.0 * next() - 1.0))
        .collect();
    let dq = (0..n).map(|_| 2.0 * (2.0 * next() - 1.0)).collect();
    (q, dq)
}

/// max_k |a_k − b_k| / max_k |b_k|.
pub fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    diff / scale
}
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
