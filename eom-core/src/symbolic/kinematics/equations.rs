//! Lagrange's equations of a mechanism kept in its structure: the same
//! `M = ∂²T/∂q̇∂q̇` and `f = Q − ∂V/∂q − ∂D/∂q̇ + ∂T/∂q − (∂²T/∂q̇∂q) q̇` as the expanded route
//! of the derivation, but taken on the hash-consed expression graph of T as the kinematics
//! built it (positions as products of rotation matrices, Ω composed link by link), never
//! multiplied out into monomials.
//!
//! Why: T of a chain of N spatial links, expanded, has a number of monomials exponential in N
//! (each position is a product of up to 2N rotation factors); kept in its structure it is a
//! graph of size O(N²), and so are its derivatives: `∂T/∂q̇_i = Σ m ċ·∂c/∂q_i + Ωᵀ I ∂Ω/∂q̇_i`
//! (ċ and Ω linear in q̇), `M_ij = Σ m ∂c/∂q_i·∂c/∂q_j + (∂Ω/∂q̇_i)ᵀ I ∂Ω/∂q̇_j` come out of
//! the chain rule on the shared graph, and the generated code binds each shared node once.
//! The velocity-product term `(∂²T/∂q̇_i∂q) q̇` is the total derivative of the momentum
//! `p_i = ∂T/∂q̇_i` at fixed q̇ (`Σ_j ∂p_i/∂q_j q̇_j`).

use super::inertia::Inertial;
use super::rate::Rates;
use super::value;
use crate::symbolic::derive::ExprMatrix;
use crate::symbolic::sym::{Arena, ExprId, SymbolId};

/// The number of coordinates above which a model with particles or bodies is derived in its
/// structure (below it, the expanded route gives the compact canonical text people read and
/// snapshot; its cost grows exponentially with the length of rotation products).
pub(crate) const EXPANDED_UP_TO: usize = 4;

/// `M(q)` and `f(q, q̇, u, t)` of T, V, D and Q without expansion. `q` and `dq` are the
/// coordinates' and velocities' symbols.
pub(crate) fn structured(
    a: &mut Arena,
    q: &[SymbolId],
    dq: &[(SymbolId, ExprId)],
    kinetic: ExprId,
    potential: ExprId,
    dissipation: ExprId,
    forces: &[ExprId],
) -> (ExprMatrix, Vec<ExprId>) {
    let n = q.len();
    let momenta: Vec<ExprId> = dq.iter().map(|&(v, _)| a.diff(kinetic, v)).collect();
    let mut mass = vec![vec![a.zero(); n]; n];
    for i in 0..n {
        for j in i..n {
            let m = a.diff(momenta[i], dq[j].0);
            mass[i][j] = m;
            mass[j][i] = m;
        }
    }
    let mut forcing = Vec::with_capacity(n);
    for i in 0..n {
        let mut parts = vec![forces[i]];
        let dv = a.diff(potential, q[i]);
        parts.push(a.neg(dv));
        let dd = a.diff(dissipation, dq[i].0);
        parts.push(a.neg(dd));
        parts.push(a.diff(kinetic, q[i]));
        for j in 0..n {
            let dp = a.diff(momenta[i], q[j]);
            let term = a.mul2(dp, dq[j].1);
            parts.push(a.neg(term));
        }
        forcing.push(a.add(&parts));
    }
    (mass, forcing)
}

/// Prescribed motion: when T depends on time explicitly (a rotation `rot_z(Omega * t)`),
/// `d/dt(∂T/∂q̇_i)` has the part `∂²T/∂q̇_i∂t`, which the derivation (written for T(q, q̇))
/// takes as the generalized force `Q_i −= ∂²T/∂q̇_i∂t`. Nothing changes when T is free of t.
pub(crate) fn prescribed_motion(
    a: &mut Arena,
    kinetic: ExprId,
    dq: &[ExprId],
    t: ExprId,
    forces: &mut [ExprId],
) {
    let Some(time) = a.as_symbol(t) else {
        return;
    };
    if !super::contains_symbol(a, kinetic, time) {
        return;
    }
    for (q, &v) in forces.iter_mut().zip(dq) {
        let Some(v) = a.as_symbol(v) else {
            continue;
        };
        let momentum = a.diff(kinetic, v);
        let rate = a.diff(momentum, time);
        *q = a.sub(*q, rate);
    }
}

/// `exprs` free of time where they can be: each one that contains t is expanded and simplified
/// (sin² + cos² = 1, angle sums); `Err` (with every expression simplified) when one still
/// contains t.
pub(crate) fn free_of_time<const N: usize>(
    a: &mut Arena,
    exprs: [ExprId; N],
    t: ExprId,
) -> Result<[ExprId; N], [ExprId; N]> {
    let Some(time) = a.as_symbol(t) else {
        return Ok(exprs);
    };
    let mut out = exprs;
    let mut free = true;
    for e in out.iter_mut() {
        if !super::contains_symbol(a, *e, time) {
            continue;
        }
        let expanded = a.expand(*e);
        let simplified = a.simplify_trig(&[expanded])[0];
        free &= !super::contains_symbol(a, simplified, time);
        *e = simplified;
    }
    if free { Ok(out) } else { Err(out) }
}

/// The particles' and bodies' part of `M(q)` and `f` in Kane's form, which is Lagrange's
/// equations for `T = Σ ½ m |ċ|² + ½ Ωᵀ I Ω` with the cancelling terms cancelled by hand:
///
/// ```text
/// M_ij += m ∂c/∂q_i · ∂c/∂q_j + W_iᵀ I W_j,
/// f_i  −= m ∂c/∂q_i · (a − g) + W_i · (I α + Ω × I Ω),
/// ```
///
/// (`g` the uniform field `gravity` when it is given: its generalized force
/// `−∂V/∂q_i = m g · ∂c/∂q_i` joins the mass's load, one subtraction per component instead of
/// a product per coordinate; the caller leaves gravity's terms out of V.)
/// with `W_i = ∂Ω/∂q̇_i`, `a = c̈ − Σ_j ∂c/∂q_j q̈_j` and `α = Ω̇ − Σ_j W_j q̈_j` the parts of
/// the accelerations free of q̈ (including `∂/∂t` of prescribed motion), both taken as
/// forward total derivatives ([`rate`](super::rate)) of the velocities with q̇ held. (For the
/// translation, `∂T/∂q_i = m ċ · ∂ċ/∂q_i` equals the part `m ċ · d/dt(∂c/∂q_i)` of
/// `d/dt(∂T/∂q̇_i)`, because `∂ċ/∂q_i = d/dt(∂c/∂q_i)`; what remains is `m c̈ · ∂c/∂q_i`. For the
/// rotation, the same reduction with body axes gives Euler's `I Ω̇ + Ω × I Ω` projected on
/// `W_i`.) A planar body has one Ω component and no gyroscopic term. Adds to `mass` and
/// `forcing` (n × n and n).
#[allow(
    clippy::too_many_arguments,
    reason = "the arena, the coordinates, velocities, time, gravity and parts read, M and f written"
)]
pub(crate) fn inertial(
    a: &mut Arena,
    q: &[SymbolId],
    dq: &[(SymbolId, ExprId)],
    time: Option<SymbolId>,
    gravity: Option<&[ExprId]>,
    parts: &[Inertial],
    mass: &mut ExprMatrix,
    forcing: &mut [ExprId],
) {
    let n = q.len();
    // The positions' rates: each coordinate moves with its velocity, time with rate 1. The
    // accelerations' q̈-free parts: the same rates applied to the velocities, q̇ held.
    let mut moving: Vec<(SymbolId, ExprId)> =
        q.iter().zip(dq).map(|(&s, &(_, v))| (s, v)).collect();
    if let Some(t) = time {
        moving.push((t, a.one()));
    }
    let mut rates = Rates::new(moving);
    let mut mass_terms: Vec<Vec<Vec<ExprId>>> = vec![vec![Vec::new(); n]; n];
    let mut force_terms: Vec<Vec<ExprId>> = vec![Vec::new(); n];
    for part in parts {
        // `columns[i]` = ∂x/∂q̇_i of the velocity (a vector), `load` = what each column is
        // projected on in f, `weight` the matrix between two columns in M.
        let (columns, load, weight): (Vec<Vec<ExprId>>, Vec<ExprId>, Weight) = match part {
            Inertial::Translation { mass: m, at } => {
                let columns: Vec<Vec<ExprId>> = q
                    .iter()
                    .map(|&s| at.iter().map(|&x| a.diff(x, s)).collect())
                    .collect();
                let velocity = rates.of_all(a, at);
                let mut acceleration = rates.of_all(a, &velocity);
                if let Some(g) = gravity {
                    for (x, &gk) in acceleration.iter_mut().zip(g) {
                        *x = a.sub(*x, gk);
                    }
                }
                let load = acceleration.iter().map(|&x| a.mul2(*m, x)).collect();
                (columns, load, Weight::Scalar(*m))
            }
            Inertial::Rotation { inertia, omega } => {
                let columns: Vec<Vec<ExprId>> = dq
                    .iter()
                    .map(|&(v, _)| omega.iter().map(|&w| a.diff(w, v)).collect())
                    .collect();
                let alpha = rates.of_all(a, omega);
                let load = if omega.len() == 1 {
                    vec![a.mul2(inertia[0], alpha[0])]
                } else {
                    let turned = value::apply(a, inertia, &alpha);
                    let momentum = value::apply(a, inertia, omega);
                    let gyroscopic = value::cross(a, omega, &momentum);
                    turned
                        .iter()
                        .zip(&gyroscopic)
                        .map(|(&x, &y)| a.add2(x, y))
                        .collect()
                };
                (columns, load, Weight::Matrix(inertia.clone()))
            }
        };
        let zero = a.zero();
        let present: Vec<bool> = columns
            .iter()
            .map(|c| c.iter().any(|&x| x != zero))
            .collect();
        for i in 0..n {
            if !present[i] {
                continue;
            }
            force_terms[i].push(value::inner(a, &columns[i], &load));
            let weighted = match &weight {
                Weight::Scalar(m) => columns[i].iter().map(|&x| a.mul2(*m, x)).collect(),
                Weight::Matrix(inertia) => value::apply(a, inertia, &columns[i]),
            };
            for j in i..n {
                if present[j] {
                    mass_terms[i][j].push(value::inner(a, &weighted, &columns[j]));
                }
            }
        }
    }
    for i in 0..n {
        for j in i..n {
            if mass_terms[i][j].is_empty() {
                continue;
            }
            let mut all = vec![mass[i][j]];
            all.append(&mut mass_terms[i][j]);
            let m = a.add(&all);
            mass[i][j] = m;
            mass[j][i] = m;
        }
        if !force_terms[i].is_empty() {
            let inertia_force = a.add(&force_terms[i]);
            forcing[i] = a.sub(forcing[i], inertia_force);
        }
    }
}

/// How two velocity columns of one inertial part combine in M.
enum Weight {
    /// `m x·y`.
    Scalar(ExprId),
    /// `xᵀ I y`.
    Matrix(Vec<ExprId>),
}
