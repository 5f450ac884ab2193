//! Derives one deep expression with `RuntimeModel::new` and prints how long it took and how
//! many nodes the derivation's arena holds; `/usr/bin/time -v` gives the peak memory. Used for
//! the deep-expression measurements of `benches/README.md`:
//!
//! ```text
//! cargo build --release -p eom-core --example deep_expressions
//! /usr/bin/time -v target/release/examples/deep_expressions sin 10000
//! ```
//!
//! Kinds (each `k/2·e²` in the potential, unless said): `sin` (sin(sin(…(x))))), `force` (the same nest as a generalized
//! force), `product` (x·(½ + x·(½ + …))), `power` (x·(1 + x·(1 + …)^½)^½), `sum` (a chain
//! of `+` nested to the right), `define` (a chain of `define`s, each the sine of the previous).

use eom_core::bridge::RuntimeModel;
use std::time::Instant;

fn attribute(kind: &str, d: usize) -> String {
    let head = "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2)";
    match kind {
        "sin" => format!(
            "{head}, potential = k / 2.0 * ({}x{}).powi(2)",
            "sin(".repeat(d),
            ")".repeat(d)
        ),
        "force" => format!(
            "{head}, generalized_force(x = k * {}x{})",
            "sin(".repeat(d),
            ")".repeat(d)
        ),
        "product" => format!(
            "{head}, potential = k / 2.0 * ({}x{}).powi(2)",
            "x * (0.5 + ".repeat(d),
            ")".repeat(d)
        ),
        "power" => format!(
            "{head}, potential = k / 2.0 * ({}x{}).powi(2)",
            "x * (1.0 + ".repeat(d),
            ").powf(0.5)".repeat(d)
        ),
        "sum" => format!(
            "{head}, potential = {}0.0{}",
            "(k / 2.0 * x.powi(2) + ".repeat(d),
            ")".repeat(d)
        ),
        "define" => {
            let mut defines = vec!["s0 = x.sin()".to_string()];
            for i in 1..d {
                defines.push(format!("s{i} = s{}.sin()", i - 1));
            }
            format!(
                "coordinates(x), define({}), kinetic = m / 2.0 * dot(x).powi(2), potential = k / 2.0 * s{}.powi(2)",
                defines.join(", "),
                d - 1
            )
        }
        other => panic!("unknown kind {other}"),
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let kind = args.next().unwrap_or_else(|| "sin".to_string());
    let d: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let text = attribute(&kind, d);
    let start = Instant::now();
    let model = RuntimeModel::new(&text, &["m", "k"]);
    let elapsed = start.elapsed();
    match model {
        Ok(model) => {
            let k = model.linearize(&[1.0, 1.0]).map(|l| l.stiffness()[(0, 0)]);
            println!(
                "{kind} d = {d}: {:.3} s, stiffness at k = 1: {k:?}",
                elapsed.as_secs_f64()
            );
        }
        Err(e) => println!("{kind} d = {d}: {:.3} s, error: {e}", elapsed.as_secs_f64()),
    }
}
