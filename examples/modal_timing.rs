//! Times eom's eigensolvers on the benchmark problems of `scripts/bench_modal.py` and prints
//! the medians (seconds) as one JSON object on stdout.
//!
//! Problems (same construction as the script's SciPy side):
//! - `chain`: n unit masses in a line, unit springs between neighbours and one to ground
//!   (`K u = ω² M u`, M diagonal, K tridiagonal);
//! - `dense`: a dense SPD pair `M = GᵀG/n + I`, `K = HᵀH/n + I` (G, H uniform in [−1, 1]);
//! - `state`: the state matrix of the dense pair with a dense SPD damping `C = EᵀE/n · 0.1`,
//!   eigenvalues with left and right eigenvectors (2n states).
//!
//! Usage: `cargo run --release --example modal_timing [sizes...]` (sizes n of the generalized
//! problems; the state-space problem uses 2n = 100, 200, 400, 800 by default).

use eom::LinearModel;
use eom::nalgebra::DMatrix;
use std::time::Instant;

/// xorshift64*: a reproducible uniform generator in [−1, 1].
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        2.0 * (bits as f64 / (1u64 << 53) as f64) - 1.0
    }
}

fn spd(n: usize, rng: &mut Rng, scale: f64, shift: f64) -> DMatrix<f64> {
    let g = DMatrix::from_fn(n, n, |_, _| rng.next());
    let mut a = g.transpose() * &g * (scale / n as f64);
    for i in 0..n {
        a[(i, i)] += shift;
    }
    a
}

fn chain(n: usize) -> LinearModel {
    let mut k = DMatrix::zeros(n, n);
    for i in 0..n {
        k[(i, i)] = if i + 1 < n { 2.0 } else { 1.0 };
        if i + 1 < n {
            k[(i, i + 1)] = -1.0;
            k[(i + 1, i)] = -1.0;
        }
    }
    LinearModel::new(DMatrix::identity(n, n), k).unwrap_or_else(|e| panic!("{e}"))
}

fn dense(n: usize, seed: u64) -> LinearModel {
    let mut rng = Rng(seed);
    let m = spd(n, &mut rng, 1.0, 1.0);
    let k = spd(n, &mut rng, 1.0, 1.0);
    LinearModel::new(m, k).unwrap_or_else(|e| panic!("{e}"))
}

fn damped(n: usize, seed: u64) -> LinearModel {
    let mut rng = Rng(seed);
    let m = spd(n, &mut rng, 1.0, 1.0);
    let k = spd(n, &mut rng, 1.0, 1.0);
    let c = spd(n, &mut rng, 0.1, 0.0);
    LinearModel::builder(m, k)
        .damping(c)
        .build()
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Median wall time of `f` over at least `min_reps` runs and about `budget` seconds.
fn median(mut f: impl FnMut(), budget: f64, min_reps: usize) -> f64 {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < min_reps || (start.elapsed().as_secs_f64() < budget && times.len() < 200) {
        let t = Instant::now();
        f();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    if let Some(n) = std::env::var("EOM_PROFILE")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        profile(n);
        return;
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    let budget: f64 = args.get(2).and_then(|b| b.parse().ok()).unwrap_or(2.0);
    let problems: Vec<(String, usize)> =
        match (args.first(), args.get(1).and_then(|n| n.parse().ok())) {
            (Some(problem), Some(n)) => vec![(problem.clone(), n)],
            _ => ["chain", "dense"]
                .iter()
                .flat_map(|p| [50, 200, 500, 1000].map(|n| (p.to_string(), n)))
                .chain([100, 200, 400, 800].map(|n| ("state".to_string(), n)))
                .collect(),
        };
    let mut out = Vec::new();
    for (problem, n) in problems {
        let t = time_problem(&problem, n, budget);
        out.push(format!("\"{problem}/{n}\": {t:e}"));
    }
    println!("{{{}}}", out.join(", "));
}

/// Median time of one problem; for `state`, `n` is the number of states 2n.
fn time_problem(problem: &str, n: usize, budget: f64) -> f64 {
    match problem {
        "chain" | "dense" => {
            let model = if problem == "chain" {
                chain(n)
            } else {
                dense(n, 0x9E37_79B9_7F4A_7C15 ^ n as u64)
            };
            median(
                || {
                    std::hint::black_box(model.modes().unwrap_or_else(|e| panic!("{e}")));
                },
                budget,
                5,
            )
        }
        "state" => {
            let model = damped(n / 2, 0xD1B5_4A32_D192_ED03 ^ n as u64);
            let ss = model.state_space().unwrap_or_else(|e| panic!("{e}"));
            median(
                || {
                    std::hint::black_box(ss.complex_modes().unwrap_or_else(|e| panic!("{e}")));
                },
                budget,
                5,
            )
        }
        other => panic!("unknown problem {other}: use chain, dense or state"),
    }
}

/// `profile n`: the stages of the dense generalized problem, one by one (stderr).
#[allow(dead_code)]
fn profile(n: usize) {
    let model = dense(n, 7);
    let t = median(
        || {
            std::hint::black_box(model.mass_cholesky_factor().ok());
        },
        1.0,
        3,
    );
    eprintln!("cholesky            {:.3} ms", t * 1e3);
    let t = median(
        || {
            std::hint::black_box(model.mass_weighted_stiffness().ok());
        },
        1.0,
        3,
    );
    eprintln!("cholesky + L⁻¹KL⁻ᵀ  {:.3} ms", t * 1e3);
    let a = model
        .mass_weighted_stiffness()
        .unwrap_or_else(|e| panic!("{e}"));
    let standard = LinearModel::new(DMatrix::identity(n, n), a).unwrap_or_else(|e| panic!("{e}"));
    let t = median(
        || {
            std::hint::black_box(standard.modes().ok());
        },
        1.0,
        3,
    );
    eprintln!("symmetric eigen     {:.3} ms", t * 1e3);
    let t = median(
        || {
            std::hint::black_box(model.modes().ok());
        },
        1.0,
        3,
    );
    eprintln!("generalized total   {:.3} ms", t * 1e3);
}
