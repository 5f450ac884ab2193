//! The runtime entry point: the same keys as `#[lagrangian(...)]`, as strings, give the same
//! derivation and the same matrices — no compiler in the loop.
//!
//! ```
//! use eom_core::lagrange::runtime::RuntimeModel;
//! let model = RuntimeModel::new(
//!     "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k / 2.0 * x.powi(2)",
//!     &["m", "k"],
//! )?;
//! let linear = model.linearize(&[2.0, 8.0])?;
//! assert_eq!(linear.stiffness()[(0, 0)], 8.0);
//! # Ok::<(), eom_core::Error>(())
//! ```

use super::derive::Derivation;
use super::program::{LinearizationProgram, MatrixKind};
use super::spec::ModelSpec;
use super::text::SymbolicText;
use crate::{Error, LinearModel};
use nalgebra::DMatrix;

/// Relative tolerance of the equilibrium check: `|f_i(q_e)| ≤ EQUILIBRIUM_TOLERANCE · s_i`, with
/// `s_i` the size of the terms of `f_i` there (a bound taking |sin|, |cos| ≤ 1).
pub const EQUILIBRIUM_TOLERANCE: f64 = 1e-9;

/// A model derived at run time.
#[derive(Debug, Clone)]
pub struct RuntimeModel {
    derivation: Derivation,
    program: Option<LinearizationProgram>,
}

impl RuntimeModel {
    /// Derives the model declared by `attribute` (the text inside `#[lagrangian(...)]`) for a
    /// struct whose fields are `parameters`.
    pub fn new(attribute: &str, parameters: &[&str]) -> Result<RuntimeModel, Error> {
        let tokens: proc_macro2::TokenStream =
            attribute.parse().map_err(|e| Error::Derivation {
                message: format!("the attribute is not valid Rust tokens: {e}"),
            })?;
        let (spec, errors) = ModelSpec::parse(tokens);
        if !errors.is_empty() {
            return Err(describe(&errors));
        }
        let mut idents = Vec::with_capacity(parameters.len());
        for p in parameters {
            let ident = syn::parse_str::<proc_macro2::Ident>(p).map_err(|_| Error::Derivation {
                message: format!("`{p}` is not a valid parameter name"),
            })?;
            idents.push(ident);
        }
        let derivation = Derivation::new(&spec, &idents).map_err(|e| describe(&e))?;
        let program = LinearizationProgram::new(&derivation);
        Ok(RuntimeModel {
            derivation,
            program,
        })
    }

    /// The symbolic derivation.
    pub fn derivation(&self) -> &Derivation {
        &self.derivation
    }
    /// The derivation as text.
    pub fn symbolic(&self) -> SymbolicText {
        SymbolicText::of(&self.derivation)
    }

    /// Evaluates the linearized model for the parameter values (in the order given to
    /// [`RuntimeModel::new`]), checking that the declared equilibrium is one.
    pub fn linearize(&self, parameters: &[f64]) -> Result<LinearModel, Error> {
        let d = &self.derivation;
        let Some(program) = &self.program else {
            return Err(Error::Derivation {
                message: "this model's equilibrium is solved for at run time; linearize it with the generated code".to_string(),
            });
        };
        if parameters.len() != d.parameters.len() {
            return Err(Error::DimensionMismatch {
                matrix: "parameter vector",
                expected: (d.parameters.len(), 1),
                found: (parameters.len(), 1),
            });
        }
        let names: Vec<&str> = d.parameters.iter().map(String::as_str).collect();
        check_parameters(&names, parameters)?;
        let mut symbols = vec![f64::NAN; d.arena.symbols().count()];
        for (&s, &v) in program.parameter_symbols.iter().zip(parameters) {
            if let Some(slot) = symbols.get_mut(s) {
                *slot = v;
            }
        }
        let values = program.tape.eval_vec(&symbols);
        let n = program.dof;
        let coordinates: Vec<&str> = d.coordinates.iter().map(String::as_str).collect();
        check_equilibrium(&coordinates, &values[..n], &values[n..2 * n])?;
        let mut matrices: Vec<DMatrix<f64>> = MatrixKind::ALL
            .iter()
            .map(|k| match k {
                MatrixKind::Input => DMatrix::zeros(n, program.inputs),
                _ => DMatrix::zeros(n, n),
            })
            .collect();
        for (&(kind, i, j), &v) in program.entries.iter().zip(&values[2 * n..]) {
            let k = MatrixKind::ALL.iter().position(|x| *x == kind).unwrap_or(0);
            matrices[k][(i, j)] = v;
        }
        let mut it = matrices.into_iter();
        let mut next = || it.next().unwrap_or_else(|| DMatrix::zeros(0, 0));
        let (m, c, g, k, h, b) = (next(), next(), next(), next(), next(), next());
        LinearModel::builder(m, k)
            .damping(c)
            .gyroscopic(g)
            .circulatory(h)
            .input_matrix(b)
            .coordinates(d.coordinates.iter().cloned())
            .inputs(d.inputs.iter().cloned())
            .build()
    }
}

fn describe(errors: &[crate::lower::LowerError]) -> Error {
    let parts: Vec<String> = errors
        .iter()
        .map(|e| {
            let snippet = e.snippet();
            if snippet.is_empty() || snippet == "x" {
                e.message.clone()
            } else {
                format!("{} (at `{snippet}`)", e.message)
            }
        })
        .collect();
    Error::Derivation {
        message: parts.join("; "),
    }
}

/// Every parameter finite, or an error naming the first that is not.
pub fn check_parameters(names: &[&str], values: &[f64]) -> Result<(), Error> {
    for (name, &value) in names.iter().zip(values) {
        if !value.is_finite() {
            return Err(Error::NonFiniteValue {
                name: format!("parameter `{name}`"),
                value,
            });
        }
    }
    Ok(())
}

/// `|f_i| ≤ EQUILIBRIUM_TOLERANCE · s_i` for every coordinate, or an error naming the first
/// that fails with its residual and scale.
pub fn check_equilibrium(
    coordinates: &[&str],
    residual: &[f64],
    scale: &[f64],
) -> Result<(), Error> {
    for ((name, &r), &s) in coordinates.iter().zip(residual).zip(scale) {
        if !r.is_finite() || r.abs() > EQUILIBRIUM_TOLERANCE * s {
            return Err(Error::NotAnEquilibrium {
                coordinate: (*name).to_string(),
                residual: r,
                scale: s,
            });
        }
    }
    Ok(())
}
