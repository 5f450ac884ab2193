//! The derivation : with T(q, q̇), V(q, u), D(q, q̇, u) and
//! Q(q, q̇, u, t), Lagrange's equations `d/dt(∂T/∂q̇) − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ = Q` give
//! `M(q) q̈ = f(q, q̇, u, t)` with
//!
//! ```text
//! M = ∂²T/∂q̇∂q̇,   f = Q − ∂V/∂q − ∂D/∂q̇ + ∂T/∂q − (∂²T/∂q̇∂q) q̇,
//! ```
//!
//! and about the equilibrium (q_e, q̇ = 0, u = 0, t = 0)
//! `M δq̈ + (C + G) δq̇ + (K + H) δq = B δu` with `C + G = −∂f/∂q̇`, `K + H = −∂f/∂q`,
//! `B = ∂f/∂u`; C, K the symmetric and G, H the skew parts.

// Matrix code indexes rows and columns by coordinate: clearer than iterator chains. Every index
// runs over 0..n (or 0..r) of vectors built with n (r) entries in the same function, so no index
// that user input controls is unchecked.
#![allow(clippy::needless_range_loop)]

use super::constraints::Constraints;
use super::front::keys::{Assignment, Equilibrium, Keys, NameRef};
use super::front::keyword as kw;
use super::front::{Diagnostic, LowerError, ModelSpec, NodeId, Spot, Tree};
use crate::symbolic::kinematics::horner::Order;
use crate::symbolic::kinematics::{self, Contributions};
use crate::symbolic::lower::{Name, NameKind, Scope, culprit, lower_scalar};
use crate::symbolic::sym::{Arena, ExprId, Func, Node, Partials, Rational, Substitution, SymbolId};
use crate::{Matrices, MatrixKind};
use proc_macro2::Ident;
use rustc_hash::{FxHashMap, FxHashSet};
use std::fmt;
use std::sync::OnceLock;

/// A square or rectangular matrix of expressions, row-major.
pub type ExprMatrix = Vec<Vec<ExprId>>;

/// A matrix of expressions by its nonzero entries: `(row, column, entry)` in row-major order,
/// each position at most once, every entry other than the arena's zero; the positions absent
/// are zero. The same matrix as the dense [`ExprMatrix`] (`rows × columns`) without its zeros:
/// a chain's n × n M(q) holds n entries, and reading it costs n, not n².
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MatrixEntries {
    /// The number of rows.
    pub(crate) rows: usize,
    /// The number of columns.
    pub(crate) columns: usize,
    /// The nonzero entries, row-major.
    pub(crate) entries: Vec<(usize, usize, ExprId)>,
}

impl MatrixEntries {
    /// The entries of the dense `m` (`m.len()` rows of `columns` entries) that are not `zero`.
    pub(crate) fn of_dense(m: &[Vec<ExprId>], columns: usize, zero: ExprId) -> MatrixEntries {
        let mut entries = Vec::new();
        for (i, row) in m.iter().enumerate() {
            for (j, &e) in row.iter().enumerate() {
                if e != zero {
                    entries.push((i, j, e));
                }
            }
        }
        MatrixEntries {
            rows: m.len(),
            columns,
            entries,
        }
    }

    /// The dense matrix, `zero` where no entry is.
    pub(crate) fn to_dense(&self, zero: ExprId) -> ExprMatrix {
        let mut m = vec![vec![zero; self.columns]; self.rows];
        for &(i, j, e) in &self.entries {
            m[i][j] = e;
        }
        m
    }

    /// The entries' expressions, row-major.
    pub(crate) fn values(&self) -> impl Iterator<Item = ExprId> + '_ {
        self.entries.iter().map(|&(_, _, e)| e)
    }
}

/// The linearized matrices, symbolic, in the parameters, with the residual force they were
/// linearized at.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearizedMatrices {
    /// M(q_e), C and K (symmetric parts of `−∂f/∂q̇`, `−∂f/∂q`), G and H (their skew parts) and
    /// B = ∂f/∂u (n × r), indexed by [`MatrixKind`].
    pub matrices: Matrices<ExprMatrix>,
    /// `f(q_e, 0, 0, 0)`, which must vanish.
    pub residual: Vec<ExprId>,
    /// The size of the terms making up each residual (a bound with |sin|, |cos| ≤ 1).
    pub residual_scale: Vec<ExprId>,
}

/// Linearized matrices by their structural entries: per matrix, `(row, column, entry)` in
/// row-major order, each position at most once; the positions absent are zero (a present entry
/// may be zero too). The same matrices as [`LinearizedMatrices`] without the n² zeros of a
/// sparse model (a chain's five n × n matrices hold about 3n entries each).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinearizedEntries {
    /// n: M, C, G, K and H are n × n.
    pub(crate) dof: usize,
    /// r: B is n × r.
    pub(crate) inputs: usize,
    /// The entries of each matrix, indexed by [`MatrixKind`].
    pub(crate) entries: Matrices<Vec<(usize, usize, ExprId)>>,
    /// `f(q_e, 0, 0, 0)`, which must vanish.
    pub(crate) residual: Vec<ExprId>,
    /// The size of the terms making up each residual (a bound with |sin|, |cos| ≤ 1).
    pub(crate) residual_scale: Vec<ExprId>,
}

impl LinearizedEntries {
    /// The entries of dense matrices `l` that are not `zero`, row-major.
    pub(crate) fn of_dense(l: &LinearizedMatrices, zero: ExprId) -> LinearizedEntries {
        let entries = Matrices::from_fn(|kind| {
            let mut out = Vec::new();
            for (i, row) in l.matrices[kind].iter().enumerate() {
                for (j, &e) in row.iter().enumerate() {
                    if e != zero {
                        out.push((i, j, e));
                    }
                }
            }
            out
        });
        LinearizedEntries {
            dof: l.matrices[MatrixKind::Mass].len(),
            inputs: l.matrices[MatrixKind::Input].first().map_or(0, Vec::len),
            entries,
            residual: l.residual.clone(),
            residual_scale: l.residual_scale.clone(),
        }
    }

    /// The number of columns of matrix `kind` (n, or r for B).
    fn columns(&self, kind: MatrixKind) -> usize {
        if kind == MatrixKind::Input {
            self.inputs
        } else {
            self.dof
        }
    }

    /// The dense matrices: n × n (n × r for B), `zero` where no entry is.
    fn to_dense(&self, zero: ExprId) -> LinearizedMatrices {
        let matrices = Matrices::from_fn(|kind| {
            let mut m = vec![vec![zero; self.columns(kind)]; self.dof];
            for &(i, j, e) in &self.entries[kind] {
                m[i][j] = e;
            }
            m
        });
        LinearizedMatrices {
            matrices,
            residual: self.residual.clone(),
            residual_scale: self.residual_scale.clone(),
        }
    }
}

/// Linearized matrices kept by their entries, made dense when first read
/// ([`Derivation::linearized`]): the derivation itself reads the entries only.
#[derive(Clone, Default)]
pub(crate) struct Linearized {
    /// The entries.
    pub(crate) entries: LinearizedEntries,
    /// The dense matrices, once asked for.
    dense: OnceLock<LinearizedMatrices>,
}

impl Linearized {
    fn new(entries: LinearizedEntries) -> Linearized {
        Linearized {
            entries,
            dense: OnceLock::new(),
        }
    }

    /// The dense matrices (`zero` where no entry is), built on the first call.
    pub(crate) fn dense(&self, zero: ExprId) -> &LinearizedMatrices {
        self.dense.get_or_init(|| self.entries.to_dense(zero))
    }
}

/// Equal when the entries are: the dense form is made from them.
impl PartialEq for Linearized {
    fn eq(&self, other: &Self) -> bool {
        self.entries == other.entries
    }
}

/// The entries (the dense form is made from them).
impl fmt::Debug for Linearized {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Linearized")
            .field("entries", &self.entries)
            .finish()
    }
}

/// Everything derived from one model, symbolically. Equal derivations hold equal arenas (see
/// [`Arena`]'s `PartialEq`) and the same expressions for everything.
#[derive(Debug, Clone, PartialEq)]
pub struct Derivation {
    /// The arena holding every expression.
    pub(crate) arena: Arena,
    /// Coordinate names, in order.
    pub(crate) coordinates: Vec<String>,
    /// Input names, in order.
    pub(crate) inputs: Vec<String>,
    /// Parameter names, in order.
    pub(crate) parameters: Vec<String>,
    /// Coordinate symbols q.
    pub(crate) q: Vec<ExprId>,
    /// Velocity symbols q̇ (named `dot(q)`).
    pub(crate) dq: Vec<ExprId>,
    /// Input symbols u.
    pub(crate) u: Vec<ExprId>,
    /// Parameter symbols.
    pub(crate) p: Vec<ExprId>,
    /// Time.
    pub(crate) t: ExprId,
    /// T.
    pub(crate) kinetic: ExprId,
    /// V.
    pub(crate) potential: ExprId,
    /// D.
    pub(crate) dissipation: ExprId,
    /// Q (virtual-work coefficients of every force and generalized force).
    pub(crate) generalized_forces: Vec<ExprId>,
    /// M(q), by its nonzero entries.
    pub(crate) mass_matrix: MatrixEntries,
    /// f(q, q̇, u, t).
    pub(crate) forcing: Vec<ExprId>,
    /// The equilibrium position q_e, in the parameters (None when it is to be solved for).
    pub(crate) equilibrium: Option<Vec<ExprId>>,
    /// The Newton guess when `equilibrium(solve(...))`.
    pub(crate) equilibrium_guess: Option<Vec<ExprId>>,
    /// The linearized matrices at q_e (None when q_e is to be solved for).
    pub(crate) linearized: Option<Linearized>,
    /// The forms that are evaluated (see [`Evaluated`]).
    pub(crate) evaluated: Evaluated,
    /// Whether T, V, D or Q came (partly) from the mechanism's keys (bodies, gravity, …).
    pub(crate) mechanism: bool,
    /// The holonomic constraints `φ(q) = 0` of `constraints(...)` (empty without).
    pub(crate) constraints: Constraints,
    /// The first linearized matrix entry at q_e that depends on time even after simplification
    /// (prescribed motion that does not drop out), and its text: `linearize` is then an error.
    pub(crate) time_dependence: Option<(String, String)>,
    /// A small mechanism's Kane parts, kept until the evaluated M(q) and f are first read
    /// (see [`Derivation::choose_evaluated_forms`]): deriving and linearizing do not need
    /// the choice of the form with the fewest operations, only the nonlinear functions do.
    pub(crate) forms_to_choose: Option<Box<Structured>>,
}

/// What the tapes evaluate: M(q), f and the linearization at q_e as the derivation produced them
/// (differentiated, summed, never expanded). The expanded, trigonometrically simplified form of
/// [`Derivation`]'s `mass_matrix`, `forcing` and `linearized` is for printing and comparison:
/// expanding `k/4·(x − a)⁴` into monomials makes the forcing at `x = a + 0.01` the difference of
/// terms of size `k·a³`, so that its rounding error grows with `a³` instead of with the size of
/// the factored terms `k·(x − a)³`. Entries that the printed form shows to be exactly zero are
/// skipped in the evaluated form too, so both have the same structure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evaluated {
    /// M(q) as differentiated from the compact T, by its nonzero entries (the positions of
    /// the printed M's).
    pub(crate) mass_matrix: MatrixEntries,
    /// f(q, q̇, u, t) as the sum of its parts `Q − ∂V/∂q − ∂D/∂q̇ + ∂T/∂q − (∂²T/∂q̇∂q) q̇`.
    pub(crate) forcing: Vec<ExprId>,
    /// The linearized matrices at q_e, from the forms above, not expanded, by their entries.
    pub(crate) linearized: Option<LinearizedEntries>,
}

fn velocity_name(q: &str) -> String {
    format!("dot({q})")
}

/// The names of a model in scope, as its key list declared them.
struct Names {
    arena: Arena,
    names: FxHashMap<String, Name>,
    errors: Vec<Diagnostic>,
}

impl Names {
    /// Reports `name` (at `at`) if the language reserves it.
    fn reserve(&mut self, name: &str, what: &str, at: Spot) {
        if kw::RESERVED.contains(&name) {
            self.errors.push(Diagnostic::new(
                at,
                format!("`{name}` is reserved by the expression language and cannot name {what}"),
            ));
        }
    }
}

impl Derivation {
    /// Derives the model of a parsed attribute for a struct whose fields are `parameters`.
    ///
    /// # Errors
    /// Every problem found (unknown names, type errors, a kinetic energy that is not quadratic
    /// in the velocities, an undefined value, …), each at its tokens.
    pub fn new(spec: &ModelSpec, parameters: &[Ident]) -> Result<Derivation, Vec<LowerError>> {
        let names: Vec<String> = parameters.iter().map(ToString::to_string).collect();
        Derivation::from_tree(spec.tree(), spec.keys(), &names)
            .map_err(|problems| spec.errors(&problems, parameters))
    }

    /// Derives the model of `keys` (read from `tree`) for a struct whose fields are
    /// `parameters`. Returns every problem found, each at its spot.
    pub(crate) fn from_tree(
        tree: &Tree,
        keys: &Keys,
        parameters: &[String],
    ) -> Result<Derivation, Vec<Diagnostic>> {
        let mut scope_names = Names {
            arena: Arena::new(),
            names: FxHashMap::default(),
            errors: Vec::new(),
        };
        let names = &mut scope_names;
        let coordinates: &[NameRef] = match &keys.coordinates {
            Some(c) => c,
            None => {
                names.errors.push(Diagnostic::new(Spot::Attribute, "missing `coordinates(...)`: name the generalized coordinates, as in `#[lagrangian(coordinates(x, theta), kinetic = ...)]`"));
                &[]
            }
        };
        if keys.kinetic.is_none() && !Contributions::has_inertia(keys) {
            names.errors.push(Diagnostic::new(Spot::Attribute, "missing `kinetic = ...`: give the kinetic energy T in the coordinates and their velocities `dot(q)`"));
        }
        for (k, p) in parameters.iter().enumerate() {
            names.reserve(p, "a parameter", Spot::Parameter(k));
            let e = names.arena.symbol(p);
            names.names.insert(
                p.clone(),
                Name {
                    expr: e,
                    kind: NameKind::Parameter,
                },
            );
        }
        let mut q = Vec::new();
        let mut dq = Vec::new();
        for c in coordinates {
            let text = tree.str(c.text).to_string();
            names.reserve(&text, "a coordinate", Spot::node(c.node));
            if let Some(previous) = names.names.get(&text) {
                let msg = match previous.kind {
                    NameKind::Parameter => format!(
                        "the coordinate `{text}` has the name of a field of the struct; rename one of them (fields are parameters)"
                    ),
                    _ => format!("the coordinate `{text}` is listed twice in `coordinates(...)`"),
                };
                names.errors.push(Diagnostic::new(Spot::node(c.node), msg));
                continue;
            }
            let qe = names.arena.symbol(&text);
            let ve = names.arena.symbol(&velocity_name(&text));
            names.names.insert(
                text,
                Name {
                    expr: qe,
                    kind: NameKind::Coordinate { velocity: ve },
                },
            );
            q.push(qe);
            dq.push(ve);
        }
        let mut u = Vec::new();
        for i in &keys.inputs {
            let text = tree.str(i.text).to_string();
            names.reserve(&text, "an input", Spot::node(i.node));
            if let Some(previous) = names.names.get(&text) {
                let msg = match previous.kind {
                    NameKind::Parameter => format!(
                        "the input `{text}` has the name of a field of the struct; rename one of them"
                    ),
                    NameKind::Coordinate { .. } => format!(
                        "the input `{text}` has the name of a coordinate; rename one of them"
                    ),
                    _ => format!("the input `{text}` is listed twice in `inputs(...)`"),
                };
                names.errors.push(Diagnostic::new(Spot::node(i.node), msg));
                continue;
            }
            let e = names.arena.symbol(&text);
            names.names.insert(
                text,
                Name {
                    expr: e,
                    kind: NameKind::Input,
                },
            );
            u.push(e);
        }
        let t = names.arena.symbol(kw::TIME);
        // A coordinate wrongly named `t` has been reported; keep it a coordinate so that its
        // uses add no further errors.
        names.names.entry(kw::TIME.to_string()).or_insert(Name {
            expr: t,
            kind: NameKind::Time,
        });

        let Names {
            mut arena,
            names,
            mut errors,
            ..
        } = scope_names;
        // The mechanism first (its definitions are in scope for everything below).
        let (defines, mechanism) =
            kinematics::mechanism(tree, keys, &mut arena, &names, &mut errors);
        let scope = |what, velocities, inputs, time, coordinates| Scope {
            names: &names,
            what,
            velocities,
            inputs,
            time,
            coordinates,
        };
        let zero = arena.zero();
        let mut lower = |e: Option<NodeId>, scope: &Scope, errors: &mut Vec<Diagnostic>| match e {
            Some(e) => lower_scalar(tree, e, &mut arena, scope, &defines, errors),
            None => zero,
        };
        let kinetic = lower(
            keys.kinetic,
            &scope("the kinetic energy", true, false, false, true),
            &mut errors,
        );
        let potential = lower(
            keys.potential,
            &scope("the potential energy", false, true, false, true),
            &mut errors,
        );
        let dissipation = lower(
            keys.dissipation,
            &scope("the dissipation function", true, true, false, true),
            &mut errors,
        );
        let n = q.len();
        let mut generalized_forces = vec![zero; n];
        // The position of a coordinate in `coordinates(...)` as written (duplicates included).
        let coordinate_index = |name: NameRef| {
            let text = tree.str(name.text);
            coordinates.iter().position(|c| tree.str(c.text) == text)
        };
        for f in keys.forces.iter().filter(|f| !f.at) {
            let force = lower_scalar(
                tree,
                f.force,
                &mut arena,
                &scope("a force", true, true, true, true),
                &defines,
                &mut errors,
            );
            let along = lower_scalar(
                tree,
                f.point,
                &mut arena,
                &scope(
                    "the `along` displacement of a force (it depends on the coordinates and parameters only)",
                    false,
                    false,
                    false,
                    true,
                ),
                &defines,
                &mut errors,
            );
            for (i, qi) in q.iter().enumerate() {
                let Some(s) = arena.as_symbol(*qi) else {
                    continue;
                };
                let dx = arena.diff(along, s);
                let work = arena.mul2(force, dx);
                generalized_forces[i] = arena.add2(generalized_forces[i], work);
            }
        }
        for g in &keys.generalized_forces {
            let value = lower_scalar(
                tree,
                g.value,
                &mut arena,
                &scope("a generalized force", true, true, true, true),
                &defines,
                &mut errors,
            );
            let name = tree.str(g.name.text);
            match coordinate_index(g.name) {
                Some(i) if i < n => generalized_forces[i] = arena.add2(generalized_forces[i], value),
                _ => errors.push(Diagnostic::new(Spot::node(g.name.node), format!("`generalized_force({name} = ...)`: `{name}` is not a coordinate; name one of `coordinates(...)`"))),
            }
        }
        let has_mechanism = mechanism.is_some(keys);
        let (user_kinetic, user_potential) = (kinetic, potential);
        let (kinetic, potential, dissipation) = mechanism.add_to(
            &mut arena,
            kinetic,
            potential,
            dissipation,
            &mut generalized_forces,
        );
        // The structured route's inputs: the hand-written T, the loads' Q (prescribed motion
        // enters it through the bodies' accelerations) and the particles and bodies.
        let structured_potential = mechanism.potential_without_gravity(&mut arena, user_potential);
        let structured_potential =
            match kinematics::equations::free_of_time(&mut arena, [structured_potential], t) {
                Ok([v]) | Err([v]) => v,
            };
        let structured_parts = Structured {
            kinetic: user_kinetic,
            potential: structured_potential,
            gravity: mechanism.gravity.as_ref().map(|g| g.field.clone()),
            forces: generalized_forces.clone(),
            inertial: mechanism.inertial.clone(),
        };
        kinematics::equations::prescribed_motion(
            &mut arena,
            kinetic,
            &dq,
            t,
            &mut generalized_forces,
        );
        // T and V of prescribed motion (a spin `Omega * t`) simplified (sin² + cos² = 1, angle
        // sums) when they contain t: most lose it. What keeps t (an asymmetric body spinning, a
        // shaken support) is a model of its own; only `linearize` needs matrices free of t,
        // and says which entry is not (see `Derivation::time_dependence`).
        let (kinetic, potential) =
            match kinematics::equations::free_of_time(&mut arena, [kinetic, potential], t) {
                Ok([kinetic, potential]) | Err([kinetic, potential]) => (kinetic, potential),
            };
        let (equilibrium_given, equilibrium_guess) = {
            let mut read = |list: &[Assignment],
                            what: &'static str,
                            errors: &mut Vec<Diagnostic>| {
                let mut values = vec![zero; n];
                let mut set = vec![false; n];
                for a in list {
                    let value = lower_scalar(
                        tree,
                        a.value,
                        &mut arena,
                        &scope(what, false, false, false, false),
                        &defines,
                        errors,
                    );
                    let name = tree.str(a.name.text);
                    match coordinate_index(a.name) {
                        Some(i) if i < n => {
                            if set[i] {
                                errors.push(Diagnostic::new(Spot::node(a.name.node), format!("`{name}` is given twice in `equilibrium(...)`")));
                            }
                            set[i] = true;
                            values[i] = value;
                        }
                        _ => errors.push(Diagnostic::new(Spot::node(a.name.node), format!("`equilibrium({name} = ...)`: `{name}` is not a coordinate; name one of `coordinates(...)`"))),
                    }
                }
                values
            };
            match &keys.equilibrium {
                None => (Some(vec![zero; n]), None),
                Some(Equilibrium::Given(list)) => (
                    Some(read(list, "an equilibrium position", &mut errors)),
                    None,
                ),
                Some(Equilibrium::Solve(list)) => {
                    (None, Some(read(list, "an equilibrium guess", &mut errors)))
                }
            }
        };
        let constraints = super::constraints::lower_constraints(
            tree,
            keys,
            &mut arena,
            &names,
            &defines,
            coordinates,
            &mut errors,
        );
        errors.extend(dissipation_without_velocities(
            &arena,
            dissipation,
            &dq,
            keys.dissipation,
        ));
        if !errors.is_empty() {
            return Err(errors);
        }

        let mut d = Derivation {
            arena,
            coordinates: coordinates
                .iter()
                .map(|c| tree.str(c.text).to_string())
                .collect(),
            inputs: keys
                .inputs
                .iter()
                .map(|i| tree.str(i.text).to_string())
                .collect(),
            parameters: parameters.to_vec(),
            q,
            dq,
            u,
            p: Vec::new(),
            t,
            kinetic,
            potential,
            dissipation,
            generalized_forces,
            mass_matrix: MatrixEntries::default(),
            forcing: Vec::new(),
            equilibrium: equilibrium_given,
            equilibrium_guess,
            linearized: None,
            evaluated: Evaluated::default(),
            mechanism: has_mechanism,
            constraints,
            time_dependence: None,
            forms_to_choose: None,
        };
        d.p = d.parameters.iter().map(|p| d.arena.symbol(p)).collect();
        let has_inertia = Contributions::has_inertia(keys);
        let structured = has_inertia && d.q.len() > kinematics::equations::EXPANDED_UP_TO;
        if structured {
            d.derive_structured(&structured_parts);
        } else {
            d.derive_equations();
            if has_inertia {
                d.forms_to_choose = Some(Box::new(structured_parts));
            }
        }
        // M = ∂²T/∂q̇∂q̇ must not depend on the velocities; the error points at the term of the
        // kinetic energy that makes it so.
        if let Err(message) = d.check_mass_matrix() {
            let spot = match keys.kinetic {
                Some(root) => {
                    let vs: Vec<SymbolId> =
                        d.dq.iter().filter_map(|&v| d.arena.as_symbol(v)).collect();
                    Spot::node(culprit(
                        tree,
                        root,
                        &mut d.arena,
                        &scope("the kinetic energy", true, false, false, true),
                        &defines,
                        &mut |a, e| mass_depends_on_velocity(a, e, &vs),
                    ))
                }
                None => Spot::Attribute,
            };
            return Err(vec![Diagnostic::new(spot, message)]);
        }
        if let Some(qe) = d.equilibrium.clone() {
            let keeps_time = d.keeps_time();
            if structured {
                // The structured route never expands: what is printed is what is evaluated.
                let printed = d.linearize_entries(&qe, false, Form::Printed);
                d.evaluated.linearized = Some(printed.clone());
                d.linearized = Some(Linearized::new(printed));
            } else if keeps_time {
                // Prescribed motion: the printed matrices simplify the entries with t (which
                // `time_dependent_entry` reads), the evaluated ones take them at t = 0.
                let printed = d.linearize_entries(&qe, false, Form::Printed);
                d.linearized = Some(Linearized::new(printed));
                d.evaluated.linearized = Some(d.linearize_entries(&qe, false, Form::Evaluated));
            } else {
                // One linearization: the printed matrices are the evaluated ones expanded.
                let evaluated = d.linearize_entries(&qe, false, Form::Evaluated);
                let printed = d.printed_form(&evaluated);
                d.linearized = Some(Linearized::new(printed));
                d.evaluated.linearized = Some(evaluated);
            }
            // Without t in f and M, every route substitutes t = 0 into the matrices
            // (`linearize_with`): none of their entries can hold it, and their n² entries need
            // no walk.
            d.time_dependence = if keeps_time {
                d.linearized
                    .as_ref()
                    .and_then(|l| d.time_dependent_entry(&l.entries))
            } else {
                None
            };
        }
        if let Some(problem) = d.arena.problems().first().cloned() {
            // At the term whose derivatives (or their values at the equilibrium) are undefined.
            let roots = [
                (
                    keys.kinetic,
                    scope("the kinetic energy", true, false, false, true),
                ),
                (
                    keys.potential,
                    scope("the potential energy", false, true, false, true),
                ),
                (
                    keys.dissipation,
                    scope("the dissipation function", true, true, false, true),
                ),
            ]
            .into_iter()
            .filter_map(|(root, sc)| root.map(|r| (r, sc)))
            .chain(keys.forces.iter().filter(|f| !f.at).flat_map(|f| {
                [f.force, f.point].map(|r| (r, scope("a force", true, true, true, true)))
            }))
            .chain(keys.generalized_forces.iter().map(|g| {
                (
                    g.value,
                    scope("a generalized force", true, true, true, true),
                )
            }));
            let state: Vec<SymbolId> =
                d.q.iter()
                    .chain(&d.dq)
                    .chain(&d.u)
                    .filter_map(|&v| d.arena.as_symbol(v))
                    .collect();
            let at = d.equilibrium.clone().map(|qe| d.operating_point(&qe));
            let mut at_fault =
                |a: &mut Arena, e: ExprId| undefined_when_derived(a, e, &state, at.as_ref());
            let mut spot = Spot::Attribute;
            for (root, sc) in roots {
                let mut scratch = Vec::new();
                let e = lower_scalar(tree, root, &mut d.arena, &sc, &defines, &mut scratch);
                if scratch.is_empty() && at_fault(&mut d.arena, e) {
                    spot = Spot::node(culprit(
                        tree,
                        root,
                        &mut d.arena,
                        &sc,
                        &defines,
                        &mut at_fault,
                    ));
                    break;
                }
            }
            return Err(vec![Diagnostic::new(
                spot,
                format!("the derivation produced an undefined value: {problem}"),
            )]);
        }
        Ok(d)
    }

    /// The arena holding every expression of the derivation.
    pub fn arena(&self) -> &Arena {
        &self.arena
    }
    /// The coordinates' names, in order.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }
    /// The inputs' names, in order.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// The parameters' names (the struct's fields), in order.
    pub fn parameters(&self) -> &[String] {
        &self.parameters
    }
    /// The equilibrium position q_e, in the parameters (`None` when it is solved for at run
    /// time).
    pub fn equilibrium(&self) -> Option<&[ExprId]> {
        self.equilibrium.as_deref()
    }
    /// The linearized matrices at q_e (`None` when q_e is solved for at run time); for a
    /// constrained model, of all the coordinates (reduced at run time). Kept by their
    /// structural entries; the dense n × n matrices are made on the first call.
    pub fn linearized(&self) -> Option<&LinearizedMatrices> {
        let zero = self.arena.zero();
        self.linearized.as_ref().map(|l| l.dense(zero))
    }
    /// The holonomic constraints (empty without `constraints(...)`).
    pub fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    fn sym(&self, e: ExprId) -> crate::symbolic::sym::SymbolId {
        match self.arena.node(e) {
            Node::Symbol(s) => *s,
            _ => crate::symbolic::sym::SymbolId(0),
        }
    }

    /// `M(q)` and `f(q, q̇, u, t)`.
    ///
    /// Linear in the size of T, V, D and Q where each term holds a few coordinates (a chain):
    /// the derivatives by a coordinate or a velocity are taken only of the terms that contain
    /// it ([`Partials`]), and only the nonzero entries of M are simplified. The derivatives
    /// are taken in the order of the dense loops this replaces (the absent ones create no
    /// node), so the arena numbers nodes as they did.
    fn derive_equations(&mut self) {
        let n = self.q.len();
        let qs: Vec<_> = self.q.iter().map(|&e| self.sym(e)).collect();
        let vs: Vec<_> = self.dq.iter().map(|&e| self.sym(e)).collect();
        let a = &mut self.arena;
        let slots = SymbolSlots::new(a, &qs, &vs, &[]);
        // T in its compact form first (expanded, cos² + sin² = 1, angle differences): every
        // derivative below is then taken of a few monomials instead of squares of long sums.
        let expanded = a.expand(self.kinetic);
        let kinetic = a.simplify_trig(&[expanded])[0];
        let kinetic_terms = a.partials(kinetic);
        let momenta: Vec<ExprId> = vs.iter().map(|&v| a.partial(&kinetic_terms, v)).collect();
        let momentum_terms: Vec<Partials> = momenta.iter().map(|&p| a.partials(p)).collect();
        let zero = a.zero();
        // M's nonzero entries (i, j, M_ij), both triangles.
        let mut mass = Vec::new();
        for i in 0..n {
            // M_ij = ∂p_i/∂q̇_j for j ≥ i, at the velocities p_i contains.
            for j in slots.velocities_in(&momentum_terms[i]) {
                if j >= i {
                    let m = a.partial(&momentum_terms[i], vs[j]);
                    if m != zero {
                        mass.push((i, j, m));
                        if j > i {
                            mass.push((j, i, m));
                        }
                    }
                }
            }
        }
        mass.sort_unstable_by_key(|&(i, j, _)| (i, j));
        let potential = a.partials(self.potential);
        let dissipation = a.partials(self.dissipation);
        let mut forcing = Vec::with_capacity(n);
        for i in 0..n {
            let mut parts = vec![self.generalized_forces[i]];
            let dv = a.partial(&potential, qs[i]);
            parts.push(a.neg(dv));
            let dd = a.partial(&dissipation, vs[i]);
            parts.push(a.neg(dd));
            parts.push(a.partial(&kinetic_terms, qs[i]));
            // −(∂p_i/∂q_j) q̇_j at the coordinates p_i contains.
            for j in slots.coordinates_in(&momentum_terms[i]) {
                let dp = a.partial(&momentum_terms[i], qs[j]);
                let term = a.mul2(dp, self.dq[j]);
                parts.push(a.neg(term));
            }
            forcing.push(a.add(&parts));
        }
        // The compact trigonometric form (cos² + sin² = 1, angle sums) before anything else is
        // derived from them: smaller Jacobians, smaller generated code.
        // That form is printed; the unexpanded one is evaluated (see `Evaluated`), with the
        // entries the printed form shows to be zero set to zero. M's zeros stay zero (their
        // expanded and simplified forms are 0, and create no node), in row-major order.
        let mut flat: Vec<ExprId> = mass.iter().map(|&(_, _, m)| m).collect();
        flat.extend(&forcing);
        let expanded: Vec<ExprId> = flat.iter().map(|&e| a.expand(e)).collect();
        let simplified = a.simplify_trig(&expanded);
        let evaluated: Vec<ExprId> = flat
            .iter()
            .zip(&simplified)
            .map(|(&raw, &printed)| if printed == zero { zero } else { raw })
            .collect();
        let (printed_mass, printed_forcing) = simplified.split_at(mass.len());
        let (evaluated_mass, evaluated_forcing) = evaluated.split_at(mass.len());
        // By their nonzero entries, row-major (`mass` is sorted): the evaluated entry is zero
        // exactly where the printed one is.
        let mut printed = MatrixEntries {
            rows: n,
            columns: n,
            entries: Vec::with_capacity(mass.len()),
        };
        let mut evaluated = printed.clone();
        for ((&(i, j, _), &p), &e) in mass.iter().zip(printed_mass).zip(evaluated_mass) {
            if p != zero {
                printed.entries.push((i, j, p));
            }
            if e != zero {
                evaluated.entries.push((i, j, e));
            }
        }
        self.mass_matrix = printed;
        self.forcing = printed_forcing.to_vec();
        self.evaluated.mass_matrix = evaluated;
        self.evaluated.forcing = evaluated_forcing.to_vec();
    }

    /// `M(q)` and `f` of a mechanism kept in its structure: Lagrange's equations of the
    /// hand-written T, V, D and Q, and Kane's form of the particles and bodies (see
    /// [`kinematics::equations`](crate::symbolic::kinematics::equations)).
    fn structured_equations(&mut self, parts: &Structured) -> (ExprMatrix, Vec<ExprId>) {
        let qs: Vec<_> = self.q.iter().map(|&e| self.sym(e)).collect();
        let vs: Vec<_> = self.dq.iter().map(|&e| (self.sym(e), e)).collect();
        let (mut mass, mut forcing) = kinematics::equations::structured(
            &mut self.arena,
            &qs,
            &vs,
            parts.kinetic,
            parts.potential,
            self.dissipation,
            &parts.forces,
        );
        let time = self.arena.as_symbol(self.t);
        kinematics::equations::inertial(
            &mut self.arena,
            &qs,
            &vs,
            time,
            parts.gravity.as_deref(),
            &parts.inertial,
            &mut mass,
            &mut forcing,
        );
        (mass, forcing)
    }

    /// `M(q)` and `f` of a mechanism kept in its structure, printed and evaluated.
    fn derive_structured(&mut self, parts: &Structured) {
        let (mass, forcing) = self.structured_equations(parts);
        // Every sum nested (its most shared factors taken out): fewer operations to emit. f
        // in both orders, the one with fewer operations kept.
        let mass: ExprMatrix = mass
            .iter()
            .map(|row| kinematics::horner::nested_all(&mut self.arena, row, Order::MostShared))
            .collect();
        let candidates = [Order::MostShared, Order::SymbolsLast]
            .map(|order| kinematics::horner::nested_all(&mut self.arena, &forcing, order));
        let best = fewest_operations(&self.arena, &candidates);
        let [most_shared, symbols_last] = candidates;
        let forcing = if best == 0 { most_shared } else { symbols_last };
        let n = mass.len();
        let mass = MatrixEntries::of_dense(&mass, n, self.arena.zero());
        // Kept in its structure, never expanded: the printed and the evaluated forms are one.
        self.evaluated.mass_matrix = mass.clone();
        self.evaluated.forcing = forcing.clone();
        self.mass_matrix = mass;
        self.forcing = forcing;
    }

    /// The evaluated M(q) and f of a small mechanism chosen (see
    /// [`Derivation::evaluate_the_smaller`]), once, before they are first read for the
    /// nonlinear functions. The linearization at the declared equilibrium is taken before,
    /// from the forms as differentiated, by the macro and the runtime alike (the same
    /// numbers from both).
    pub(crate) fn choose_evaluated_forms(&mut self) {
        if let Some(parts) = self.forms_to_choose.take() {
            self.evaluate_the_smaller(&parts);
        }
    }

    /// A mechanism small enough to be printed expanded: each of M(q) and f is evaluated in
    /// the form whose compiled code has the fewest arithmetic operations — as differentiated
    /// from the expanded T (the default), in the structured form (Kane's, for nested
    /// rotations), or as printed (expanded, sin² + cos² = 1 applied) and nested
    /// ([`horner`](kinematics::horner): the monomials' shared factors taken out), or the
    /// structured form nested — each nesting with the most shared factors first, and the
    /// printed M and the structured f also with the symbols last ([`Order`]). On a tie the
    /// earlier. Entries the printed form shows to be zero stay zero.
    fn evaluate_the_smaller(&mut self, parts: &Structured) {
        let (mass, forcing) = self.structured_equations(parts);
        let zero = self.arena.zero();
        let n = mass.len();
        let printed_mass = self.mass_matrix.to_dense(zero);
        let keep_zeros = |printed: &[ExprId], candidate: &[ExprId]| -> Vec<ExprId> {
            printed
                .iter()
                .zip(candidate)
                .map(|(&p, &c)| if p == zero { zero } else { c })
                .collect()
        };
        let mass: ExprMatrix = printed_mass
            .iter()
            .zip(&mass)
            .map(|(p, c)| keep_zeros(p, c))
            .collect();
        let forcing = keep_zeros(&self.forcing, &forcing);
        let upper = |m: &ExprMatrix| -> Vec<ExprId> {
            (0..m.len())
                .flat_map(|i| m[i][i..].iter().copied())
                .collect()
        };
        let nested = |a: &mut Arena, m: &[ExprId], order: Order| -> Vec<ExprId> {
            m.iter()
                .map(|&e| kinematics::horner::nested(a, e, order))
                .collect()
        };
        // (Of the nestings in the second order, the printed M's and Kane's f are the ones that
        // win on the small mechanisms measured; the other two never did.)
        let orders = [Order::MostShared, Order::SymbolsLast];
        let [printed_mass, printed_mass_symbols_last] = orders.map(|order| -> ExprMatrix {
            printed_mass
                .iter()
                .map(|row| nested(&mut self.arena, row, order))
                .collect()
        });
        let printed_forcing = nested(&mut self.arena, &self.forcing.clone(), Order::MostShared);
        let mass_nested: ExprMatrix = mass
            .iter()
            .map(|row| kinematics::horner::nested_all(&mut self.arena, row, Order::MostShared))
            .collect();
        let candidates = [
            self.evaluated.mass_matrix.to_dense(zero),
            mass,
            printed_mass,
            mass_nested,
            printed_mass_symbols_last,
        ];
        let roots: Vec<Vec<ExprId>> = candidates.iter().map(upper).collect();
        let best = fewest_operations(&self.arena, &roots);
        if let Some(best) = candidates.into_iter().nth(best) {
            self.evaluated.mass_matrix = MatrixEntries::of_dense(&best, n, zero);
        }
        let [forcing_nested, forcing_nested_symbols_last] =
            orders.map(|order| kinematics::horner::nested_all(&mut self.arena, &forcing, order));
        let candidates = [
            self.evaluated.forcing.clone(),
            forcing,
            printed_forcing,
            forcing_nested,
            forcing_nested_symbols_last,
        ];
        let best = fewest_operations(&self.arena, &candidates);
        if let Some(best) = candidates.into_iter().nth(best) {
            self.evaluated.forcing = best;
        }
    }

    /// The substitution `q → q_e, q̇ → 0, t → 0`, and `u → 0` unless `keep_inputs`.
    fn operating_point_with(&self, qe: &[ExprId], keep_inputs: bool) -> Substitution {
        let mut map = Substitution::default();
        for (&q, &v) in self.q.iter().zip(qe) {
            if q != v {
                map.insert(self.sym(q), v);
            }
        }
        let zero = self.arena.zero();
        for &v in self.dq.iter().chain(std::iter::once(&self.t)) {
            map.insert(self.sym(v), zero);
        }
        if !keep_inputs {
            for &v in &self.u {
                map.insert(self.sym(v), zero);
            }
        }
        map
    }

    /// The substitution `q → q_e, q̇ → 0, u → 0, t → 0`.
    fn operating_point(&self, qe: &[ExprId]) -> Substitution {
        self.operating_point_with(qe, false)
    }

    /// The linearized matrices at `q_e` (expressions in the parameters), expanded.
    pub fn linearize_at_symbolic(&mut self, qe: &[ExprId]) -> LinearizedMatrices {
        self.linearize_with(qe, false, Form::Printed)
    }

    /// The matrices at any operating point `(q, q̇ = 0, u, t = 0)`: expressions in q, u and the
    /// parameters, from the evaluated forms (not expanded: they are evaluated, not read). The
    /// residual is `f(q, 0, u, 0)`.
    pub fn linearize_at_operating_point(&mut self) -> LinearizedMatrices {
        self.choose_evaluated_forms();
        let q = self.q.clone();
        self.linearize_with(&q, true, Form::Evaluated)
    }

    /// The linearized matrices at `(q_e, q̇ = 0, u, t = 0)` (u = 0 unless `keep_inputs`), of
    /// the printed forms (expanded) or of the evaluated ones (as derived).
    fn linearize_with(
        &mut self,
        qe: &[ExprId],
        keep_inputs: bool,
        form: Form,
    ) -> LinearizedMatrices {
        let zero = self.arena.zero();
        self.linearize_entries(qe, keep_inputs, form).to_dense(zero)
    }

    /// [`Derivation::linearize_with`] by the matrices' structural entries (no n × n matrix
    /// is built).
    fn linearize_entries(
        &mut self,
        qe: &[ExprId],
        keep_inputs: bool,
        form: Form,
    ) -> LinearizedEntries {
        let expand = form == Form::Printed;
        let n = self.q.len();
        let r = self.u.len();
        let at = self.operating_point_with(qe, keep_inputs);
        let zero = self.arena.zero();
        // Velocities to zero first: ∂f/∂q and ∂f/∂u at q̇ = 0 only need f there; the inputs too
        // for ∂f/∂q when they are set to 0 anyway. Time stays until the matrices are built
        // (prescribed motion may leave t in them, which `time_dependent_entry` reports); the
        // residual is taken at t = 0.
        let mut rest = Substitution::default();
        for &v in &self.dq {
            rest.insert(self.sym(v), zero);
        }
        if !keep_inputs {
            for &v in &self.u {
                rest.insert(self.sym(v), zero);
            }
        }
        let mut at_rest_velocity = Substitution::default();
        for &v in &self.dq {
            at_rest_velocity.insert(self.sym(v), zero);
        }
        let time_symbol = self.sym(self.t);
        let keeps_time = self.keeps_time();
        let mut at_time = at.clone();
        if keeps_time {
            at_time.remove(&time_symbol);
        }
        let qs: Vec<_> = self.q.iter().map(|&e| self.sym(e)).collect();
        let vs: Vec<_> = self.dq.iter().map(|&e| self.sym(e)).collect();
        let us: Vec<_> = self.u.iter().map(|&e| self.sym(e)).collect();
        let (forcing, mass_matrix) = match form {
            Form::Printed => (self.forcing.clone(), &self.mass_matrix),
            Form::Evaluated => (self.evaluated.forcing.clone(), &self.evaluated.mass_matrix),
        };
        let a = &mut self.arena;
        let f_still = a.substitute_all(&forcing, &at_rest_velocity);
        let f_rest = a.substitute_all(&f_still, &rest);
        // Differentiate the structurally present entries only (row i of ∂f/∂q, ∂f/∂q̇, ∂f/∂u
        // is zero at every symbol f_i does not contain: one walk of f_i's DAG finds them; the
        // velocities and inputs substituted away only make the sets smaller), then substitute
        // the operating point once for all of them (one memo: shared subexpressions are
        // substituted once). The derivatives are taken in the order `∂f_i/∂q_0, ∂f_i/∂q̇_0, …,
        // ∂f_i/∂q_{n−1}, ∂f_i/∂q̇_{n−1}, ∂f_i/∂u_0, …` of the dense loop this replaces, the
        // absent ones skipped (they create no node), so the arena numbers nodes as before.
        let row = 2 * n + r;
        let mut positions: Vec<(usize, Wrt)> = Vec::new();
        let mut derivatives = Vec::new();
        let mut take = |position: (usize, Wrt), d: ExprId| {
            if d != zero {
                positions.push(position);
                derivatives.push(d);
            }
        };
        let slots = SymbolSlots::new(a, &qs, &vs, &us);
        let every: Vec<Wrt> = (0..n)
            .flat_map(|j| [Wrt::Coordinate(j), Wrt::Velocity(j)])
            .chain((0..r).map(Wrt::Input))
            .collect();
        for i in 0..n {
            // The walk pays when f_i is small beside the 2n + r derivatives it can save (a
            // chain's f_i holds a handful of nodes): only the symbols it contains are visited,
            // in the dense order. A large f_i (a pendulum's holds every coordinate) is
            // differentiated by every symbol, as before.
            let present = symbols_within(a, forcing[i], row).map(|p| slots.in_dense_order(p));
            for &wrt in present.as_ref().unwrap_or(&every) {
                let d = match wrt {
                    Wrt::Coordinate(j) => a.diff(f_rest[i], qs[j]),
                    Wrt::Velocity(j) => a.diff(forcing[i], vs[j]),
                    Wrt::Input(k) => a.diff(f_still[i], us[k]),
                };
                take((i, wrt), d);
            }
        }
        // `substitute_all` returns one expression per input: `positions` and `jacobians` pair
        // up.
        let jacobians = a.substitute_all(&derivatives, &at_time);
        // ∂f/∂q and ∂f/∂q̇ by their nonzero entries (i, j); ∂f/∂u is B itself.
        let mut jq: FxHashMap<(usize, usize), ExprId> = FxHashMap::default();
        let mut jv: FxHashMap<(usize, usize), ExprId> = FxHashMap::default();
        let mut ju: ExprMatrix = vec![vec![zero; r]; n];
        // Where `jq` and `jv` or their transposes are nonzero, sorted row-major below (the
        // order of the dense loop over (i, j) they stand for).
        let (mut pattern_q, mut pattern_v) = (Vec::new(), Vec::new());
        for (&(i, wrt), &d) in positions.iter().zip(&jacobians) {
            if d == zero {
                continue;
            }
            match wrt {
                Wrt::Coordinate(j) => {
                    jq.insert((i, j), d);
                    pattern_q.extend([(i, j), (j, i)]);
                }
                Wrt::Velocity(j) => {
                    jv.insert((i, j), d);
                    pattern_v.extend([(i, j), (j, i)]);
                }
                Wrt::Input(k) => ju[i][k] = d,
            }
        }
        for pattern in [&mut pattern_q, &mut pattern_v] {
            pattern.sort_unstable();
            pattern.dedup();
        }
        // The symmetric part `(A + Aᵀ)/2` or the skew part `(A − Aᵀ)/2` of `−A`.
        let minus_half = match Rational::new(-1, 2) {
            Some(h) => h,
            None => unreachable!("−1/2 has a nonzero denominator"),
        };
        let part = |m: &FxHashMap<(usize, usize), ExprId>,
                    pattern: &[(usize, usize)],
                    skew: bool,
                    a: &mut Arena| {
            let at = |i: usize, j: usize| m.get(&(i, j)).copied().unwrap_or(zero);
            let mut out = Vec::with_capacity(pattern.len());
            for &(i, j) in pattern {
                let other = if skew { a.neg(at(j, i)) } else { at(j, i) };
                let s = a.add2(at(i, j), other);
                let s = a.scale(s, minus_half);
                out.push((i, j, if expand { a.expand(s) } else { s }));
            }
            out
        };
        // In the order of `MatrixKind::ALL` after M (which comes from the substitution below):
        // the arena numbers nodes in creation order, and the canonical text follows it.
        let mut matrices: Matrices<Vec<(usize, usize, ExprId)>> = Matrices::default();
        for kind in MatrixKind::ALL {
            matrices[kind] = match kind {
                MatrixKind::Mass => continue,
                MatrixKind::Damping | MatrixKind::Gyroscopic => {
                    part(&jv, &pattern_v, kind.symmetry() < 0, a)
                }
                MatrixKind::Stiffness | MatrixKind::Circulatory => {
                    part(&jq, &pattern_q, kind.symmetry() < 0, a)
                }
                MatrixKind::Input => {
                    let mut out = Vec::with_capacity(n * r);
                    for (i, row) in ju.iter().enumerate() {
                        for (k, &e) in row.iter().enumerate() {
                            out.push((i, k, if expand { a.expand(e) } else { e }));
                        }
                    }
                    out
                }
            };
        }
        // M's nonzeros and the residual at the operating point, in one substitution (one
        // memo); M's zeros stay zero (and substituting them would create no node).
        let mass_nonzeros: Vec<(usize, usize)> = mass_matrix
            .entries
            .iter()
            .map(|&(i, j, _)| (i, j))
            .collect();
        let mut flat: Vec<ExprId> = mass_matrix.values().collect();
        flat.extend(&f_rest);
        let flat: Vec<ExprId> = a
            .substitute_all(&flat, &at_time)
            .into_iter()
            .map(|s| if expand { a.expand(s) } else { s })
            .collect();
        let (mass, residual) = flat.split_at(mass_nonzeros.len());
        matrices[MatrixKind::Mass] = mass_nonzeros
            .iter()
            .zip(mass)
            .map(|(&(i, j), &m)| (i, j, m))
            .collect();
        // The residual at t = 0 (an excitation by prescribed motion is not part of the matrices).
        let residual = a.substitute_all(residual, &at);
        if keeps_time {
            // Entries with t: simplified (printed) or, when they depend on t only in form,
            // evaluated at t = 0 (evaluated); `time_dependent_entry` reports what keeps t.
            let mut at_zero = Substitution::default();
            at_zero.insert(time_symbol, zero);
            for kind in MatrixKind::ALL {
                for (_, _, e) in matrices[kind].iter_mut() {
                    if !a.may_contain(*e, time_symbol) {
                        continue;
                    }
                    *e = if expand {
                        a.simplify_trig(&[*e])[0]
                    } else {
                        a.substitute(*e, &at_zero)
                    };
                }
            }
        }
        let residual_scale = magnitudes(a, &residual);
        LinearizedEntries {
            dof: n,
            inputs: r,
            entries: matrices,
            residual,
            residual_scale,
        }
    }

    /// The printed form of linearized matrices `l` (expressions in the parameters): every
    /// entry and residual expanded, then simplified trigonometrically — the form
    /// [`Derivation::linearize_at_symbolic`] gives, from the one linearization of the evaluated
    /// forms instead of a second one of the printed forms (the Jacobians of f are the costly
    /// part of a small model's derivation).
    fn printed_form(&mut self, l: &LinearizedEntries) -> LinearizedEntries {
        let a = &mut self.arena;
        let zero = a.zero();
        // The nonzero entries only, in the order of the matrices (0 expands and simplifies to
        // 0, creating no node), found in one pass and put back where they were.
        let mut flat: Vec<ExprId> = Vec::new();
        let mut at: Vec<(MatrixKind, usize, usize)> = Vec::new();
        for (kind, entries) in l.entries.iter() {
            for &(i, j, e) in entries {
                if e != zero {
                    flat.push(e);
                    at.push((kind, i, j));
                }
            }
        }
        flat.extend(&l.residual);
        let expanded: Vec<ExprId> = flat.iter().map(|&e| a.expand(e)).collect();
        let simplified = a.simplify_trig(&expanded);
        let mut entries: Matrices<Vec<(usize, usize, ExprId)>> = Matrices::default();
        for (&(kind, i, j), &e) in at.iter().zip(&simplified) {
            entries[kind].push((i, j, e));
        }
        let residual: Vec<ExprId> = simplified[at.len()..].to_vec();
        let residual_scale = magnitudes(a, &residual);
        LinearizedEntries {
            dof: l.dof,
            inputs: l.inputs,
            entries,
            residual,
            residual_scale,
        }
    }

    /// The first entry (in the order M, C, G, K, H, B, row by row) of `linearized` that
    /// depends on time, as `("K[0][1]", its text)`: prescribed motion whose t does not drop out
    /// of the linearized matrices (sin² + cos² = 1 and the angle sums applied) leaves no
    /// time-invariant linear model.
    fn time_dependent_entry(&self, linearized: &LinearizedEntries) -> Option<(String, String)> {
        let time = self.arena.as_symbol(self.t)?;
        // One walk of every entry first: most models hold no t at all.
        let entries = linearized
            .entries
            .iter()
            .flat_map(|(_, m)| m.iter().map(|&(_, _, e)| e));
        if !kinematics::any_contains_symbol(&self.arena, entries, time) {
            return None;
        }
        for kind in MatrixKind::ALL {
            for &(i, j, e) in &linearized.entries[kind] {
                // The mask proves most entries free of t without a walk.
                if self.arena.may_contain(e, time)
                    && kinematics::contains_symbol(&self.arena, e, time)
                {
                    return Some((
                        format!("{}[{i}][{j}]", kind.symbol()),
                        self.arena.to_text(e),
                    ));
                }
            }
        }
        None
    }

    /// True when f or M (printed) contains time: prescribed motion that does not drop out.
    /// Exact (a walk), not the symbol masks' guess: beyond 64 symbols a mask bit also stands
    /// for time.
    fn keeps_time(&self) -> bool {
        let time = self.sym(self.t);
        let entries = self
            .forcing
            .iter()
            .copied()
            .chain(self.mass_matrix.values());
        kinematics::any_contains_symbol(&self.arena, entries, time)
    }

    /// Checks that the mass matrix `M = ∂²T/∂q̇∂q̇` is free of the velocities, as it is when T
    /// is at most quadratic in them (`T = ½ q̇ᵀ M(q) q̇ + Σ a_i(q) q̇_i + T₀(q)`, every system of
    /// particles and rigid bodies): the equations `M(q) q̈ = f` and `mass_matrix_at(q)` need it.
    ///
    /// # Errors
    /// A sentence naming the first velocity M depends on (a term such as `dot(x).powi(4)`).
    pub fn check_mass_matrix(&self) -> Result<(), String> {
        let a = &self.arena;
        // Only the entries whose masks hold a velocity's bit can contain one.
        let velocity_bits = self
            .dq
            .iter()
            .filter_map(|&v| a.as_symbol(v))
            .fold(0, |bits, v| bits | crate::symbolic::sym::symbol_bit(v));
        let present = symbols_in(
            a,
            self.mass_matrix
                .values()
                .filter(|&e| a.symbol_mask(e) & velocity_bits != 0),
        );
        for &v in &self.dq {
            let Some(velocity) = a.as_symbol(v) else {
                continue;
            };
            if present.contains(&velocity) {
                return Err(format!(
                    "the kinetic energy must be at most quadratic in the velocities (T = ½ q̇ᵀ M(q) q̇ + terms linear in q̇ + terms free of q̇), but its mass matrix M = ∂²T/∂q̇∂q̇ depends on `{}`",
                    a.symbol_name(velocity)
                ));
            }
        }
        Ok(())
    }

    /// The energy route (for conservative checks): `K = ∂²(V − T₀)/∂q²`, `C = ∂²D/∂q̇²` and
    /// `G_ij = ∂a_i/∂q_j − ∂a_j/∂q_i` with `T₁ = Σ a_i(q) q̇_i`, at `q_e` with u = 0.
    pub fn energy_route(&mut self, qe: &[ExprId]) -> (ExprMatrix, ExprMatrix, ExprMatrix) {
        let n = self.q.len();
        let at = self.operating_point(qe);
        let zero = self.arena.zero();
        let mut still = Substitution::default();
        for &v in self.dq.iter().chain(&self.u) {
            still.insert(self.sym(v), zero);
        }
        let qs: Vec<_> = self.q.iter().map(|&e| self.sym(e)).collect();
        let vs: Vec<_> = self.dq.iter().map(|&e| self.sym(e)).collect();
        let (kinetic, potential, dissipation) = (self.kinetic, self.potential, self.dissipation);
        let a = &mut self.arena;
        let t0 = a.substitute(kinetic, &still);
        let v0 = a.substitute(potential, &still);
        let dynamic_potential = a.sub(v0, t0);
        let linear_coefficients: Vec<ExprId> = vs
            .iter()
            .map(|&v| {
                let d = a.diff(kinetic, v);
                a.substitute(d, &still)
            })
            .collect();
        let mut k = vec![vec![zero; n]; n];
        let mut c = vec![vec![zero; n]; n];
        let mut g = vec![vec![zero; n]; n];
        for i in 0..n {
            let dvi = a.diff(dynamic_potential, qs[i]);
            let ddi = a.diff(dissipation, vs[i]);
            for j in 0..n {
                let h = a.diff(dvi, qs[j]);
                let h = a.substitute(h, &at);
                k[i][j] = a.expand(h);
                let h = a.diff(ddi, vs[j]);
                let h = a.substitute(h, &at);
                c[i][j] = a.expand(h);
                let x = a.diff(linear_coefficients[i], qs[j]);
                let y = a.diff(linear_coefficients[j], qs[i]);
                let s = a.sub(x, y);
                let s = a.substitute(s, &at);
                g[i][j] = a.expand(s);
            }
        }
        (k, c, g)
    }
}

/// What the structured route derives from besides the derivation's V and D: the hand-written
/// T, Q without the prescribed-motion term `−∂²T/∂q̇∂t` (the bodies' accelerations carry it)
/// and the particles' and bodies' parts.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Structured {
    kinetic: ExprId,
    /// V, without gravity's terms when `gravity` is given.
    potential: ExprId,
    /// The uniform field every mass feels, taken as a load (see
    /// [`kinematics::equations::inertial`]).
    gravity: Option<Vec<ExprId>>,
    forces: Vec<ExprId>,
    inertial: Vec<kinematics::inertia::Inertial>,
}

/// Which forms of M and f an operation reads.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Form {
    /// Expanded and simplified: printed and compared.
    Printed,
    /// As derived (see [`Evaluated`]).
    Evaluated,
}

/// How much larger than the smallest estimate a form's estimated operation count
/// ([`Tape::estimated_operations`](crate::symbolic::sym::Tape::estimated_operations)) may be and
/// the form still be compiled and counted exactly. The tape's rewriting (common factors out of
/// sums, repeated operations, negations, shared pairs of factors and scalings once) removed
/// 20–35 % of every form's estimate on the mechanisms of `scripts/compare_bodies.py` (the Furuta
/// pendulum, the 3-D double pendulum, the chains of 2 and 4 links); a form estimated at more
/// than 3/2 of the smallest would need more than 47 % removed to win, so the pruned choice
/// was the exhaustive one on each of them.
const ESTIMATE_MARGIN: (usize, usize) = (3, 2);

/// The index of the form (each a list of roots) whose tape has the fewest arithmetic
/// operations, the earlier on a tie. Only the forms whose estimate is within
/// [`ESTIMATE_MARGIN`] of the smallest estimate are compiled: the others (the differentiated
/// form of a long expanded T, beside its nested Kane form) cannot win.
fn fewest_operations(a: &Arena, forms: &[Vec<ExprId>]) -> usize {
    use crate::symbolic::sym::Tape;
    let estimates: Vec<usize> = forms
        .iter()
        .map(|f| Tape::estimated_operations(a, f))
        .collect();
    let Some(&smallest) = estimates.iter().min() else {
        return 0;
    };
    let (num, den) = ESTIMATE_MARGIN;
    let close: Vec<usize> = (0..forms.len())
        .filter(|&k| estimates[k] * den <= smallest * num)
        .collect();
    match close[..] {
        [only] => only,
        _ => close
            .into_iter()
            .min_by_key(|&k| Tape::new(a, &forms[k]).arithmetic_operations())
            .unwrap_or(0),
    }
}

/// True when the symbol `s` occurs in `e`.
/// A `dissipation = D` that depends on no velocity is meaningless: D enters Lagrange's
/// equations only through ∂D/∂q̇, so it would add nothing (typically a D written in the
/// displacements instead of the velocities). An error at the expression; none for an absent
/// or zero D, or one already undefined (reported where it became so).
fn dissipation_without_velocities(
    a: &Arena,
    dissipation: ExprId,
    dq: &[ExprId],
    at: Option<NodeId>,
) -> Option<Diagnostic> {
    let at = at?;
    if a.is_zero(dissipation) || a.is_undefined(dissipation) {
        return None;
    }
    let present = symbols_in(a, [dissipation]);
    let has_velocity = dq
        .iter()
        .any(|&v| a.as_symbol(v).is_some_and(|s| present.contains(&s)));
    (!has_velocity).then(|| {
        Diagnostic::new(
            Spot::node(at),
            "the dissipation function depends on no velocity `dot(q)`: Rayleigh's D enters the equations only through ∂D/∂q̇, so this one would add no force; write it in the velocities, as in `dissipation = c / 2.0 * dot(x).powi(2)`",
        )
    })
}

/// Which coordinate, velocity or input each symbol is (indexed by symbol): the positions of
/// the symbols an expression contains, without a loop over every coordinate.
struct SymbolSlots {
    slots: Vec<Option<Wrt>>,
}

impl SymbolSlots {
    fn new(a: &Arena, qs: &[SymbolId], vs: &[SymbolId], us: &[SymbolId]) -> SymbolSlots {
        let mut slots = vec![None; a.symbols().count()];
        let named = qs
            .iter()
            .enumerate()
            .map(|(j, &s)| (s, Wrt::Coordinate(j)))
            .chain(vs.iter().enumerate().map(|(j, &s)| (s, Wrt::Velocity(j))))
            .chain(us.iter().enumerate().map(|(k, &s)| (s, Wrt::Input(k))));
        for (s, wrt) in named {
            if let Some(slot) = slots.get_mut(s.index()) {
                *slot = Some(wrt);
            }
        }
        SymbolSlots { slots }
    }

    /// What the symbol `s` is (None for a parameter or time).
    fn of(&self, s: SymbolId) -> Option<Wrt> {
        self.slots.get(s.index()).copied().flatten()
    }

    /// The positions of the coordinates `symbols` holds, ascending.
    fn coordinates(&self, symbols: impl Iterator<Item = SymbolId>) -> Vec<usize> {
        let mut js: Vec<usize> = symbols
            .filter_map(|s| match self.of(s) {
                Some(Wrt::Coordinate(j)) => Some(j),
                _ => None,
            })
            .collect();
        js.sort_unstable();
        js
    }

    /// The positions of the velocities `symbols` holds, ascending.
    fn velocities(&self, symbols: impl Iterator<Item = SymbolId>) -> Vec<usize> {
        let mut js: Vec<usize> = symbols
            .filter_map(|s| match self.of(s) {
                Some(Wrt::Velocity(j)) => Some(j),
                _ => None,
            })
            .collect();
        js.sort_unstable();
        js
    }

    /// The coordinates, velocities and inputs among `symbols`, in the order
    /// `q_0, q̇_0, q_1, q̇_1, …, q_{n−1}, q̇_{n−1}, u_0, …`.
    fn in_dense_order(&self, symbols: FxHashSet<SymbolId>) -> Vec<Wrt> {
        let mut wrt: Vec<Wrt> = symbols.into_iter().filter_map(|s| self.of(s)).collect();
        wrt.sort_unstable_by_key(|w| match *w {
            Wrt::Coordinate(j) => (0, 2 * j),
            Wrt::Velocity(j) => (0, 2 * j + 1),
            Wrt::Input(k) => (1, k),
        });
        wrt
    }

    /// The positions of the coordinates `p`'s expression contains, ascending.
    fn coordinates_in(&self, p: &Partials) -> Vec<usize> {
        self.coordinates(p.symbols())
    }

    /// The positions of the velocities `p`'s expression contains, ascending.
    fn velocities_in(&self, p: &Partials) -> Vec<usize> {
        self.velocities(p.symbols())
    }
}

/// What a derivative of the linearization is taken with respect to.
#[derive(Clone, Copy)]
enum Wrt {
    Coordinate(usize),
    Velocity(usize),
    Input(usize),
}

/// The symbols that occur in any of `roots`, in one walk of the shared DAG (each node once).
fn symbols_in(a: &Arena, roots: impl IntoIterator<Item = ExprId>) -> FxHashSet<SymbolId> {
    let mut seen = FxHashSet::default();
    let mut symbols = FxHashSet::default();
    let mut stack: Vec<ExprId> = roots.into_iter().collect();
    while let Some(e) = stack.pop() {
        if !seen.insert(e) {
            continue;
        }
        match a.node(e) {
            Node::Symbol(x) => {
                symbols.insert(*x);
            }
            _ => stack.extend(a.children(e)),
        }
    }
    symbols
}

/// True when the mass matrix of `e` alone, `∂²e/∂q̇∂q̇`, depends on a velocity (of `vs`).
fn mass_depends_on_velocity(a: &mut Arena, e: ExprId, vs: &[SymbolId]) -> bool {
    for &vi in vs {
        let p = a.diff(e, vi);
        if a.is_zero(p) {
            continue;
        }
        for &vj in vs {
            let m = a.diff(p, vj);
            let present = symbols_in(a, [m]);
            if vs.iter().any(|v| present.contains(v)) {
                return true;
            }
        }
    }
    false
}

/// True when `e` or one of its first or second derivatives in the `state` symbols — or, with
/// `at`, one of them at the operating point — is undefined: the values the derivation takes
/// from a term.
fn undefined_when_derived(
    a: &mut Arena,
    e: ExprId,
    state: &[SymbolId],
    at: Option<&Substitution>,
) -> bool {
    let mut values = vec![e];
    for &x in state {
        let dx = a.diff(e, x);
        values.push(dx);
        for &y in state {
            values.push(a.diff(dx, y));
        }
    }
    if let Some(at) = at {
        let there = a.substitute_all(&values, at);
        values.extend(there);
    }
    values.iter().any(|&v| a.is_undefined(v))
}

/// The symbols that occur in `root`, or `None` when its DAG has more than `budget` nodes (the
/// walk stops there).
fn symbols_within(a: &Arena, root: ExprId, budget: usize) -> Option<FxHashSet<SymbolId>> {
    let mut seen = FxHashSet::default();
    let mut symbols = FxHashSet::default();
    let mut stack = vec![root];
    while let Some(e) = stack.pop() {
        if !seen.insert(e) {
            continue;
        }
        if seen.len() > budget {
            return None;
        }
        match a.node(e) {
            Node::Symbol(x) => {
                symbols.insert(*x);
            }
            _ => stack.extend(a.children(e)),
        }
    }
    Some(symbols)
}

/// A bound on the size of the terms of each root: sums of absolute values, |sin|, |cos|,
/// |tanh| ≤ 1; the bound of a subexpression shared by several roots (or within one: nested
/// forms share much) found once.
pub(crate) fn magnitudes(a: &mut Arena, roots: &[ExprId]) -> Vec<ExprId> {
    let mut memo = FxHashMap::default();
    roots
        .iter()
        .map(|&e| magnitude_memo(a, e, &mut memo))
        .collect()
}

/// The bound of [`magnitudes`] for `e`, with the bounds found so far: the same walk in the
/// same order as without them (so the same nodes, created in the same order), each shared node
/// visited once instead of once per path to it.
fn magnitude_memo(a: &mut Arena, e: ExprId, memo: &mut FxHashMap<ExprId, ExprId>) -> ExprId {
    if let Some(&m) = memo.get(&e) {
        return m;
    }
    let m = match a.node(e).clone() {
        Node::Number(r) => a.number(r.abs()),
        Node::Add { constant, terms } => {
            let mut parts = vec![a.number(constant.abs())];
            for (t, k) in terms.iter() {
                let m = magnitude_memo(a, *t, memo);
                parts.push(a.scale(m, k.abs()));
            }
            a.add(&parts)
        }
        Node::Mul { coeff, factors } => {
            let mut parts = vec![a.number(coeff.abs())];
            for f in factors.iter() {
                parts.push(magnitude_memo(a, *f, memo));
            }
            a.mul(&parts)
        }
        Node::Func(Func::Sin | Func::Cos | Func::Tanh, _) => a.one(),
        Node::Pow(b, x) if a.as_number(x).is_some_and(|r| !r.is_negative()) => {
            let m = magnitude_memo(a, b, memo);
            a.pow(m, x)
        }
        _ => a.func(Func::Abs, e),
    };
    memo.insert(e, m);
    m
}

#[cfg(test)]
mod tests {
    use crate::symbolic::text_parser;

    /// `chain_N` of the benchmarks: N masses, springs and dashpots in a line from a wall.
    fn chain(n: usize) -> String {
        let coordinates: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
        let term = |i: usize, energy: &str, q: &dyn Fn(usize) -> String| {
            if i == 1 {
                format!("{energy} / 2.0 * {}.powi(2)", q(1))
            } else {
                format!("{energy} / 2.0 * ({} - {}).powi(2)", q(i), q(i - 1))
            }
        };
        let sum = |energy: &str, q: &dyn Fn(usize) -> String| -> String {
            (1..=n)
                .map(|i| term(i, energy, q))
                .collect::<Vec<_>>()
                .join(" + ")
        };
        let kinetic: Vec<String> = (1..=n)
            .map(|i| format!("m / 2.0 * dot(x{i}).powi(2)"))
            .collect();
        format!(
            "coordinates({}), kinetic = {}, potential = {}, dissipation = {}",
            coordinates.join(", "),
            kinetic.join(" + "),
            sum("k", &|i| format!("x{i}")),
            sum("c", &|i| format!("dot(x{i})")),
        )
    }

    /// The work of deriving `text`: derivatives asked, nodes made, references they hold.
    fn work(text: &str, parameters: &[&str]) -> [u64; 3] {
        let parameters: Vec<String> = parameters.iter().map(ToString::to_string).collect();
        let Some(d) = text_parser::derive(text, &parameters) else {
            panic!("the model derives: {text}")
        };
        let a = d.arena();
        [a.derivative_calls(), a.len() as u64, a.references() as u64]
    }

    /// A chain's linearized matrices are kept by their structural entries (a few per row, not
    /// n² of them), the dense form read from `linearized()` holds exactly those that are not
    /// zero, and the compiled linearization takes the entries nonzero in both the evaluated
    /// and the printed form, in the order of a dense row-major walk of both.
    #[test]
    fn chain_linearization_is_kept_by_its_entries() {
        let n = 40;
        let parameters: Vec<String> = ["m", "k", "c"].iter().map(ToString::to_string).collect();
        let Some(d) = text_parser::derive(&chain(n), &parameters) else {
            panic!("the chain derives")
        };
        let zero = d.arena().zero();
        let (Some(printed), Some(evaluated)) = (&d.linearized, &d.evaluated.linearized) else {
            panic!("the chain is linearized at its declared equilibrium")
        };
        for (kind, entries) in printed.entries.entries.iter() {
            assert!(
                entries.len() <= 3 * n,
                "{kind:?}: {} entries",
                entries.len()
            );
        }
        let dense = d
            .linearized()
            .unwrap_or_else(|| panic!("the dense form is readable"));
        let evaluated_dense = evaluated.to_dense(zero);
        let mut expected = Vec::new();
        for kind in crate::MatrixKind::ALL {
            let m = &dense.matrices[kind];
            assert_eq!(m.len(), n, "{kind:?} rows");
            let nonzero: Vec<(usize, usize)> = (0..n)
                .flat_map(|i| (0..m[i].len()).map(move |j| (i, j)))
                .filter(|&(i, j)| m[i][j] != zero)
                .collect();
            let listed: Vec<(usize, usize)> = printed.entries.entries[kind]
                .iter()
                .filter(|&&(_, _, e)| e != zero)
                .map(|&(i, j, _)| (i, j))
                .collect();
            assert_eq!(nonzero, listed, "{kind:?}");
            let e = &evaluated_dense.matrices[kind];
            expected.extend(
                nonzero
                    .iter()
                    .filter(|&&(i, j)| e[i][j] != zero)
                    .map(|&(i, j)| (kind, i, j)),
            );
        }
        // M diagonal (n entries), C and K tridiagonal (3n − 2 each), G, H and B empty.
        assert_eq!(expected.len(), n + 2 * (3 * n - 2));
        let program = crate::symbolic::program::LinearizationProgram::new(&d)
            .unwrap_or_else(|| panic!("compiled"));
        assert_eq!(program.entries, expected);
    }

    /// M(q) is kept by its nonzero entries: a chain's diagonal (n entries, not n²) in the
    /// printed and the evaluated form (a coupled M read back through the accelerations' tape
    /// is tested with the runtime readers).
    #[test]
    fn mass_matrix_is_kept_by_its_nonzero_entries() {
        let n = 40;
        let parameters: Vec<String> = ["m", "k", "c"].iter().map(ToString::to_string).collect();
        let Some(d) = text_parser::derive(&chain(n), &parameters) else {
            panic!("the chain derives")
        };
        let zero = d.arena().zero();
        let diagonal: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        for m in [&d.mass_matrix, &d.evaluated.mass_matrix] {
            assert_eq!((m.rows, m.columns), (n, n));
            let positions: Vec<(usize, usize)> =
                m.entries.iter().map(|&(i, j, _)| (i, j)).collect();
            assert_eq!(positions, diagonal);
            assert!(m.values().all(|e| e != zero));
        }
    }

    /// Every doubling of a chain at most doubles the derivation's work (with a little
    /// margin): each coordinate's derivatives are taken of the few terms that hold it, not of
    /// every term and every entry of M. A dense loop over n² entries or n sums of n terms
    /// each would quadruple it.
    #[test]
    fn chain_derivation_work_grows_linearly() {
        let sizes = [100, 200, 400];
        let counts: Vec<[u64; 3]> = sizes
            .iter()
            .map(|&n| work(&chain(n), &["m", "k", "c"]))
            .collect();
        for (pair, size) in counts.windows(2).zip(sizes.windows(2)) {
            for (what, (small, large)) in ["derivatives", "nodes", "references"]
                .iter()
                .zip(pair[0].iter().zip(&pair[1]))
            {
                let ratio = *large as f64 / *small as f64;
                assert!(
                    ratio <= 2.3,
                    "{what}: chain_{} {small}, chain_{} {large} ({ratio:.2}×)",
                    size[0],
                    size[1]
                );
            }
        }
    }
}
