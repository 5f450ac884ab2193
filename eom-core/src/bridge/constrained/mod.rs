//! Constrained models at run time: the generated code's (and the runtime's) constraint values
//! joined to the numeric core of [`numeric::constraints`](crate::numeric) — the equilibrium
//! check with multipliers, Newton's method on q and λ together, the reduced linear model, the
//! accelerations of the augmented system, consistent initial conditions and the simulation
//! that stays on the constraints.
//!
//! Sign convention: the constraint forces enter as `M q̈ = f + Φ_qᵀ λ`, `Φ_q = ∂φ/∂q`, λ in the
//! order of `constraints(...)`.

mod equilibrium;
mod simulate;

pub use equilibrium::constrained_equilibrium;
pub(crate) use equilibrium::solve_equilibrium;

pub use simulate::START_TOLERANCE;
pub(crate) use simulate::simulate_constrained;

use super::OperatingPoint;
use super::checks::{EQUILIBRIUM_TOLERANCE, check_equilibrium};
use crate::Error;
use crate::bridge::Lagrangian;
use crate::numeric::{
    ConstrainedAccelerations, ConstraintBasis, LinearModel, constrained_accelerations,
    constraint_basis, equilibrium_multipliers, project_position, project_velocity,
    reduce_linear_model,
};
use nalgebra::{DMatrix, DVector};

/// The projection onto the constraints stops when `|φ_k(q)| ≤ CONSISTENCY_TOLERANCE · s_k`
/// for every k, `s_k` the size of the terms of `φ_k` (as the equilibrium check judges
/// residuals): a relative test, so that lengths in millimetres or in metres converge alike.
pub const CONSISTENCY_TOLERANCE: f64 = 1e-13;

/// The constraints at a configuration: `φ(q)`, the size of their terms and `Φ_q(q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintValues {
    /// `φ_k(q)`, one per constraint.
    pub values: DVector<f64>,
    /// The size of the terms making up each `φ_k` (a bound with |sin|, |cos| ≤ 1): the scale
    /// `φ_k` is judged against.
    pub scale: DVector<f64>,
    /// `Φ_q = ∂φ/∂q` (m × n).
    pub jacobian: DMatrix<f64>,
}

impl ConstraintValues {
    /// No constraint, on `n` coordinates.
    pub fn none(n: usize) -> ConstraintValues {
        ConstraintValues {
            values: DVector::zeros(0),
            scale: DVector::zeros(0),
            jacobian: DMatrix::zeros(0, n),
        }
    }

    /// The values of a compiled constraint tape, laid out as `φ` (m), their scales (m), then
    /// `Φ_q` row by row (m · n) — what the generated code and the runtime evaluate.
    pub fn from_values(values: &[f64], m: usize, n: usize) -> ConstraintValues {
        debug_assert_eq!(
            values.len(),
            2 * m + m * n,
            "the layout of a constraint tape"
        );
        ConstraintValues {
            values: DVector::from_column_slice(&values[..m]),
            scale: DVector::from_column_slice(&values[m..2 * m]),
            jacobian: DMatrix::from_row_slice(m, n, &values[2 * m..]),
        }
    }

    /// `max_k |φ_k|`, 0 without constraints.
    pub fn residual(&self) -> f64 {
        self.values.iter().fold(0.0, |a, v| a.max(v.abs()))
    }
}

/// The Hessians `∂²φ_k/∂q²` from the upper triangles of a compiled Hessian tape (constraint by
/// constraint, row by row, `i ≤ j`).
pub fn hessians_from_values(values: &[f64], m: usize, n: usize) -> Vec<DMatrix<f64>> {
    let per = n * (n + 1) / 2;
    debug_assert_eq!(values.len(), m * per, "the layout of a Hessian tape");
    (0..m)
        .map(|k| {
            let mut h = DMatrix::zeros(n, n);
            let mut at = k * per;
            for i in 0..n {
                for j in i..n {
                    h[(i, j)] = values[at];
                    h[(j, i)] = values[at];
                    at += 1;
                }
            }
            h
        })
        .collect()
}

/// A constrained model linearized about its equilibrium, in the independent coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedLinearization {
    /// The reduced model `M_r δq̈_i + (C_r + G_r) δq̇_i + (K_r + H_r) δq_i = B_r δu` in the
    /// independent coordinates, with `M_r = Nᵀ M N`, `C_r + G_r = −Nᵀ (∂f/∂q̇) N`,
    /// `K_r + H_r = −Nᵀ (∂f/∂q + Σ λ_k ∂²φ_k/∂q²) N`, `B_r = Nᵀ ∂f/∂u`.
    pub model: LinearModel,
    /// The equilibrium `q_e` of every coordinate, dependent ones included.
    pub equilibrium: DVector<f64>,
    /// The multipliers λ at the equilibrium (one per constraint): the constraint forces on the
    /// coordinates are `Φ_qᵀ λ`, balancing `f(q_e)`.
    pub multipliers: DVector<f64>,
    /// The independent and dependent coordinates and the map `N` (`δq = N δq_i`, `Φ_q N = 0`).
    pub basis: ConstraintBasis,
    /// `S = Σ_k λ_k ∂²φ_k/∂q²` (n × n): the stiffness of the constraint forces, subtracted from
    /// K before the reduction.
    pub constraint_stiffness: DMatrix<f64>,
    /// The linearization of all n coordinates at `q_e`, before the reduction (M, C, G, K, H, B
    /// of `M δq̈ + … = B δu + Φ_qᵀ δλ`).
    pub full: OperatingPoint,
}

impl ConstrainedLinearization {
    /// The map `N` (n × (n − m)) from the independent coordinates' increments to all of them.
    pub fn map(&self) -> &DMatrix<f64> {
        self.basis.map()
    }
}

/// What the constrained algorithms need of a model: the generated code (through
/// [`Lagrangian`]) and the runtime give the same values from the same tapes.
pub(crate) trait Holonomic {
    /// The coordinates' names.
    fn coordinate_names(&self) -> Vec<String>;
    /// The inputs' names.
    fn input_names(&self) -> Vec<String>;
    /// The constraints' names (`φ1`, …).
    fn constraint_names(&self) -> Vec<String>;
    /// The coordinates of `independent(...)`, if given.
    fn independent_names(&self) -> Option<Vec<String>>;
    /// The equilibrium (declared or solved).
    fn equilibrium(&self) -> Result<DVector<f64>, Error>;
    /// The linearization of all coordinates at `(q, 0, u = 0)`.
    fn operating_point(&self, q: &[f64]) -> Result<OperatingPoint, Error>;
    /// φ, its scale and Φ_q at q.
    fn constraint_values(&self, q: &[f64]) -> Result<ConstraintValues, Error>;
    /// `∂²φ_k/∂q²` at q.
    fn constraint_hessians(&self, q: &[f64]) -> Result<Vec<DMatrix<f64>>, Error>;
    /// `γ_k = q̇ᵀ (∂²φ_k/∂q²) q̇` at (q, q̇).
    fn constraint_curvature(&self, q: &[f64], dq: &[f64]) -> Result<DVector<f64>, Error>;
    /// M(q).
    fn mass_matrix(&self, q: &[f64]) -> Result<DMatrix<f64>, Error>;
    /// f(q, q̇, u, t).
    fn forcing(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> Result<DVector<f64>, Error>;
}

/// A generated model seen as [`Holonomic`].
pub(crate) struct Generated<'m, M>(pub &'m M);

fn strings(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| (*s).to_string()).collect()
}

impl<M: Lagrangian> Holonomic for Generated<'_, M> {
    fn coordinate_names(&self) -> Vec<String> {
        strings(M::COORDINATES)
    }
    fn input_names(&self) -> Vec<String> {
        strings(M::INPUTS)
    }
    fn constraint_names(&self) -> Vec<String> {
        strings(M::CONSTRAINTS)
    }
    fn independent_names(&self) -> Option<Vec<String>> {
        M::INDEPENDENT.map(strings)
    }
    fn equilibrium(&self) -> Result<DVector<f64>, Error> {
        self.0.equilibrium()
    }
    fn operating_point(&self, q: &[f64]) -> Result<OperatingPoint, Error> {
        self.0.linearize_at(q, &vec![0.0; M::INPUTS.len()])
    }
    fn constraint_values(&self, q: &[f64]) -> Result<ConstraintValues, Error> {
        self.0.constraints_at(q)
    }
    fn constraint_hessians(&self, q: &[f64]) -> Result<Vec<DMatrix<f64>>, Error> {
        self.0.constraint_hessians(q)
    }
    fn constraint_curvature(&self, q: &[f64], dq: &[f64]) -> Result<DVector<f64>, Error> {
        self.0.constraint_curvature(q, dq)
    }
    fn mass_matrix(&self, q: &[f64]) -> Result<DMatrix<f64>, Error> {
        self.0.mass_matrix_at(q)
    }
    fn forcing(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64]) -> Result<DVector<f64>, Error> {
        self.0.forcing_at(t, q, dq, u)
    }
}

/// The multipliers at a configuration q where `φ(q) = 0` should hold, with both checks of an
/// equilibrium: `|φ_k(q)| ≤ EQUILIBRIUM_TOLERANCE · s_k` and, with λ the least-squares
/// solution of `min ‖f + Φ_qᵀ λ‖`, `|(f + Φ_qᵀ λ)_i| ≤ EQUILIBRIUM_TOLERANCE · (s_i + Σ_k
/// |Φ_ki λ_k|)` (s the size of the terms of φ_k and of f_i).
fn checked_multipliers(
    point: &OperatingPoint,
    constraints: &ConstraintValues,
    coordinates: &[String],
    names: &[String],
) -> Result<DVector<f64>, Error> {
    for (k, name) in names.iter().enumerate() {
        let (r, s) = (constraints.values[k], constraints.scale[k]);
        if !r.is_finite() || r.abs() > EQUILIBRIUM_TOLERANCE * s {
            return Err(Error::ConstraintViolated {
                constraint: name.clone(),
                residual: r,
                scale: s,
            });
        }
    }
    let balance = equilibrium_multipliers(&constraints.jacobian, &point.residual, names)?;
    let lambda = balance.multipliers;
    let phi = &constraints.jacobian;
    let scale: Vec<f64> = (0..coordinates.len())
        .map(|i| {
            point.residual_scale[i]
                + (0..names.len())
                    .map(|k| (phi[(k, i)] * lambda[k]).abs())
                    .sum::<f64>()
        })
        .collect();
    let coordinate_refs: Vec<&str> = coordinates.iter().map(String::as_str).collect();
    check_equilibrium(&coordinate_refs, balance.residual.as_slice(), &scale)?;
    Ok(lambda)
}

/// The indices of the named coordinates.
fn indices(names: &[String], coordinates: &[String]) -> Result<Vec<usize>, Error> {
    names
        .iter()
        .map(|name| {
            coordinates
                .iter()
                .position(|c| c == name)
                .ok_or_else(|| Error::NotIndependent {
                    coordinates: vec![name.clone()],
                    reason: "it is not one of the coordinates".to_string(),
                })
        })
        .collect()
}

/// `Σ_k λ_k H_k`.
fn combine(hessians: &[DMatrix<f64>], lambda: &DVector<f64>, n: usize) -> DMatrix<f64> {
    let mut s = DMatrix::zeros(n, n);
    for (h, &l) in hessians.iter().zip(lambda.iter()) {
        s += h * l;
    }
    s
}

/// The constrained linearization at the equilibrium `q_e` (see [`ConstrainedLinearization`]).
pub(crate) fn linearization_at(
    system: &impl Holonomic,
    q: &DVector<f64>,
) -> Result<ConstrainedLinearization, Error> {
    let coordinates = system.coordinate_names();
    let names = system.constraint_names();
    let n = coordinates.len();
    let point = system.operating_point(q.as_slice())?;
    let values = system.constraint_values(q.as_slice())?;
    let lambda = checked_multipliers(&point, &values, &coordinates, &names)?;
    let stiffness = combine(&system.constraint_hessians(q.as_slice())?, &lambda, n);
    let independent = match system.independent_names() {
        Some(list) => Some(indices(&list, &coordinates)?),
        None => None,
    };
    let basis = constraint_basis(
        &values.jacobian,
        independent.as_deref(),
        &coordinates,
        &names,
    )?;
    let model = reduce_linear_model(
        &point.model.matrices().map(|_, m| m.clone()),
        &stiffness,
        &basis,
        &coordinates,
        &system.input_names(),
    )?;
    Ok(ConstrainedLinearization {
        model,
        equilibrium: q.clone(),
        multipliers: lambda,
        basis,
        constraint_stiffness: stiffness,
        full: point,
    })
}

/// The constrained linearization at the model's equilibrium.
pub(crate) fn linearization(system: &impl Holonomic) -> Result<ConstrainedLinearization, Error> {
    let q = system.equilibrium()?;
    linearization_at(system, &q)
}

/// q̈ and λ from the augmented system `[M −Φ_qᵀ; Φ_q 0] [q̈; λ] = [f; −γ]`.
pub(crate) fn accelerations(
    system: &impl Holonomic,
    t: f64,
    q: &[f64],
    dq: &[f64],
    u: &[f64],
) -> Result<ConstrainedAccelerations, Error> {
    let mass = system.mass_matrix(q)?;
    let forcing = system.forcing(t, q, dq, u)?;
    let values = system.constraint_values(q)?;
    let curvature = system.constraint_curvature(q, dq)?;
    constrained_accelerations(
        &mass,
        &forcing,
        &values.jacobian,
        &curvature,
        &system.constraint_names(),
    )
}

/// The state nearest `(q, q̇)` on `φ(q) = 0`, `Φ_q q̇ = 0`, in the kinetic-energy metric M(q):
/// Gauss–Newton steps `q ← q − M⁻¹ Φ_qᵀ (Φ_q M⁻¹ Φ_qᵀ)⁻¹ φ(q)` until
/// `|φ_k| ≤ CONSISTENCY_TOLERANCE · s_k`, then `q̇ ← q̇ − M⁻¹ Φ_qᵀ (Φ_q M⁻¹ Φ_qᵀ)⁻¹ Φ_q q̇`.
pub(crate) fn consistent_state(
    system: &impl Holonomic,
    q: &[f64],
    dq: &[f64],
) -> Result<(DVector<f64>, DVector<f64>), Error> {
    let names = system.constraint_names();
    let start = system.constraint_values(q)?;
    if names.is_empty() {
        return Ok((
            DVector::from_column_slice(q),
            DVector::from_column_slice(dq),
        ));
    }
    // Dependent constraints at the guess itself are reported as such (the multipliers of a
    // zero force exist exactly when Φ_q has full rank).
    equilibrium_multipliers(&start.jacobian, &DVector::zeros(q.len()), &names)?;
    let mass = system.mass_matrix(q)?;
    let scale = start.scale.iter().fold(f64::MIN_POSITIVE, |a, &s| a.max(s));
    let tolerance = CONSISTENCY_TOLERANCE * scale;
    let projected = project_position(
        &DVector::from_column_slice(q),
        Some(&mass),
        tolerance,
        &names,
        |q| {
            let c = system.constraint_values(q.as_slice())?;
            Ok((c.values, c.jacobian))
        },
    );
    let q = match projected {
        Ok(q) => q,
        // Wandering off (no convergence, non-finite values): the guess is too far from the
        // constraints, or they have no point near it.
        Err(
            Error::NoConvergence { residual, .. }
            | Error::NonFiniteValue {
                value: residual, ..
            }
            | Error::NonFinite {
                value: residual, ..
            },
        ) => {
            let violated = names
                .iter()
                .zip(start.values.iter())
                .filter(|(_, v)| v.abs() > tolerance)
                .map(|(n, _)| n.clone())
                .collect();
            return Err(Error::InconsistentInitialConditions {
                constraints: violated,
                residual,
                reason: "the projection onto φ(q) = 0 from this guess does not converge; start from a configuration nearer the constraints".to_string(),
            });
        }
        Err(Error::SingularConfiguration { .. }) => {
            return Err(Error::InconsistentInitialConditions {
                constraints: names.clone(),
                residual: start.residual(),
                reason: "the projection onto φ(q) = 0 from this guess reaches a configuration where the constraints are dependent; start from a configuration nearer the constraints".to_string(),
            });
        }
        Err(e) => return Err(e),
    };
    let values = system.constraint_values(q.as_slice())?;
    let mass = system.mass_matrix(q.as_slice())?;
    let dq = project_velocity(
        &DVector::from_column_slice(dq),
        &values.jacobian,
        Some(&mass),
        &names,
    )?;
    Ok((q, dq))
}
