//! Kinematics: the mechanism — particles, rigid bodies, gravity, springs, dampers, forces at
//! points and torques on bodies — turned into contributions to the kinetic energy T, the
//! potential energy V, the dissipation function D and the generalized forces Q, which the
//! derivation adds to the hand-written energies before it applies Lagrange's equations.
//!
//! - [`value`]: the typed values of the language (vectors, rotations) and their algebra;
//! - [`defines`]: `define(name = expr, …)`;
//! - [`inertia`]: particles and bodies (T) and gravity (V);
//! - [`elements`]: springs (V) and dampers (D);
//! - [`loads`]: forces at points and torques on bodies (Q).

pub(crate) mod defines;
pub(crate) mod elements;
pub(crate) mod equations;
pub(crate) mod horner;
pub(crate) mod inertia;
pub(crate) mod loads;
pub(crate) mod rate;
pub(crate) mod value;

#[cfg(test)]
mod tests;

use crate::symbolic::front::keys::Keys;
use crate::symbolic::front::{Diagnostic, NodeId, Spot, Tree};
use crate::symbolic::lower::{Defines, Motion, Name, Scope, lower_value};
use crate::symbolic::sym::{Arena, ExprId, Node, SymbolId};
use rustc_hash::{FxHashMap, FxHashSet};
use value::Value;

/// True when the symbol `s` occurs in `e`.
pub(crate) fn contains_symbol(a: &Arena, e: ExprId, s: SymbolId) -> bool {
    any_contains_symbol(a, [e], s)
}

/// True when the symbol `s` occurs in any of `roots`: one walk of their shared DAG (each node
/// once), pruned where the nodes' masks exclude `s`. The masks alone are not exact beyond 64
/// symbols (a bit stands for every symbol `s mod 64`), so a large model's masks hold the bit
/// of time although no expression holds time.
pub(crate) fn any_contains_symbol(
    a: &Arena,
    roots: impl IntoIterator<Item = ExprId>,
    s: SymbolId,
) -> bool {
    let mut seen = FxHashSet::default();
    let mut stack: Vec<ExprId> = roots.into_iter().filter(|&e| a.may_contain(e, s)).collect();
    while let Some(e) = stack.pop() {
        if !a.may_contain(e, s) || !seen.insert(e) {
            continue;
        }
        match a.node(e) {
            Node::Symbol(x) if *x == s => return true,
            _ => stack.extend(a.children(e)),
        }
    }
    false
}

/// What the mechanism adds to the model: terms of T, V and D, and to each Q_i.
#[derive(Clone, Debug, Default)]
pub(crate) struct Contributions {
    /// Terms of T.
    pub kinetic: Vec<ExprId>,
    /// Terms of V.
    pub potential: Vec<ExprId>,
    /// Terms of D.
    pub dissipation: Vec<ExprId>,
    /// Terms of each Q_i, one list per coordinate.
    pub forces: Vec<Vec<ExprId>>,
    /// The particles' and bodies' terms of T in their parts (masses, positions, inertias,
    /// angular velocities), for the equations in the structured form.
    pub inertial: Vec<inertia::Inertial>,
    /// `gravity = g` when every particle and body feels it: the field, and which terms of
    /// `potential` are its `−m g·c`. The structured form takes it as the load `m g` on each
    /// mass instead of differentiating those terms.
    pub gravity: Option<Gravity>,
}

/// A uniform field acting on every mass (see [`Contributions::gravity`]).
#[derive(Clone, Debug)]
pub(crate) struct Gravity {
    /// g.
    pub field: Vec<ExprId>,
    /// The positions in [`Contributions::potential`] of its terms of V.
    pub terms: std::ops::Range<usize>,
}

impl Contributions {
    /// Whether the mechanism has a particle or a body (then `kinetic` is optional).
    pub fn has_inertia(keys: &Keys) -> bool {
        keys.inertia_written || !keys.particles.is_empty() || !keys.bodies.is_empty()
    }

    /// Whether the model has any kinematic element (a particle, body, gravity, spring, damper,
    /// force at a point or torque).
    pub fn is_some(&self, keys: &Keys) -> bool {
        Contributions::has_inertia(keys)
            || keys.gravity.is_some()
            || !keys.springs.is_empty()
            || !keys.dampers.is_empty()
            || !keys.torques.is_empty()
            || keys.forces.iter().any(|f| f.at)
    }
}

/// The context every element is lowered in: the tree, the arena, the names and definitions,
/// the coordinates' motion, and the errors found so far.
pub(crate) struct Mechanism<'t, 'a> {
    pub tree: &'t Tree<'t>,
    pub arena: &'a mut Arena,
    pub names: &'a FxHashMap<String, Name>,
    pub defines: Defines,
    pub motion: Motion,
    pub errors: &'a mut Vec<Diagnostic>,
    pub out: Contributions,
}

/// What an element's expression may depend on.
#[derive(Copy, Clone, Debug)]
pub(crate) enum Role {
    /// A position or a rotation: coordinates, `t` and parameters.
    Position(&'static str),
    /// A constant of the mechanism (a mass, an inertia, gravity, a stiffness): parameters.
    Constant(&'static str),
    /// A load (a force, a torque): anything.
    Load(&'static str),
}

impl<'t> Mechanism<'t, '_> {
    /// Lowers `node` in the scope of `role`.
    pub fn lower(&mut self, node: NodeId, role: Role) -> Value {
        let (what, velocities, inputs, time, coordinates) = match role {
            Role::Position(what) => (what, false, false, true, true),
            Role::Constant(what) => (what, false, false, false, false),
            Role::Load(what) => (what, true, true, true, true),
        };
        let scope = Scope {
            names: self.names,
            what,
            velocities,
            inputs,
            time,
            coordinates,
        };
        lower_value(
            self.tree,
            node,
            self.arena,
            &scope,
            &self.defines,
            self.errors,
        )
    }

    /// Reports `message` at `node`.
    pub fn error(&mut self, node: NodeId, message: impl Into<String>) {
        self.errors.push(Diagnostic::new(Spot::node(node), message));
    }

    /// The scalar `v` (lowered from `node`), or an error saying that `what` is a scalar.
    pub fn scalar(&mut self, v: Value, node: NodeId, what: &str) -> Option<ExprId> {
        match v {
            Value::Scalar(e) if !self.arena.is_undefined(e) => Some(e),
            Value::Scalar(_) | Value::Invalid => None,
            other => {
                self.error(
                    node,
                    format!("{what} is a scalar, not {}", other.type_name()),
                );
                None
            }
        }
    }

    /// The vector `v` (lowered from `node`), or an error saying that `what` is a vector.
    pub fn vector(&mut self, v: Value, node: NodeId, what: &str) -> Option<Vec<ExprId>> {
        match v {
            Value::Vector(x) => Some(x),
            Value::Invalid => None,
            Value::Scalar(e) if self.arena.is_undefined(e) => None,
            other => {
                self.error(
                    node,
                    format!(
                        "{what} is a vector (`[x, y]` or `[x, y, z]`), not {}",
                        other.type_name()
                    ),
                );
                None
            }
        }
    }

    /// `∂e/∂q_i` for every coordinate.
    pub fn gradient(&mut self, e: ExprId) -> Vec<ExprId> {
        let coordinates = self.motion.coordinates.clone();
        coordinates
            .iter()
            .map(|&(q, _)| self.arena.diff(e, q))
            .collect()
    }

    /// `∂e/∂q̇_i` for every coordinate.
    pub fn velocity_gradient(&mut self, e: ExprId) -> Vec<ExprId> {
        let coordinates = self.motion.coordinates.clone();
        coordinates
            .iter()
            .map(|&(_, v)| match self.arena.as_symbol(v) {
                Some(s) => self.arena.diff(e, s),
                None => self.arena.zero(),
            })
            .collect()
    }

    /// Adds `terms[i]` to Q_i.
    pub fn add_forces(&mut self, terms: Vec<ExprId>) {
        for (i, t) in terms.into_iter().enumerate() {
            if let Some(q) = self.out.forces.get_mut(i) {
                q.push(t);
            }
        }
    }
}

/// Lowers the mechanism of `keys`: the definitions, then every particle, body, gravity,
/// spring, damper, force at a point and torque, pushing every problem found. Returns the
/// definitions (in scope for the rest of the model) and the contributions.
pub(crate) fn mechanism(
    tree: &Tree,
    keys: &Keys,
    arena: &mut Arena,
    names: &FxHashMap<String, Name>,
    errors: &mut Vec<Diagnostic>,
) -> (Defines, Contributions) {
    let motion = Motion::of(arena, names);
    let n = motion.coordinates.len();
    let mut m = Mechanism {
        tree,
        arena,
        names,
        defines: Defines::default(),
        motion,
        errors,
        out: Contributions {
            forces: vec![Vec::new(); n],
            ..Contributions::default()
        },
    };
    defines::lower(&mut m, &keys.defines);
    let masses = inertia::lower(&mut m, keys);
    inertia::gravity(&mut m, keys.gravity, &masses);
    elements::springs(&mut m, &keys.springs);
    elements::dampers(&mut m, &keys.dampers);
    loads::forces(&mut m, keys);
    loads::torques(&mut m, &keys.torques);
    (m.defines, m.out)
}

impl Contributions {
    /// `T + ΣT_k`, `V + ΣV_k`, `D + ΣD_k` of the hand-written energies and the mechanism's
    /// terms, and `Q_i += ΣQ_ik` (a model without mechanism keeps its expressions unchanged).
    pub fn add_to(
        &self,
        arena: &mut Arena,
        kinetic: ExprId,
        potential: ExprId,
        dissipation: ExprId,
        forces: &mut [ExprId],
    ) -> (ExprId, ExprId, ExprId) {
        let total = |base: ExprId, terms: &[ExprId], arena: &mut Arena| {
            if terms.is_empty() {
                return base;
            }
            let mut all = vec![base];
            all.extend_from_slice(terms);
            arena.add(&all)
        };
        let t = total(kinetic, &self.kinetic, arena);
        // (`potential_without_gravity` sums the same terms but gravity's, in the same order.)
        let v = total(potential, &self.potential, arena);
        let d = total(dissipation, &self.dissipation, arena);
        for (q, terms) in forces.iter_mut().zip(&self.forces) {
            *q = total(*q, terms, arena);
        }
        (t, v, d)
    }

    /// `V + ΣV_k` without gravity's terms (`V + ΣV_k` itself when there is no gravity): the
    /// potential the structured form differentiates when it takes gravity as a load.
    pub fn potential_without_gravity(&self, arena: &mut Arena, potential: ExprId) -> ExprId {
        let skip = self.gravity.as_ref().map_or(0..0, |g| g.terms.clone());
        let terms: Vec<ExprId> = self
            .potential
            .iter()
            .enumerate()
            .filter(|(k, _)| !skip.contains(k))
            .map(|(_, &e)| e)
            .collect();
        if terms.is_empty() {
            return potential;
        }
        let mut all = vec![potential];
        all.extend(terms);
        arena.add(&all)
    }
}
