//! The derivation compiled into [`Tape`]s with fixed layouts: the linearization (residual,
//! residual scale and every nonzero matrix entry) and the nonlinear functions (M(q), f, the
//! accelerations, T + V, Jacobi's integral, Q). The runtime entry point evaluates them; the macro prints them as
//! Rust. Both read the same layouts and symbol assignments, so they compute the same numbers.

use super::derive::{Derivation, LinearizedEntries, LinearizedMatrices};
use crate::MatrixKind;
use crate::symbolic::sym::{ExprId, Tape};

/// What a symbol of the arena stands for at run time.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Variable {
    /// Parameter k.
    Parameter(usize),
    /// Coordinate q_i.
    Coordinate(usize),
    /// Velocity q̇_i.
    Velocity(usize),
    /// Input u_k.
    Input(usize),
    /// Time.
    Time,
}

impl Variable {
    /// The Rust local the generated code binds it to.
    pub fn rust_name(self) -> String {
        match self {
            Variable::Parameter(k) => format!("__p{k}"),
            Variable::Coordinate(i) => format!("__q{i}"),
            Variable::Velocity(i) => format!("__v{i}"),
            Variable::Input(k) => format!("__u{k}"),
            Variable::Time => "__time".to_string(),
        }
    }
}

/// The run-time meaning of every symbol of a derivation, by symbol index.
pub fn variables(d: &Derivation) -> Vec<Option<Variable>> {
    let mut v = vec![None; d.arena.symbols().count()];
    let mut set = |e: ExprId, var: Variable| {
        if let Some(s) = d.arena.as_symbol(e)
            && let Some(slot) = v.get_mut(s.index())
        {
            *slot = Some(var);
        }
    };
    for (k, &e) in d.p.iter().enumerate() {
        set(e, Variable::Parameter(k));
    }
    for (i, &e) in d.q.iter().enumerate() {
        set(e, Variable::Coordinate(i));
    }
    for (i, &e) in d.dq.iter().enumerate() {
        set(e, Variable::Velocity(i));
    }
    for (k, &e) in d.u.iter().enumerate() {
        set(e, Variable::Input(k));
    }
    set(d.t, Variable::Time);
    v
}

/// A compiled set of linearized matrices.
#[derive(Debug, Clone)]
pub struct LinearizationProgram {
    /// The tape: roots are `n` residuals, `n` scales, then `entries`.
    pub tape: Tape,
    /// Degrees of freedom.
    pub dof: usize,
    /// Inputs.
    pub inputs: usize,
    /// `(matrix, row, col)` of each nonzero entry, in root order after the residuals and scales.
    pub entries: Vec<(MatrixKind, usize, usize)>,
}

impl LinearizationProgram {
    /// Compiles the linearized matrices of `d` at its declared equilibrium, in the evaluated
    /// form, with the entries of the printed form that are not zero; `None` when the
    /// equilibrium is solved for at run time.
    pub fn new(d: &Derivation) -> Option<LinearizationProgram> {
        match (&d.linearized, &d.evaluated.linearized) {
            (Some(printed), Some(evaluated)) => {
                Some(Self::compile_masked(d, evaluated, &printed.entries))
            }
            _ => None,
        }
    }

    /// Compiles any set of linearized matrices of `d`.
    pub fn compile(d: &Derivation, l: &LinearizedMatrices) -> LinearizationProgram {
        let entries = LinearizedEntries::of_dense(l, d.arena.zero());
        Self::compile_masked(d, &entries, &entries)
    }

    /// Compiles the entries of `l` where `structure` is not zero (both of the same
    /// dimensions, their entries row-major), in the order of the matrices, row-major.
    fn compile_masked(
        d: &Derivation,
        l: &LinearizedEntries,
        structure: &LinearizedEntries,
    ) -> LinearizationProgram {
        let mut roots: Vec<ExprId> = Vec::new();
        roots.extend(&l.residual);
        roots.extend(&l.residual_scale);
        let mut entries = Vec::new();
        for (kind, m) in l.entries.iter() {
            // Both row-major: the structure's entry at (i, j), if any, is found by walking it
            // alongside.
            let mut s = structure.entries[kind].iter().peekable();
            for &(i, j, e) in m {
                while s.next_if(|&&(si, sj, _)| (si, sj) < (i, j)).is_some() {}
                let z = s
                    .peek()
                    .filter(|&&&(si, sj, _)| (si, sj) == (i, j))
                    .map(|&&(_, _, z)| z);
                if !d.arena.is_zero(e) && z.is_some_and(|z| !d.arena.is_zero(z)) {
                    entries.push((kind, i, j));
                    roots.push(e);
                }
            }
        }
        LinearizationProgram {
            tape: Tape::new(&d.arena, &roots),
            dof: d.coordinates.len(),
            inputs: d.inputs.len(),
            entries,
        }
    }
}

/// The nonlinear functions of a derivation, compiled.
///
/// M(q) and f are one tape, `accelerations`, which `mass_matrix_at` and `forcing_at` read too
/// (the generated code holds its operations once), except where they have tapes of their own:
/// a constrained model, whose accelerations evaluate M(q) and f apart (each once), and an M
/// that depends on t or u (prescribed motion, an input in T), which `mass_matrix_at` takes at
/// t = 0, u = 0.
#[derive(Debug, Clone)]
pub struct NonlinearProgram {
    /// Roots: the upper triangle of M(q) at t = 0, u = 0, row by row (`i ≤ j`), when it has a
    /// tape of its own; `None`: the first roots of `accelerations`.
    pub mass: Option<Tape>,
    /// Roots: f(q, q̇, u, t), when it has a tape of its own; `None`: the last roots of
    /// `accelerations`.
    pub forcing: Option<Tape>,
    /// Roots: the upper triangle of M(q), then f — what one acceleration needs.
    pub accelerations: Tape,
    /// Root: T + V at u = 0.
    pub energy: Tape,
    /// Root: Jacobi's integral `h = Σ q̇ᵢ ∂T/∂q̇ᵢ − T + V = T₂ − T₀ + V` at u = 0 (see
    /// [`jacobi_integral`]).
    pub jacobi_integral: Tape,
    /// Roots: Q(q, q̇, u, t).
    pub generalized_forces: Tape,
    /// The matrices at any operating point `(q, 0, u, 0)`, in q, u and the parameters.
    pub operating_point: LinearizationProgram,
    /// The declared equilibrium or the Newton guess, in the parameters.
    pub equilibrium: EquilibriumProgram,
}

/// Where the equilibrium comes from, compiled: roots one per coordinate, in the parameters.
#[derive(Debug, Clone)]
pub enum EquilibriumProgram {
    /// The declared q_e of `equilibrium(q1 = …)` (0 for every coordinate by default).
    Declared(Tape),
    /// The guess of `equilibrium(solve(q1 = …))`, from which Newton's method starts.
    Solved(Tape),
}

/// The roots of M(q) and f as compiled: the upper triangle of M(q) row by row, the same at
/// t = 0, u = 0, and f.
struct MassAndForcing {
    upper: Vec<ExprId>,
    mass_at_start: Vec<ExprId>,
    forcing: Vec<ExprId>,
    at_start: crate::symbolic::sym::Substitution,
}

impl NonlinearProgram {
    /// M(q) at t = 0, u = 0 and f compiled apart, whether or not `new` shares them with the
    /// accelerations' tape (for reports of each one's operation count).
    pub fn mass_and_forcing_apart(d: &mut Derivation) -> (Tape, Tape) {
        let roots = Self::mass_and_forcing(d);
        (
            Tape::new(&d.arena, &roots.mass_at_start),
            Tape::new(&d.arena, &roots.forcing),
        )
    }

    fn mass_and_forcing(d: &mut Derivation) -> MassAndForcing {
        d.choose_evaluated_forms();
        let n = d.coordinates.len();
        // Row i of the upper triangle starts at `i·n − i(i − 1)/2` (rows 0 … i − 1 hold
        // n, n − 1, …, n − i + 1 entries); the entries absent are zero.
        let mut upper: Vec<ExprId> = vec![d.arena.zero(); n * (n + 1) / 2];
        for &(i, j, e) in &d.evaluated.mass_matrix.entries {
            if i <= j {
                upper[i * n - i * i.saturating_sub(1) / 2 + (j - i)] = e;
            }
        }
        // Evaluated, not read: sines and cosines of angle sums become products of each angle's
        // sine and cosine, computed once (a rounding error bounded by the products' size, ≤ 1
        // times the coefficient, as for the sine of the sum).
        let upper = d.arena.expand_trig_arguments(&upper);
        let forcing = d.arena.expand_trig_arguments(&d.evaluated.forcing);
        let zero = d.arena.zero();
        let mut no_inputs = crate::symbolic::sym::Substitution::default();
        for &u in &d.u {
            if let Some(s) = d.arena.as_symbol(u) {
                no_inputs.insert(s, zero);
            }
        }
        // `mass_matrix_at(q)`, `energy(q, q̇)` and Jacobi's integral take no time: with
        // prescribed motion that stays in M, T or V (an asymmetric body spinning), they are
        // taken at t = 0, as the runtime evaluates them.
        let mut at_start = no_inputs.clone();
        if let Some(t) = d.arena.as_symbol(d.t) {
            at_start.insert(t, zero);
        }
        let mass_at_start = d.arena.substitute_all(&upper, &at_start);
        MassAndForcing {
            upper,
            mass_at_start,
            forcing,
            at_start,
        }
    }

    /// Compiles the nonlinear functions of `d`.
    pub fn new(d: &mut Derivation) -> NonlinearProgram {
        let MassAndForcing {
            upper,
            mass_at_start,
            forcing,
            at_start,
        } = Self::mass_and_forcing(d);
        let mut both = upper.clone();
        both.extend(&forcing);
        let total = d.arena.add2(d.kinetic, d.potential);
        let total = d.arena.substitute(total, &at_start);
        let jacobi = jacobi_integral(d);
        let jacobi = d.arena.substitute(jacobi, &at_start);
        let op = d.linearize_at_operating_point();
        let constrained = !d.constraints.is_empty();
        NonlinearProgram {
            mass: (constrained || mass_at_start != upper)
                .then(|| Tape::new(&d.arena, &mass_at_start)),
            forcing: constrained.then(|| Tape::new(&d.arena, &forcing)),
            accelerations: Tape::new(&d.arena, &both),
            energy: Tape::new(&d.arena, &[total]),
            jacobi_integral: Tape::new(&d.arena, &[jacobi]),
            generalized_forces: Tape::new(&d.arena, &d.generalized_forces),
            operating_point: LinearizationProgram::compile(d, &op),
            equilibrium: match (&d.equilibrium, &d.equilibrium_guess) {
                (Some(q), _) => EquilibriumProgram::Declared(Tape::new(&d.arena, q)),
                (None, Some(guess)) => EquilibriumProgram::Solved(Tape::new(&d.arena, guess)),
                (None, None) => {
                    unreachable!("a derivation holds its declared equilibrium or a guess for it")
                }
            },
        }
    }
}

/// Jacobi's integral (the energy function) `h = Σ q̇ᵢ ∂T/∂q̇ᵢ − T + V`. With
/// `T = T₂ + T₁ + T₀` (quadratic, linear and free of q̇) it is `T₂ − T₀ + V`: equal to `T + V`
/// when T is quadratic in q̇, and the quantity conserved along a motion with T and V free of
/// explicit time, no dissipation and no generalized forces — also when T has velocity-linear
/// (gyroscopic) terms or q̇-free terms (a rotating frame), where `T + V` is not conserved.
pub fn jacobi_integral(d: &mut Derivation) -> ExprId {
    let a = &mut d.arena;
    let mut terms = Vec::with_capacity(d.dq.len() + 2);
    for &v in &d.dq {
        if let Some(s) = a.as_symbol(v) {
            let momentum = a.diff(d.kinetic, s);
            terms.push(a.mul2(v, momentum));
        }
    }
    terms.push(a.neg(d.kinetic));
    terms.push(d.potential);
    a.add(&terms)
}

/// Values of every symbol, by index, for evaluating a tape. A symbol the slices do not cover
/// (the coordinates given as `&[]` to evaluate a linearization at the declared equilibrium,
/// whose tape holds no coordinate) is NaN: a tape that read it would say so in its result.
pub fn symbol_values(
    variables: &[Option<Variable>],
    parameters: &[f64],
    t: f64,
    q: &[f64],
    dq: &[f64],
    u: &[f64],
) -> Vec<f64> {
    variables
        .iter()
        .map(|v| {
            let get = |s: &[f64], i: usize| s.get(i).copied().unwrap_or(f64::NAN);
            match v {
                Some(Variable::Parameter(k)) => get(parameters, *k),
                Some(Variable::Coordinate(i)) => get(q, *i),
                Some(Variable::Velocity(i)) => get(dq, *i),
                Some(Variable::Input(k)) => get(u, *k),
                Some(Variable::Time) => t,
                None => f64::NAN,
            }
        })
        .collect()
}
