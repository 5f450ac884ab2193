//! The constrained functions of a [`RuntimeModel`]: the same tapes the macro prints for
//! `constraints(...)`, and the same constrained algorithms as the generated code.

use super::{NonlinearRuntime, RuntimeModel};
use crate::Error;
use crate::bridge::OperatingPoint;
use crate::bridge::checks::check_vector;
use crate::bridge::constrained::{
    self, ConstrainedLinearization, ConstraintValues, Holonomic, hessians_from_values,
};
use crate::bridge::equilibrium::newton_equilibrium;
use crate::bridge::finite_outputs::check_mass_and_forcing;
use crate::numeric::ConstrainedAccelerations;
use crate::symbolic::Derivation;
use crate::symbolic::constraints::ConstraintProgram;
use crate::symbolic::program::{EquilibriumProgram, symbol_values};
use nalgebra::{DMatrix, DVector};

/// The compiled constraints of a runtime model and their names.
#[derive(Debug, Clone)]
pub(super) struct RuntimeConstraints {
    program: ConstraintProgram,
    names: Vec<String>,
    independent: Option<Vec<String>>,
}

impl RuntimeConstraints {
    /// The constraints of `d` compiled (`None` without).
    pub(super) fn new(d: &mut Derivation) -> Option<RuntimeConstraints> {
        let program = ConstraintProgram::new(d)?;
        let c = d.constraints();
        Some(RuntimeConstraints {
            program,
            names: c.names().to_vec(),
            independent: c
                .independent()
                .map(|list| list.iter().map(|&i| d.coordinates()[i].clone()).collect()),
        })
    }
}

impl RuntimeModel {
    /// The linearization about the equilibrium in the independent coordinates, with the
    /// equilibrium, the multipliers and the map N (see [`ConstrainedLinearization`]);
    /// [`RuntimeModel::linearize`] returns its `model` for a constrained model.
    ///
    /// # Errors
    /// As [`RuntimeModel::nonlinear`] and
    /// [`Lagrangian::constrained_linearization`](crate::bridge::Lagrangian::constrained_linearization).
    ///
    /// ```
    /// use eom_core::bridge::RuntimeModel;
    /// // A pendulum in (x, y), y up: all of its stiffness m g / l comes from the constraint.
    /// let model = RuntimeModel::new(
    ///     "coordinates(x, y), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)), \
    ///      potential = m * g * y, constraints(x.powi(2) + y.powi(2) - l.powi(2)), \
    ///      equilibrium(y = -l)",
    ///     &["m", "g", "l"],
    /// )?;
    /// let linear = model.constrained_linearization(&[2.0, 9.81, 0.5])?;
    /// assert_eq!(linear.model.coordinates(), ["x"]);
    /// assert!((linear.model.stiffness()[(0, 0)] - 2.0 * 9.81 / 0.5).abs() < 1e-12);
    /// // λ: the rod's tension balances gravity, M q̈ = f + Φ_qᵀ λ with Φ_q = [2x, 2y].
    /// assert!((linear.multipliers[0] + 2.0 * 9.81 / (2.0 * 0.5)).abs() < 1e-12);
    /// # Ok::<(), eom_core::Error>(())
    /// ```
    pub fn constrained_linearization(
        &self,
        parameters: &[f64],
    ) -> Result<ConstrainedLinearization, Error> {
        self.nonlinear(parameters)?.constrained_linearization()
    }
}

impl NonlinearRuntime {
    fn symbols(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> Vec<f64> {
        symbol_values(&self.variables, &self.parameters, t, q, dq, u)
    }

    /// The constraints' names, `φ1`, `φ2`, … (empty without constraints).
    pub fn constraints(&self) -> &[String] {
        self.constraints.as_ref().map_or(&[], |c| &c.names)
    }

    /// The equilibrium: the declared one, or Newton's method from the guess of
    /// `equilibrium(solve(...))` (on q and λ together for a constrained model), as the
    /// generated `equilibrium` computes it.
    ///
    /// # Errors
    /// Newton's method failing ([`Error::NoConvergence`]); the errors of the model's functions.
    pub fn equilibrium(&self) -> Result<DVector<f64>, Error> {
        let (tape, solve) = match &self.program.equilibrium {
            EquilibriumProgram::Declared(tape) => (tape, false),
            EquilibriumProgram::Solved(tape) => (tape, true),
        };
        let q = tape.eval_vec(&self.symbols(0.0, &[], &[], &[]));
        if !solve {
            return Ok(DVector::from_vec(q));
        }
        if self.constraints.is_some() {
            return constrained::solve_equilibrium(self, &q).map(|(q, _)| q);
        }
        let no_input = vec![0.0; self.inputs.len()];
        newton_equilibrium(&q, |q| self.linearize_at(q, &no_input))
    }

    /// The mass matrix M(q), as [`Lagrangian::mass_matrix_at`](crate::bridge::Lagrangian::mass_matrix_at).
    ///
    /// # Errors
    /// Wrong size or non-finite values of `q` (named); a non-finite entry of M(q).
    pub fn mass_matrix_at(&self, q: &[f64]) -> Result<DMatrix<f64>, Error> {
        let (c, _) = self.names();
        check_vector("coordinate", &c, q)?;
        let n = c.len();
        // M(q) does not read the velocities (nor, without a tape of its own, t or u).
        let symbols = self.symbols(0.0, q, &[], &[]);
        let values = match &self.program.mass {
            Some(mass) => mass.eval_vec(&symbols),
            None => self.program.accelerations.eval_vec(&symbols),
        };
        let mut mass = DMatrix::zeros(n, n);
        let mut k = 0;
        for i in 0..n {
            for j in i..n {
                mass[(i, j)] = values[k];
                mass[(j, i)] = values[k];
                k += 1;
            }
        }
        if !super::all_finite(mass.as_slice()) {
            check_mass_and_forcing(Some(mass.as_slice()), &[], &c, 0.0, q, &[])?;
        }
        Ok(mass)
    }

    /// `f(q, q̇, u, t)`, as [`Lagrangian::forcing_at`](crate::bridge::Lagrangian::forcing_at).
    ///
    /// # Errors
    /// Wrong sizes or non-finite values (named); a non-finite entry of f.
    pub fn forcing_at(
        &self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        u: &[f64],
    ) -> Result<DVector<f64>, Error> {
        self.check_state(t, q, dq, u)?;
        let c = self.names().0;
        let symbols = self.symbols(t, q, dq, u);
        let f = match &self.program.forcing {
            Some(forcing) => forcing.eval_vec(&symbols),
            None => {
                let mut values = self.program.accelerations.eval_vec(&symbols);
                values.split_off(c.len() * (c.len() + 1) / 2)
            }
        };
        if !super::all_finite(&f) {
            check_mass_and_forcing(None, &f, &c, t, q, dq)?;
        }
        Ok(DVector::from_vec(f))
    }

    /// `φ(q)`, the size of its terms and `Φ_q(q)`, as
    /// [`Lagrangian::constraints_at`](crate::bridge::Lagrangian::constraints_at).
    ///
    /// # Errors
    /// Wrong size or non-finite values of `q` (named).
    pub fn constraints_at(&self, q: &[f64]) -> Result<ConstraintValues, Error> {
        let (c, _) = self.names();
        check_vector("coordinate", &c, q)?;
        Ok(match &self.constraints {
            None => ConstraintValues::none(c.len()),
            Some(k) => {
                let p = &k.program;
                let values = p.values.eval_vec(&self.symbols(0.0, q, &[], &[]));
                ConstraintValues::from_values(&values, p.constraints, p.coordinates)
            }
        })
    }

    /// `γ = (Φ_q q̇)_q q̇`, as
    /// [`Lagrangian::constraint_curvature`](crate::bridge::Lagrangian::constraint_curvature).
    ///
    /// # Errors
    /// Wrong sizes or non-finite values of `q`, `dq` (named).
    pub fn constraint_curvature(&self, q: &[f64], dq: &[f64]) -> Result<DVector<f64>, Error> {
        self.check_coordinates_and_velocities(q, dq)?;
        Ok(match &self.constraints {
            None => DVector::zeros(0),
            Some(k) => {
                DVector::from_vec(k.program.curvature.eval_vec(&self.symbols(0.0, q, dq, &[])))
            }
        })
    }

    /// `∂²φ_k/∂q²` at q, as
    /// [`Lagrangian::constraint_hessians`](crate::bridge::Lagrangian::constraint_hessians).
    ///
    /// # Errors
    /// Wrong size or non-finite values of `q` (named).
    pub fn constraint_hessians(&self, q: &[f64]) -> Result<Vec<DMatrix<f64>>, Error> {
        let (c, _) = self.names();
        check_vector("coordinate", &c, q)?;
        Ok(match &self.constraints {
            None => Vec::new(),
            Some(k) => {
                let p = &k.program;
                let values = p.hessians.eval_vec(&self.symbols(0.0, q, &[], &[]));
                hessians_from_values(&values, p.constraints, p.coordinates)
            }
        })
    }

    /// q̈ and λ, as
    /// [`Lagrangian::accelerations_and_multipliers`](crate::bridge::Lagrangian::accelerations_and_multipliers).
    ///
    /// # Errors
    /// As [`NonlinearRuntime::accelerations`]; [`Error::SingularConfiguration`] where the
    /// constraints are dependent or the augmented matrix is singular.
    pub fn accelerations_and_multipliers(
        &self,
        t: f64,
        q: &[f64],
        dq: &[f64],
        u: &[f64],
    ) -> Result<ConstrainedAccelerations, Error> {
        if self.constraints.is_none() {
            return Ok(ConstrainedAccelerations {
                accelerations: self.unconstrained_accelerations(t, q, dq, u)?,
                multipliers: DVector::zeros(0),
            });
        }
        constrained::accelerations(self, t, q, dq, u)
    }

    /// The constrained linearization at the equilibrium, as
    /// [`Lagrangian::constrained_linearization`](crate::bridge::Lagrangian::constrained_linearization).
    ///
    /// # Errors
    /// As [`Lagrangian::constrained_linearization`](crate::bridge::Lagrangian::constrained_linearization).
    pub fn constrained_linearization(&self) -> Result<ConstrainedLinearization, Error> {
        constrained::linearization(self)
    }

    /// The consistent state nearest `(q, q̇)`, as
    /// [`Lagrangian::consistent_initial_conditions`](crate::bridge::Lagrangian::consistent_initial_conditions).
    ///
    /// # Errors
    /// As [`Lagrangian::consistent_initial_conditions`](crate::bridge::Lagrangian::consistent_initial_conditions).
    pub fn consistent_initial_conditions(
        &self,
        q: &[f64],
        dq: &[f64],
    ) -> Result<(DVector<f64>, DVector<f64>), Error> {
        self.check_coordinates_and_velocities(q, dq)?;
        constrained::consistent_state(self, q, dq)
    }
}

impl Holonomic for NonlinearRuntime {
    fn coordinate_names(&self) -> Vec<String> {
        self.coordinates.clone()
    }
    fn input_names(&self) -> Vec<String> {
        self.inputs.clone()
    }
    fn constraint_names(&self) -> Vec<String> {
        self.constraints().to_vec()
    }
    fn independent_names(&self) -> Option<Vec<String>> {
        self.constraints
            .as_ref()
            .and_then(|c| c.independent.clone())
    }
    fn equilibrium(&self) -> Result<DVector<f64>, Error> {
        NonlinearRuntime::equilibrium(self)
    }
    fn operating_point(&self, q: &[f64]) -> Result<OperatingPoint, Error> {
        self.linearize_at(q, &vec![0.0; self.inputs.len()])
    }
    fn constraint_values(&self, q: &[f64]) -> Result<ConstraintValues, Error> {
        self.constraints_at(q)
    }
    fn constraint_hessians(&self, q: &[f64]) -> Result<Vec<DMatrix<f64>>, Error> {
        NonlinearRuntime::constraint_hessians(self, q)
    }
    fn constraint_curvature(&self, q: &[f64], dq: &[f64]) -> Result<DVector<f64>, Error> {
        NonlinearRuntime::constraint_curvature(self, q, dq)
    }
    fn mass_matrix(&self, q: &[f64]) -> Result<DMatrix<f64>, Error> {
        self.mass_matrix_at(q)
    }
    fn forcing(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> Result<DVector<f64>, Error> {
        self.forcing_at(t, q, dq, u)
    }
}
