//! Rust code for the `#[lagrangian]` impl, as text (the macro parses it into tokens).
//! Straight-line arithmetic from the compiled tapes, shared subexpressions bound once, zero
//! entries skipped; every runtime item named through the user's path to the crate; no
//! allocation beyond the returned values.
//!
//! Invariant of the slicing below: a tape has exactly the roots it was compiled from (`2n` then
//! one per entry for a linearization, `n(n+1)/2 + n` for the accelerations), and the generated
//! code indexes `q`, `dq`, `u` only after their lengths are checked (`read_inputs`).

use super::derive::Derivation;
use super::program::{LinearizationProgram, NonlinearProgram, Variable, variables};
use super::text::SymbolicText;
use crate::symbolic::sym::{Tape, float_literal};
use std::fmt::Write;

fn string_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("{s:?}")).collect();
    format!("&[{}]", quoted.join(", "))
}

struct Emitter<'a> {
    vars: Vec<Option<Variable>>,
    d: &'a Derivation,
    out: String,
}

impl Emitter<'_> {
    fn line(&mut self, s: &str) {
        self.out.push_str(s);
        self.out.push('\n');
    }

    /// Prints `tape` with every symbol as its bound local; returns the root expressions.
    fn tape(&mut self, tape: &Tape, prefix: &str) -> Vec<String> {
        let vars = &self.vars;
        let (code, roots) = tape.emit_rust(prefix, &|s| match vars.get(s).copied().flatten() {
            Some(v) => v.rust_name(),
            None => "f64::NAN".to_string(),
        });
        self.out.push_str(&code);
        roots
    }

    /// Binds the parameters and the `q`, `dq`, `u`, `t` asked for, after checking them: one
    /// branch-free test (lengths, and `Σ 0·x` finite, which holds exactly when every value is
    /// finite) on the hot path; only when it fails, the checks that name the value at fault.
    fn read_inputs(&mut self, q: bool, dq: bool, u: bool, t: bool) {
        let n = self.d.coordinates.len();
        let r = self.d.inputs.len();
        for (k, p) in self.d.parameters.iter().enumerate() {
            let _ = writeln!(self.out, "let __p{k}: f64 = self.{p};");
        }
        let parameters: Vec<String> = (0..self.d.parameters.len())
            .map(|k| format!("__p{k}"))
            .collect();
        let mut scalars = parameters.clone();
        if t {
            scalars.push("t".to_string());
        }
        let vectors = [
            (q, "coordinate", "Self::COORDINATES", "q", "__q", n),
            (dq, "velocity", "Self::COORDINATES", "dq", "__v", n),
            (u, "input", "Self::INPUTS", "u", "__u", r),
        ];
        let mut fast = vec![format!(
            "__eom::__private::all_finite(&[{}])",
            scalars.join(", ")
        )];
        for &(flag, _, _, slice, _, count) in &vectors {
            if flag {
                fast.push(format!(
                    "{slice}.len() == {count} && __eom::__private::all_finite({slice})"
                ));
            }
        }
        let _ = writeln!(self.out, "if !({}) {{", fast.join(" && "));
        let _ = writeln!(
            self.out,
            "__eom::__private::check_parameters(Self::PARAMETERS, &[{}])?;",
            parameters.join(", ")
        );
        if t {
            self.line("__eom::__private::check_time(t)?;");
        }
        for &(flag, what, names, slice, _, _) in &vectors {
            if flag {
                let _ = writeln!(
                    self.out,
                    "__eom::__private::check_vector({what:?}, {names}, {slice})?;"
                );
            }
        }
        self.line("}");
        if t {
            self.line("let __time: f64 = t;");
        }
        for &(flag, _, _, slice, prefix, count) in &vectors {
            if flag {
                for i in 0..count {
                    let _ = writeln!(self.out, "let {prefix}{i}: f64 = {slice}[{i}];");
                }
            }
        }
    }

    fn symmetric_fill(
        &mut self,
        target: &str,
        roots: &[String],
        n: usize,
        index: &dyn Fn(usize, usize) -> String,
    ) {
        let mut k = 0;
        for i in 0..n {
            for j in i..n {
                let v = &roots[k];
                k += 1;
                if *v == float_literal(0.0) {
                    continue;
                }
                let _ = writeln!(self.out, "{target}[{}] = {v};", index(i, j));
                if i != j {
                    let _ = writeln!(
                        self.out,
                        "{target}[{}] = {target}[{}];",
                        index(j, i),
                        index(i, j)
                    );
                }
            }
        }
    }

    /// The entry table of `program` as a `const` and its root values as one array: what
    /// `__private::linearize_at_equilibrium` and `__private::assemble_operating_point` take.
    fn linear_values(&mut self, program: &LinearizationProgram, roots: &[String]) {
        let entries: Vec<String> = program
            .entries
            .iter()
            .map(|(kind, i, j)| format!("(__eom::MatrixKind::{kind:?}, {i}, {j})"))
            .collect();
        let _ = writeln!(
            self.out,
            "const __ENTRIES: &[(__eom::MatrixKind, usize, usize)] = &[{}];",
            entries.join(", ")
        );
        let _ = writeln!(
            self.out,
            "let __values: [f64; {}] = [{}];",
            roots.len(),
            roots.join(", ")
        );
    }
}

/// The whole impl block for `ty`, using `krate` (e.g. `::eom`) for runtime items.
pub fn emit_impl(d: &mut Derivation, ty: &str, krate: &str) -> String {
    let nonlinear = NonlinearProgram::new(d);
    let d: &Derivation = d;
    let text = SymbolicText::of(d);
    let n = d.coordinates.len();
    let r = d.inputs.len();
    let mut e = Emitter {
        vars: variables(d),
        d,
        out: String::new(),
    };
    let _ = writeln!(
        e.out,
        "const _: () = {{\nuse {krate} as __eom;\n#[automatically_derived]\n#[allow(unused, clippy::all, clippy::pedantic, clippy::nursery)]\nimpl __eom::Lagrangian for {ty} {{"
    );
    let _ = writeln!(
        e.out,
        "const COORDINATES: &'static [&'static str] = {};",
        string_list(&d.coordinates)
    );
    let _ = writeln!(
        e.out,
        "const INPUTS: &'static [&'static str] = {};",
        string_list(&d.inputs)
    );
    let _ = writeln!(
        e.out,
        "const PARAMETERS: &'static [&'static str] = {};",
        string_list(&d.parameters)
    );
    let _ = writeln!(e.out, "const DOF: usize = {n};");
    let fields: Vec<String> = d.parameters.iter().map(|p| format!("self.{p}")).collect();
    let _ = writeln!(
        e.out,
        "fn parameter_values(&self) -> ::std::vec::Vec<f64> {{ ::std::vec![{}] }}",
        fields.join(", ")
    );

    // equilibrium()
    e.line("fn equilibrium(&self) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {");
    e.read_inputs(false, false, false, false);
    if let Some(tape) = &nonlinear.equilibrium {
        let roots = e.tape(tape, "__e");
        let _ = writeln!(
            e.out,
            "::core::result::Result::Ok(__eom::nalgebra::DVector::from_vec(::std::vec![{}]))",
            roots.join(", ")
        );
    } else if let Some(tape) = &nonlinear.equilibrium_guess {
        let roots = e.tape(tape, "__e");
        let _ = writeln!(e.out, "let __guess: [f64; {n}] = [{}];", roots.join(", "));
        let _ = writeln!(e.out, "let __no_input = [0.0f64; {r}];");
        e.line("__eom::__private::newton_equilibrium(&__guess, |__q| self.linearize_at(__q, &__no_input))");
    }
    e.line("}");

    // linearize_at()
    e.line("fn linearize_at(&self, q: &[f64], u: &[f64]) -> ::core::result::Result<__eom::OperatingPoint, __eom::Error> {");
    e.read_inputs(true, false, true, false);
    let roots = e.tape(&nonlinear.operating_point.tape, "__t");
    e.linear_values(&nonlinear.operating_point, &roots);
    e.line("__eom::__private::assemble_operating_point(__ENTRIES, &__values, Self::COORDINATES, Self::INPUTS, q, u)");
    e.line("}");

    // linearize()
    e.line("fn linearize(&self) -> ::core::result::Result<__eom::LinearModel, __eom::Error> {");
    match LinearizationProgram::new(d) {
        Some(program) => {
            e.read_inputs(false, false, false, false);
            let roots = e.tape(&program.tape, "__t");
            e.linear_values(&program, &roots);
            e.line("__eom::__private::linearize_at_equilibrium(__ENTRIES, &__values, Self::COORDINATES, Self::INPUTS)");
        }
        None => {
            let _ = writeln!(
                e.out,
                "let __q = self.equilibrium()?;\nlet __point = self.linearize_at(__q.as_slice(), &[0.0f64; {r}])?;"
            );
            e.line("__eom::__private::check_equilibrium(Self::COORDINATES, __point.residual.as_slice(), __point.residual_scale.as_slice())?;");
            e.line("::core::result::Result::Ok(__point.model)");
        }
    }
    e.line("}");

    // mass_matrix_at()
    e.line("fn mass_matrix_at(&self, q: &[f64]) -> ::core::result::Result<__eom::nalgebra::DMatrix<f64>, __eom::Error> {");
    e.read_inputs(true, false, false, false);
    let roots = e.tape(&nonlinear.mass, "__t");
    let _ = writeln!(
        e.out,
        "let mut __m: __eom::nalgebra::DMatrix<f64> = __eom::nalgebra::DMatrix::zeros({n}, {n});"
    );
    e.symmetric_fill("__m", &roots, n, &|i, j| format!("({i}, {j})"));
    e.line("::core::result::Result::Ok(__m)");
    e.line("}");

    // forcing_at()
    e.line("fn forcing_at(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {");
    e.read_inputs(true, true, true, true);
    let roots = e.tape(&nonlinear.forcing, "__t");
    let _ = writeln!(
        e.out,
        "::core::result::Result::Ok(__eom::nalgebra::DVector::from_vec(::std::vec![{}]))",
        roots.join(", ")
    );
    e.line("}");

    // generalized_forces()
    e.line("fn generalized_forces(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {");
    e.read_inputs(true, true, true, true);
    let roots = e.tape(&nonlinear.generalized_forces, "__t");
    let _ = writeln!(
        e.out,
        "::core::result::Result::Ok(__eom::nalgebra::DVector::from_vec(::std::vec![{}]))",
        roots.join(", ")
    );
    e.line("}");

    // accelerations()
    e.line("fn accelerations(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {");
    e.read_inputs(true, true, true, true);
    let roots = e.tape(&nonlinear.accelerations, "__t");
    let upper = n * (n + 1) / 2;
    let _ = writeln!(e.out, "let mut __mass = [[0.0f64; {n}]; {n}];");
    e.symmetric_fill("__mass", &roots[..upper], n, &|i, j| format!("{i}][{j}"));
    let _ = writeln!(
        e.out,
        "let mut __rhs: [f64; {n}] = [{}];",
        roots[upper..].join(", ")
    );
    e.line("__eom::__private::solve_mass_array(&__mass, &mut __rhs, Self::COORDINATES, q)?;");
    e.line("::core::result::Result::Ok(__eom::nalgebra::DVector::from_column_slice(&__rhs))");
    e.line("}");

    // energy()
    e.line(
        "fn energy(&self, q: &[f64], dq: &[f64]) -> ::core::result::Result<f64, __eom::Error> {",
    );
    e.read_inputs(true, true, false, false);
    let roots = e.tape(&nonlinear.energy, "__t");
    let _ = writeln!(e.out, "::core::result::Result::Ok({})", roots[0]);
    e.line("}");

    // symbolic(): every string in one constant (thousands of `String::from` calls would make
    // the user's release build crawl).
    let flat = text.to_flat();
    let quoted: Vec<String> = flat.iter().map(|s| format!("{s:?}")).collect();
    let _ = writeln!(
        e.out,
        "fn symbolic() -> __eom::SymbolicText {{\nconst __TEXT: &[&str] = &[{}];\n__eom::SymbolicText::from_flat({n}, {r}, {}, {}, __TEXT)\n}}",
        quoted.join(", "),
        !text.equilibrium().is_empty(),
        d.linearized.is_some()
    );
    e.line("}\n};");

    e.out
}

/// The stub impl emitted beside `compile_error!`, so that one mistake gives one error.
pub fn emit_stub(ty: &str, krate: &str) -> String {
    let unreachable = "{ ::core::unreachable!() }";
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
fn parameter_values(&self) -> ::std::vec::Vec<f64> {unreachable}
fn equilibrium(&self) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {unreachable}
fn linearize(&self) -> ::core::result::Result<__eom::LinearModel, __eom::Error> {unreachable}
fn linearize_at(&self, q: &[f64], u: &[f64]) -> ::core::result::Result<__eom::OperatingPoint, __eom::Error> {unreachable}
fn mass_matrix_at(&self, q: &[f64]) -> ::core::result::Result<__eom::nalgebra::DMatrix<f64>, __eom::Error> {unreachable}
fn forcing_at(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {unreachable}
fn generalized_forces(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {unreachable}
fn accelerations(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> ::core::result::Result<__eom::nalgebra::DVector<f64>, __eom::Error> {unreachable}
fn energy(&self, q: &[f64], dq: &[f64]) -> ::core::result::Result<f64, __eom::Error> {unreachable}
fn symbolic() -> __eom::SymbolicText {unreachable}
}}
}};"
    )
}
