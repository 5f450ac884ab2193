//! Lowering: the expression language (Rust syntax, see the crate README) from the model tree
//! into the symbolic engine — one code path for the `#[lagrangian]` macro and the runtime entry
//! point, whichever reader built the tree. Every unsupported construct is an error at its own
//! spot that says what is supported.
//!
//! Values are typed (the `kinematics::value::Value` of the crate): scalars, vectors of 2 or 3 components, rotations and
//! 3 × 3 matrices. Each operation checks its operands' types; a mismatch is an error at the
//! operator or the call that names both types ("`*` of a 3-vector and a 3-vector: use `inner`
//! or `cross`"), and a value already in error makes no further error.

use crate::symbolic::front::keyword as kw;
use crate::symbolic::front::{Diagnostic, LowerError, Node, NodeId, NumberKind, Operator, Part};
use crate::symbolic::front::{Spot, Tree, tokens};
use crate::symbolic::kinematics::value::{self as algebra, Value};
use crate::symbolic::sym::{Arena, ExprId, Func, SymbolId};
use rustc_hash::{FxHashMap, FxHashSet};
use std::sync::LazyLock;

/// A function of the language.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Function {
    /// `x.sin()`, … — the elementary functions of the engine users may write.
    Elementary(Func),
    /// `x.sqrt()`.
    Sqrt,
    /// `x.powi(n)`, n an integer literal.
    Powi,
    /// `x.powf(y)`.
    Powf,
}

/// The functions besides the elementary ones, by name.
const POWERS_AND_ROOTS: [(&str, Function); 3] = [
    ("sqrt", Function::Sqrt),
    ("powi", Function::Powi),
    ("powf", Function::Powf),
];

impl Function {
    /// The function a user calls `name`.
    fn named(name: &str) -> Option<Function> {
        Func::USER
            .iter()
            .find(|(_, n)| *n == name)
            .map(|&(f, _)| Function::Elementary(f))
            .or_else(|| {
                POWERS_AND_ROOTS
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|&(_, f)| f)
            })
    }
}

/// What the language supports, quoted by every "unsupported syntax" error (its function list is
/// [`Func::USER`] and the powers and roots, in that order).
pub static SUPPORTED: LazyLock<String> = LazyLock::new(|| {
    let functions: Vec<&str> = Func::USER
        .iter()
        .map(|&(_, name)| name)
        .chain(POWERS_AND_ROOTS.iter().map(|&(name, _)| name))
        .collect();
    format!(
        "the expression language has numbers, the struct's fields (parameters), coordinates, `dot(q)` for a coordinate's velocity, inputs, `t`, `PI`, `+ - * /`, unary `-`, parentheses, and the functions {}, written `x.sin()` or `sin(x)`",
        functions.join(" ")
    )
});

/// [`SUPPORTED`], for messages.
fn supported() -> &'static str {
    SUPPORTED.as_str()
}

/// The kind of a name in scope.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum NameKind {
    /// A struct field.
    Parameter,
    /// A generalized coordinate (with its velocity symbol).
    Coordinate {
        /// Its velocity `dot(q)`.
        velocity: ExprId,
    },
    /// An input.
    Input,
    /// Time `t`.
    Time,
}

/// A name the language knows.
#[derive(Copy, Clone, Debug)]
pub struct Name {
    /// Its symbol.
    pub expr: ExprId,
    /// What it is.
    pub kind: NameKind,
}

/// Names in scope and what the expression being lowered may depend on.
#[derive(Clone, Debug)]
pub struct Scope<'a> {
    /// Every name.
    pub names: &'a FxHashMap<String, Name>,
    /// What is being lowered, for messages: `"the kinetic energy"`.
    pub what: &'static str,
    /// May it use `dot(q)`?
    pub velocities: bool,
    /// May it use inputs?
    pub inputs: bool,
    /// May it use `t`?
    pub time: bool,
    /// May it use coordinates (and so velocities)? False for equilibrium positions.
    pub coordinates: bool,
}

/// The deepest nesting of the expression tree (each parenthesis, call, operator chain is a
/// level) the language accepts; deeper input is an error (not a stack overflow). The runtime
/// entry point runs on a thread with a stack large enough for it.
pub const MAX_NESTING: usize = 50_000;

/// The names of `define(...)` in scope: the values of those before the one being lowered, and
/// the names of those after it (a use of which is an error).
#[derive(Clone, Debug, Default)]
pub(crate) struct Defines {
    /// The values, by name.
    pub values: FxHashMap<String, Value>,
    /// The names defined later.
    pub later: FxHashSet<String>,
}

/// Lowers one expression written in Rust syntax (as `syn` reads it), pushing every error found
/// at its tokens (the result is then undefined, but lowering goes on to report the others).
pub fn lower(
    arena: &mut Arena,
    expr: &syn::Expr,
    scope: &Scope,
    errors: &mut Vec<LowerError>,
) -> ExprId {
    let (tree, root, source) = tokens::expression(expr);
    let mut diagnostics = Vec::new();
    let e = lower_node(&tree, root, arena, scope, &mut diagnostics);
    errors.extend(source.errors(&tree, &diagnostics, &[]));
    e
}

/// Lowers node `root` of `tree`, a scalar, pushing every problem found (the result is then
/// undefined, but lowering goes on to report the others).
pub(crate) fn lower_node(
    tree: &Tree,
    root: NodeId,
    arena: &mut Arena,
    scope: &Scope,
    errors: &mut Vec<Diagnostic>,
) -> ExprId {
    lower_scalar(tree, root, arena, scope, &Defines::default(), errors)
}

/// Lowers node `root`, which must be a scalar, with the names of `defines` in scope.
pub(crate) fn lower_scalar(
    tree: &Tree,
    root: NodeId,
    arena: &mut Arena,
    scope: &Scope,
    defines: &Defines,
    errors: &mut Vec<Diagnostic>,
) -> ExprId {
    match lower_value(tree, root, arena, scope, defines, errors) {
        Value::Scalar(e) => e,
        Value::Invalid => arena.undefined(),
        other => {
            errors.push(Diagnostic::new(
                Spot::node(root),
                format!(
                    "{} is a scalar, but this is {}",
                    capitalized(scope.what),
                    other.type_name()
                ),
            ));
            arena.undefined()
        }
    }
}

/// Lowers node `root` to a value of any type, with the names of `defines` in scope.
pub(crate) fn lower_value(
    tree: &Tree,
    root: NodeId,
    arena: &mut Arena,
    scope: &Scope,
    defines: &Defines,
    errors: &mut Vec<Diagnostic>,
) -> Value {
    let before = errors.len();
    let mut lowering = Lowering {
        tree,
        arena,
        scope,
        defines,
        errors,
        too_deep_reported: false,
        inside_dot: 0,
        motion: None,
    };
    let v = lowering.inner(root, 0);
    let undefined = v.entries().iter().any(|&e| lowering.arena.is_undefined(e));
    if undefined && lowering.errors.len() == before {
        let why = lowering.why_undefined();
        lowering.errors.push(Diagnostic::new(
            Spot::node(root),
            format!("this expression is undefined: {why}"),
        ));
    }
    if lowering.errors.len() > before {
        // A value in error is invalid as a whole, so that its uses add no further errors.
        if let Value::Scalar(_) = v {
            return Value::Scalar(lowering.arena.undefined());
        }
        return Value::Invalid;
    }
    v
}

/// The most levels [`culprit`] descends below the expression it starts from.
const MAX_CULPRIT_DEPTH: usize = 256;

/// The smallest sub-expression of node `root` at fault, for an error found in what was derived
/// from the whole expression (a kinetic energy beyond quadratic in the velocities, a derivative
/// that overflowed): from `root`, down to the first child, in source order, whose value lowered
/// on its own still has the property `at_fault`, until none has (or [`MAX_CULPRIT_DEPTH`]
/// levels), so that the error points at the user's own term inside a long expression. A child
/// that is not a valid scalar on its own (a function's name, a vector) is not at fault.
pub(crate) fn culprit(
    tree: &Tree,
    root: NodeId,
    arena: &mut Arena,
    scope: &Scope,
    defines: &Defines,
    at_fault: &mut dyn FnMut(&mut Arena, ExprId) -> bool,
) -> NodeId {
    let mut at = root;
    for _ in 0..MAX_CULPRIT_DEPTH {
        let children: Vec<NodeId> = tree.children(tree.node(at)).collect();
        let mut next = None;
        for child in children {
            let mut scratch = Vec::new();
            if let Value::Scalar(e) = lower_value(tree, child, arena, scope, defines, &mut scratch)
                && scratch.is_empty()
                && !arena.is_undefined(e)
                && at_fault(arena, e)
            {
                next = Some(child);
                break;
            }
        }
        match next {
            Some(child) => at = child,
            None => break,
        }
    }
    at
}

/// "the kinetic energy" → "The kinetic energy".
fn capitalized(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}

/// The coordinates (symbol, velocity) in declaration order and time, for total derivatives.
#[derive(Clone, Debug)]
pub(crate) struct Motion {
    /// Each coordinate's symbol with its velocity's expression.
    pub coordinates: Vec<(SymbolId, ExprId)>,
    /// Time's symbol, when it is a name.
    pub time: Option<SymbolId>,
}

impl Motion {
    /// The coordinates and time of the names in `scope`.
    pub fn of(arena: &Arena, names: &FxHashMap<String, Name>) -> Motion {
        let mut coordinates: Vec<(ExprId, ExprId)> = names
            .values()
            .filter_map(|n| match n.kind {
                NameKind::Coordinate { velocity } => Some((n.expr, velocity)),
                _ => None,
            })
            .collect();
        // Declaration order (the arena numbers symbols as they are made), not the map's order.
        coordinates.sort();
        Motion {
            coordinates: coordinates
                .into_iter()
                .filter_map(|(q, v)| arena.as_symbol(q).map(|s| (s, v)))
                .collect(),
            time: names
                .get(kw::TIME)
                .filter(|n| n.kind == NameKind::Time)
                .and_then(|n| arena.as_symbol(n.expr)),
        }
    }

    /// The total time derivative `Σ ∂e/∂qᵢ q̇ᵢ + ∂e/∂t` of `e`, a function of q, t and the
    /// parameters.
    pub fn derivative(&self, arena: &mut Arena, e: ExprId) -> ExprId {
        let mut terms = Vec::with_capacity(self.coordinates.len() + 1);
        for &(q, v) in &self.coordinates {
            if !arena.may_contain(e, q) {
                continue;
            }
            let d = arena.diff(e, q);
            terms.push(arena.mul2(d, v));
        }
        if let Some(t) = self.time
            && arena.may_contain(e, t)
        {
            terms.push(arena.diff(e, t));
        }
        arena.add(&terms)
    }

    /// The total time derivative of every scalar of a value (a rotation's matrix becomes a
    /// matrix).
    pub fn derivative_of(&self, arena: &mut Arena, v: &Value) -> Value {
        let mut each = |xs: &[ExprId]| -> Vec<ExprId> {
            xs.iter().map(|&x| self.derivative(arena, x)).collect()
        };
        match v {
            Value::Scalar(e) => Value::Scalar(each(&[*e])[0]),
            Value::Vector(xs) => Value::Vector(each(xs)),
            Value::Matrix(xs) => Value::Matrix(each(xs)),
            Value::Rotation(r) => Value::Matrix(each(&r.matrix)),
            Value::Invalid => Value::Invalid,
        }
    }
}

/// One expression being lowered.
struct Lowering<'t, 'a, 's> {
    tree: &'t Tree<'t>,
    arena: &'a mut Arena,
    scope: &'s Scope<'s>,
    defines: &'s Defines,
    errors: &'a mut Vec<Diagnostic>,
    /// Only the first node too deep is reported.
    too_deep_reported: bool,
    /// How many `dot(...)` of expressions enclose the node being lowered.
    inside_dot: usize,
    /// The coordinates and time, made when a total derivative first needs them.
    motion: Option<Motion>,
}

impl Lowering<'_, '_, '_> {
    fn error(&mut self, at: Spot, message: impl Into<String>) -> ExprId {
        self.errors.push(Diagnostic::new(at, message));
        self.arena.undefined()
    }

    /// Reports `message` at `at` and returns an invalid value.
    fn invalid(&mut self, at: Spot, message: impl Into<String>) -> Value {
        self.errors.push(Diagnostic::new(at, message));
        Value::Invalid
    }

    /// Why the arena made a value undefined: an operation on defined values that is undefined
    /// records its reason before it returns the undefined value.
    fn why_undefined(&self) -> String {
        #[allow(
            clippy::expect_used,
            reason = "the arena records a reason for every undefined value it makes"
        )]
        self.arena
            .problems()
            .last()
            .cloned()
            .expect("an undefined value made by the arena has a reason")
    }

    /// Reports `at` as undefined when `out` is and none of `inputs` was (the arena says why).
    fn check_defined(&mut self, out: ExprId, inputs: &[ExprId], at: Spot) -> ExprId {
        if self.arena.is_undefined(out) && !inputs.iter().any(|&x| self.arena.is_undefined(x)) {
            let why = self.why_undefined();
            self.errors.push(Diagnostic::new(
                at,
                format!("this expression is undefined: {why}"),
            ));
        }
        out
    }

    /// Reports a power `out` of defined `inputs` that is undefined, with the arena's reason: a
    /// negative power of zero, or an exact coefficient that overflowed (`(1e20 * x).powi(2)`),
    /// which is not a division by zero.
    fn check_power(&mut self, out: ExprId, inputs: &[ExprId], at: Spot) -> ExprId {
        if self.arena.is_undefined(out) && !inputs.iter().any(|&x| self.arena.is_undefined(x)) {
            let why = self.why_undefined();
            let message = if why.starts_with("division by zero") {
                "division by zero: a negative power of an expression that is identically 0"
                    .to_string()
            } else {
                format!("this expression is undefined: {why}")
            };
            self.errors.push(Diagnostic::new(at, message));
        }
        out
    }

    /// The coordinates and time.
    fn motion(&mut self) -> Motion {
        if self.motion.is_none() {
            self.motion = Some(Motion::of(self.arena, self.scope.names));
        }
        self.motion.clone().unwrap_or(Motion {
            coordinates: Vec::new(),
            time: None,
        })
    }

    /// The scalar `v`, or an error at `at` saying that `what` takes a scalar.
    fn scalar(&mut self, v: Value, at: Spot, what: &str) -> ExprId {
        match v {
            Value::Scalar(e) => e,
            Value::Invalid => self.arena.undefined(),
            other => {
                let message = format!("{what} takes a scalar, not {}", other.type_name());
                self.error(at, message)
            }
        }
    }

    /// Lowers `id` at nesting `depth` (its parent's plus one).
    fn inner(&mut self, id: NodeId, depth: usize) -> Value {
        let depth = depth + 1;
        if depth > MAX_NESTING {
            if !std::mem::replace(&mut self.too_deep_reported, true) {
                self.errors.push(Diagnostic::new(
                    Spot::node(id),
                    format!("this expression is nested deeper than {MAX_NESTING} levels"),
                ));
            }
            return Value::Scalar(self.arena.undefined());
        }
        self.node(id, depth)
    }

    fn node(&mut self, id: NodeId, depth: usize) -> Value {
        let tree = self.tree;
        let scalar = Value::Scalar;
        match tree.node(id) {
            Node::Number { .. } | Node::Literal { .. } => scalar(self.literal(id, false)),
            Node::Paren(inner) => self.inner(inner, depth),
            Node::Name(name) => self.name(tree.str(name), id),
            Node::Path(p) if !p.qualified => {
                if p.generic_arguments {
                    return scalar(self.error(
                        Spot::node(id),
                        format!("generic arguments are not supported here; {}", supported()),
                    ));
                }
                let joined = tree.str(p.joined);
                if p.segments > 1 {
                    if kw::PI_PATHS.contains(&joined) {
                        return scalar(self.arena.pi());
                    }
                    return scalar(self.error(
                        Spot::node(id),
                        format!("unknown path `{joined}`; {}", supported()),
                    ));
                }
                self.name(joined, id)
            }
            Node::Neg(operand) => {
                if let Node::Number { .. } | Node::Literal { .. } = tree.node(operand) {
                    return scalar(self.literal(operand, true));
                }
                let x = self.inner(operand, depth);
                match x {
                    Value::Scalar(e) => scalar(self.arena.neg(e)),
                    Value::Vector(v) => {
                        Value::Vector(v.iter().map(|&e| self.arena.neg(e)).collect())
                    }
                    Value::Invalid => Value::Invalid,
                    other => {
                        let message = format!(
                            "unary `-` of {}: only scalars and vectors can be negated{}",
                            other.type_name(),
                            if let Value::Rotation(_) = other {
                                " (the inverse of a rotation is `R.transpose()`)"
                            } else {
                                ""
                            }
                        );
                        self.invalid(Spot::node(id), message)
                    }
                }
            }
            Node::Unary { operator, operand } => {
                let message = format!(
                    "the operator `{}` is not supported; only unary `-` is; {}",
                    tree.str(operator),
                    supported()
                );
                self.errors
                    .push(Diagnostic::new(Spot::Node(id, Part::Operator), message));
                self.inner(operand, depth);
                scalar(self.arena.undefined())
            }
            Node::Binary {
                operator: Operator::Add | Operator::Sub,
                ..
            } => self.sum(id, depth),
            Node::Binary {
                operator: Operator::Mul,
                ..
            } => self.product(id, depth),
            Node::Binary {
                operator,
                left,
                right,
            } => {
                let l = self.inner(left, depth);
                let r = self.inner(right, depth);
                match operator {
                    Operator::Div => self.quotient(id, l, r, right),
                    Operator::Other(text) => {
                        let message = format!(
                            "the operator `{}` is not supported (powers are `x.powi(n)` or `x.powf(y)`); {}",
                            tree.str(text),
                            supported()
                        );
                        scalar(self.error(Spot::Node(id, Part::Operator), message))
                    }
                    Operator::Add | Operator::Sub | Operator::Mul => {
                        unreachable!("sums and products are lowered as chains above")
                    }
                }
            }
            Node::Method {
                receiver,
                method,
                arguments,
                turbofish,
            } => {
                if turbofish {
                    return scalar(self.error(
                        Spot::node(id),
                        format!("turbofish `::<…>` is not supported; {}", supported()),
                    ));
                }
                let x = self.inner(receiver, depth);
                let rest = tree.nodes(arguments);
                let name = tree.str(method);
                let at = Spot::Node(id, Part::Method);
                if is_kinematic(name) {
                    let mut values = vec![x];
                    for &r in rest {
                        values.push(self.inner(r, depth));
                    }
                    return self.kinematic(name, at, values, id);
                }
                self.apply(name, at, x, rest, id, depth)
            }
            Node::Call {
                callee, arguments, ..
            } => {
                let name = match tree.node(callee) {
                    Node::Name(name) => tree.str(name),
                    Node::Path(p) => {
                        if p.leading_colon || p.segments != 1 || p.generic_arguments {
                            let message = format!(
                                "unknown function `{}`; {}",
                                tree.str(p.display),
                                supported()
                            );
                            return scalar(self.error(Spot::node(callee), message));
                        }
                        tree.str(p.joined)
                    }
                    _ => {
                        return scalar(self.error(
                            Spot::node(callee),
                            format!("only named functions can be called; {}", supported()),
                        ));
                    }
                };
                let arguments = tree.nodes(arguments);
                if name == kw::DOT {
                    return self.dot(arguments, id, depth);
                }
                if is_kinematic(name) {
                    let values = arguments.iter().map(|&a| self.inner(a, depth)).collect();
                    return self.kinematic(name, Spot::Node(callee, Part::Ident), values, id);
                }
                let Some((&first, rest)) = arguments.split_first() else {
                    return scalar(self.error(
                        Spot::node(id),
                        format!("`{name}` needs an argument, as in `{name}(x)`"),
                    ));
                };
                let x = self.inner(first, depth);
                self.apply(name, Spot::Node(callee, Part::Ident), x, rest, id, depth)
            }
            Node::Array(list) => {
                let elements: Vec<NodeId> = tree.nodes(list).to_vec();
                let values: Vec<Value> = elements.iter().map(|&e| self.inner(e, depth)).collect();
                self.array(id, values)
            }
            other => {
                let what = match other {
                    Node::Unsupported { construct, .. } => construct.description(),
                    Node::Assign { .. } => "an assignment",
                    Node::Tuple(_) => "a tuple",
                    _ => "this syntax",
                };
                let message = format!(
                    "{what} is not supported in {}; {}",
                    self.scope.what,
                    supported()
                );
                scalar(self.error(Spot::node(id), message))
            }
        }
    }

    /// `[a, b]`, `[a, b, c]` (vectors) or `[[…], […], […]]` (a 3 × 3 matrix), node `id`.
    fn array(&mut self, id: NodeId, values: Vec<Value>) -> Value {
        if values.contains(&Value::Invalid) {
            return Value::Invalid;
        }
        let scalars: Option<Vec<ExprId>> = values
            .iter()
            .map(|v| match v {
                Value::Scalar(e) if !self.arena.is_undefined(*e) => Some(*e),
                _ => None,
            })
            .collect();
        if let Some(components) = scalars
            && (components.len() == 2 || components.len() == 3)
        {
            return Value::Vector(components);
        }
        if values.len() == 3
            && values
                .iter()
                .all(|v| matches!(v, Value::Vector(r) if r.len() == 3))
        {
            return Value::Matrix(values.iter().flat_map(Value::entries).collect());
        }
        if values
            .iter()
            .any(|v| matches!(v, Value::Scalar(e) if self.arena.is_undefined(*e)))
        {
            return Value::Invalid;
        }
        let found: Vec<&str> = values.iter().map(Value::type_name).collect();
        self.invalid(
            Spot::node(id),
            format!(
                "a vector has 2 or 3 scalar components (`[x, y]`, `[x, y, z]`) and a matrix three rows of three (`[[a, b, c], [d, e, f], [g, h, i]]`); this array holds {} element(s): {}",
                values.len(),
                found.join(", ")
            ),
        )
    }

    /// `left / right` (node `id`).
    fn quotient(&mut self, id: NodeId, l: Value, r: Value, right: NodeId) -> Value {
        let divisor = match (&l, &r) {
            (Value::Invalid, _) | (_, Value::Invalid) => return Value::Invalid,
            (Value::Scalar(_) | Value::Vector(_), Value::Scalar(d)) => *d,
            _ => {
                let message = format!(
                    "`/` of {} and {}: only scalars and vectors can be divided, by a scalar",
                    l.type_name(),
                    r.type_name()
                );
                return self.invalid(Spot::Node(id, Part::Operator), message);
            }
        };
        if self.arena.is_zero(divisor) {
            return Value::Scalar(self.error(
                Spot::node(right),
                "division by zero: this divisor is identically 0",
            ));
        }
        match l {
            Value::Scalar(x) => {
                let out = self.arena.div(x, divisor);
                Value::Scalar(self.check_defined(out, &[x, divisor], Spot::node(id)))
            }
            Value::Vector(v) => {
                Value::Vector(v.iter().map(|&x| self.arena.div(x, divisor)).collect())
            }
            _ => unreachable!("checked above"),
        }
    }

    /// `id`'s operands of a chain of `+` and `-` (nested to the left, through parentheses),
    /// flattened iteratively: a sum of 100 000 terms is one canonical construction, not 100 000
    /// nested ones.
    fn sum(&mut self, id: NodeId, depth: usize) -> Value {
        let tree = self.tree;
        let mut terms = Vec::new();
        let mut current = id;
        loop {
            let at = strip_parens(tree, current);
            let Node::Binary {
                operator,
                left,
                right,
            } = tree.node(at)
            else {
                break;
            };
            let negate = match operator {
                Operator::Add => false,
                Operator::Sub => true,
                _ => break,
            };
            terms.push((Some((negate, at)), right));
            current = left;
        }
        terms.push((None, current));
        let mut lowered = Vec::with_capacity(terms.len());
        let mut values: Vec<(Option<(bool, NodeId)>, Value)> = Vec::new();
        for (operator, t) in terms.into_iter().rev() {
            let negate = operator.is_some_and(|(n, _)| n);
            match self.inner(t, depth) {
                Value::Scalar(x) if values.is_empty() => {
                    lowered.push(if negate { self.arena.neg(x) } else { x });
                }
                other => {
                    if values.is_empty() {
                        // The scalars so far become the chain's first value.
                        let first = match lowered.len() {
                            0 => None,
                            _ => Some(Value::Scalar(self.arena.add(&lowered))),
                        };
                        values.extend(first.map(|v| (None, v)));
                    }
                    values.push((operator, other));
                }
            }
        }
        if values.is_empty() {
            return Value::Scalar(self.arena.add(&lowered));
        }
        let mut values = values.into_iter();
        let Some((_, mut acc)) = values.next() else {
            unreachable!("a chain has a first value")
        };
        for (operator, v) in values {
            let (negate, at) = operator.unwrap_or((false, id));
            acc = self.add_values(acc, v, negate, at);
        }
        acc
    }

    /// `acc ± v` at the operator of node `at`.
    fn add_values(&mut self, acc: Value, v: Value, negate: bool, at: NodeId) -> Value {
        match (acc, v) {
            (Value::Invalid, _) | (_, Value::Invalid) => Value::Invalid,
            (Value::Scalar(x), Value::Scalar(y)) => {
                let y = if negate { self.arena.neg(y) } else { y };
                Value::Scalar(self.arena.add2(x, y))
            }
            (Value::Vector(x), Value::Vector(y)) if x.len() == y.len() => Value::Vector(
                x.iter()
                    .zip(&y)
                    .map(|(&p, &q)| {
                        let q = if negate { self.arena.neg(q) } else { q };
                        self.arena.add2(p, q)
                    })
                    .collect(),
            ),
            (x, y) => {
                let message = format!(
                    "`{}` of {} and {}: only scalars, or vectors of the same dimension, add",
                    if negate { '-' } else { '+' },
                    x.type_name(),
                    y.type_name()
                );
                self.invalid(Spot::Node(at, Part::Operator), message)
            }
        }
    }

    /// The factors of a chain of `*`, flattened like [`Lowering::sum`].
    fn product(&mut self, id: NodeId, depth: usize) -> Value {
        let tree = self.tree;
        let mut factors = Vec::new();
        let mut current = id;
        loop {
            let at = strip_parens(tree, current);
            let Node::Binary {
                operator: Operator::Mul,
                left,
                right,
            } = tree.node(at)
            else {
                break;
            };
            factors.push((at, right));
            current = left;
        }
        factors.push((id, current));
        let mut values = Vec::with_capacity(factors.len());
        for (operator, f) in factors.into_iter().rev() {
            values.push((operator, self.inner(f, depth)));
        }
        if values.iter().all(|(_, v)| matches!(v, Value::Scalar(_))) {
            let lowered: Vec<ExprId> = values.iter().flat_map(|(_, v)| v.entries()).collect();
            return Value::Scalar(self.arena.mul(&lowered));
        }
        let mut values = values.into_iter();
        let Some((_, mut acc)) = values.next() else {
            unreachable!("a chain has a first factor")
        };
        for (operator, v) in values {
            acc = self.multiply(acc, v, operator);
        }
        acc
    }

    /// `x * y` at the operator of node `at`.
    fn multiply(&mut self, x: Value, y: Value, at: NodeId) -> Value {
        let a = &mut *self.arena;
        match (x, y) {
            (Value::Invalid, _) | (_, Value::Invalid) => Value::Invalid,
            (Value::Scalar(s), Value::Scalar(t)) => Value::Scalar(a.mul2(s, t)),
            (Value::Scalar(s), Value::Vector(v)) | (Value::Vector(v), Value::Scalar(s)) => {
                Value::Vector(v.iter().map(|&e| a.mul2(s, e)).collect())
            }
            (Value::Scalar(s), Value::Matrix(m)) | (Value::Matrix(m), Value::Scalar(s)) => {
                Value::Matrix(m.iter().map(|&e| a.mul2(s, e)).collect())
            }
            (Value::Rotation(r), Value::Vector(v)) if r.dimension() == v.len() => {
                Value::Vector(algebra::apply(a, &r.matrix, &v))
            }
            (Value::Matrix(m), Value::Vector(v)) if v.len() * v.len() == m.len() => {
                Value::Vector(algebra::apply(a, &m, &v))
            }
            (Value::Rotation(r1), Value::Rotation(r2)) if r1.dimension() == r2.dimension() => {
                Value::Rotation(algebra::compose(a, &r1, &r2))
            }
            (x, y) => {
                let hint = match (&x, &y) {
                    (Value::Vector(_), Value::Vector(_)) => ": use `inner` or `cross`",
                    (Value::Vector(_), Value::Rotation(_)) => {
                        ": a rotation turns a vector written after it, `R * v`"
                    }
                    (Value::Scalar(_), Value::Rotation(_))
                    | (Value::Rotation(_), Value::Scalar(_)) => ": a rotation cannot be scaled",
                    _ => ": their dimensions differ",
                };
                let message = format!("`*` of {} and {}{hint}", x.type_name(), y.type_name());
                self.invalid(Spot::Node(at, Part::Operator), message)
            }
        }
    }

    /// A literal, negated when written `-literal`.
    fn literal(&mut self, id: NodeId, negative: bool) -> ExprId {
        let tree = self.tree;
        let Node::Number { digits, suffix, .. } = tree.node(id) else {
            let message = format!("only number literals are supported; {}", supported());
            return self.error(Spot::Node(id, Part::Literal), message);
        };
        let (digits, suffix) = (tree.str(digits), tree.str(suffix));
        if !suffix.is_empty() && suffix != "f64" {
            return self.error(Spot::Node(id, Part::Literal), format!("the literal suffix `{suffix}` is not supported: every quantity is an f64 (write `2.0` or `2.0_f64`)"));
        }
        match crate::symbolic::sym::Rational::from_decimal(digits) {
            Some(r) => self.arena.number(if negative { -r } else { r }),
            None => self.error(
                Spot::Node(id, Part::Literal),
                format!("the literal `{digits}` cannot be represented exactly (numbers are exact rationals with 128-bit parts); make it a parameter (a struct field)"),
            ),
        }
    }

    /// A name (node `id`, a name or a one-segment path).
    fn name(&mut self, text: &str, id: NodeId) -> Value {
        let at = Spot::Node(id, Part::Ident);
        if text == kw::PI {
            return Value::Scalar(self.arena.pi());
        }
        if let Some(value) = self.defines.values.get(text) {
            return self.defined(text, value.clone(), at);
        }
        if self.defines.later.contains(text) {
            return self.invalid(
                at,
                format!("`{text}` is defined later in `define(...)`: a definition may use only the names defined before it"),
            );
        }
        let scope = self.scope;
        let Some(name) = scope.names.get(text) else {
            let mut known: Vec<&String> = scope
                .names
                .keys()
                .chain(self.defines.values.keys())
                .collect();
            known.sort();
            let known: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
            return Value::Scalar(self.error(
                at,
                format!(
                    "unknown name `{text}`: the names in scope are {}, and `PI`",
                    known.join(", ")
                ),
            ));
        };
        Value::Scalar(match name.kind {
            NameKind::Input if self.inside_dot > 0 => self.error(at, format!("the input `{text}` cannot appear inside `dot(...)`: `dot` differentiates expressions of the coordinates, `t` and the parameters")),
            NameKind::Input if !scope.inputs => self.error(at, format!("the input `{text}` cannot appear in {}: inputs may appear in the potential energy, the dissipation and the forces", scope.what)),
            NameKind::Time if !scope.time => self.error(
                at,
                format!(
                    "time `t` cannot appear in {}: only forces may depend on time explicitly",
                    scope.what
                ),
            ),
            NameKind::Coordinate { .. } if !scope.coordinates => self.error(
                at,
                format!(
                    "the coordinate `{text}` cannot appear in {}: it may use parameters only",
                    scope.what
                ),
            ),
            _ => name.expr,
        })
    }

    /// The use of the defined name `text` (value `value`) at `at`: what it depends on must be
    /// allowed where it is used.
    fn defined(&mut self, text: &str, value: Value, at: Spot) -> Value {
        let scope = self.scope;
        let entries = value.entries();
        let depends = |arena: &Arena, kind: fn(&NameKind) -> bool| {
            scope.names.values().any(|n| {
                kind(&n.kind)
                    && arena.as_symbol(n.expr).is_some_and(|s| {
                        entries
                            .iter()
                            .any(|&e| crate::symbolic::kinematics::contains_symbol(arena, e, s))
                    })
            })
        };
        if !scope.time && depends(self.arena, |k| *k == NameKind::Time) {
            return self.invalid(
                at,
                format!(
                    "`{text}` depends on time `t`, which cannot appear in {}",
                    scope.what
                ),
            );
        }
        if !scope.coordinates && depends(self.arena, |k| matches!(k, NameKind::Coordinate { .. })) {
            return self.invalid(at, format!("`{text}` depends on the coordinates, which cannot appear in {}: it may use parameters only", scope.what));
        }
        value
    }

    /// `dot(e)`, call node `call`: a coordinate's velocity, or the total time derivative of an
    /// expression of the coordinates, `t` and the parameters.
    fn dot(&mut self, arguments: &[NodeId], call: NodeId, depth: usize) -> Value {
        let tree = self.tree;
        let [argument] = arguments else {
            return Value::Scalar(self.error(
                Spot::node(call),
                "`dot` takes exactly one coordinate, as in `dot(theta1)`",
            ));
        };
        let text = match tree.node(*argument) {
            Node::Name(name) => Some(tree.str(name)),
            Node::Path(p) if !p.leading_colon && p.segments == 1 && !p.generic_arguments => {
                Some(tree.str(p.joined))
            }
            _ => None,
        };
        let scope = self.scope;
        if let Some(text) = text
            && !self.defines.values.contains_key(text)
            && !self.defines.later.contains(text)
        {
            return Value::Scalar(match scope.names.get(text).map(|n| n.kind) {
                Some(NameKind::Coordinate { velocity }) => {
                    if self.inside_dot > 0 {
                        return self.invalid(Spot::node(call), format!("`dot(dot({text}))`: accelerations are not part of the expression language; `dot` differentiates expressions of the coordinates, `t` and the parameters"));
                    }
                    if !scope.velocities || !scope.coordinates {
                        return Value::Scalar(self.error(Spot::node(call), format!("`dot({text})` cannot appear in {}: velocities may appear in the kinetic energy, the dissipation and the forces", scope.what)));
                    }
                    velocity
                }
                Some(NameKind::Input) => self.error(Spot::Node(*argument, Part::Ident), format!("`dot({text})`: `{text}` is an input, which has no derivative in the model; `dot` differentiates expressions of the coordinates, `t` and the parameters")),
                _ => self.error(Spot::Node(*argument, Part::Ident), format!("`dot({text})`: `{text}` is not a coordinate; `dot` takes one of the names in `coordinates(...)`")),
            });
        }
        self.inside_dot += 1;
        let inner = self.inner(*argument, depth);
        self.inside_dot -= 1;
        let motion = self.motion();
        let derivative = motion.derivative_of(self.arena, &inner);
        if !scope.velocities && derivative != Value::Invalid {
            let moves = derivative.entries().iter().any(|&e| {
                motion.coordinates.iter().any(|&(_, v)| {
                    self.arena.as_symbol(v).is_some_and(|s| {
                        crate::symbolic::kinematics::contains_symbol(self.arena, e, s)
                    })
                })
            });
            if moves {
                return self.invalid(Spot::node(call), format!("`dot(...)` of an expression of the coordinates cannot appear in {}: velocities may appear in the kinetic energy, the dissipation and the forces", scope.what));
            }
        }
        derivative
    }

    /// The vector and rotation functions (`rot`, `rot_x`, …, `inner`, `cross`, `norm`,
    /// `transpose`, the components), written at `at` in the call or method call `whole`, of the
    /// lowered arguments `values` (the receiver first).
    fn kinematic(&mut self, name: &str, at: Spot, values: Vec<Value>, whole: NodeId) -> Value {
        if values.contains(&Value::Invalid)
            || values
                .iter()
                .any(|v| matches!(v, Value::Scalar(e) if self.arena.is_undefined(*e)))
        {
            return Value::Invalid;
        }
        let found = || -> String {
            values
                .iter()
                .map(Value::type_name)
                .collect::<Vec<_>>()
                .join(" and ")
        };
        let a = &mut *self.arena;
        match (name, values.as_slice()) {
            (kw::ROT | kw::ROT_X | kw::ROT_Y | kw::ROT_Z, [Value::Scalar(angle)]) => {
                let angle = *angle;
                let motion = self.motion();
                let a = &mut *self.arena;
                let rate = motion.derivative(a, angle);
                Value::Rotation(match name {
                    kw::ROT => algebra::planar(a, angle, rate),
                    kw::ROT_X => algebra::elementary(a, 0, angle, rate),
                    kw::ROT_Y => algebra::elementary(a, 1, angle, rate),
                    _ => algebra::elementary(a, 2, angle, rate),
                })
            }
            (kw::INNER, [Value::Vector(x), Value::Vector(y)]) if x.len() == y.len() => {
                Value::Scalar(algebra::inner(a, x, y))
            }
            (kw::CROSS, [Value::Vector(x), Value::Vector(y)]) if x.len() == 3 && y.len() == 3 => {
                Value::Vector(algebra::cross(a, x, y))
            }
            (kw::CROSS, [Value::Vector(x), Value::Vector(y)]) if x.len() == 2 && y.len() == 2 => {
                let p = a.mul2(x[0], y[1]);
                let q = a.mul2(x[1], y[0]);
                Value::Scalar(a.sub(p, q))
            }
            (kw::NORM, [Value::Vector(x)]) => {
                let square = algebra::inner(a, x, x);
                Value::Scalar(a.sqrt(square))
            }
            (kw::TRANSPOSE, [Value::Rotation(r)]) => Value::Rotation(algebra::inverse(a, r)),
            (kw::TRANSPOSE, [Value::Matrix(m)]) => Value::Matrix(algebra::transpose(m, 3)),
            ("x" | "y" | "z", [Value::Vector(x)]) => {
                let k = usize::from(name.as_bytes()[0] - b'x');
                match x.get(k) {
                    Some(&e) => Value::Scalar(e),
                    None => self.invalid(
                        at,
                        format!("`{name}()` of a 2-vector: it has components `x()` and `y()` only"),
                    ),
                }
            }
            _ => {
                let usage = match name {
                    kw::ROT => "`rot(θ)` takes one scalar angle",
                    kw::ROT_X | kw::ROT_Y | kw::ROT_Z => "takes one scalar angle",
                    kw::INNER => "`inner(v, w)` takes two vectors of the same dimension",
                    kw::CROSS => "`cross(v, w)` takes two 3-vectors (or two 2-vectors)",
                    kw::NORM => "`norm(v)` takes one vector",
                    kw::TRANSPOSE => "`R.transpose()` takes a rotation (or a 3 × 3 matrix)",
                    _ => "a component `v.x()`, `v.y()`, `v.z()` is taken of a vector",
                };
                let usage = if usage.starts_with("takes") {
                    format!("`{name}(θ)` {usage}")
                } else {
                    usage.to_string()
                };
                let spot = if values.is_empty() {
                    Spot::node(whole)
                } else {
                    at
                };
                let message = if values.is_empty() {
                    usage.clone()
                } else {
                    format!("{usage}, not {}", found())
                };
                self.invalid(spot, message)
            }
        }
    }

    /// The function `name` (written at `at`) of `x` and the further arguments `rest`, in the
    /// call or method call `whole`.
    fn apply(
        &mut self,
        name: &str,
        at: Spot,
        x: Value,
        rest: &[NodeId],
        whole: NodeId,
        depth: usize,
    ) -> Value {
        let whole_spot = Spot::node(whole);
        let Some(function) = Function::named(name) else {
            return Value::Scalar(
                self.error(at, format!("unknown function `{name}`; {}", supported())),
            );
        };
        let x = self.scalar(x, at, &format!("`{name}`"));
        Value::Scalar(match function {
            Function::Elementary(f) => {
                if !rest.is_empty() {
                    return Value::Scalar(self.error(
                        whole_spot,
                        format!(
                            "`{name}` takes no further argument: write `x.{name}()` or `{name}(x)`"
                        ),
                    ));
                }
                let out = self.arena.func(f, x);
                self.check_defined(out, &[x], whole_spot)
            }
            Function::Sqrt => {
                if !rest.is_empty() {
                    return Value::Scalar(self.error(
                        whole_spot,
                        "`sqrt` takes no further argument: write `x.sqrt()` or `sqrt(x)`",
                    ));
                }
                self.arena.sqrt(x)
            }
            Function::Powi => {
                let [n] = rest else {
                    return Value::Scalar(self.error(
                        whole_spot,
                        "`powi` takes one integer exponent: write `x.powi(2)` or `powi(x, 2)`",
                    ));
                };
                match integer_literal(self.tree, *n) {
                    Some(k) => {
                        let out = self.arena.powi(x, k);
                        self.check_power(out, &[x], whole_spot)
                    }
                    None => {
                        self.errors.push(Diagnostic::quoting(
                            Spot::node(*n),
                            "`powi` takes an integer literal such as `2` or `-1`, not `",
                            *n,
                            "`; for other exponents use `powf`",
                        ));
                        self.arena.undefined()
                    }
                }
            }
            Function::Powf => {
                let [y] = rest else {
                    return Value::Scalar(self.error(
                        whole_spot,
                        "`powf` takes one exponent: write `x.powf(y)` or `powf(x, y)`",
                    ));
                };
                let y = self.inner(*y, depth);
                let y = self.scalar(y, Spot::node(whole), "the exponent of `powf`");
                let out = self.arena.pow(x, y);
                self.check_power(out, &[x, y], whole_spot)
            }
        })
    }
}

/// True for the vector and rotation functions (and components) of the language.
fn is_kinematic(name: &str) -> bool {
    kw::KINEMATIC_FUNCTIONS.contains(&name) || kw::COMPONENTS.contains(&name)
}

/// `id` without the parentheses around it.
fn strip_parens(tree: &Tree, mut id: NodeId) -> NodeId {
    while let Node::Paren(inner) = tree.node(id) {
        id = inner;
    }
    id
}

/// An integer literal, possibly negated or parenthesized (`2`, `-1`, `(3)`): `powi`'s exponent.
fn integer_literal(tree: &Tree, id: NodeId) -> Option<i128> {
    match tree.node(id) {
        Node::Number {
            digits,
            suffix,
            kind: NumberKind::Integer,
        } if ["", "i32", "i64"].contains(&tree.str(suffix)) => tree.str(digits).parse().ok(),
        Node::Neg(inner) => integer_literal(tree, inner).and_then(i128::checked_neg),
        Node::Paren(inner) => integer_literal(tree, inner),
        _ => None,
    }
}
