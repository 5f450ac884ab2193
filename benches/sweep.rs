//! Criterion benchmarks of the Campbell diagram: a 100-DOF gyroscopic rotor (25 stations of
//! x, y, tilt_x, tilt_y on a beam-like chain, G ∝ Ω), its 10 lowest modes by the shift-invert
//! solver at every speed, MAC tracking, whirl, and the critical speeds refined by Brent's
//! method. `campbell/N` times N speeds (throughput in speeds, so criterion also reports the cost
//! per speed); `dense/50` the same diagram with the full dense solve at every speed, for scale.
//! The ROSS comparison is `scripts/compare_ross.py`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use eom::nalgebra::{Complex, DMatrix};
use eom::{Eigensolver, LinearModel, MatrixKind, campbell};
use std::hint::black_box;

/// The rotor at rest and its gyroscopic matrix per unit spin speed.
fn rotor(stations: usize) -> (LinearModel, DMatrix<f64>) {
    let n = 4 * stations;
    let mut m = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    let mut g = DMatrix::zeros(n, n);
    for s in 0..stations {
        let b = 4 * s;
        let taper = 1.0 + 0.3 * (s as f64 / stations as f64);
        let (mass, id) = (1.0 * taper, 0.05 * taper);
        for (i, v) in [mass, mass, id, id].into_iter().enumerate() {
            m[(b + i, b + i)] = v;
            c[(b + i, b + i)] = 0.01 * v;
        }
        g[(b + 2, b + 3)] = 1.6 * id;
        g[(b + 3, b + 2)] = -1.6 * id;
    }
    for s in 0..=stations {
        let (kt, kr, kc) = (1.0e3, 20.0, 5.0);
        for plane in 0..2 {
            let dofs = |st: usize| (4 * st + plane, 4 * st + 2 + plane);
            let ends: Vec<usize> = [s.checked_sub(1), (s < stations).then_some(s)]
                .into_iter()
                .flatten()
                .collect();
            for &a in &ends {
                let (xa, ta) = dofs(a);
                k[(xa, xa)] += kt;
                k[(ta, ta)] += kr;
                k[(xa, ta)] += kc;
                k[(ta, xa)] += kc;
            }
            if let [a, b] = ends[..] {
                let ((xa, ta), (xb, tb)) = (dofs(a), dofs(b));
                k[(xa, xb)] -= kt;
                k[(xb, xa)] -= kt;
                k[(ta, tb)] -= 0.5 * kr;
                k[(tb, ta)] -= 0.5 * kr;
            }
        }
    }
    let coordinates: Vec<String> = (0..stations)
        .flat_map(|s| ["x", "y", "tx", "ty"].map(|c| format!("{c}{s}")))
        .collect();
    let model = LinearModel::builder(m, k)
        .damping(c)
        .coordinates(coordinates)
        .build()
        .unwrap_or_else(|e| panic!("{e}"));
    (model, g)
}

fn speeds(count: usize) -> Vec<f64> {
    (0..count)
        .map(|i| 60.0 * i as f64 / (count - 1) as f64)
        .collect()
}

fn campbell_bench(c: &mut Criterion) {
    let (base, g) = rotor(25);
    let model = |omega: f64| base.with_matrix(MatrixKind::Gyroscopic, &g * omega);
    let solver = Eigensolver::ShiftInvert {
        shift: Complex::new(0.0, 0.0),
        count: 20,
    };
    let mut group = c.benchmark_group("campbell");
    group.sample_size(10);
    for count in [50, 100, 200, 400] {
        let speeds = speeds(count);
        group.throughput(Throughput::Elements(count as u64));
        group.bench_with_input(BenchmarkId::new("shift_invert", count), &speeds, |b, s| {
            b.iter(|| {
                black_box(
                    campbell(s, model)
                        .whirl_pair("x0", "y0")
                        .solver(solver)
                        .run()
                        .unwrap_or_else(|e| panic!("{e}")),
                )
            })
        });
    }
    let speeds = speeds(50);
    group.throughput(Throughput::Elements(50));
    group.bench_with_input(BenchmarkId::new("dense", 50), &speeds, |b, s| {
        b.iter(|| {
            black_box(
                campbell(s, model)
                    .whirl_pair("x0", "y0")
                    .run()
                    .unwrap_or_else(|e| panic!("{e}")),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, campbell_bench);
criterion_main!(benches);
