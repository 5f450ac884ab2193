//! The one error type of eom's runtime: every variant names what failed (the matrix, the entry,
//! the coordinate, the step) so that a message reads as a sentence a user can act on.

use std::fmt;

/// What went wrong, as a value. Nothing in eom panics on user input; it returns one of these.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A matrix that must be square is not.
    NotSquare {
        /// Which matrix (`"mass"`, `"stiffness"`, …).
        matrix: &'static str,
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
    },
    /// A matrix or vector has a size that disagrees with the model.
    DimensionMismatch {
        /// Which matrix or vector.
        matrix: &'static str,
        /// The size it must have, `(rows, cols)`.
        expected: (usize, usize),
        /// The size it has.
        found: (usize, usize),
    },
    /// An entry of a matrix or vector is NaN or infinite.
    NonFinite {
        /// Which matrix or vector.
        matrix: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
        /// The value found there.
        value: f64,
    },
    /// A named scalar (a parameter, a state component, a time) is NaN or infinite.
    NonFiniteValue {
        /// What the value is, e.g. `"parameter m"` or `"coordinate theta1"`.
        name: String,
        /// The value found.
        value: f64,
    },
    /// A matrix that must be symmetric (or skew-symmetric) is not.
    NotSymmetric {
        /// Which matrix.
        matrix: &'static str,
        /// Row of the worst entry.
        row: usize,
        /// Column of the worst entry.
        col: usize,
        /// `A[row, col]`.
        value: f64,
        /// `A[col, row]` (for a skew matrix, its negative is expected).
        transposed: f64,
    },
    /// A matrix that must be symmetric positive definite is not.
    NotPositiveDefinite {
        /// Which matrix.
        matrix: &'static str,
        /// The coordinate at which the Cholesky factorization met a non-positive pivot.
        coordinate: String,
        /// The pivot met there.
        pivot: f64,
    },
    /// The declared equilibrium is not one: the generalized force does not vanish there.
    NotAnEquilibrium {
        /// The coordinate whose equation is not balanced.
        coordinate: String,
        /// The residual generalized force `f_i(q_e, 0, 0, 0)`.
        residual: f64,
        /// The size of the terms that make up `f_i` there (the residual is judged against it).
        scale: f64,
    },
    /// The symbolic derivation failed (a literal that cannot be represented, a division by a
    /// symbolic zero, an expression that is not in the language).
    Derivation {
        /// What failed, as a sentence.
        message: String,
    },
    /// `linearize` of a model with prescribed motion whose linearized matrices depend on time
    /// `t` even after simplification (sin² + cos² = 1, angle sums): an asymmetric body
    /// spinning, a support shaken through a stiffness. The nonlinear functions still work.
    TimeDependentMatrix {
        /// The first such entry, `"K[0][1]"` (matrix, row, column).
        entry: String,
        /// Its canonical text.
        expression: String,
    },
    /// An iterative method stopped before it converged.
    NoConvergence {
        /// Which method (`"symmetric eigensolver"`, `"Newton's method"`, …).
        method: &'static str,
        /// The iterations it made.
        iterations: usize,
        /// The residual it reached.
        residual: f64,
    },
    /// An adaptive integrator needed a step smaller than the spacing of floating-point numbers
    /// near `t` (the problem is stiff there, or its right-hand side is discontinuous).
    StepSizeUnderflow {
        /// Time at which the step failed.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// An integrator used up its step budget before reaching the end of the interval.
    StepBudgetExhausted {
        /// Time reached.
        t: f64,
        /// Steps taken (accepted and rejected).
        steps: usize,
    },
    /// The state became NaN or infinite during a time integration.
    NonFiniteState {
        /// Time at which it was detected.
        t: f64,
        /// Index of the first non-finite state component.
        component: usize,
    },
    /// A time grid or time interval is unusable (not finite, not ordered, outside the span, or a
    /// non-positive step).
    InvalidTimeGrid {
        /// What is wrong with it, as a phrase.
        reason: String,
    },
    /// A method that needs proportional (classical) damping was given a model whose damping
    /// does not decouple in the undamped modes.
    NotProportionallyDamped {
        /// The largest off-diagonal entry of `Uᵀ C U`, relative to its largest diagonal entry.
        coupling: f64,
    },
    /// A matrix that must be inverted is singular (to the stated relative tolerance).
    SingularMatrix {
        /// Which matrix.
        matrix: &'static str,
        /// The smallest pivot (or singular value) relative to the largest.
        relative_pivot: f64,
    },
    /// A vector that must be nonzero (a trial vector, an influence vector) is zero.
    ZeroVector {
        /// Which vector.
        vector: &'static str,
    },
    /// A scalar argument is outside the range where the computation is defined.
    InvalidArgument {
        /// Which argument.
        argument: &'static str,
        /// The value given.
        value: f64,
        /// What it must satisfy, as a phrase (`"positive"`, `"different from ω₁"`).
        requirement: &'static str,
    },
    /// The state matrix has no complete set of eigenvectors (a Jordan block), or is so close to
    /// one that its eigenvectors cannot be trusted: undamped rigid-body modes and critically
    /// damped modes do this.
    DefectiveStateMatrix {
        /// Real part of the eigenvalue where it happens.
        real: f64,
        /// Imaginary part of that eigenvalue.
        imag: f64,
        /// The condition number `‖x‖ ‖y‖ / |yᵀx|` of that eigenvalue (infinite when exactly
        /// defective).
        condition: f64,
        /// The number of rigid-body modes of the model (zero eigenvalues of `K + H`).
        rigid_body_modes: usize,
    },
    /// The mass matrix M(q) is singular at a configuration (the kinetic energy loses a
    /// velocity there), so `M(q) q̈ = f` has no unique solution.
    SingularMassMatrix {
        /// The coordinate whose pivot vanished in the factorization.
        coordinate: String,
        /// The configuration q where it happened.
        configuration: Vec<f64>,
    },
    /// A derived function (an entry of M(q), a force f, an acceleration) evaluated to NaN or
    /// infinity at a state where every input is finite: the model's expressions are singular
    /// there (`ln` of zero, a division by zero) or overflow.
    NonFiniteResult {
        /// What was evaluated: `"mass matrix entry (`x`, `y`)"`, `"force f of `x`"`,
        /// `"acceleration of `x`"`.
        quantity: String,
        /// The value it came out as.
        value: f64,
        /// The time t of the state.
        time: f64,
        /// The configuration q of the state.
        configuration: Vec<f64>,
        /// The velocities q̇ of the state (empty where the function does not read them).
        velocities: Vec<f64>,
    },
    /// A sweep or a Campbell diagram was given no parameter values.
    EmptyParameterList,
    /// The speeds of a Campbell diagram are not strictly increasing (critical speeds and the
    /// stability threshold are bracketed between neighbours).
    ParameterListNotIncreasing {
        /// Index of the first value that is not above its predecessor.
        index: usize,
        /// The value before it.
        previous: f64,
        /// The value itself.
        value: f64,
    },
    /// A declared whirl pair is not a pair of two different coordinates of the model.
    InvalidCoordinatePair {
        /// The pair's first name.
        first: String,
        /// The pair's second name.
        second: String,
        /// What is wrong with it, as a phrase.
        reason: String,
    },
    /// The model built for one parameter value of a sweep has another number of coordinates
    /// than the model of the first value (modes can only be tracked within one model).
    ModelSizeChanged {
        /// The parameter value at which the size changed.
        value: f64,
        /// The number of coordinates at the first value.
        expected: usize,
        /// The number at this value.
        found: usize,
    },
    /// The model built for a parameter value of a sweep failed.
    AtParameterValue {
        /// The parameter value.
        value: f64,
        /// The error there.
        source: Box<Error>,
    },
    /// A constrained model has at least as many constraints as coordinates (none would be
    /// left to move).
    TooManyConstraints {
        /// The number of constraints.
        constraints: usize,
        /// The number of coordinates.
        coordinates: usize,
    },
    /// The constraint Jacobian `Φ_q` has rank below the number of constraints at this point:
    /// the named constraints depend on the others here (the configuration is singular, like a
    /// four-bar linkage at a lock-up, or the constraints are redundant).
    SingularConfiguration {
        /// The constraints that depend on the others (empty when the augmented system is
        /// singular although `Φ_q` is not).
        constraints: Vec<String>,
        /// The rank of `Φ_q` at the point.
        rank: usize,
    },
    /// The coordinates declared `independent` cannot all be independent at this point.
    NotIndependent {
        /// The coordinates at fault.
        coordinates: Vec<String>,
        /// Why, as a phrase.
        reason: String,
    },
    /// A declared equilibrium violates a holonomic constraint: `φ_k(q_e)` is not zero against
    /// the size of its terms.
    ConstraintViolated {
        /// The constraint (`φ1`, `φ2`, … in the order of `constraints(...)`).
        constraint: String,
        /// `φ_k(q_e)`.
        residual: f64,
        /// The size of the terms of `φ_k` there.
        scale: f64,
    },
    /// Initial conditions that cannot be brought onto the constraints `φ(q) = 0`,
    /// `Φ_q q̇ = 0`: the projection from the guess did not converge.
    InconsistentInitialConditions {
        /// The constraints left violated.
        constraints: Vec<String>,
        /// The largest `|φ_k|` (or `|(Φ_q q̇)_k|`) left.
        residual: f64,
        /// What to do about it, as a phrase.
        reason: String,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NotSquare { matrix, rows, cols } => {
                write!(
                    f,
                    "the {matrix} matrix must be square, but it is {rows}×{cols}"
                )
            }
            Error::DimensionMismatch {
                matrix,
                expected,
                found,
            } => write!(
                f,
                "the {matrix} must be {}×{} to match the model, but it is {}×{}",
                expected.0, expected.1, found.0, found.1
            ),
            Error::NonFinite {
                matrix,
                row,
                col,
                value,
            } => write!(
                f,
                "entry ({row}, {col}) of the {matrix} is {value}; every entry must be finite"
            ),
            Error::NonFiniteValue { name, value } => {
                write!(f, "{name} is {value}; it must be finite")
            }
            Error::NotSymmetric {
                matrix,
                row,
                col,
                value,
                transposed,
            } => write!(
                f,
                "the {matrix} matrix is not {}: entry ({row}, {col}) is {value} but entry ({col}, {row}) is {transposed}",
                if matrix.ends_with("gyroscopic") || matrix.ends_with("circulatory") {
                    "skew-symmetric"
                } else {
                    "symmetric"
                }
            ),
            Error::NotPositiveDefinite {
                matrix,
                coordinate,
                pivot,
            } => write!(
                f,
                "the {matrix} matrix is not positive definite: its Cholesky factorization meets the pivot {pivot} at coordinate `{coordinate}` (does the kinetic energy miss that velocity?)"
            ),
            Error::NotAnEquilibrium {
                coordinate,
                residual,
                scale,
            } => write!(
                f,
                "the declared equilibrium is not an equilibrium: the generalized force on `{coordinate}` is {residual:e} there (its terms are of size {scale:e})"
            ),
            Error::Derivation { message } => write!(f, "the derivation failed: {message}"),
            Error::TimeDependentMatrix { entry, expression } => write!(
                f,
                "{entry} depends on t: {expression} (linearize needs matrices free of time `t`; the prescribed motion does not drop out of this model's linearized matrices, so it has no time-invariant linear model; its nonlinear equations still hold)"
            ),
            Error::NoConvergence {
                method,
                iterations,
                residual,
            } => write!(
                f,
                "{method} did not converge in {iterations} iterations (residual {residual:e})"
            ),
            Error::StepSizeUnderflow { t, h } => write!(
                f,
                "the integrator needed a step of {h:e} at t = {t}, below the resolution of floating-point time there; the problem may be stiff or discontinuous"
            ),
            Error::StepBudgetExhausted { t, steps } => write!(
                f,
                "the integrator used its budget of {steps} steps and stopped at t = {t}; raise the budget or loosen the tolerances"
            ),
            Error::NonFiniteState { t, component } => write!(
                f,
                "state component {component} became NaN or infinite at t = {t}"
            ),
            Error::InvalidTimeGrid { reason } => write!(f, "the time grid is unusable: {reason}"),
            Error::NotProportionallyDamped { coupling } => write!(
                f,
                "the damping is not proportional: it couples the undamped modes (relative coupling {coupling:e}); use the state-space methods instead"
            ),
            Error::SingularMatrix {
                matrix,
                relative_pivot,
            } => write!(
                f,
                "the {matrix} matrix is singular: its smallest pivot is {relative_pivot:e} times its largest (does the model have rigid-body modes?)"
            ),
            Error::ZeroVector { vector } => write!(f, "the {vector} is zero; it must not be"),
            Error::InvalidArgument {
                argument,
                value,
                requirement,
            } => write!(f, "{argument} is {value}, but it must be {requirement}"),
            Error::DefectiveStateMatrix {
                real,
                imag,
                condition,
                rigid_body_modes,
            } => {
                write!(
                    f,
                    "the state matrix is defective at the eigenvalue {real:e} {} {:e}i (eigenvector condition number {condition:e}), so it has no complete set of complex modes",
                    if *imag < 0.0 { "-" } else { "+" },
                    imag.abs()
                )?;
                if *rigid_body_modes > 0 {
                    write!(
                        f,
                        "; the model has {rigid_body_modes} rigid-body mode(s) that no damper resists: remove them with `LinearModel::rigid_body_reduction` first"
                    )
                } else {
                    write!(f, "; a critically damped mode does this")
                }
            }
            Error::SingularMassMatrix {
                coordinate,
                configuration,
            } => write!(
                f,
                "the mass matrix is singular at q = {configuration:?}: no acceleration can be found for `{coordinate}` (does the kinetic energy lose that velocity there?)"
            ),
            Error::NonFiniteResult {
                quantity,
                value,
                time,
                configuration,
                velocities,
            } => write!(
                f,
                "the {quantity} is {value} at t = {time}, q = {configuration:?}, q̇ = {velocities:?}, where every input is finite: the model's expressions are singular there (a logarithm or a division at zero) or overflow"
            ),
            Error::EmptyParameterList => write!(
                f,
                "the sweep has no parameter values; give at least one (a Campbell diagram needs two to bracket a critical speed)"
            ),
            Error::ParameterListNotIncreasing {
                index,
                previous,
                value,
            } => write!(
                f,
                "the speeds must increase strictly, but value {index} is {value} after {previous}"
            ),
            Error::InvalidCoordinatePair {
                first,
                second,
                reason,
            } => write!(
                f,
                "the whirl pair (`{first}`, `{second}`) is not a pair of coordinates: {reason}"
            ),
            Error::ModelSizeChanged {
                value,
                expected,
                found,
            } => write!(
                f,
                "the model at parameter value {value} has {found} coordinates, but the model at the first value has {expected}; a sweep tracks modes within one model"
            ),
            Error::AtParameterValue { value, source } => {
                write!(f, "at parameter value {value}: {source}")
            }
            Error::TooManyConstraints {
                constraints,
                coordinates,
            } => write!(
                f,
                "{constraints} constraints on {coordinates} coordinates leave no degree of freedom; there must be fewer constraints than coordinates"
            ),
            Error::SingularConfiguration { constraints, rank } => {
                if constraints.is_empty() {
                    write!(
                        f,
                        "the constrained equations of motion are singular at this configuration (the mass matrix is singular on the motions the constraints allow)"
                    )
                } else {
                    write!(
                        f,
                        "the constraints are dependent at this configuration (their Jacobian has rank {rank}): {} depend(s) on the others — redundant constraints, or a singular configuration such as a linkage at a lock-up",
                        quoted(constraints)
                    )
                }
            }
            Error::NotIndependent {
                coordinates,
                reason,
            } => write!(
                f,
                "{} cannot be independent here: {reason}",
                quoted(coordinates)
            ),
            Error::ConstraintViolated {
                constraint,
                residual,
                scale,
            } => write!(
                f,
                "the declared equilibrium violates the constraint `{constraint}`: it is {residual:e} there (its terms are of size {scale:e}); every coordinate, dependent ones included, must satisfy φ(q_e) = 0 (or solve for it with `equilibrium(solve(...))`)"
            ),
            Error::InconsistentInitialConditions {
                constraints,
                residual,
                reason,
            } => write!(
                f,
                "the initial conditions are inconsistent with the constraints φ(q) = 0, Φ_q q̇ = 0: {} violated by up to {residual:e}; {reason}",
                quoted(constraints)
            ),
        }
    }
}

impl std::error::Error for Error {}

/// `` `a`, `b` `` for a list of names.
fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
