//! Rust code for the `#[lagrangian]` impl, as text (the macro parses it into tokens).
//! Straight-line arithmetic from the [`LinearizationProgram`], shared subexpressions bound once,
//! zero entries skipped; every runtime item named through the user's path to the crate.

use super::derive::Derivation;
use super::program::{LinearizationProgram, MatrixKind};
use super::text::{SymbolicText, TextMatrix};
use crate::sym::Tape;
use std::fmt::Write;

fn string_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("{s:?}")).collect();
    format!("&[{}]", quoted.join(", "))
}

fn text_matrix(m: &TextMatrix) -> String {
    let rows: Vec<String> = m
        .iter()
        .map(|row| {
            let cells: Vec<String> = row.iter().map(|s| format!("{s:?}.to_string()")).collect();
            format!("vec![{}]", cells.join(", "))
        })
        .collect();
    format!("vec![{}]", rows.join(", "))
}

fn text_vector(v: &[String]) -> String {
    let cells: Vec<String> = v.iter().map(|s| format!("{s:?}.to_string()")).collect();
    format!("vec![{}]", cells.join(", "))
}

/// Statements binding `__p{k}` to the fields and checking they are finite.
fn read_parameters(d: &Derivation, krate: &str) -> String {
    let mut s = String::new();
    for (k, p) in d.parameters.iter().enumerate() {
        let _ = writeln!(s, "let __p{k}: f64 = self.{p};");
    }
    let names = string_list(&d.parameters);
    let values: Vec<String> = (0..d.parameters.len()).map(|k| format!("__p{k}")).collect();
    let _ = writeln!(
        s,
        "{krate}::__private::check_parameters({names}, &[{}])?;",
        values.join(", ")
    );
    s
}

/// The whole impl block for `ty`, using `krate` (e.g. `::eom`) for runtime items.
pub fn emit_impl(d: &Derivation, ty: &str, krate: &str) -> String {
    let text = SymbolicText::of(d);
    let n = d.coordinates.len();
    let r = d.inputs.len();
    let mut out = String::new();
    let _ = writeln!(out, "const _: () = {{");
    let _ = writeln!(out, "use {krate} as __eom;");
    let _ = writeln!(out, "#[automatically_derived]");
    let _ = writeln!(
        out,
        "#[allow(unused, clippy::all, clippy::pedantic, clippy::nursery)]"
    );
    let _ = writeln!(out, "impl __eom::Lagrangian for {ty} {{");
    let _ = writeln!(
        out,
        "const COORDINATES: &'static [&'static str] = {};",
        string_list(&d.coordinates)
    );
    let _ = writeln!(
        out,
        "const INPUTS: &'static [&'static str] = {};",
        string_list(&d.inputs)
    );
    let _ = writeln!(
        out,
        "const PARAMETERS: &'static [&'static str] = {};",
        string_list(&d.parameters)
    );
    let _ = writeln!(out, "const DOF: usize = {n};");
    let fields: Vec<String> = d.parameters.iter().map(|p| format!("self.{p}")).collect();
    let _ = writeln!(
        out,
        "fn parameter_values(&self) -> ::std::vec::Vec<f64> {{ ::std::vec![{}] }}",
        fields.join(", ")
    );

    // equilibrium()
    let _ = writeln!(
        out,
        "fn equilibrium(&self) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {{"
    );
    match &d.equilibrium {
        Some(qe) => {
            out.push_str(&read_parameters(d, "__eom"));
            let tape = Tape::new(&d.arena, qe);
            let symbols: Vec<usize> = d
                .parameters
                .iter()
                .map(|p| d.arena.find_symbol(p).map_or(usize::MAX, |s| s.index()))
                .collect();
            let (code, roots) =
                tape.emit_rust("__e", &|s| match symbols.iter().position(|&x| x == s) {
                    Some(k) => format!("__p{k}"),
                    None => "f64::NAN".to_string(),
                });
            out.push_str(&code);
            let _ = writeln!(
                out,
                "::core::result::Result::Ok(__eom::nalgebra::DVector::from_vec(::std::vec![{}]))",
                roots.join(", ")
            );
        }
        None => {
            let _ = writeln!(
                out,
                "::core::result::Result::Err(__eom::Error::Derivation {{ message: ::std::string::String::from(\"equilibrium(solve(...)) is not available yet\") }})"
            );
        }
    }
    let _ = writeln!(out, "}}");

    // linearize()
    let _ = writeln!(
        out,
        "fn linearize(&self) -> ::core::result::Result<__eom::LinearModel, __eom::Error> {{"
    );
    match LinearizationProgram::new(d) {
        Some(program) => {
            out.push_str(&read_parameters(d, "__eom"));
            let (code, roots) = program.emit();
            out.push_str(&code);
            let residual: Vec<&str> = roots[..n].iter().map(String::as_str).collect();
            let scale: Vec<&str> = roots[n..2 * n].iter().map(String::as_str).collect();
            let _ = writeln!(
                out,
                "__eom::__private::check_equilibrium(Self::COORDINATES, &[{}], &[{}])?;",
                residual.join(", "),
                scale.join(", ")
            );
            for kind in MatrixKind::ALL {
                let (rows, cols) = if kind == MatrixKind::Input {
                    (n, r)
                } else {
                    (n, n)
                };
                let _ = writeln!(
                    out,
                    "let mut __{kind:?}: __eom::nalgebra::DMatrix<f64> = __eom::nalgebra::DMatrix::zeros({rows}, {cols});"
                );
            }
            for (&(kind, i, j), value) in program.entries.iter().zip(&roots[2 * n..]) {
                let _ = writeln!(out, "__{kind:?}[({i}, {j})] = {value};");
            }
            let _ = writeln!(
                out,
                "__eom::LinearModel::builder(__Mass, __Stiffness).damping(__Damping).gyroscopic(__Gyroscopic).circulatory(__Circulatory).input_matrix(__Input).coordinates(Self::COORDINATES.iter().copied()).inputs(Self::INPUTS.iter().copied()).build()"
            );
        }
        None => {
            let _ = writeln!(out, "let __q = self.equilibrium()?;");
            let _ = writeln!(
                out,
                "::core::result::Result::Err(__eom::Error::Derivation {{ message: ::std::string::String::from(\"equilibrium(solve(...)) is not available yet\") }})"
            );
        }
    }
    let _ = writeln!(out, "}}");

    // symbolic()
    let _ = writeln!(out, "fn symbolic() -> __eom::lagrange::SymbolicText {{");
    let _ = writeln!(out, "__eom::lagrange::SymbolicText {{");
    let _ = writeln!(out, "coordinates: {},", text_vector(&text.coordinates));
    let _ = writeln!(out, "inputs: {},", text_vector(&text.inputs));
    let _ = writeln!(out, "mass_matrix: {},", text_matrix(&text.mass_matrix));
    let _ = writeln!(out, "forcing: {},", text_vector(&text.forcing));
    let _ = writeln!(out, "equilibrium: {},", text_vector(&text.equilibrium));
    for (field, m) in [
        ("mass", &text.mass),
        ("damping", &text.damping),
        ("gyroscopic", &text.gyroscopic),
        ("stiffness", &text.stiffness),
        ("circulatory", &text.circulatory),
        ("input", &text.input),
    ] {
        let _ = writeln!(out, "{field}: {},", text_matrix(m));
    }
    let _ = writeln!(out, "}}");
    let _ = writeln!(out, "}}");
    let _ = writeln!(out, "}}");
    let _ = writeln!(out, "}};");
    out
}

/// The stub impl emitted beside `compile_error!`, so that one mistake gives one error.
pub fn emit_stub(ty: &str, krate: &str) -> String {
    format!(
        "const _: () = {{
use {krate} as __eom;
#[automatically_derived]
#[allow(unused, clippy::all)]
impl __eom::Lagrangian for {ty} {{
const COORDINATES: &'static [&'static str] = &[];
const INPUTS: &'static [&'static str] = &[];
const PARAMETERS: &'static [&'static str] = &[];
const DOF: usize = 0;
fn parameter_values(&self) -> ::std::vec::Vec<f64> {{ ::core::unreachable!() }}
fn equilibrium(&self) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {{ ::core::unreachable!() }}
fn linearize(&self) -> ::core::result::Result<__eom::LinearModel, __eom::Error> {{ ::core::unreachable!() }}
fn symbolic() -> __eom::lagrange::SymbolicText {{ ::core::unreachable!() }}
}}
}};"
    )
}
