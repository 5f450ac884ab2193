//! Holonomic constraints `φ(q) = 0`, symbolically: the keys `constraints(φ1, …)` and
//! `independent(q…)` lowered and checked, and the derivatives the numeric part combines —
//! `φ`, the Jacobian `Φ_q = ∂φ/∂q` (m × n), the velocity curvature
//! `γ_k = ((Φ_q q̇)_q q̇)_k = q̇ᵀ (∂²φ_k/∂q²) q̇` and the Hessians `∂²φ_k/∂q²` — compiled to tapes.
//!
//! Nothing here inverts or eliminates: the null space `N`, the multipliers λ and the reduced
//! matrices are numbers, formed at run time by `numeric::constraints` from these values (an
//! exact elimination would need the constraints solved for the dependent coordinates, which a
//! closed loop does not allow in closed form).
//!
//! The constraints are named `φ1`, `φ2`, … in the order of `constraints(...)`: the names of
//! errors and of the multipliers λ1, λ2, ….

use super::derive::{Derivation, magnitudes};
use super::front::keys::{Keys, NameRef};
use super::front::{Diagnostic, Spot, Tree};
use super::lower::{Defines, Name, Scope, lower_scalar};
use super::sym::{Arena, ExprId, SymbolId, Tape};
use rustc_hash::FxHashMap;

/// The constraints of a model, lowered.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Constraints {
    /// `φ_k(q)`, in the order of `constraints(...)`.
    pub(crate) values: Vec<ExprId>,
    /// `φ1`, `φ2`, ….
    pub(crate) names: Vec<String>,
    /// The coordinates named by `independent(...)` (indices, in the order written), if given.
    pub(crate) independent: Option<Vec<usize>>,
}

impl Constraints {
    /// Whether the model has constraints.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
    /// The constraints' names, `φ1`, `φ2`, … (λ is in this order).
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// The coordinates `independent(...)` names, as indices, if it was given.
    pub fn independent(&self) -> Option<&[usize]> {
        self.independent.as_deref()
    }
}

/// The name of the k-th constraint (k from 0).
pub(crate) fn constraint_name(k: usize) -> String {
    format!("φ{}", k + 1)
}

/// Lowers and checks `constraints(...)` and `independent(...)` of `keys`: each constraint a
/// scalar function of the coordinates and parameters (no velocity, input or time), depending on
/// some coordinate; fewer constraints than coordinates; `independent` naming n − m different
/// coordinates, only with constraints. Every problem is pushed at its spot.
pub(crate) fn lower_constraints(
    tree: &Tree,
    keys: &Keys,
    arena: &mut Arena,
    names: &FxHashMap<String, Name>,
    defines: &Defines,
    coordinates: &[NameRef],
    errors: &mut Vec<Diagnostic>,
) -> Constraints {
    let coordinate_symbols: Vec<ExprId> = coordinates
        .iter()
        .filter_map(|c| names.get(tree.str(c.text)).map(|name| name.expr))
        .collect();
    let n = coordinates.len();
    let mut out = Constraints::default();
    let scope = Scope {
        names,
        what: "a holonomic constraint φ(q) = 0 (a function of the coordinates and parameters)",
        velocities: false,
        inputs: false,
        time: false,
        coordinates: true,
    };
    let m = match &keys.constraints {
        None => 0,
        Some((key, list)) => {
            for (k, &node) in list.iter().enumerate() {
                let before = errors.len();
                let phi = lower_scalar(tree, node, arena, &scope, defines, errors);
                let free = coordinate_symbols.iter().all(|&q| {
                    arena
                        .as_symbol(q)
                        .is_none_or(|s| !super::kinematics::contains_symbol(arena, phi, s))
                });
                if errors.len() == before && !arena.is_undefined(phi) && free {
                    errors.push(Diagnostic::new(
                        Spot::node(node),
                        "this constraint depends on no coordinate: a holonomic constraint φ(q) = 0 relates coordinates (a constant one is either always or never satisfied)",
                    ));
                }
                out.values.push(phi);
                out.names.push(constraint_name(k));
            }
            if n > 0 && list.len() >= n {
                errors.push(Diagnostic::new(
                    *key,
                    format!(
                        "`constraints(...)` has {} constraints on {n} coordinates, which leaves no degree of freedom: there must be fewer constraints than coordinates",
                        list.len()
                    ),
                ));
            }
            list.len()
        }
    };
    if let Some((key, list)) = &keys.independent {
        if m == 0 {
            errors.push(Diagnostic::new(
                *key,
                "`independent(...)` chooses the coordinates of a constrained model's linearization, but there is no `constraints(...)`",
            ));
            return out;
        }
        let mut chosen = Vec::with_capacity(list.len());
        let mut known = true;
        for name in list {
            let text = tree.str(name.text);
            match coordinates.iter().position(|c| tree.str(c.text) == text) {
                Some(i) if chosen.contains(&i) => {
                    errors.push(Diagnostic::new(
                        Spot::node(name.node),
                        format!("`{text}` is listed twice in `independent(...)`"),
                    ));
                    known = false;
                }
                Some(i) => chosen.push(i),
                None => {
                    errors.push(Diagnostic::new(
                        Spot::node(name.node),
                        format!("`independent({text})`: `{text}` is not a coordinate; name the independent ones among `coordinates(...)`"),
                    ));
                    known = false;
                }
            }
        }
        if known && m < n && chosen.len() != n - m {
            errors.push(Diagnostic::new(
                *key,
                format!(
                    "`independent(...)` names {} coordinate(s), but {m} constraint(s) on {n} coordinates leave {} independent one(s)",
                    chosen.len(),
                    n - m
                ),
            ));
        }
        out.independent = Some(chosen);
    }
    out
}

/// The constraint functions of a derivation, compiled (one layout for the runtime and the
/// generated code).
#[derive(Debug, Clone)]
pub struct ConstraintProgram {
    /// Roots, in (parameters, q): `φ` (m), the size of the terms of each `φ_k` (m, the scale of
    /// the relative tests), then `Φ_q` row by row (m · n).
    pub values: Tape,
    /// Roots, in (parameters, q, q̇): `γ_k = q̇ᵀ (∂²φ_k/∂q²) q̇` (m).
    pub curvature: Tape,
    /// Roots, in (parameters, q): for each constraint k, the upper triangle of `∂²φ_k/∂q²`
    /// row by row (`i ≤ j`), m · n(n+1)/2 in all.
    pub hessians: Tape,
    /// m.
    pub constraints: usize,
    /// n.
    pub coordinates: usize,
}

impl ConstraintProgram {
    /// Differentiates and compiles the constraints of `d` (`None` without constraints).
    pub fn new(d: &mut Derivation) -> Option<ConstraintProgram> {
        if d.constraints.is_empty() {
            return None;
        }
        let n = d.q.len();
        let phi = d.constraints.values.clone();
        let m = phi.len();
        let qs: Vec<SymbolId> = d.q.iter().filter_map(|&e| d.arena.as_symbol(e)).collect();
        let dq = d.dq.clone();
        let a = &mut d.arena;
        let mut values = phi.clone();
        values.extend(magnitudes(a, &phi));
        let mut jacobian = Vec::with_capacity(m * n);
        for &f in &phi {
            for &q in &qs {
                jacobian.push(a.diff(f, q));
            }
        }
        values.extend(&jacobian);
        let mut curvature = Vec::with_capacity(m);
        let mut hessians = Vec::with_capacity(m * n * (n + 1) / 2);
        for k in 0..m {
            let row = &jacobian[k * n..(k + 1) * n];
            for (i, &entry) in row.iter().enumerate() {
                for &q in &qs[i..] {
                    hessians.push(a.diff(entry, q));
                }
            }
            // (Φ_q q̇)_k, then its derivative along q̇.
            let terms: Vec<ExprId> = row.iter().zip(&dq).map(|(&p, &v)| a.mul2(p, v)).collect();
            let rate = a.add(&terms);
            let terms: Vec<ExprId> = qs
                .iter()
                .zip(&dq)
                .map(|(&q, &v)| {
                    let d = a.diff(rate, q);
                    a.mul2(d, v)
                })
                .collect();
            curvature.push(a.add(&terms));
        }
        Some(ConstraintProgram {
            values: Tape::new(a, &values),
            curvature: Tape::new(a, &curvature),
            hessians: Tape::new(a, &hessians),
            constraints: m,
            coordinates: n,
        })
    }
}
