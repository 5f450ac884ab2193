//! Criterion benchmarks of the eigensolvers: the generalized symmetric problem `K u = ω² M u`
//! (a spring chain and a dense SPD pair) and the state-space problem with left and right
//! eigenvectors. The side-by-side comparison with SciPy is `scripts/bench_modal.py`.

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use eom::LinearModel;
use eom::nalgebra::DMatrix;
use std::hint::black_box;

/// A reproducible SPD matrix `GᵀG/n + shift·I` (G from a xorshift generator in [−1, 1]).
fn spd(n: usize, seed: &mut u64, scale: f64, shift: f64) -> DMatrix<f64> {
    let g = DMatrix::from_fn(n, n, |_, _| {
        *seed ^= *seed >> 12;
        *seed ^= *seed << 25;
        *seed ^= *seed >> 27;
        let bits = seed.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        2.0 * (bits as f64 / (1u64 << 53) as f64) - 1.0
    });
    let mut a = g.transpose() * &g * (scale / n as f64);
    for i in 0..n {
        a[(i, i)] += shift;
    }
    a
}

fn chain(n: usize) -> LinearModel {
    let k = DMatrix::from_fn(n, n, |i, j| match (i, j) {
        _ if i == j && i + 1 < n => 2.0,
        _ if i == j => 1.0,
        _ if i.abs_diff(j) == 1 => -1.0,
        _ => 0.0,
    });
    LinearModel::new(DMatrix::identity(n, n), k).unwrap_or_else(|e| panic!("{e}"))
}

fn generalized(c: &mut Criterion) {
    let mut group = c.benchmark_group("modes");
    group.sample_size(10);
    for n in [50, 200, 500] {
        let model = chain(n);
        group.bench_with_input(BenchmarkId::new("chain", n), &model, |b, m| {
            b.iter(|| black_box(m.modes()))
        });
        let mut seed = 0x9E37_79B9_7F4A_7C15 ^ n as u64;
        let model = LinearModel::new(spd(n, &mut seed, 1.0, 1.0), spd(n, &mut seed, 1.0, 1.0))
            .unwrap_or_else(|e| panic!("{e}"));
        group.bench_with_input(BenchmarkId::new("dense", n), &model, |b, m| {
            b.iter(|| black_box(m.modes()))
        });
    }
    group.finish();
}

fn state_space(c: &mut Criterion) {
    let mut group = c.benchmark_group("complex_modes");
    group.sample_size(10);
    for n in [50, 100, 200] {
        let mut seed = 0xD1B5_4A32_D192_ED03 ^ n as u64;
        let model = LinearModel::builder(spd(n, &mut seed, 1.0, 1.0), spd(n, &mut seed, 1.0, 1.0))
            .damping(spd(n, &mut seed, 0.1, 0.0))
            .build()
            .unwrap_or_else(|e| panic!("{e}"));
        let ss = model.state_space().unwrap_or_else(|e| panic!("{e}"));
        group.bench_with_input(BenchmarkId::new("state", 2 * n), &ss, |b, s| {
            b.iter(|| black_box(s.complex_modes()))
        });
    }
    group.finish();
}

/// The matrices `linearize` hands to the builder for `chain_N` (N unit masses, unit springs and
/// dashpots between neighbours and to the ground at one end): M diagonal, C and K tridiagonal,
/// G and H zero, no inputs — all six dense, as the bridge fills them.
fn chain_matrices(n: usize) -> [DMatrix<f64>; 6] {
    let tridiagonal = |value: f64| {
        DMatrix::from_fn(n, n, |i, j| match (i, j) {
            _ if i == j && i + 1 < n => 2.0 * value,
            _ if i == j => value,
            _ if i.abs_diff(j) == 1 => -value,
            _ => 0.0,
        })
    };
    [
        DMatrix::identity(n, n),
        tridiagonal(0.1),
        DMatrix::zeros(n, n),
        tridiagonal(1.0),
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, 0),
    ]
}

/// `LinearModel` construction (shape, finiteness, symmetry and positive-definiteness checks) of
/// a tridiagonal chain as the bridge builds it, and for comparison the allocation and zeroing of
/// the six dense matrices alone.
fn construction(c: &mut Criterion) {
    let mut group = c.benchmark_group("linear_model");
    group.sample_size(20);
    for n in [800, 1600] {
        group.bench_function(BenchmarkId::new("build_chain", n), |b| {
            b.iter_batched(
                || chain_matrices(n),
                |[m, damping, g, k, h, input]| {
                    black_box(
                        LinearModel::builder(m, k)
                            .damping(damping)
                            .gyroscopic(g)
                            .circulatory(h)
                            .input_matrix(input)
                            .build(),
                    )
                },
                BatchSize::LargeInput,
            )
        });
        group.bench_function(BenchmarkId::new("zeros_six", n), |b| {
            b.iter(|| {
                black_box([
                    DMatrix::<f64>::zeros(n, n),
                    DMatrix::zeros(n, n),
                    DMatrix::zeros(n, n),
                    DMatrix::zeros(n, n),
                    DMatrix::zeros(n, n),
                    DMatrix::zeros(n, 0),
                ])
            })
        });
    }
    group.finish();
}

criterion_group!(benches, generalized, state_space, construction);
criterion_main!(benches);
