//! The eom side of `scripts/compare_bodies.py`: reads the cases of `scripts/sympy_bodies.py`'s
//! JSON (each with its attribute text, parameter names and values, and random states), and for
//! each prints, as JSON, what eom derives — the linear matrices at the equilibrium, M(q) and
//! f(q, q̇, u) at the states — with the median times of the runtime derivation
//! (`RuntimeModel::new`: parse, lower, kinematics, Lagrange, linearization symbolically) and of
//! `linearize` (numbers), and the operation counts of the compiled tapes of M(q) and f.
//!
//! ```text
//! cargo run --release --example bodies_timing -- sympy.json > eom.json
//! ```
//!
//! Operation count: the tapes the generated code is emitted from (shared subexpressions bound
//! once, zero entries skipped), one per arithmetic instruction (`+`, `-`, `*`, `/`, an integer
//! power, a square root, an elementary function); an n-ary sum or product of k operands counts
//! k − 1, like SymPy's `count_ops` on the `cse` of an expression.

// M(q) is filled from its upper triangle by row and column index.
#![allow(clippy::needless_range_loop)]

use eom::__private::derive_general;
use eom::RuntimeModel;
use eom_core::symbolic::program::{NonlinearProgram, symbol_values, variables};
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
        .ok_or("usage: bodies_timing SYMPY_JSON [--repeats N]")?;
    let repeats: usize = std::env::args()
        .skip_while(|a| a != "--repeats")
        .nth(1)
        .map_or(Ok(5), |s| s.parse())?;
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(path)?)?;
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
        let values = numbers(&case["parameter_values"]);
        let parameter_names: Vec<&str> = names.iter().map(String::as_str).collect();
        let (mut derive, mut linearize) = (Vec::new(), Vec::new());
        let mut model = None;
        for _ in 0..repeats.max(1) {
            let start = Instant::now();
            let m = RuntimeModel::new(text, &parameter_names)?;
            derive.push(start.elapsed());
            let start = Instant::now();
            let linear = m.linearize(&values)?;
            linearize.push(start.elapsed());
            model = Some(linear);
        }
        let linear = model.ok_or("no run")?;
        let mut derivation = derive_general(text, &names)?;
        let program = NonlinearProgram::new(&mut derivation);
        let (mass_tape, forcing_tape) = NonlinearProgram::mass_and_forcing_apart(&mut derivation);
        let vars = variables(&derivation);
        let n = derivation.coordinates().len();
        let mut states = Vec::new();
        for s in case["states"].as_array().into_iter().flatten() {
            let (q, dq, u) = (numbers(&s["q"]), numbers(&s["dq"]), numbers(&s["u"]));
            let symbols = symbol_values(&vars, &values, 0.0, &q, &dq, &u);
            let upper = mass_tape.eval_vec(&symbols);
            let mut mass = vec![vec![0.0; n]; n];
            let mut k = 0;
            for i in 0..n {
                for j in i..n {
                    mass[i][j] = upper[k];
                    mass[j][i] = upper[k];
                    k += 1;
                }
            }
            states.push(json!({"mass": mass, "forcing": forcing_tape.eval_vec(&symbols)}));
        }
        let derive_s = median(derive);
        let linearize_s = median(linearize);
        eprintln!(
            "{name:22} eom derive {derive_s:.3e} s, linearize {linearize_s:.3e} s, ops M {} f {}",
            mass_tape.arithmetic_operations(),
            forcing_tape.arithmetic_operations()
        );
        out.push(json!({
            "name": name,
            "mass": rows(linear.mass()),
            "damping": rows(linear.damping()),
            "gyroscopic": rows(linear.gyroscopic()),
            "stiffness": rows(linear.stiffness()),
            "circulatory": rows(linear.circulatory()),
            "input": rows(linear.input_matrix()),
            "states": states,
            "median_s": {"derive": derive_s, "linearize": linearize_s, "total": derive_s + linearize_s},
            "ops": {"mass": mass_tape.arithmetic_operations(), "forcing": forcing_tape.arithmetic_operations(),
                    "both": program.accelerations.arithmetic_operations()},
        }));
    }
    println!("{}", serde_json::to_string_pretty(&json!({"cases": out}))?);
    Ok(())
}
