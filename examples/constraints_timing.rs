//! The eom side of `scripts/compare_constraints.py`: reads the cases of
//! `scripts/sympy_constraints.py`'s JSON (each with its attribute text, parameter names and
//! values, and consistent random states), and prints, as JSON, what eom derives for each — the
//! reduced matrices in the independent coordinates, the multipliers and the equilibrium, q̈ and
//! λ at the states — with the median times of the runtime derivation (`RuntimeModel::new`:
//! parse, lower, kinematics, Lagrange, symbolically) and of the constrained linearization
//! (compiling the nonlinear and constraint tapes, Newton on q and λ, the reduction).
//!
//! ```text
//! cargo run --release --example constraints_timing -- sympy_constraints.json > eom.json
//! ```

use eom::RuntimeModel;
use serde_json::{Value, json};
use std::time::{Duration, Instant};

fn median(mut v: Vec<Duration>) -> f64 {
    v.sort();
    v.get(v.len() / 2).map_or(f64::NAN, Duration::as_secs_f64)
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: constraints_timing SYMPY_JSON [--repeats N]")?;
    let repeats: usize = std::env::args()
        .skip_while(|a| a != "--repeats")
        .nth(1)
        .map_or(Ok(5), |s| s.parse())?;
    // Python's json writes non-finite numbers as bare words, which JSON does not have.
    let text = std::fs::read_to_string(path)?
        .replace(": -Infinity", ": null")
        .replace(": Infinity", ": null")
        .replace(": NaN", ": null");
    let doc: Value = serde_json::from_str(&text)?;
    let mut out = Vec::new();
    for case in doc["cases"].as_array().ok_or("no cases")? {
        let name = case["name"].as_str().unwrap_or("?");
        let text = case["text"].as_str().ok_or("a case without text")?;
        let names: Vec<String> = case["parameter_names"]
            .as_array()
            .ok_or("no parameter names")?
            .iter()
            .filter_map(|v| v.as_str().map(String::from))
            .collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let values = numbers(&case["parameter_values"]);
        let (mut derive, mut linearize) = (Vec::new(), Vec::new());
        let mut last = None;
        for _ in 0..repeats.max(1) {
            let start = Instant::now();
            let model = RuntimeModel::new(text, &names)?;
            let derived = Instant::now();
            let lin = model.constrained_linearization(&values)?;
            let done = Instant::now();
            derive.push(derived - start);
            linearize.push(done - derived);
            last = Some((model, lin));
        }
        let Some((model, lin)) = last else {
            continue;
        };
        let nonlinear = model.nonlinear(&values)?;
        let mut states = Vec::new();
        for st in case["states"].as_array().into_iter().flatten() {
            let (q, dq) = (numbers(&st["q"]), numbers(&st["dq"]));
            let a = nonlinear.accelerations_and_multipliers(0.0, &q, &dq, &[])?;
            states.push(json!({
                "ddq": a.accelerations.as_slice(),
                "multipliers": a.multipliers.as_slice(),
            }));
        }
        let (d, l) = (median(derive.clone()), median(linearize.clone()));
        let total = median(
            derive
                .iter()
                .zip(&linearize)
                .map(|(a, b)| *a + *b)
                .collect(),
        );
        eprintln!(
            "{name:26} eom derive {:.3} ms, linearize {:.3} ms, total {:.3} ms",
            d * 1e3,
            l * 1e3,
            total * 1e3
        );
        let m = &lin.model;
        out.push(json!({
            "name": name,
            "coordinates": m.coordinates(),
            "mass": rows(m.mass()),
            "damping": rows(m.damping()),
            "gyroscopic": rows(m.gyroscopic()),
            "stiffness": rows(m.stiffness()),
            "circulatory": rows(m.circulatory()),
            "multipliers": lin.multipliers.as_slice(),
            "equilibrium": lin.equilibrium.as_slice(),
            "states": states,
            "median_s": {"derive": d, "linearize": l, "total": total},
            "runs": repeats.max(1),
        }));
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&json!({ "cases": out }))?
    );
    Ok(())
}
