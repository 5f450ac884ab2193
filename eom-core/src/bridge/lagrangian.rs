//! The trait `#[lagrangian]` implements.
//!
//! The examples of this part use `SpringMass`, a mass on a spring and a dashpot driven by a
//! force, declared as
//!
//! ```text
//! #[lagrangian(
//!     coordinates(x),
//!     inputs(f),
//!     kinetic = m / 2.0 * dot(x).powi(2),
//!     potential = k / 2.0 * x.powi(2),
//!     dissipation = c / 2.0 * dot(x).powi(2),
//!     force(f, along = x),
//! )]
//! pub struct SpringMass { pub m: f64, pub c: f64, pub k: f64 }
//! ```
//!
//! Its impl in `doc_model.rs` beside this file is what the macro's emitter generates for that
//! declaration (a unit test keeps it so).

use crate::Error;
use crate::bridge::OperatingPoint;
use crate::bridge::checks::check_vector;
use crate::bridge::constrained::{self, ConstrainedLinearization, ConstraintValues, Generated};
use crate::numeric::{ConstrainedAccelerations, LinearModel};
use crate::symbolic::SymbolicText;
use nalgebra::{DMatrix, DVector};

/// A mechanical model derived from its energies by `#[lagrangian(...)]`: the nonlinear
/// equations `M(q) q̈ = f(q, q̇, u, t)` and the linearized `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu`.
///
/// The generated code is straight-line arithmetic: no symbolic work happens at run time. Every
/// method checks what it is given (sizes, finite values, finite parameters) and names the value
/// at fault in its error.
///
/// ```
/// # include!("doc_model.rs");
/// # fn main() -> Result<(), eom_core::Error> {
/// use eom_core::bridge::Lagrangian;
/// let model = SpringMass { m: 2.0, c: 0.4, k: 8.0 };
/// assert_eq!(SpringMass::COORDINATES, ["x"]);
/// let linear = model.linearize()?;
/// assert_eq!(linear.stiffness()[(0, 0)], 8.0);
/// let a = model.accelerations(0.0, &[0.5], &[0.0], &[1.0])?;
/// assert!((a[0] - (1.0 - 8.0 * 0.5) / 2.0).abs() < 1e-15);
/// # Ok(())
/// # }
/// ```
pub trait Lagrangian {
    /// The generalized coordinates, in order.
    const COORDINATES: &'static [&'static str];
    /// The inputs, in order.
    const INPUTS: &'static [&'static str];
    /// The parameters (the struct's fields), in order.
    const PARAMETERS: &'static [&'static str];
    /// The number of degrees of freedom.
    const DOF: usize;

    /// The parameters' values, in the order of [`Lagrangian::PARAMETERS`].
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() {
    /// use eom_core::bridge::Lagrangian;
    /// let model = SpringMass { m: 2.0, c: 0.4, k: 8.0 };
    /// assert_eq!(SpringMass::PARAMETERS, ["m", "c", "k"]);
    /// assert_eq!(model.parameter_values(), [2.0, 0.4, 8.0]);
    /// # }
    /// ```
    fn parameter_values(&self) -> Vec<f64>;

    /// The equilibrium `q_e` the model is linearized about: the declared expressions, or for
    /// `equilibrium(solve(...))` Newton's method with a line search from the guess.
    ///
    /// # Errors
    /// A non-finite parameter ([`Error::NonFiniteValue`]); for `equilibrium(solve(...))`,
    /// Newton's method failing to converge ([`Error::NoConvergence`]).
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() -> Result<(), eom_core::Error> {
    /// use eom_core::bridge::Lagrangian;
    /// // No `equilibrium(...)` key: every coordinate is 0.
    /// assert_eq!(SpringMass { m: 2.0, c: 0.4, k: 8.0 }.equilibrium()?.as_slice(), [0.0]);
    /// # Ok(())
    /// # }
    /// ```
    fn equilibrium(&self) -> Result<DVector<f64>, Error>;

    /// The linearized model `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu` about the equilibrium,
    /// after checking that `f(q_e, 0, 0, 0)` vanishes (relative tolerance
    /// [`EQUILIBRIUM_TOLERANCE`](crate::bridge::EQUILIBRIUM_TOLERANCE)).
    ///
    /// # Errors
    /// A non-finite parameter; a declared equilibrium that is not one
    /// ([`Error::NotAnEquilibrium`], naming the coordinate and the residual); the errors of
    /// [`Lagrangian::equilibrium`]; linearized matrices that depend on time
    /// ([`Error::TimeDependentMatrix`]); a mass matrix that is not positive definite there, or other
    /// matrices that fail [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build).
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() -> Result<(), eom_core::Error> {
    /// use eom_core::bridge::Lagrangian;
    /// let linear = SpringMass { m: 2.0, c: 0.4, k: 8.0 }.linearize()?;
    /// assert_eq!(linear.mass()[(0, 0)], 2.0);
    /// assert_eq!(linear.damping()[(0, 0)], 0.4);
    /// assert_eq!(linear.input_matrix()[(0, 0)], 1.0);
    /// # Ok(())
    /// # }
    /// ```
    fn linearize(&self) -> Result<LinearModel, Error>;

    /// The model linearized at any operating point `(q, q̇ = 0, u)`, with the residual
    /// generalized force `f(q, 0, u, 0)` there (no equilibrium check).
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `q`, `u` or the parameters (named); matrices that fail
    /// [`LinearModelBuilder::build`](crate::numeric::LinearModelBuilder::build) there.
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() -> Result<(), eom_core::Error> {
    /// use eom_core::bridge::Lagrangian;
    /// let point = SpringMass { m: 2.0, c: 0.4, k: 8.0 }.linearize_at(&[0.5], &[1.0])?;
    /// // f = u − k x is left over: 1 − 8 · 0.5.
    /// assert_eq!(point.residual[0], -3.0);
    /// assert_eq!(point.model.stiffness()[(0, 0)], 8.0);
    /// # Ok(())
    /// # }
    /// ```
    fn linearize_at(&self, q: &[f64], u: &[f64]) -> Result<OperatingPoint, Error>;

    /// The mass matrix `M(q) = ∂²T/∂q̇∂q̇` at a configuration (at t = 0 when prescribed
    /// motion leaves M depending on time; [`Lagrangian::accelerations`] uses M at its t).
    ///
    /// # Errors
    /// Wrong size or non-finite values of `q` or the parameters (named).
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() -> Result<(), eom_core::Error> {
    /// use eom_core::bridge::Lagrangian;
    /// let mass = SpringMass { m: 2.0, c: 0.4, k: 8.0 }.mass_matrix_at(&[0.5])?;
    /// assert_eq!(mass[(0, 0)], 2.0);
    /// # Ok(())
    /// # }
    /// ```
    fn mass_matrix_at(&self, q: &[f64]) -> Result<DMatrix<f64>, Error>;

    /// `f(q, q̇, u, t) = Q − ∂V/∂q − ∂D/∂q̇ + ∂T/∂q − (∂²T/∂q̇∂q) q̇`, the right-hand side of
    /// `M(q) q̈ = f`.
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `t`, `q`, `dq`, `u` or the parameters (named).
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() -> Result<(), eom_core::Error> {
    /// use eom_core::bridge::Lagrangian;
    /// let f = SpringMass { m: 2.0, c: 0.4, k: 8.0 }.forcing_at(0.0, &[0.5], &[1.0], &[2.0])?;
    /// assert_eq!(f[0], 2.0 - 0.4 * 1.0 - 8.0 * 0.5);
    /// # Ok(())
    /// # }
    /// ```
    fn forcing_at(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> Result<DVector<f64>, Error>;

    /// The generalized forces Q(q, q̇, u, t) of every `force` and `generalized_force`.
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `t`, `q`, `dq`, `u` or the parameters (named).
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() -> Result<(), eom_core::Error> {
    /// use eom_core::bridge::Lagrangian;
    /// let model = SpringMass { m: 2.0, c: 0.4, k: 8.0 };
    /// // `force(f, along = x)`: Q = f ∂x/∂x.
    /// assert_eq!(model.generalized_forces(0.0, &[0.5], &[1.0], &[2.0])?[0], 2.0);
    /// # Ok(())
    /// # }
    /// ```
    fn generalized_forces(
        &self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        u: &[f64],
    ) -> Result<DVector<f64>, Error>;

    /// The accelerations q̈ solving `M(q) q̈ = f(q, q̇, u, t)` numerically (Cholesky, falling back
    /// to LU; never a symbolic inverse).
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `t`, `q`, `dq`, `u` or the parameters (named); a
    /// singular M(q) ([`Error::SingularMassMatrix`], naming the coordinate).
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() -> Result<(), eom_core::Error> {
    /// use eom_core::bridge::Lagrangian;
    /// let model = SpringMass { m: 2.0, c: 0.4, k: 8.0 };
    /// let a = model.accelerations(0.0, &[0.5], &[1.0], &[2.0])?;
    /// // M q̈ = f solved by Cholesky: equal to rounding.
    /// assert!((a[0] - (2.0 - 0.4 - 4.0) / 2.0).abs() < 1e-15);
    /// // The error names what is wrong.
    /// assert!(model.accelerations(0.0, &[f64::NAN], &[1.0], &[2.0]).is_err());
    /// # Ok(())
    /// # }
    /// ```
    fn accelerations(
        &self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        u: &[f64],
    ) -> Result<DVector<f64>, Error>;

    /// The energy `T + V` at `(q, q̇)` with the inputs at zero (at t = 0 when prescribed motion
    /// leaves T or V depending on time).
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `q`, `dq` or the parameters (named).
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() -> Result<(), eom_core::Error> {
    /// use eom_core::bridge::Lagrangian;
    /// let energy = SpringMass { m: 2.0, c: 0.4, k: 8.0 }.energy(&[0.5], &[1.0])?;
    /// assert_eq!(energy, 2.0 / 2.0 * 1.0 + 8.0 / 2.0 * 0.25);
    /// # Ok(())
    /// # }
    /// ```
    fn energy(&self, q: &[f64], dq: &[f64]) -> Result<f64, Error>;

    /// Jacobi's integral (the energy function) `h = Σ q̇ᵢ ∂T/∂q̇ᵢ − T + V` at `(q, q̇)` with the
    /// inputs at zero. Splitting `T = T₂ + T₁ + T₀` into the parts quadratic, linear and free of
    /// q̇, `h = T₂ − T₀ + V`: it equals [`Lagrangian::energy`] when T is quadratic in q̇, and it
    /// is what stays constant along a motion when T and V do not depend on time explicitly,
    /// there is no dissipation and no generalized force (the inputs at zero, no
    /// `generalized_force` free of them) — gyroscopic terms and rotating frames included,
    /// where `T + V` changes. [`simulate`](crate::bridge::simulate) monitors it.
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `q`, `dq` or the parameters (named).
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() -> Result<(), eom_core::Error> {
    /// use eom_core::bridge::Lagrangian;
    /// // T = m ẋ²/2 is quadratic: h = T + V.
    /// let model = SpringMass { m: 2.0, c: 0.4, k: 8.0 };
    /// assert_eq!(model.jacobi_integral(&[0.5], &[1.0])?, model.energy(&[0.5], &[1.0])?);
    /// # Ok(())
    /// # }
    /// ```
    fn jacobi_integral(&self, q: &[f64], dq: &[f64]) -> Result<f64, Error>;

    /// The derived equations and matrices as canonical text.
    ///
    /// ```
    /// # include!("doc_model.rs");
    /// # fn main() {
    /// use eom_core::bridge::Lagrangian;
    /// let text = SpringMass::symbolic();
    /// assert_eq!(text.forcing(), ["-c*dot(x) + f - k*x"]);
    /// assert_eq!(text.damping(), &[["c"]]);
    /// # }
    /// ```
    fn symbolic() -> SymbolicText;

    /// The holonomic constraints `φ(q) = 0` of `constraints(...)`, named `φ1`, `φ2`, … in
    /// their order (empty for a model without constraints). With constraints, the equations
    /// of motion are `M q̈ = f + Φ_qᵀ λ`, `Φ_q = ∂φ/∂q`, and λ is in this order.
    const CONSTRAINTS: &'static [&'static str] = &[];

    /// The coordinates of `independent(...)`: those the linear model of a constrained model is
    /// written in (`None`: chosen at the equilibrium by column pivoting on `Φ_q`).
    const INDEPENDENT: Option<&'static [&'static str]> = None;

    /// `φ(q)`, the size of the terms of each `φ_k` and the Jacobian `Φ_q(q) = ∂φ/∂q` (m × n).
    ///
    /// # Errors
    /// Wrong size or non-finite values of `q` or the parameters (named).
    fn constraints_at(&self, q: &[f64]) -> Result<ConstraintValues, Error> {
        check_vector("coordinate", Self::COORDINATES, q)?;
        Ok(ConstraintValues::none(Self::DOF))
    }

    /// The velocity curvature `γ = (Φ_q q̇)_q q̇`, `γ_k = q̇ᵀ (∂²φ_k/∂q²) q̇`: with it the
    /// constraints' second time derivative is `Φ_q q̈ + γ = 0`.
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `q`, `dq` or the parameters (named).
    fn constraint_curvature(&self, q: &[f64], dq: &[f64]) -> Result<DVector<f64>, Error> {
        check_vector("coordinate", Self::COORDINATES, q)?;
        check_vector("velocity", Self::COORDINATES, dq)?;
        Ok(DVector::zeros(0))
    }

    /// The Hessians `∂²φ_k/∂q²` (n × n, one per constraint) at q: combined with the
    /// multipliers, `Σ λ_k ∂²φ_k/∂q²` is the stiffness of the constraint forces.
    ///
    /// # Errors
    /// Wrong size or non-finite values of `q` or the parameters (named).
    fn constraint_hessians(&self, q: &[f64]) -> Result<Vec<DMatrix<f64>>, Error> {
        check_vector("coordinate", Self::COORDINATES, q)?;
        Ok(Vec::new())
    }

    /// q̈ and the multipliers λ (the constraint forces `Φ_qᵀ λ`): for a constrained model the
    /// solution of `[M −Φ_qᵀ; Φ_q 0] [q̈; λ] = [f; −γ]` (LU with partial pivoting), otherwise
    /// [`Lagrangian::accelerations`] and no multiplier.
    ///
    /// # Errors
    /// The errors of [`Lagrangian::accelerations`]; [`Error::SingularConfiguration`] where the
    /// constraints are dependent (naming them) or the augmented matrix is singular.
    fn accelerations_and_multipliers(
        &self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        u: &[f64],
    ) -> Result<ConstrainedAccelerations, Error>
    where
        Self: Sized,
    {
        if Self::CONSTRAINTS.is_empty() {
            return Ok(ConstrainedAccelerations {
                accelerations: self.accelerations(t, q, dq, u)?,
                multipliers: DVector::zeros(0),
            });
        }
        constrained::accelerations(&Generated(self), t, q, dq, u)
    }

    /// The linearization about the equilibrium in the independent coordinates, with the
    /// equilibrium, the multipliers λ, the map N and the full linearization kept (see
    /// [`ConstrainedLinearization`]); [`Lagrangian::linearize`] returns its `model`. Without
    /// constraints, N is the identity.
    ///
    /// # Errors
    /// [`Error::ConstraintViolated`] when the equilibrium violates a constraint;
    /// [`Error::NotAnEquilibrium`] when `f + Φ_qᵀ λ` does not vanish for the least-squares λ
    /// (relative tolerance [`EQUILIBRIUM_TOLERANCE`](crate::bridge::EQUILIBRIUM_TOLERANCE));
    /// [`Error::SingularConfiguration`] where the constraints are dependent;
    /// [`Error::NotIndependent`] when the `independent(...)` coordinates cannot be independent
    /// there; the errors of [`Lagrangian::equilibrium`] and [`Lagrangian::linearize_at`] (the
    /// full mass matrix must be positive definite) and of the reduced model's checks.
    fn constrained_linearization(&self) -> Result<ConstrainedLinearization, Error>
    where
        Self: Sized,
    {
        constrained::linearization(&Generated(self))
    }

    /// The state nearest `(q, q̇)` that satisfies the constraints, `φ(q) = 0` and
    /// `Φ_q q̇ = 0`, in the kinetic-energy metric M(q) (the same projection
    /// [`simulate`](crate::bridge::simulate) makes at each output time); `(q, q̇)` unchanged
    /// without constraints.
    ///
    /// # Errors
    /// Wrong sizes or non-finite values (named); [`Error::InconsistentInitialConditions`] when
    /// the projection from this guess does not converge; [`Error::SingularConfiguration`]
    /// where the constraints are dependent.
    fn consistent_initial_conditions(
        &self,
        q: &[f64],
        dq: &[f64],
    ) -> Result<(DVector<f64>, DVector<f64>), Error>
    where
        Self: Sized,
    {
        check_vector("coordinate", Self::COORDINATES, q)?;
        check_vector("velocity", Self::COORDINATES, dq)?;
        constrained::consistent_state(&Generated(self), q, dq)
    }
}

#[cfg(test)]
mod tests {
    use crate::bridge::__private::derive_general;
    use crate::symbolic::emit::emit_impl;

    /// The declaration the module documentation shows.
    const SPRING_MASS: &str = "coordinates(x), inputs(f), kinetic = m / 2.0 * dot(x).powi(2), potential = k / 2.0 * x.powi(2), dissipation = c / 2.0 * dot(x).powi(2), force(f, along = x)";

    #[test]
    fn the_doc_model_is_what_the_emitter_generates() {
        let parameters = ["m", "c", "k"].map(String::from);
        let mut d = derive_general(SPRING_MASS, &parameters).unwrap_or_else(|e| panic!("{e}"));
        let ty = proc_macro2::Ident::new("SpringMass", proc_macro2::Span::call_site());
        let krate: syn::Path = syn::parse_quote!(eom_core::bridge);
        let code = emit_impl(&mut d, &ty, &krate).unwrap_or_else(|e| panic!("{e}"));
        let file = format!(
            "// Generated by eom-core's unit test `the_doc_model_is_what_the_emitter_generates`\n\
             // (`EOM_BLESS=1 cargo test -p eom-core --lib doc_model` rewrites it): the impl the\n\
             // emitter generates for the `SpringMass` of `lagrangian.rs`, naming the runtime\n\
             // through `crate = \"eom_core::bridge\"`.\n\
             #[derive(Debug, Clone, Copy)]\n\
             pub struct SpringMass {{ pub m: f64, pub c: f64, pub k: f64 }}\n\
             {code}\n"
        );
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/src/bridge/doc_model.rs");
        if std::env::var_os("EOM_BLESS").is_some() {
            std::fs::write(path, &file).unwrap_or_else(|e| panic!("{path}: {e}"));
        }
        let stored = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            stored == file,
            "{path} is not what the emitter generates: rerun with EOM_BLESS=1"
        );
    }
}
