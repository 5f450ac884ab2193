//! Lowering: the expression language (Rust syntax, see the crate README) from the model tree
//! into the symbolic engine — one code path for the `#[lagrangian]` macro and the runtime entry
//! point, whichever reader built the tree. Every unsupported construct is an error at its own
//! spot that says what is supported.

use crate::symbolic::front::keyword as kw;
use crate::symbolic::front::{Diagnostic, LowerError, Node, NodeId, NumberKind, Operator, Part};
use crate::symbolic::front::{Spot, Tree, tokens};
use crate::symbolic::sym::{Arena, ExprId, Func};
use rustc_hash::FxHashMap;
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

/// Lowers node `root` of `tree`, pushing every problem found (the result is then undefined,
/// but lowering goes on to report the others).
pub(crate) fn lower_node(
    tree: &Tree,
    root: NodeId,
    arena: &mut Arena,
    scope: &Scope,
    errors: &mut Vec<Diagnostic>,
) -> ExprId {
    let before = errors.len();
    let mut lowering = Lowering {
        tree,
        arena,
        scope,
        errors,
        too_deep_reported: false,
    };
    let e = lowering.inner(root, 0);
    if lowering.arena.is_undefined(e) && lowering.errors.len() == before {
        let why = lowering.why_undefined();
        lowering.errors.push(Diagnostic::new(
            Spot::node(root),
            format!("this expression is undefined: {why}"),
        ));
    }
    e
}

/// One expression being lowered.
struct Lowering<'t, 'a, 's> {
    tree: &'t Tree<'t>,
    arena: &'a mut Arena,
    scope: &'s Scope<'s>,
    errors: &'a mut Vec<Diagnostic>,
    /// Only the first node too deep is reported.
    too_deep_reported: bool,
}

impl Lowering<'_, '_, '_> {
    fn error(&mut self, at: Spot, message: impl Into<String>) -> ExprId {
        self.errors.push(Diagnostic::new(at, message));
        self.arena.undefined()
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

    /// Lowers `id` at nesting `depth` (its parent's plus one).
    fn inner(&mut self, id: NodeId, depth: usize) -> ExprId {
        let depth = depth + 1;
        if depth > MAX_NESTING {
            if !std::mem::replace(&mut self.too_deep_reported, true) {
                self.errors.push(Diagnostic::new(
                    Spot::node(id),
                    format!("this expression is nested deeper than {MAX_NESTING} levels"),
                ));
            }
            return self.arena.undefined();
        }
        self.node(id, depth)
    }

    fn node(&mut self, id: NodeId, depth: usize) -> ExprId {
        let tree = self.tree;
        match tree.node(id) {
            Node::Number { .. } | Node::Literal { .. } => self.literal(id, false),
            Node::Paren(inner) => self.inner(inner, depth),
            Node::Name(name) => self.name(tree.str(name), id),
            Node::Path(p) if !p.qualified => {
                if p.generic_arguments {
                    return self.error(
                        Spot::node(id),
                        format!("generic arguments are not supported here; {}", supported()),
                    );
                }
                let joined = tree.str(p.joined);
                if p.segments > 1 {
                    if kw::PI_PATHS.contains(&joined) {
                        return self.arena.pi();
                    }
                    return self.error(
                        Spot::node(id),
                        format!("unknown path `{joined}`; {}", supported()),
                    );
                }
                self.name(joined, id)
            }
            Node::Neg(operand) => {
                if let Node::Number { .. } | Node::Literal { .. } = tree.node(operand) {
                    return self.literal(operand, true);
                }
                let x = self.inner(operand, depth);
                self.arena.neg(x)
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
                self.arena.undefined()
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
                let out = match operator {
                    Operator::Div => {
                        if self.arena.is_zero(r) {
                            return self.error(
                                Spot::node(right),
                                "division by zero: this divisor is identically 0",
                            );
                        }
                        self.arena.div(l, r)
                    }
                    Operator::Other(text) => {
                        let message = format!(
                            "the operator `{}` is not supported (powers are `x.powi(n)` or `x.powf(y)`); {}",
                            tree.str(text),
                            supported()
                        );
                        return self.error(Spot::Node(id, Part::Operator), message);
                    }
                    Operator::Add | Operator::Sub | Operator::Mul => {
                        unreachable!("sums and products are lowered as chains above")
                    }
                };
                self.check_defined(out, &[l, r], Spot::node(id))
            }
            Node::Method {
                receiver,
                method,
                arguments,
                turbofish,
            } => {
                if turbofish {
                    return self.error(
                        Spot::node(id),
                        format!("turbofish `::<…>` is not supported; {}", supported()),
                    );
                }
                let x = self.inner(receiver, depth);
                let rest = tree.nodes(arguments);
                self.apply(
                    tree.str(method),
                    Spot::Node(id, Part::Method),
                    x,
                    rest,
                    id,
                    depth,
                )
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
                            return self.error(Spot::node(callee), message);
                        }
                        tree.str(p.joined)
                    }
                    _ => {
                        return self.error(
                            Spot::node(callee),
                            format!("only named functions can be called; {}", supported()),
                        );
                    }
                };
                let arguments = tree.nodes(arguments);
                if name == kw::DOT {
                    return self.dot(arguments, id);
                }
                let Some((&first, rest)) = arguments.split_first() else {
                    return self.error(
                        Spot::node(id),
                        format!("`{name}` needs an argument, as in `{name}(x)`"),
                    );
                };
                let x = self.inner(first, depth);
                self.apply(name, Spot::Node(callee, Part::Ident), x, rest, id, depth)
            }
            other => {
                let what = match other {
                    Node::Unsupported { construct, .. } => construct.description(),
                    Node::Assign { .. } => "an assignment",
                    Node::Tuple(_) => "a tuple",
                    Node::Array(_) => "an array",
                    _ => "this syntax",
                };
                let message = format!(
                    "{what} is not supported in {}; {}",
                    self.scope.what,
                    supported()
                );
                self.error(Spot::node(id), message)
            }
        }
    }

    /// `id`'s operands of a chain of `+` and `-` (nested to the left, through parentheses),
    /// flattened iteratively: a sum of 100 000 terms is one canonical construction, not 100 000
    /// nested ones.
    fn sum(&mut self, id: NodeId, depth: usize) -> ExprId {
        let tree = self.tree;
        let mut terms = Vec::new();
        let mut current = id;
        while let Node::Binary {
            operator,
            left,
            right,
        } = tree.node(strip_parens(tree, current))
        {
            let negate = match operator {
                Operator::Add => false,
                Operator::Sub => true,
                _ => break,
            };
            terms.push((negate, right));
            current = left;
        }
        terms.push((false, current));
        let mut lowered = Vec::with_capacity(terms.len());
        for (negate, t) in terms.into_iter().rev() {
            let x = self.inner(t, depth);
            lowered.push(if negate { self.arena.neg(x) } else { x });
        }
        self.arena.add(&lowered)
    }

    /// The factors of a chain of `*`, flattened like [`Lowering::sum`].
    fn product(&mut self, id: NodeId, depth: usize) -> ExprId {
        let tree = self.tree;
        let mut factors = Vec::new();
        let mut current = id;
        while let Node::Binary {
            operator: Operator::Mul,
            left,
            right,
        } = tree.node(strip_parens(tree, current))
        {
            factors.push(right);
            current = left;
        }
        factors.push(current);
        let mut lowered = Vec::with_capacity(factors.len());
        for f in factors.into_iter().rev() {
            lowered.push(self.inner(f, depth));
        }
        self.arena.mul(&lowered)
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
    fn name(&mut self, text: &str, id: NodeId) -> ExprId {
        let at = Spot::Node(id, Part::Ident);
        if text == kw::PI {
            return self.arena.pi();
        }
        let scope = self.scope;
        let Some(name) = scope.names.get(text) else {
            let mut known: Vec<&String> = scope.names.keys().collect();
            known.sort();
            let known: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
            return self.error(
                at,
                format!(
                    "unknown name `{text}`: the names in scope are {}, and `PI`",
                    known.join(", ")
                ),
            );
        };
        match name.kind {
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
        }
    }

    /// `dot(q)`, call node `call`.
    fn dot(&mut self, arguments: &[NodeId], call: NodeId) -> ExprId {
        let tree = self.tree;
        let [argument] = arguments else {
            return self.error(
                Spot::node(call),
                "`dot` takes exactly one coordinate, as in `dot(theta1)`",
            );
        };
        let text = match tree.node(*argument) {
            Node::Name(name) => Some(tree.str(name)),
            Node::Path(p) if !p.leading_colon && p.segments == 1 && !p.generic_arguments => {
                Some(tree.str(p.joined))
            }
            _ => None,
        };
        let Some(text) = text else {
            return self.error(
                Spot::node(*argument),
                "`dot` takes a coordinate's name, as in `dot(theta1)`",
            );
        };
        let scope = self.scope;
        match scope.names.get(text).map(|n| n.kind) {
            Some(NameKind::Coordinate { velocity }) => {
                if !scope.velocities || !scope.coordinates {
                    return self.error(Spot::node(call), format!("`dot({text})` cannot appear in {}: velocities may appear in the kinetic energy, the dissipation and the forces", scope.what));
                }
                velocity
            }
            _ => self.error(Spot::Node(*argument, Part::Ident), format!("`dot({text})`: `{text}` is not a coordinate; `dot` takes one of the names in `coordinates(...)`")),
        }
    }

    /// The function `name` (written at `at`) of `x` and the further arguments `rest`, in the
    /// call or method call `whole`.
    fn apply(
        &mut self,
        name: &str,
        at: Spot,
        x: ExprId,
        rest: &[NodeId],
        whole: NodeId,
        depth: usize,
    ) -> ExprId {
        let whole_spot = Spot::node(whole);
        let Some(function) = Function::named(name) else {
            return self.error(at, format!("unknown function `{name}`; {}", supported()));
        };
        match function {
            Function::Elementary(f) => {
                if !rest.is_empty() {
                    return self.error(
                        whole_spot,
                        format!(
                            "`{name}` takes no further argument: write `x.{name}()` or `{name}(x)`"
                        ),
                    );
                }
                let out = self.arena.func(f, x);
                self.check_defined(out, &[x], whole_spot)
            }
            Function::Sqrt => {
                if !rest.is_empty() {
                    return self.error(
                        whole_spot,
                        "`sqrt` takes no further argument: write `x.sqrt()` or `sqrt(x)`",
                    );
                }
                self.arena.sqrt(x)
            }
            Function::Powi => {
                let [n] = rest else {
                    return self.error(
                        whole_spot,
                        "`powi` takes one integer exponent: write `x.powi(2)` or `powi(x, 2)`",
                    );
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
                    return self.error(
                        whole_spot,
                        "`powf` takes one exponent: write `x.powf(y)` or `powf(x, y)`",
                    );
                };
                let y = self.inner(*y, depth);
                let out = self.arena.pow(x, y);
                self.check_power(out, &[x, y], whole_spot)
            }
        }
    }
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
