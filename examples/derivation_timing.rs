//! Times the runtime derivation (`RuntimeModel::new`: parse, lower, Lagrange derivation,
//! Jacobians, simplification) and the evaluation (`linearize`) of the benchmark systems:
//! `chain_N` (N masses, springs and dashpots from the wall and between neighbours, free right
//! end; N = 10, 50, 100) and `pendulum_N` (N-link planar pendulum of point masses on massless
//! links, absolute angles; N = 2, 4, 8, 16).
//!
//! ```text
//! cargo run --release --example derivation_timing            # a table
//! cargo run --release --example derivation_timing -- --json  # JSON with M, C, K (for scripts/compare_derivation.py)
//! ```
//!
//! Options: `--min-time SECONDS` (per case, default 1), `--max-runs N` (default: no cap),
//! `--only chain_10,pendulum_8`. Each case runs for `--min-time` seconds and at least 3 times
//! (after one warm-up run), and the medians are reported: a time budget, so that a case of
//! 100 µs is sampled over the whole second as one of 100 ms is (a cap of 1000 runs sampled
//! it over a tenth of it, and one burst of load moved its median). The systems' text is generated exactly as in
//! `benches/derivation.rs` and `scripts/compare_derivation.py`.

use std::fmt::Write as _;
use std::time::{Duration, Instant};

include!("../benches/common/systems.rs");

struct Case {
    name: String,
    text: String,
    parameters: &'static [&'static str],
    values: &'static [f64],
}

/// Parameter values of the numeric cross-check (the same in the Python script, read from here).
const CHAIN_PARAMETERS: &[&str] = &["m", "k", "c"];
const CHAIN_VALUES: &[f64] = &[1.25, 2.0, 0.1];
const PENDULUM_PARAMETERS: &[&str] = &["m", "l", "g"];
const PENDULUM_VALUES: &[f64] = &[1.25, 0.75, 9.81];

fn cases() -> Vec<Case> {
    let mut cases = Vec::new();
    for n in [10, 50, 100] {
        cases.push(Case {
            name: format!("chain_{n}"),
            text: chain(n),
            parameters: CHAIN_PARAMETERS,
            values: CHAIN_VALUES,
        });
    }
    for n in [2, 4, 8, 16] {
        cases.push(Case {
            name: format!("pendulum_{n}"),
            text: pendulum(n),
            parameters: PENDULUM_PARAMETERS,
            values: PENDULUM_VALUES,
        });
    }
    cases
}

fn median(v: &mut [Duration]) -> f64 {
    v.sort();
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    let a = v[(n - 1) / 2].as_secs_f64();
    let b = v[n / 2].as_secs_f64();
    (a + b) / 2.0
}

fn matrix_json(m: &eom::nalgebra::DMatrix<f64>) -> String {
    let rows: Vec<String> = (0..m.nrows())
        .map(|i| {
            let row: Vec<String> = (0..m.ncols()).map(|j| format!("{:e}", m[(i, j)])).collect();
            format!("[{}]", row.join(","))
        })
        .collect();
    format!("[{}]", rows.join(","))
}

struct Measured {
    name: String,
    dof: usize,
    text_len: usize,
    runs: usize,
    derive: f64,
    linearize: f64,
    total: f64,
    json_matrices: String,
}

fn measure(
    case: &Case,
    min_time: f64,
    max_runs: usize,
) -> Result<Measured, Box<dyn std::error::Error>> {
    // Warm-up run, which also gives the matrices of the cross-check.
    let model = eom::RuntimeModel::new(&case.text, case.parameters)?;
    let linear = model.linearize(case.values)?;
    let mut json_matrices = String::new();
    let params: Vec<String> = case
        .parameters
        .iter()
        .zip(case.values)
        .map(|(p, v)| format!("\"{p}\":{v:e}"))
        .collect();
    let escaped = case.text.replace('\\', "\\\\").replace('"', "\\\"");
    write!(
        json_matrices,
        "\"text\":\"{escaped}\",\"parameters\":{{{}}},\"mass\":{},\"damping\":{},\"stiffness\":{}",
        params.join(","),
        matrix_json(linear.mass()),
        matrix_json(linear.damping()),
        matrix_json(linear.stiffness())
    )?;
    let (mut derive, mut linearize, mut total) = (Vec::new(), Vec::new(), Vec::new());
    let started = Instant::now();
    while derive.len() < 3
        || (started.elapsed().as_secs_f64() < min_time && derive.len() < max_runs)
    {
        let t0 = Instant::now();
        let model = eom::RuntimeModel::new(&case.text, case.parameters)?;
        let t1 = Instant::now();
        let linear = model.linearize(case.values)?;
        let t2 = Instant::now();
        std::hint::black_box(&linear);
        derive.push(t1 - t0);
        linearize.push(t2 - t1);
        total.push(t2 - t0);
    }
    Ok(Measured {
        name: case.name.clone(),
        dof: linear.dof(),
        text_len: case.text.len(),
        runs: total.len(),
        derive: median(&mut derive),
        linearize: median(&mut linearize),
        total: median(&mut total),
        json_matrices,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut json = false;
    let mut min_time = 1.0_f64;
    let mut max_runs = usize::MAX;
    let mut only: Option<Vec<String>> = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--json" => json = true,
            "--min-time" => min_time = args.next().ok_or("--min-time needs a value")?.parse()?,
            "--max-runs" => max_runs = args.next().ok_or("--max-runs needs a value")?.parse()?,
            "--only" => {
                let list = args.next().ok_or("--only needs a value")?;
                only = Some(list.split(',').map(str::to_string).collect());
            }
            "--print" => {
                let name = args.next().ok_or("--print needs a case name")?;
                let case = cases()
                    .into_iter()
                    .find(|c| c.name == name)
                    .ok_or("unknown case")?;
                println!("{}", case.text);
                return Ok(());
            }
            other => return Err(format!("unknown argument `{other}`").into()),
        }
    }
    let mut results = Vec::new();
    for case in cases() {
        if let Some(only) = &only
            && !only.contains(&case.name)
        {
            continue;
        }
        let r = measure(&case, min_time, max_runs)?;
        if !json {
            println!(
                "{:<12} dof {:>3}  runs {:>5}  derive {:>10.3} ms  linearize {:>8.3} ms  total {:>10.3} ms",
                r.name,
                r.dof,
                r.runs,
                r.derive * 1e3,
                r.linearize * 1e3,
                r.total * 1e3
            );
        }
        results.push(r);
    }
    if json {
        let items: Vec<String> = results
            .iter()
            .map(|r| {
                format!(
                    "{{\"name\":\"{}\",\"dof\":{},\"text_len\":{},\"runs\":{},\"derive_median_s\":{:e},\"linearize_median_s\":{:e},\"total_median_s\":{:e},{}}}",
                    r.name, r.dof, r.text_len, r.runs, r.derive, r.linearize, r.total, r.json_matrices
                )
            })
            .collect();
        println!("{{\"cases\":[\n{}\n]}}", items.join(",\n"));
    }
    Ok(())
}
