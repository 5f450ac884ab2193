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

/// `chain_N`: T = Σ m/2 ẋᵢ², V = Σ k/2 (xᵢ − xᵢ₋₁)², D = Σ c/2 (ẋᵢ − ẋᵢ₋₁)², x₀ = 0.
fn chain(n: usize) -> String {
    let coordinates: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let kinetic: Vec<String> = (1..=n)
        .map(|i| format!("m / 2.0 * dot(x{i}).powi(2)"))
        .collect();
    let potential: Vec<String> = (1..=n)
        .map(|i| {
            if i == 1 {
                "k / 2.0 * x1.powi(2)".to_string()
            } else {
                format!("k / 2.0 * (x{i} - x{}).powi(2)", i - 1)
            }
        })
        .collect();
    let dissipation: Vec<String> = (1..=n)
        .map(|i| {
            if i == 1 {
                "c / 2.0 * dot(x1).powi(2)".to_string()
            } else {
                format!("c / 2.0 * (dot(x{i}) - dot(x{})).powi(2)", i - 1)
            }
        })
        .collect();
    format!(
        "coordinates({}), kinetic = {}, potential = {}, dissipation = {}",
        coordinates.join(", "),
        kinetic.join(" + "),
        potential.join(" + "),
        dissipation.join(" + ")
    )
}

/// `pendulum_N`: xᵢ = Σⱼ≤ᵢ l sin θⱼ, yᵢ = −Σⱼ≤ᵢ l cos θⱼ, T = Σ m/2 (ẋᵢ² + ẏᵢ²), V = Σ m g yᵢ.
fn pendulum(n: usize) -> String {
    let coordinates: Vec<String> = (1..=n).map(|i| format!("th{i}")).collect();
    let sum = |i: usize, f: &dyn Fn(usize) -> String| -> String {
        (1..=i).map(f).collect::<Vec<_>>().join(" + ")
    };
    let kinetic: Vec<String> = (1..=n)
        .map(|i| {
            let vx = sum(i, &|j| format!("l * th{j}.cos() * dot(th{j})"));
            let vy = sum(i, &|j| format!("l * th{j}.sin() * dot(th{j})"));
            format!("m / 2.0 * (({vx}).powi(2) + ({vy}).powi(2))")
        })
        .collect();
    // V = Σᵢ m g yᵢ = −Σᵢ m g (Σⱼ≤ᵢ l cos θⱼ).
    let potential: Vec<String> = (1..=n)
        .map(|i| format!("m * g * ({})", sum(i, &|j| format!("l * th{j}.cos()"))))
        .collect();
    format!(
        "coordinates({}), kinetic = {}, potential = -({})",
        coordinates.join(", "),
        kinetic.join(" + "),
        potential.join(" + ")
    )
}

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
