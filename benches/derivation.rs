//! Runtime derive + linearize (`RuntimeModel::new` then `linearize`) of the benchmark systems:
//! group `chain` (N-mass spring chain with dashpots, N = 10, 50, 100) and group `pendulum`
//! (N-link planar pendulum of point masses, N = 2, 4, 8, 16). The systems' text is generated
//! exactly as in `examples/derivation_timing.rs` and `scripts/compare_derivation.py`.
//!
//! At scale, the two halves apart: group `derive` (`RuntimeModel::new` alone) on `chain_N`,
//! N = 200, 400, 800, 1600, and `pendulum_N`, N = 16, 32, 64; group `linearize` (`linearize`
//! alone, the model derived outside the measurement) on `chain_N`, N = 200 … 1600.
//!
//! ```text
//! cargo bench --bench derivation             # full criterion run
//! cargo bench --bench derivation -- --quick  # a quick pass
//! ```

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

include!("common/systems.rs");

fn derive_and_linearize(text: &str, parameters: &[&str], values: &[f64]) -> eom::LinearModel {
    match eom::RuntimeModel::new(text, parameters).and_then(|m| m.linearize(values)) {
        Ok(linear) => linear,
        Err(e) => panic!("derivation failed: {e}"),
    }
}

fn group(
    c: &mut Criterion,
    name: &str,
    sizes: &[usize],
    system: fn(usize) -> String,
    parameters: &[&str],
    values: &[f64],
) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    for &n in sizes {
        let text = system(n);
        // Check once outside the measurement that the model derives and linearizes.
        assert_eq!(
            derive_and_linearize(&text, parameters, values).dof(),
            n,
            "{name}_{n}"
        );
        group.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
            b.iter(|| derive_and_linearize(black_box(text), parameters, black_box(values)));
        });
    }
    group.finish();
}

/// `RuntimeModel::new` alone, per size.
fn derive_group(
    c: &mut Criterion,
    name: &str,
    sizes: &[usize],
    system: fn(usize) -> String,
    parameters: &[&str],
) {
    let mut group = c.benchmark_group(format!("derive/{name}"));
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    for &n in sizes {
        let text = system(n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
            b.iter(
                || match eom::RuntimeModel::new(black_box(text), parameters) {
                    Ok(model) => model,
                    Err(e) => panic!("derivation failed: {e}"),
                },
            );
        });
    }
    group.finish();
}

/// `linearize` alone on `chain_N`, the model derived once outside the measurement.
fn linearize_group(c: &mut Criterion, sizes: &[usize]) {
    let mut group = c.benchmark_group("linearize/chain");
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    let values = [1.25, 2.0, 0.1];
    for &n in sizes {
        let model = match eom::RuntimeModel::new(&chain(n), &["m", "k", "c"]) {
            Ok(model) => model,
            Err(e) => panic!("derivation failed: {e}"),
        };
        group.bench_with_input(BenchmarkId::from_parameter(n), &model, |b, model| {
            b.iter(|| match model.linearize(black_box(&values)) {
                Ok(linear) => linear,
                Err(e) => panic!("linearization failed: {e}"),
            });
        });
    }
    group.finish();
}

fn scale(c: &mut Criterion) {
    derive_group(c, "chain", &[200, 400, 800, 1600], chain, &["m", "k", "c"]);
    derive_group(c, "pendulum", &[16, 32, 64], pendulum, &["m", "l", "g"]);
    linearize_group(c, &[200, 400, 800, 1600]);
}

fn benches(c: &mut Criterion) {
    group(
        c,
        "chain",
        &[10, 50, 100],
        chain,
        &["m", "k", "c"],
        &[1.25, 2.0, 0.1],
    );
    group(
        c,
        "pendulum",
        &[2, 4, 8, 16],
        pendulum,
        &["m", "l", "g"],
        &[1.25, 0.75, 9.81],
    );
}

criterion_group!(derivation, benches, scale);
criterion_main!(derivation);
