//! The runtime entry point: the same keys as `#[lagrangian(...)]`, as strings, give the same
//! derivation and the same matrices — no compiler in the loop.
//!
//! ```
//! use eom_core::bridge::RuntimeModel;
//! let model = RuntimeModel::new(
//!     "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k / 2.0 * x.powi(2)",
//!     &["m", "k"],
//! )?;
//! let linear = model.linearize(&[2.0, 8.0])?;
//! assert_eq!(linear.stiffness()[(0, 0)], 8.0);
//! # Ok::<(), eom_core::Error>(())
//! ```

mod constraints;

use super::assemble::linearize_at_equilibrium;
use super::checks::{all_finite, check_parameters, check_time, check_vector};
use super::finite_outputs::{check_accelerations, check_mass_and_forcing};
use super::mass_solve::solve_mass;
use super::operating_point::{OperatingPoint, assemble_operating_point};
use super::worker::on_derivation_thread;
use crate::Error;
use crate::numeric::LinearModel;
use crate::symbolic::program::{
    LinearizationProgram, NonlinearProgram, Variable, symbol_values, variables,
};
use crate::symbolic::{Derivation, ModelSpec, SymbolicText, text_parser};
use nalgebra::DVector;

/// A model derived at run time from the text of a `#[lagrangian(...)]` attribute: the same
/// derivation, the same tapes and so the same numbers as the generated code.
///
/// ```
/// use eom_core::bridge::RuntimeModel;
/// let model = RuntimeModel::new(
///     "coordinates(x), inputs(f), kinetic = m / 2.0 * dot(x).powi(2), \
///      potential = k / 2.0 * x.powi(2), force(f, along = x)",
///     &["m", "k"],
/// )?;
/// assert_eq!(model.coordinates(), ["x"]);
/// assert_eq!(model.symbolic().stiffness(), &[["k"]]);
/// let nonlinear = model.nonlinear(&[2.0, 8.0])?;
/// let a = nonlinear.accelerations(0.0, &[0.5], &[0.0], &[1.0])?;
/// assert!((a[0] + 1.5).abs() < 1e-15);
/// # Ok::<(), eom_core::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct RuntimeModel {
    derivation: Derivation,
    program: Option<LinearizationProgram>,
}

impl RuntimeModel {
    /// Derives the model declared by `attribute` (the text inside `#[lagrangian(...)]`) for a
    /// struct whose fields are `parameters`.
    ///
    /// # Errors
    /// [`Error::Derivation`] with every problem of the text, each quoting its tokens (at most 80
    /// characters of them) and giving their line and column in `attribute`,
    /// as the macro reports them at compile time (unknown keys and names, unsupported syntax, a
    /// kinetic energy beyond quadratic in the velocities, a dissipation function without
    /// velocities, …); a parameter name given twice in `parameters`.
    ///
    /// ```
    /// use eom_core::{Error, bridge::RuntimeModel};
    /// let err = RuntimeModel::new("coordinates(x), kinetic = m / 2.0 * dot(y).powi(2)", &["m"]);
    /// assert!(matches!(err, Err(Error::Derivation { message })
    ///     if message.contains("`y`") && message.contains("line 1, column 41")));
    /// ```
    pub fn new(attribute: &str, parameters: &[&str]) -> Result<RuntimeModel, Error> {
        check_parameter_names(parameters)?;
        let parameters: Vec<String> = parameters.iter().map(|p| (*p).to_string()).collect();
        // The common case, read directly and derived on this thread (its nesting is bounded);
        // anything else — and every error — takes the general path.
        let derivation = match text_parser::derive(attribute, &parameters) {
            Some(d) => d,
            None => derive_general(attribute, &parameters)?,
        };
        let program = LinearizationProgram::new(&derivation);
        Ok(RuntimeModel {
            derivation,
            program,
        })
    }

    /// The coordinate names, in order (as [`RuntimeModel`]'s example shows).
    pub fn coordinates(&self) -> &[String] {
        &self.derivation.coordinates
    }
    /// The input names, in order.
    pub fn inputs(&self) -> &[String] {
        &self.derivation.inputs
    }
    /// The parameter names, in the order [`RuntimeModel::linearize`] and
    /// [`RuntimeModel::nonlinear`] take their values.
    pub fn parameters(&self) -> &[String] {
        &self.derivation.parameters
    }
    /// The derivation as text (as [`RuntimeModel`]'s example shows).
    pub fn symbolic(&self) -> SymbolicText {
        SymbolicText::of(&self.derivation)
    }

    /// Evaluates the linearized model `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu` for the parameter
    /// values (in the order given to [`RuntimeModel::new`]), checking that the declared
    /// equilibrium is one.
    ///
    /// # Errors
    /// A parameter vector of the wrong length or with a non-finite value (named); a model whose
    /// equilibrium is solved for at run time ([`Error::Derivation`]: linearize it with
    /// [`NonlinearRuntime::linearize_at`] at the equilibrium, or with the generated code); a
    /// declared equilibrium that is not one ([`Error::NotAnEquilibrium`]); linearized matrices
    /// that depend on time ([`Error::TimeDependentMatrix`], prescribed motion that does not drop
    /// out); matrices that fail
    /// [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build).
    ///
    /// ```
    /// use eom_core::bridge::RuntimeModel;
    /// let model = RuntimeModel::new(
    ///     "coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k / 2.0 * x.powi(2)",
    ///     &["m", "k"],
    /// )?;
    /// let linear = model.linearize(&[2.0, 8.0])?;
    /// assert_eq!((linear.mass()[(0, 0)], linear.stiffness()[(0, 0)]), (2.0, 8.0));
    /// assert!(model.linearize(&[2.0]).is_err());
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    pub fn linearize(&self, parameters: &[f64]) -> Result<LinearModel, Error> {
        let d = &self.derivation;
        if !d.constraints.is_empty() {
            return self.constrained_linearization(parameters).map(|l| l.model);
        }
        let Some(program) = &self.program else {
            return Err(Error::Derivation {
                message: "this model's equilibrium is solved for at run time; linearize it with the generated code".to_string(),
            });
        };
        if let Some((entry, expression)) = &d.time_dependence {
            return Err(Error::TimeDependentMatrix {
                entry: entry.clone(),
                expression: expression.clone(),
            });
        }
        self.check_parameter_values(parameters)?;
        let symbols = symbol_values(&variables(d), parameters, 0.0, &[], &[], &[]);
        let values = program.tape.eval_vec(&symbols);
        let coordinates: Vec<&str> = d.coordinates.iter().map(String::as_str).collect();
        let inputs: Vec<&str> = d.inputs.iter().map(String::as_str).collect();
        linearize_at_equilibrium(&program.entries, &values, &coordinates, &inputs)
    }
}

impl RuntimeModel {
    /// Compiles the nonlinear functions (M(q), f, accelerations, energy, operating points) for
    /// parameter values (in the order given to [`RuntimeModel::new`]).
    ///
    /// # Errors
    /// A parameter vector of the wrong length or with a non-finite value (named).
    ///
    /// ```
    /// use eom_core::bridge::RuntimeModel;
    /// let model = RuntimeModel::new(
    ///     "coordinates(theta), kinetic = m / 2.0 * dot(theta).powi(2), potential = -m * g * theta.cos()",
    ///     &["m", "g"],
    /// )?;
    /// let pendulum = model.nonlinear(&[1.0, 9.81])?;
    /// assert_eq!(pendulum.energy(&[0.0], &[2.0])?, 2.0 - 9.81);
    /// assert!(model.nonlinear(&[1.0, f64::NAN]).is_err());
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    pub fn nonlinear(&self, parameters: &[f64]) -> Result<NonlinearRuntime, Error> {
        self.check_parameter_values(parameters)?;
        let mut derivation = self.derivation.clone();
        let program = NonlinearProgram::new(&mut derivation);
        let constraints = constraints::RuntimeConstraints::new(&mut derivation);
        Ok(NonlinearRuntime {
            constraints,
            variables: variables(&derivation),
            coordinates: derivation.coordinates.clone(),
            inputs: derivation.inputs.clone(),
            parameters: parameters.to_vec(),
            program,
        })
    }
}

impl RuntimeModel {
    /// One value per parameter, each finite; errors name the parameter.
    fn check_parameter_values(&self, parameters: &[f64]) -> Result<(), Error> {
        let d = &self.derivation;
        if parameters.len() != d.parameters.len() {
            return Err(Error::DimensionMismatch {
                matrix: "parameter vector",
                expected: (d.parameters.len(), 1),
                found: (parameters.len(), 1),
            });
        }
        let names: Vec<&str> = d.parameters.iter().map(String::as_str).collect();
        check_parameters(&names, parameters)
    }
}

/// The nonlinear functions of a [`RuntimeModel`] at fixed parameter values, evaluated from the
/// same tapes the macro prints.
#[derive(Debug, Clone)]
pub struct NonlinearRuntime {
    constraints: Option<constraints::RuntimeConstraints>,
    variables: Vec<Option<Variable>>,
    coordinates: Vec<String>,
    inputs: Vec<String>,
    parameters: Vec<f64>,
    program: NonlinearProgram,
}

impl NonlinearRuntime {
    fn names(&self) -> (Vec<&str>, Vec<&str>) {
        (
            self.coordinates.iter().map(String::as_str).collect(),
            self.inputs.iter().map(String::as_str).collect(),
        )
    }

    /// Checks the sizes and finiteness of `q` and `q̇` (named errors).
    fn check_coordinates_and_velocities(&self, q: &[f64], dq: &[f64]) -> Result<(), Error> {
        let (c, _) = self.names();
        check_vector("coordinate", &c, q)?;
        check_vector("velocity", &c, dq)
    }

    /// Checks `t`, `q`, `q̇` and `u` (named errors).
    fn check_state(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> Result<(), Error> {
        check_time(t)?;
        self.check_coordinates_and_velocities(q, dq)?;
        check_vector("input", &self.names().1, u)
    }

    /// The accelerations solving `M(q) q̈ = f(q, q̇, u, t)` (Cholesky, falling back to LU), as
    /// [`Lagrangian::accelerations`](crate::bridge::Lagrangian::accelerations) does.
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `t`, `q`, `dq`, `u` (named); a singular M(q)
    /// ([`Error::SingularMassMatrix`], naming the coordinate); an entry of M(q) or f, or an
    /// acceleration, that is not finite at this state ([`Error::NonFiniteResult`], naming it).
    ///
    /// ```
    /// use eom_core::bridge::RuntimeModel;
    /// let model = RuntimeModel::new(
    ///     "coordinates(theta), kinetic = m / 2.0 * dot(theta).powi(2), potential = -m * g * theta.cos()",
    ///     &["m", "g"],
    /// )?;
    /// let pendulum = model.nonlinear(&[2.0, 9.81])?;
    /// let a = pendulum.accelerations(0.0, &[0.5], &[0.0], &[])?;
    /// assert!((a[0] + 9.81 * 0.5f64.sin()).abs() < 1e-14);
    /// assert!(pendulum.accelerations(0.0, &[0.5, 0.1], &[0.0], &[]).is_err());
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    pub fn accelerations(
        &self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        u: &[f64],
    ) -> Result<DVector<f64>, Error> {
        if self.constraints.is_some() {
            return self
                .accelerations_and_multipliers(t, q, dq, u)
                .map(|a| a.accelerations);
        }
        self.unconstrained_accelerations(t, q, dq, u)
    }

    /// `M(q) q̈ = f` solved, ignoring constraints.
    fn unconstrained_accelerations(
        &self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        u: &[f64],
    ) -> Result<DVector<f64>, Error> {
        self.check_state(t, q, dq, u)?;
        let c = self.names().0;
        let n = c.len();
        let symbols = symbol_values(&self.variables, &self.parameters, t, q, dq, u);
        let values = self.program.accelerations.eval_vec(&symbols);
        let upper = n * (n + 1) / 2;
        let mut mass = vec![0.0; n * n];
        let mut k = 0;
        for a in 0..n {
            for b in a..n {
                mass[a * n + b] = values[k];
                mass[b * n + a] = values[k];
                k += 1;
            }
        }
        let mut rhs = values[upper..].to_vec();
        // As the generated code: a non-finite M(q), f or q̈ is an error naming the entry.
        if !(all_finite(&mass) && all_finite(&rhs)) {
            check_mass_and_forcing(Some(&mass), &rhs, &c, t, q, dq)?;
        }
        solve_mass(&mut mass, &mut rhs, &mut vec![0.0; n], &c, q)?;
        check_accelerations(&rhs, &c, t, q, dq)?;
        Ok(DVector::from_vec(rhs))
    }

    /// `T + V` with the inputs at zero (see [`RuntimeModel::nonlinear`]'s example).
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `q`, `dq` (named).
    pub fn energy(&self, q: &[f64], dq: &[f64]) -> Result<f64, Error> {
        self.check_coordinates_and_velocities(q, dq)?;
        let symbols = symbol_values(&self.variables, &self.parameters, 0.0, q, dq, &[]);
        Ok(self.program.energy.eval_vec(&symbols)[0])
    }

    /// Jacobi's integral `h = Σ q̇ᵢ ∂T/∂q̇ᵢ − T + V = T₂ − T₀ + V` with the inputs at zero, as
    /// [`Lagrangian::jacobi_integral`](crate::bridge::Lagrangian::jacobi_integral) computes it
    /// (the same tape): conserved without explicit time, dissipation or generalized forces.
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `q`, `dq` (named).
    ///
    /// ```
    /// use eom_core::bridge::RuntimeModel;
    /// // A mass in a frame turning at w: T₀ = m w² x² / 2 is not part of h.
    /// let model = RuntimeModel::new(
    ///     "coordinates(x), kinetic = m / 2.0 * (dot(x).powi(2) + w.powi(2) * x.powi(2)), \
    ///      potential = k / 2.0 * x.powi(2)",
    ///     &["m", "w", "k"],
    /// )?;
    /// let rotating = model.nonlinear(&[1.0, 2.0, 8.0])?;
    /// assert_eq!(rotating.jacobi_integral(&[1.0], &[3.0])?, 4.5 - 2.0 + 4.0);
    /// assert_eq!(rotating.energy(&[1.0], &[3.0])?, 4.5 + 2.0 + 4.0);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    pub fn jacobi_integral(&self, q: &[f64], dq: &[f64]) -> Result<f64, Error> {
        self.check_coordinates_and_velocities(q, dq)?;
        let symbols = symbol_values(&self.variables, &self.parameters, 0.0, q, dq, &[]);
        Ok(self.program.jacobi_integral.eval_vec(&symbols)[0])
    }

    /// The model linearized at `(q, 0, u)` with the residual force `f(q, 0, u, 0)` there (no
    /// equilibrium check).
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `q`, `u` (named); matrices that fail
    /// [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build) there.
    ///
    /// ```
    /// use eom_core::bridge::RuntimeModel;
    /// let model = RuntimeModel::new(
    ///     "coordinates(theta), kinetic = m / 2.0 * dot(theta).powi(2), potential = -m * g * theta.cos()",
    ///     &["m", "g"],
    /// )?;
    /// let pendulum = model.nonlinear(&[2.0, 9.81])?;
    /// // Upright: in equilibrium, and unstable (K = −m g).
    /// let point = pendulum.linearize_at(&[std::f64::consts::PI], &[])?;
    /// assert!(point.residual[0].abs() < 1e-14);
    /// assert_eq!(point.model.stiffness()[(0, 0)], -2.0 * 9.81);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    pub fn linearize_at(&self, q: &[f64], u: &[f64]) -> Result<OperatingPoint, Error> {
        let (c, i) = self.names();
        check_vector("coordinate", &c, q)?;
        check_vector("input", &i, u)?;
        let symbols = symbol_values(&self.variables, &self.parameters, 0.0, q, &[], u);
        let values = self.program.operating_point.tape.eval_vec(&symbols);
        assemble_operating_point(&self.program.operating_point.entries, &values, &c, &i, q, u)
    }
}

/// The general path of [`RuntimeModel::new`]: `syn`'s parser and [`lower`](crate::symbolic::lower) (the
/// macro's own), with every error at its tokens. Parsing and deriving recurse once per level of
/// nesting, so they run on a thread whose stack holds the deepest input the language accepts.
/// Reachable through the support module only, for the tests that compare it with the direct
/// reader ([`text_parser`](crate::symbolic::text_parser)).
///
/// # Errors
/// [`Error::Derivation`] with every problem of the text, each quoting its tokens.
#[doc(hidden)]
pub fn derive_general(attribute: &str, parameters: &[String]) -> Result<Derivation, Error> {
    let attribute = attribute.to_string();
    let parameters = parameters.to_vec();
    on_derivation_thread(attribute.len(), move || {
        derive_and_forget_spans(&attribute, &parameters)
    })?
}

fn derive_from_text(attribute: &str, parameters: &[String]) -> Result<Derivation, Error> {
    let tokens: proc_macro2::TokenStream = attribute.parse().map_err(|e| Error::Derivation {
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
    let derivation = Derivation::new(&spec, &idents).map_err(|e| describe(&e));
    // Dropping deep syntax trees recurses too: do it here, on this thread.
    drop(spec);
    drop(idents);
    derivation
}

/// [`derive_from_text`], then, on a derivation thread, the text's span locations are dropped
/// (`proc-macro2` keeps the source of every parse on its thread, and no span outlives the
/// call); on any other thread — the caller's, which may be a procedural macro's — they are left.
fn derive_and_forget_spans(attribute: &str, parameters: &[String]) -> Result<Derivation, Error> {
    let derivation = derive_from_text(attribute, parameters);
    if super::worker::on_a_derivation_thread() {
        proc_macro2::extra::invalidate_current_thread_spans();
    }
    derivation
}

/// The most characters of the offending text a runtime error message quotes; longer text is
/// cut there, ending in `…` (an error inside a 60 000-deep expression quotes 80 characters, not
/// the whole expression).
const SNIPPET_CHARS: usize = 80;

/// `text` if it has at most [`SNIPPET_CHARS`] characters, otherwise its first
/// `SNIPPET_CHARS − 1` characters and `…`.
fn bounded(text: &str) -> String {
    match text.char_indices().nth(SNIPPET_CHARS) {
        None => text.to_string(),
        Some(_) => {
            let cut = text
                .char_indices()
                .nth(SNIPPET_CHARS - 1)
                .map_or(text.len(), |(i, _)| i);
            format!("{}…", &text[..cut])
        }
    }
}

/// Where the first token of `tokens` is in the parsed text, as `line L, column C` (both
/// counted from 1); `None` for tokens made by the front end (a spot without source text).
fn location(tokens: &proc_macro2::TokenStream) -> Option<String> {
    let span = tokens.clone().into_iter().next()?.span();
    let range = span.byte_range();
    if range.is_empty() {
        return None;
    }
    let start = span.start();
    Some(format!("line {}, column {}", start.line, start.column + 1))
}

fn describe(errors: &[crate::symbolic::LowerError]) -> Error {
    let parts: Vec<String> = errors
        .iter()
        .map(|e| {
            let snippet = e.snippet();
            let place = location(&e.tokens);
            match place {
                _ if snippet.is_empty() => e.message.clone(),
                None if snippet == "x" => e.message.clone(),
                None => format!("{} (at `{}`)", e.message, bounded(&snippet)),
                Some(place) => format!("{} (at `{}`, {place})", e.message, bounded(&snippet)),
            }
        })
        .collect();
    Error::Derivation {
        message: parts.join("; "),
    }
}

/// Each parameter name once: the values of [`RuntimeModel::linearize`] are matched to names by
/// position, so a name given twice would make one of its values silently unused.
fn check_parameter_names(parameters: &[&str]) -> Result<(), Error> {
    for (k, name) in parameters.iter().enumerate() {
        if parameters[..k].contains(name) {
            return Err(Error::Derivation {
                message: format!(
                    "the parameter `{name}` is given twice in the parameter list (at positions {} and {}): each field of the struct is one parameter",
                    parameters[..k]
                        .iter()
                        .position(|p| p == name)
                        .map_or(0, |i| i + 1),
                    k + 1
                ),
            });
        }
    }
    Ok(())
}
