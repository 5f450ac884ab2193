//! Runtime derive + linearize (`RuntimeModel::new` then `linearize`) of the benchmark systems:
//! group `chain` (N-mass spring chain with dashpots, N = 10, 50, 100) and group `pendulum`
//! (N-link planar pendulum of point masses, N = 2, 4, 8, 16). The systems' text is generated
//! exactly as in `examples/derivation_timing.rs` and `scripts/compare_derivation.py`.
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

criterion_group!(derivation, benches);
criterion_main!(derivation);
