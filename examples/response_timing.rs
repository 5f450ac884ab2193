//! Timing of eom's response solvers, printed as JSON for `scripts/bench_response.py` (which runs
//! the SciPy/NumPy side in the same run). `-- steps` prints the Dormand–Prince step counts on the
//! damped 3-DOF chain for `scripts/compare_rk45.py`.
//!
//! Run with `cargo run --release --example response_timing [-- steps]`.

// A benchmark binary has no caller to hand an error to: a failed setup aborts it.
#![allow(clippy::expect_used)]

use eom::nalgebra::{DMatrix, DVector};
use eom::{DormandPrince, FrfKind, FrfRoute, LinearModel, frf_direct, frf_modal};
use eom::{Hold, ModalStepper, simulate_exact};
use std::time::Instant;

fn damped_chain3() -> LinearModel {
    let m = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 2.0]));
    let k = DMatrix::from_row_slice(3, 3, &[2.0, -1.0, 0.0, -1.0, 3.0, -2.0, 0.0, -2.0, 2.0]);
    let c = &m * 0.05 + &k * 0.02;
    LinearModel::builder(m, k)
        .damping(c)
        .build()
        .expect("valid model")
}

/// A fixed-free chain of n unit masses and unit springs, C = 0.01 M + 0.01 K, a force on the
/// last mass.
fn chain(n: usize) -> LinearModel {
    let m = DMatrix::identity(n, n);
    let mut k = DMatrix::zeros(n, n);
    for i in 0..n {
        k[(i, i)] = if i + 1 < n { 2.0 } else { 1.0 };
        if i + 1 < n {
            k[(i, i + 1)] = -1.0;
            k[(i + 1, i)] = -1.0;
        }
    }
    let c = &m * 0.01 + &k * 0.01;
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    LinearModel::builder(m, k)
        .damping(c)
        .input_matrix(b)
        .build()
        .expect("valid model")
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time<F: FnMut()>(reps: usize, mut f: F) -> f64 {
    let mut samples = Vec::with_capacity(reps);
    for _ in 0..reps {
        let t = Instant::now();
        f();
        samples.push(t.elapsed().as_secs_f64());
    }
    median(samples)
}

fn dp_chain(rtol: f64, atol: f64) -> eom::OdeSolution {
    let a = damped_chain3()
        .state_space()
        .expect("state space")
        .a()
        .clone();
    let a: Vec<f64> = a.transpose().as_slice().to_vec();
    DormandPrince::new()
        .rtol(rtol)
        .atol(atol)
        .solve(
            |_t, x, dx| {
                for i in 0..6 {
                    let row = &a[i * 6..(i + 1) * 6];
                    dx[i] = row.iter().zip(x).map(|(p, q)| p * q).sum();
                }
            },
            0.0,
            &[1.0, 2.0, 3.0, 0.0, 0.0, 0.0],
            10.0,
            &[],
        )
        .expect("integration succeeds")
}

fn steps() {
    let cases: Vec<String> = [(1e-8, 1e-10), (1e-3, 1e-6)]
        .iter()
        .map(|&(rtol, atol)| {
            let sol = dp_chain(rtol, atol);
            format!(
                "{{\"rtol\": {rtol:e}, \"atol\": {atol:e}, \"accepted_steps\": {}, \"rejected_steps\": {}, \"rhs_evaluations\": {}, \"final_state\": {:?}}}",
                sol.stats.accepted_steps, sol.stats.rejected_steps, sol.stats.rhs_evaluations, sol.final_state
            )
        })
        .collect();
    println!("{{\"cases\": [{}]}}", cases.join(", "));
}

fn main() {
    if std::env::args().any(|a| a == "steps") {
        steps();
        return;
    }
    let quick = std::env::args().any(|a| a == "quick");
    let mut out: Vec<String> = Vec::new();

    // 1. Dormand–Prince on the damped 3-DOF chain, rtol 1e-8, atol 1e-10, 10 s.
    let dp = time(50, || {
        std::hint::black_box(dp_chain(1e-8, 1e-10));
    });
    let sol = dp_chain(1e-8, 1e-10);
    out.push(format!(
        "\"dopri_chain3\": {{\"median_s\": {dp:e}, \"accepted_steps\": {}, \"final_state\": {:?}}}",
        sol.stats.accepted_steps, sol.final_state
    ));

    // 2. Modal exact stepping, 10 / 100 / 1000 DOF, 1e5 steps, modal state only.
    let sizes: &[usize] = if quick { &[10, 100] } else { &[10, 100, 1000] };
    let steps = 100_000;
    let mut rows = Vec::new();
    for &n in sizes {
        let model = chain(n);
        let setup_t = Instant::now();
        let mut stepper = ModalStepper::new(&model, 0.01, Hold::Zero).expect("diagonalizable");
        let setup = setup_t.elapsed().as_secs_f64();
        let reps = if n >= 1000 { 1 } else { 3 };
        // A sampled force history, prepared before timing.
        let history: Vec<[f64; 1]> = (0..=steps).map(|k| [(k as f64 * 0.01).sin()]).collect();
        let run = time(reps, || {
            let mut x0 = vec![0.0; 2 * n];
            x0[0] = 1.0;
            stepper.set_state(&x0).expect("state of the right size");
            for k in 0..steps {
                stepper
                    .advance(&history[k], &history[k + 1])
                    .expect("input of the right size");
            }
            std::hint::black_box(stepper.modal_state());
        });
        rows.push(format!(
            "{{\"dof\": {n}, \"steps\": {steps}, \"setup_s\": {setup:e}, \"run_s\": {run:e}, \"ns_per_dof_step\": {:e}}}",
            run / (steps as f64 * n as f64) * 1e9
        ));
    }
    out.push(format!("\"modal_stepping\": [{}]", rows.join(", ")));

    // 3. lsim-equivalent: 200-DOF chain, 1e4 ZOH steps, tip displacement output at every step,
    //    including the discretization/diagonalization.
    let model = chain(200);
    let n = 200;
    let lsim_modal = time(3, || {
        let mut stepper = ModalStepper::new(&model, 0.01, Hold::Zero).expect("diagonalizable");
        let mut y = Vec::with_capacity(10_001);
        stepper
            .set_state(&vec![0.0; 2 * n])
            .expect("state of the right size");
        for k in 0..10_000 {
            let u = [(k as f64 * 0.01).sin()];
            stepper.advance(&u, &u).expect("input of the right size");
            y.push(stepper.state_component(n - 1).expect("index in range"));
        }
        std::hint::black_box(y);
    });
    let lsim_dense = time(1, || {
        let r = simulate_exact(
            &model,
            &vec![0.0; n],
            &vec![0.0; n],
            0.01,
            10_000,
            Hold::Zero,
            |t, u| u[0] = t.sin(),
        )
        .expect("simulation succeeds");
        std::hint::black_box(r.displacements.last().map(|q| q[n - 1]));
    });
    out.push(format!(
        "\"lsim_chain200\": {{\"steps\": 10000, \"modal_s\": {lsim_modal:e}, \"dense_exact_s\": {lsim_dense:e}}}"
    ));

    // 4. FRF of the 200-DOF chain at 1000 frequencies (tip force, all displacements).
    let omegas: Vec<f64> = (0..1000).map(|i| 0.001 + 2.2 * i as f64 / 999.0).collect();
    let direct = time(3, || {
        std::hint::black_box(frf_direct(&model, &omegas, FrfKind::Receptance).expect("frf"));
    });
    let modal = time(3, || {
        std::hint::black_box(frf_modal(&model, &omegas, FrfKind::Receptance).expect("frf"));
    });
    out.push(format!("\"frf_chain200\": {{\"frequencies\": 1000, \"direct_s\": {direct:e}, \"modal_s\": {modal:e}}}"));

    // 5. The same chain with a dashpot of 0.5 on the first mass (non-proportional damping):
    // frf_direct's route, its time, and its agreement with the per-frequency LU (the route a
    // one-frequency grid takes), max over the grid of ‖H − H_LU‖₁ / ‖H_LU‖₁.
    let mut c = model.damping().clone();
    c[(0, 0)] += 0.5;
    let nonproportional = LinearModel::builder(model.mass().clone(), model.stiffness().clone())
        .damping(c)
        .input_matrix(model.input_matrix().clone())
        .build()
        .expect("valid model");
    let direct_np = time(3, || {
        std::hint::black_box(
            frf_direct(&nonproportional, &omegas, FrfKind::Receptance).expect("frf"),
        );
    });
    let frf = frf_direct(&nonproportional, &omegas, FrfKind::Receptance).expect("frf");
    let lu_frequencies = match &frf.route {
        FrfRoute::StateSpaceEigen { lu_frequencies } => lu_frequencies.len() as i64,
        _ => -1,
    };
    let start = Instant::now();
    let mut gap = 0.0_f64;
    for (k, &w) in omegas.iter().enumerate() {
        let lu = frf_direct(&nonproportional, &[w], FrfKind::Receptance).expect("frf");
        let norm1 = |m: &DMatrix<eom::nalgebra::Complex<f64>>| {
            m.column_iter()
                .map(|c| c.iter().map(|z| z.norm()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        gap = gap.max(norm1(&(frf.matrix(k) - lu.matrix(0))) / norm1(&lu.matrix(0)));
    }
    let lu_s = start.elapsed().as_secs_f64();
    out.push(format!(
        "\"frf_chain200_nonproportional\": {{\"frequencies\": 1000, \"direct_s\": {direct_np:e}, \"lu_s\": {lu_s:e}, \"lu_frequencies\": {lu_frequencies}, \"max_relative_gap\": {gap:e}}}"
    ));
    println!("{{{}}}", out.join(", "));
}
