//! The keys of `#[lagrangian(...)]`, read from the model tree: which item is which key, and
//! whether each has the shape its key needs. Every problem is reported at once, each at its own
//! spot, in the order of the source, and reading goes on after an error — as the reader of a
//! compiler would: an item in error is skipped, and after an item read without error only a
//! comma may follow (otherwise reading stops there).
//!
//! Messages about the syntax of a key quote the syntax expected, in the words `syn` uses for
//! its own errors ("expected parentheses", "expected identifier").

use super::keyword as kw;
use super::spot::{Diagnostic, Part, Spot};
use super::tree::{Item, List, LiteralKind, Node, NodeId, Str, Tree};

/// A name written in the attribute: its node (where it was written) and its text.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct NameRef {
    /// The node, a [`Node::Name`].
    pub node: NodeId,
    /// Its text.
    pub text: Str,
}

/// `force(F, along = x)` or `force(F, at = p)`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct Force {
    /// The force F (a scalar with `along`, a vector with `at`).
    pub force: NodeId,
    /// The displacement x(q) of its point of application along its direction (`along`), or
    /// the point p(q) itself (`at`).
    pub point: NodeId,
    /// Written `at = p` (a vector force at a point) rather than `along = x`.
    pub at: bool,
}

/// `particle(mass = m, at = p)`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct Particle {
    /// The key's spot (for errors about the whole particle).
    pub key: NodeId,
    /// m.
    pub mass: NodeId,
    /// p.
    pub at: NodeId,
}

/// `body(mass = m, at = c, rotation = R | angle = θ, inertia = I)`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct RigidBody {
    /// The key (for errors about the whole body).
    pub key: NodeId,
    /// m.
    pub mass: NodeId,
    /// c, the centre of mass in the world frame.
    pub at: NodeId,
    /// R (or, planar, `angle = θ`: then `angle` is true).
    pub rotation: NodeId,
    /// Written `angle = θ`.
    pub angle: bool,
    /// I, the central inertia in body axes.
    pub inertia: NodeId,
}

/// `spring(k, between = (p1, p2), rest = l0)` or `damper(c, between = (p1, p2))`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct Spring {
    /// The key.
    pub key: NodeId,
    /// k (or c).
    pub coefficient: NodeId,
    /// p1, p2.
    pub between: (NodeId, NodeId),
    /// l0 (springs only).
    pub rest: Option<NodeId>,
}

/// `torque(τ, on = R, axis = a)` or `torque(τ_vector, on = R)`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct Torque {
    /// The key.
    pub key: NodeId,
    /// τ.
    pub torque: NodeId,
    /// R.
    pub on: NodeId,
    /// a, the body-frame axis.
    pub axis: Option<NodeId>,
}

/// `name = value`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct Assignment {
    /// The name.
    pub name: NameRef,
    /// The value.
    pub value: NodeId,
}

/// Where to linearize.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Equilibrium {
    /// `equilibrium(q = expr, …)`: given in closed form (unnamed coordinates are 0).
    Given(Vec<Assignment>),
    /// `equilibrium(solve(q = guess, …))`: found at run time by Newton's method from the guess.
    Solve(Vec<Assignment>),
}

/// The keys of a model, as nodes of its tree.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Keys {
    /// `coordinates(...)`, in order (`None` when the key is missing).
    pub coordinates: Option<Vec<NameRef>>,
    /// `inputs(...)`.
    pub inputs: Vec<NameRef>,
    /// `kinetic = …`.
    pub kinetic: Option<NodeId>,
    /// `potential = …`.
    pub potential: Option<NodeId>,
    /// `dissipation = …`.
    pub dissipation: Option<NodeId>,
    /// Every `force(...)`.
    pub forces: Vec<Force>,
    /// `define(...)`, in order.
    pub defines: Vec<Assignment>,
    /// Every `particle(...)`.
    pub particles: Vec<Particle>,
    /// Every `body(...)`.
    pub bodies: Vec<RigidBody>,
    /// `gravity = …`.
    pub gravity: Option<NodeId>,
    /// Every `spring(...)`.
    pub springs: Vec<Spring>,
    /// Every `damper(...)`.
    pub dampers: Vec<Spring>,
    /// Every `torque(...)`.
    pub torques: Vec<Torque>,
    /// A `particle(...)` or `body(...)` was written (even one in error: then `kinetic` is not
    /// reported missing).
    pub inertia_written: bool,
    /// Every `generalized_force(...)` entry.
    pub generalized_forces: Vec<Assignment>,
    /// `equilibrium(...)`.
    pub equilibrium: Option<Equilibrium>,
    /// `crate = "path"`.
    pub crate_path: Option<syn::Path>,
    /// `constraints(φ1, …)`: the key's spot and each constraint's expression, in order.
    pub constraints: Option<(Spot, Vec<NodeId>)>,
    /// `independent(q…)`: the key's spot and the names.
    pub independent: Option<(Spot, Vec<NameRef>)>,
}

/// What follows an item's key.
#[derive(Copy, Clone, Debug)]
enum Body {
    /// `key = value`, with the spot of the `=`.
    Value { value: NodeId, equals: Spot },
    /// `key(arguments)`: the call node.
    Arguments(NodeId),
    /// Neither: the token after the key (`at_end` when the attribute ends there).
    Missing { at: Spot, at_end: bool },
}

/// An item split into its key, its body and what follows the body before the next comma.
#[derive(Copy, Clone, Debug)]
struct Entry<'t> {
    key: &'t str,
    key_spot: Spot,
    body: Body,
    rest: Option<Spot>,
}

const END: &str = "unexpected end of input, ";

/// What `syn` says of tokens left unread inside parentheses.
const UNREAD_IN_PARENTHESES: &str = "unexpected token, expected `)`";

fn at_end(prefix: bool) -> &'static str {
    if prefix { END } else { "" }
}

/// Reads the keys of `tree`, with every problem found.
pub(crate) fn read(tree: &Tree) -> (Keys, Vec<Diagnostic>) {
    let mut reader = Reader {
        tree,
        keys: Keys::default(),
        errors: Vec::new(),
        seen: Vec::new(),
        unexpected: None,
    };
    let items = tree.items();
    for (k, item) in items.iter().enumerate() {
        let entry = match *item {
            Item::Malformed {
                key,
                message,
                unread,
            } => {
                reader.malformed(k, key, message, unread);
                continue;
            }
            Item::Entry { node, trailing } => {
                let last = k + 1 == items.len() && !tree.ends_with_comma();
                match split(tree, k, node, trailing, last) {
                    Ok(entry) => entry,
                    Err(e) => {
                        reader.errors.push(e);
                        continue;
                    }
                }
            }
        };
        if !reader.known(entry.key, entry.key_spot) {
            continue;
        }
        match reader.item(&entry) {
            Ok(Some(rest)) => {
                // After an item read without error, only a comma may follow: reading stops.
                reader.errors.push(Diagnostic::syntax(rest, "expected `,`"));
                return (reader.keys, reader.errors);
            }
            Ok(None) => {}
            Err(e) => reader.errors.push(e),
        }
    }
    if let Some(unexpected) = reader.unexpected {
        reader.errors.push(unexpected);
    }
    (reader.keys, reader.errors)
}

/// The word a leaf's source text starts with: a name, or the first segment of a path (`None`
/// for anything else, such as a literal or a parenthesis).
fn first_word<'t>(tree: &'t Tree, leaf: NodeId) -> Option<&'t str> {
    match tree.node(leaf) {
        Node::Name(s) => Some(tree.str(s)),
        Node::Path(p) if !p.leading_colon && !p.qualified => tree.str(p.joined).split("::").next(),
        _ => None,
    }
}

/// The node `from` descends to by first children (see [`Tree::first_leaf`]), with the spot of
/// the token that follows the leaf's first word inside `from` (`None` when `from` is a single
/// name: what follows it lies outside).
fn after_first_word(tree: &Tree, from: NodeId) -> (NodeId, Option<Spot>) {
    let leaf = tree.first_leaf(from);
    if let Node::Path(_) = tree.node(leaf) {
        return (leaf, Some(Spot::Node(leaf, Part::AfterFirstChild)));
    }
    let parent = parent_on_spine(tree, from, leaf);
    (leaf, parent.map(|p| Spot::Node(p, Part::AfterFirstChild)))
}

/// The node whose first child is `leaf`, on the way from `from` down to it.
fn parent_on_spine(tree: &Tree, from: NodeId, leaf: NodeId) -> Option<NodeId> {
    let mut parent = None;
    let mut at = from;
    while at != leaf {
        parent = Some(at);
        match tree.first_operand(at) {
            Some(first) => at = first,
            None => return parent,
        }
    }
    parent
}

/// Splits item `k` (`node`, `trailing` when tokens followed it, `last` when the attribute ends
/// right after it) into its key, body and rest.
fn split<'t>(
    tree: &'t Tree,
    k: usize,
    node: NodeId,
    trailing: bool,
    last: bool,
) -> Result<Entry<'t>, Diagnostic> {
    let leaf = tree.first_leaf(node);
    let Some(key) = first_word(tree, leaf) else {
        return Err(Diagnostic::syntax(
            Spot::Node(leaf, Part::FirstToken),
            "expected ident",
        ));
    };
    let key_spot = Spot::Node(leaf, Part::Ident);
    let trailing = trailing.then_some(Spot::Trailing(k));
    if let Node::Path(_) = tree.node(leaf) {
        let body = Body::Missing {
            at: Spot::Node(leaf, Part::AfterFirstChild),
            at_end: false,
        };
        return Ok(Entry {
            key,
            key_spot,
            body,
            rest: None,
        });
    }
    let parent = parent_on_spine(tree, node, leaf);
    let (body, rest) = match parent.map(|p| (p, tree.node(p))) {
        None => {
            let body = match trailing {
                Some(at) => Body::Missing { at, at_end: false },
                None => Body::Missing {
                    at: Spot::AfterItem(k),
                    at_end: last,
                },
            };
            (body, None)
        }
        Some((p, Node::Assign { value, .. })) => (
            Body::Value {
                value,
                equals: Spot::Node(p, Part::Operator),
            },
            trailing,
        ),
        Some((p, Node::Call { .. })) => {
            let rest = match parent_on_spine(tree, node, p) {
                Some(grandparent) => Some(Spot::Node(grandparent, Part::AfterFirstChild)),
                None => trailing,
            };
            (Body::Arguments(p), rest)
        }
        Some((p, _)) => (
            Body::Missing {
                at: Spot::Node(p, Part::AfterFirstChild),
                at_end: false,
            },
            None,
        ),
    };
    Ok(Entry {
        key,
        key_spot,
        body,
        rest,
    })
}

struct Reader<'t, 'a> {
    tree: &'t Tree<'a>,
    keys: Keys,
    errors: Vec<Diagnostic>,
    seen: Vec<&'t str>,
    /// Where tokens were left inside `equilibrium(...)` after `solve(...)` (reported last).
    unexpected: Option<Diagnostic>,
}

impl<'t> Reader<'t, '_> {
    /// Checks that `key` is a key, and not a duplicate one; false when the item is to be
    /// skipped.
    fn known(&mut self, key: &'t str, at: Spot) -> bool {
        if !kw::ALL.contains(&key) {
            self.errors.push(Diagnostic::syntax(
                at,
                format!(
                    "unknown key `{key}`; the keys are {}",
                    kw::ALL.map(|k| format!("`{k}`")).join(", ")
                ),
            ));
            return false;
        }
        if !kw::REPEATABLE.contains(&key) && self.seen.contains(&key) {
            self.errors.push(Diagnostic::new(
                at,
                format!(
                    "duplicate key `{key}`: each key may appear once (only {} may repeat)",
                    repeatable()
                ),
            ));
        }
        self.seen.push(key);
        true
    }

    /// Item `k`, which the reader could not read: its key (a word, when there is one) is
    /// checked, then the reader's message reported.
    fn malformed(&mut self, k: usize, key: Option<NodeId>, message: Str, unread: [Option<Str>; 2]) {
        let tree = self.tree;
        if let Some(key) = key
            && let Some(name) = tree.name_of(key)
        {
            if !self.known(name, Spot::Node(key, Part::Ident)) {
                return;
            }
            // What the error leaves unread inside brackets is reported once the whole
            // attribute is read — except inside the parentheses of the keys whose arguments
            // are read whole.
            let whole = kw::READ_WHOLE.contains(&name);
            if let Some(unread) = unread[usize::from(whole)]
                && self.unexpected.is_none()
            {
                self.unexpected =
                    Some(Diagnostic::syntax(Spot::Unread(k, whole), tree.str(unread)));
            }
        }
        self.errors
            .push(Diagnostic::syntax(Spot::Syntax(k), tree.str(message)));
    }

    /// Reads one item whose key is known; returns the spot of what follows it, if anything.
    fn item(&mut self, entry: &Entry<'t>) -> Result<Option<Spot>, Diagnostic> {
        let tree = self.tree;
        match entry.key {
            kw::CONSTRAINTS => {
                let (_, arguments) = self.arguments(entry.body)?;
                let list = tree.nodes(arguments).to_vec();
                if list.is_empty() {
                    self.errors.push(Diagnostic::new(entry.key_spot, "`constraints()` is empty: write each holonomic constraint φ(q) = 0 as its left-hand side, as in `constraints(x.powi(2) + y.powi(2) - l.powi(2))`"));
                }
                self.keys.constraints.get_or_insert((entry.key_spot, list));
            }
            kw::COORDINATES | kw::INPUTS | kw::INDEPENDENT => {
                let (_, arguments) = self.arguments(entry.body)?;
                let names = tree
                    .nodes(arguments)
                    .iter()
                    .map(|&a| name(tree, a))
                    .collect::<Result<Vec<NameRef>, Diagnostic>>()
                    .inspect_err(|e| {
                        // A list of names stops at its first error and leaves the rest of its
                        // parentheses unread, which is reported once the whole attribute is.
                        if self.unexpected.is_none() {
                            self.unexpected = Some(Diagnostic::syntax(e.at, UNREAD_IN_PARENTHESES));
                        }
                    })?;
                if entry.key == kw::COORDINATES {
                    if names.is_empty() {
                        self.errors.push(Diagnostic::new(entry.key_spot, "`coordinates()` is empty: name at least one generalized coordinate, as in `coordinates(x, theta)`"));
                    }
                    self.keys.coordinates.get_or_insert(names);
                } else if entry.key == kw::INDEPENDENT {
                    self.keys.independent.get_or_insert((entry.key_spot, names));
                } else {
                    self.keys.inputs.extend(names);
                }
            }
            kw::KINETIC | kw::POTENTIAL | kw::DISSIPATION | kw::GRAVITY => {
                let expected = || format!("expected `{} = <expression>`", entry.key);
                let value = match entry.body {
                    Body::Value { value, .. } => value,
                    Body::Arguments(call) => {
                        return Err(Diagnostic::syntax(
                            Spot::Node(call, Part::AfterFirstChild),
                            expected(),
                        ));
                    }
                    Body::Missing { at, .. } => return Err(Diagnostic::syntax(at, expected())),
                };
                let slot = match entry.key {
                    kw::KINETIC => &mut self.keys.kinetic,
                    kw::POTENTIAL => &mut self.keys.potential,
                    kw::GRAVITY => &mut self.keys.gravity,
                    _ => &mut self.keys.dissipation,
                };
                slot.get_or_insert(value);
            }
            kw::FORCE => {
                let (call, _) = self.arguments(entry.body)?;
                let force = force(tree, call)?;
                self.keys.forces.push(force);
            }
            kw::DEFINE => {
                let (call, arguments) = self.arguments(entry.body)?;
                let list = assignments(tree, call, arguments)?;
                self.keys.defines.extend(list);
            }
            kw::PARTICLE | kw::BODY | kw::SPRING | kw::DAMPER | kw::TORQUE => {
                self.keys.inertia_written |= [kw::PARTICLE, kw::BODY].contains(&entry.key);
                let (call, _) = self.arguments(entry.body)?;
                let key = tree.first_leaf(call);
                self.element(entry.key, key, call)?;
            }
            kw::GENERALIZED_FORCE => {
                let (call, arguments) = self.arguments(entry.body)?;
                let list = assignments(tree, call, arguments)?;
                self.keys.generalized_forces.extend(list);
            }
            kw::EQUILIBRIUM => {
                let (call, arguments) = self.arguments(entry.body)?;
                let equilibrium = self.equilibrium(call, arguments)?;
                self.keys.equilibrium.get_or_insert(equilibrium);
            }
            _ => {
                // `crate = "path"`.
                let value = match entry.body {
                    Body::Value { value, .. } => value,
                    Body::Arguments(call) => {
                        return Err(Diagnostic::syntax(
                            Spot::Node(call, Part::AfterFirstChild),
                            "expected `=`",
                        ));
                    }
                    Body::Missing { at, .. } => return Err(Diagnostic::syntax(at, "expected `=`")),
                };
                let (leaf, after) = after_first_word(tree, value);
                let Node::Literal {
                    kind: LiteralKind::Str,
                    value: text,
                } = tree.node(leaf)
                else {
                    return Err(Diagnostic::syntax(
                        Spot::Node(leaf, Part::FirstToken),
                        "expected string literal",
                    ));
                };
                let path = syn::parse_str::<syn::Path>(tree.str(text)).map_err(|_| {
                    Diagnostic::syntax(
                        Spot::Node(leaf, Part::Literal),
                        "`crate = \"…\"` takes a path such as `\"::eom\"`",
                    )
                })?;
                self.keys.crate_path.get_or_insert(path);
                if leaf != value {
                    return Ok(after.or(entry.rest));
                }
            }
        }
        Ok(entry.rest)
    }

    /// The call node and arguments of `key(arguments)`.
    fn arguments(&self, body: Body) -> Result<(NodeId, List), Diagnostic> {
        match body {
            Body::Arguments(call) => match self.tree.node(call) {
                Node::Call { arguments, .. } => Ok((call, arguments)),
                _ => unreachable!("a body of arguments is a call"),
            },
            Body::Value { equals, .. } => Err(Diagnostic::syntax(equals, "expected parentheses")),
            Body::Missing { at, at_end: end } => Err(Diagnostic::syntax(
                at,
                format!("{}expected parentheses", at_end(end)),
            )),
        }
    }

    /// `q = expr, …` or `solve(q = guess, …)`.
    fn equilibrium(&mut self, call: NodeId, arguments: List) -> Result<Equilibrium, Diagnostic> {
        let tree = self.tree;
        let list = tree.nodes(arguments);
        let solve = list.first().and_then(|&first| {
            let leaf = tree.first_leaf(first);
            if tree.name_of(leaf) != Some(kw::SOLVE) {
                return None;
            }
            let parent = parent_on_spine(tree, first, leaf)?;
            match tree.node(parent) {
                Node::Call { .. } => Some((first, parent)),
                _ => None,
            }
        });
        let Some((first, solve)) = solve else {
            return Ok(Equilibrium::Given(assignments(tree, call, arguments)?));
        };
        let Node::Call {
            arguments: guesses, ..
        } = tree.node(solve)
        else {
            unreachable!("`solve` is a call")
        };
        let guesses = assignments(tree, solve, guesses)?;
        // Tokens after `solve(...)` inside `equilibrium(...)` are left unread, and reported
        // once the whole attribute is read.
        let left = match parent_on_spine(tree, first, solve) {
            Some(p) => Some(Spot::Node(p, Part::AfterFirstChild)),
            None if list.len() > 1 => Some(Spot::Node(call, Part::AfterArgument(0))),
            None => None,
        };
        if self.unexpected.is_none() {
            self.unexpected = left.map(|at| Diagnostic::syntax(at, UNREAD_IN_PARENTHESES));
        }
        Ok(Equilibrium::Solve(guesses))
    }
}

impl Reader<'_, '_> {
    /// `particle(...)`, `body(...)`, `spring(...)`, `damper(...)` or `torque(...)` (key node
    /// `key`, call node `call`).
    fn element(&mut self, name: &str, key: NodeId, call: NodeId) -> Result<(), Diagnostic> {
        let tree = self.tree;
        let (positional, allowed, usage): (usize, &[&str], &str) = match name {
            kw::PARTICLE => (0, &[kw::MASS, kw::AT], "particle(mass = m, at = p)"),
            kw::BODY => (
                0,
                &[kw::MASS, kw::AT, kw::ROTATION, kw::ANGLE, kw::INERTIA],
                "body(mass = m, at = c, rotation = R, inertia = I)",
            ),
            kw::SPRING => (
                1,
                &[kw::BETWEEN, kw::REST],
                "spring(k, between = (p1, p2), rest = l0)",
            ),
            kw::DAMPER => (1, &[kw::BETWEEN], "damper(c, between = (p1, p2))"),
            _ => (1, &[kw::ON, kw::AXIS], "torque(tau, on = R, axis = a)"),
        };
        let arguments = keyword_arguments(tree, call, positional, allowed, name, usage)?;
        let missing = |what: &str, meaning: &str| {
            Diagnostic::new(
                Spot::Node(key, Part::Ident),
                format!("`{name}` needs `{what}`, {meaning}: write `{usage}`"),
            )
        };
        match name {
            kw::PARTICLE => {
                let mass = arguments
                    .get(kw::MASS)
                    .ok_or_else(|| missing("mass = m", "its mass"))?;
                let at = arguments
                    .get(kw::AT)
                    .ok_or_else(|| missing("at = p", "its position"))?;
                self.keys.particles.push(Particle { key, mass, at });
            }
            kw::BODY => {
                let mass = arguments
                    .get(kw::MASS)
                    .ok_or_else(|| missing("mass = m", "its mass"))?;
                let at = arguments
                    .get(kw::AT)
                    .ok_or_else(|| missing("at = c", "the position of its centre of mass"))?;
                let (rotation, angle) = match (
                    arguments.get(kw::ROTATION),
                    arguments.get(kw::ANGLE),
                ) {
                    (Some(r), None) => (r, false),
                    (None, Some(a)) => (a, true),
                    (Some(_), Some(a)) => {
                        return Err(Diagnostic::new(
                            Spot::node(arguments.target(a)),
                            "`body` takes either `rotation = R` or (planar) `angle = θ`, not both",
                        ));
                    }
                    (None, None) => {
                        return Err(missing(
                            "rotation = R",
                            "its orientation (or, planar, `angle = θ`)",
                        ));
                    }
                };
                let inertia = arguments
                    .get(kw::INERTIA)
                    .ok_or_else(|| missing("inertia = I", "its central inertia in body axes"))?;
                self.keys.bodies.push(RigidBody {
                    key,
                    mass,
                    at,
                    rotation,
                    angle,
                    inertia,
                });
            }
            kw::SPRING | kw::DAMPER => {
                let coefficient = arguments.positional[0];
                let Some(between) = arguments.get(kw::BETWEEN) else {
                    return Err(missing("between = (p1, p2)", "the two points it joins"));
                };
                let pair = match tree.node(between) {
                    Node::Tuple(list) if list.len() == 2 => {
                        let nodes = tree.nodes(list);
                        Some((nodes[0], nodes[1]))
                    }
                    _ => None,
                };
                let Some(between) = pair else {
                    return Err(Diagnostic::new(
                        Spot::node(between),
                        format!(
                            "`between` takes two points, as in `between = (p1, p2)`: write `{usage}`"
                        ),
                    ));
                };
                let element = Spring {
                    key,
                    coefficient,
                    between,
                    rest: arguments.get(kw::REST),
                };
                if name == kw::SPRING {
                    self.keys.springs.push(element);
                } else {
                    self.keys.dampers.push(element);
                }
            }
            _ => {
                let torque = arguments.positional[0];
                let on = arguments
                    .get(kw::ON)
                    .ok_or_else(|| missing("on = R", "the rotation of the body it acts on"))?;
                self.keys.torques.push(Torque {
                    key,
                    torque,
                    on,
                    axis: arguments.get(kw::AXIS),
                });
            }
        }
        Ok(())
    }
}

/// The arguments of an element: positional ones first, then `name = value` ones.
struct KeywordArguments {
    positional: Vec<NodeId>,
    named: Vec<(&'static str, NodeId, NodeId)>,
}

impl KeywordArguments {
    /// The value of `name = value`.
    fn get(&self, name: &str) -> Option<NodeId> {
        self.named
            .iter()
            .find(|(n, ..)| *n == name)
            .map(|&(_, _, v)| v)
    }
    /// The name node of the argument whose value is `value`.
    fn target(&self, value: NodeId) -> NodeId {
        self.named
            .iter()
            .find(|&&(_, _, v)| v == value)
            .map_or(value, |&(_, t, _)| t)
    }
}

/// Reads the arguments of `call` (key `key`, as in `usage`): exactly `positional` expressions,
/// then keyword arguments among `allowed`, each once.
fn keyword_arguments(
    tree: &Tree,
    call: NodeId,
    positional: usize,
    allowed: &[&'static str],
    key: &str,
    usage: &str,
) -> Result<KeywordArguments, Diagnostic> {
    let Node::Call { arguments, .. } = tree.node(call) else {
        unreachable!("a body of arguments is a call")
    };
    let list = tree.nodes(arguments);
    let mut out = KeywordArguments {
        positional: Vec::new(),
        named: Vec::new(),
    };
    for (k, &a) in list.iter().enumerate() {
        let keyword = match tree.node(a) {
            Node::Assign { target, value } => tree.name_of(target).map(|n| (target, n, value)),
            _ => None,
        };
        match keyword {
            None if k < positional => out.positional.push(a),
            None => {
                return Err(Diagnostic::syntax(
                    Spot::node(a),
                    format!(
                        "expected a keyword argument such as `{} = …`: write `{usage}`",
                        allowed[0]
                    ),
                ));
            }
            Some(_) if k < positional => {
                return Err(Diagnostic::syntax(
                    Spot::node(a),
                    format!("`{key}` starts with its coefficient: write `{usage}`"),
                ));
            }
            Some((target, name, value)) => {
                let Some(&known) = allowed.iter().find(|&&n| n == name) else {
                    return Err(Diagnostic::syntax(
                        Spot::Node(target, Part::Ident),
                        format!(
                            "`{key}` takes {}, not `{name}`: write `{usage}`",
                            allowed
                                .iter()
                                .map(|n| format!("`{n}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ));
                };
                if out.get(known).is_some() {
                    return Err(Diagnostic::new(
                        Spot::Node(target, Part::Ident),
                        format!("`{name}` is given twice in `{key}(...)`"),
                    ));
                }
                out.named.push((known, target, value));
            }
        }
    }
    if out.positional.len() < positional {
        return Err(Diagnostic::syntax(
            Spot::Node(call, Part::Close),
            format!("`{key}` needs its coefficient first: write `{usage}`"),
        ));
    }
    Ok(out)
}

/// The repeatable keys, for messages: "`force`, `generalized_force`, … and `torque`".
fn repeatable() -> String {
    let quoted: Vec<String> = kw::REPEATABLE.iter().map(|k| format!("`{k}`")).collect();
    match quoted.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => quoted.concat(),
    }
}

/// Argument `a` of a list of names.
fn name(tree: &Tree, a: NodeId) -> Result<NameRef, Diagnostic> {
    let (leaf, inside) = after_first_word(tree, a);
    match (first_word(tree, leaf), tree.node(a)) {
        (Some(word), _) if kw::is_rust_keyword(word) => Err(Diagnostic::syntax(
            Spot::Node(leaf, Part::Ident),
            format!("expected identifier, found keyword `{word}`"),
        )),
        (Some(_), Node::Name(text)) => Ok(NameRef { node: a, text }),
        (Some(_), _) => Err(Diagnostic::syntax(
            inside.unwrap_or(Spot::Node(a, Part::AfterFirstChild)),
            "expected `,`",
        )),
        (None, _) => Err(Diagnostic::syntax(
            Spot::Node(leaf, Part::FirstToken),
            "expected identifier",
        )),
    }
}

/// The arguments of `call`, each `name = value`.
fn assignments(tree: &Tree, call: NodeId, arguments: List) -> Result<Vec<Assignment>, Diagnostic> {
    let mut out = Vec::with_capacity(arguments.len());
    for (k, &a) in tree.nodes(arguments).iter().enumerate() {
        if let Node::Assign { target, value } = tree.node(a)
            && let Node::Name(text) = tree.node(target)
            && !kw::is_rust_keyword(tree.str(text))
        {
            out.push(Assignment {
                name: NameRef { node: target, text },
                value,
            });
            continue;
        }
        let (leaf, inside) = after_first_word(tree, a);
        let after = Spot::Node(call, Part::AfterArgument(k as u32));
        return Err(match first_word(tree, leaf) {
            Some(word) if kw::is_rust_keyword(word) => Diagnostic::syntax(
                Spot::Node(leaf, Part::Ident),
                format!("expected identifier, found keyword `{word}`"),
            ),
            Some(word) => Diagnostic::syntax(
                inside.unwrap_or(after),
                format!("expected `{word} = <expression>`"),
            ),
            None => Diagnostic::syntax(Spot::Node(leaf, Part::FirstToken), "expected identifier"),
        });
    }
    Ok(out)
}

/// `F, along = x`.
fn force(tree: &Tree, call: NodeId) -> Result<Force, Diagnostic> {
    let Node::Call {
        arguments,
        trailing_comma,
        ..
    } = tree.node(call)
    else {
        unreachable!("a body of arguments is a call")
    };
    let list = tree.nodes(arguments);
    let close = Spot::Node(call, Part::Close);
    let (&force, rest) = list.split_first().ok_or_else(|| {
        Diagnostic::syntax(close, "unexpected end of input, expected an expression")
    })?;
    let Some(&part) = rest.first() else {
        return Err(if trailing_comma {
            Diagnostic::syntax(close, "unexpected end of input, expected ident")
        } else {
            Diagnostic::syntax(
                Spot::node(force),
                "`force` needs the displacement of its point along the force: write `force(F, along = x)`",
            )
        });
    };
    let (leaf, inside) = after_first_word(tree, part);
    let Some(word) = first_word(tree, leaf) else {
        return Err(Diagnostic::syntax(
            Spot::Node(leaf, Part::FirstToken),
            "expected ident",
        ));
    };
    if word != kw::ALONG && word != kw::AT {
        return Err(Diagnostic::syntax(
            Spot::Node(leaf, Part::Ident),
            format!(
                "expected `along = x` after the force, found `{word}`: write `force(F, along = x)`"
            ),
        ));
    }
    let along = match (tree.node(part), inside) {
        (Node::Assign { target, value }, _) if target == leaf => value,
        (_, Some(spot)) => return Err(Diagnostic::syntax(spot, "expected `=`")),
        (_, None) => {
            // `along` alone: the token after it is a comma or the closing parenthesis.
            return Err(Diagnostic::syntax(
                Spot::Node(call, Part::AfterArgument(1)),
                "expected `=`",
            ));
        }
    };
    if let Some(&third) = rest.get(1) {
        return Err(Diagnostic::syntax(
            Spot::Node(third, Part::FirstToken),
            "`force` takes two parts: `force(F, along = x)`",
        ));
    }
    Ok(Force {
        force,
        point: along,
        at: word == kw::AT,
    })
}
