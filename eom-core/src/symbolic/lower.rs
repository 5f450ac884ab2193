//! Lowering: the expression language (Rust syntax, see the crate README) from a `syn::Expr`
//! into the symbolic engine. One code path for the `#[lagrangian]` macro and the runtime entry
//! point; every unsupported construct is an error at its own span that says what is supported.

use crate::symbolic::sym::{Arena, ExprId, Func, Rational};
use proc_macro2::{Span, TokenStream};
use quote::ToTokens;
use rustc_hash::FxHashMap;
use syn::{BinOp, Expr, Lit, UnOp};

/// What the language supports, quoted by every "unsupported syntax" error.
pub const SUPPORTED: &str = "the expression language has numbers, the struct's fields (parameters), coordinates, `dot(q)` for a coordinate's velocity, inputs, `t`, `PI`, `+ - * /`, unary `-`, parentheses, and the functions sin cos tan asin acos atan sinh cosh tanh exp ln sqrt powi powf, written `x.sin()` or `sin(x)`";

/// An error at the user's tokens.
#[derive(Debug, Clone)]
pub struct LowerError {
    /// The offending tokens (their spans locate the error).
    pub tokens: TokenStream,
    /// What, as a sentence.
    pub message: String,
}

impl LowerError {
    /// An error at `tokens`.
    pub fn new(tokens: &dyn ToTokens, message: impl Into<String>) -> Self {
        LowerError {
            tokens: tokens.to_token_stream(),
            message: message.into(),
        }
    }
    /// An error at a single span.
    pub fn at(span: Span, message: impl Into<String>) -> Self {
        let mut tokens = TokenStream::new();
        tokens.extend([proc_macro2::TokenTree::Ident(proc_macro2::Ident::new(
            "x", span,
        ))]);
        LowerError {
            tokens,
            message: message.into(),
        }
    }
    /// The offending source text (for messages outside a compiler, where spans have no file).
    pub fn snippet(&self) -> String {
        self.tokens.to_string()
    }
    /// Converts into a `syn::Error` spanning the same tokens.
    pub fn to_syn(&self) -> syn::Error {
        if self.tokens.is_empty() {
            syn::Error::new(Span::call_site(), &self.message)
        } else {
            syn::Error::new_spanned(&self.tokens, &self.message)
        }
    }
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

/// An expression of the language in some syntax, lowerable into an arena.
pub trait Lower {
    /// Lowers `self` (see [`lower`]).
    fn lower_into(&self, arena: &mut Arena, scope: &Scope, errors: &mut Vec<LowerError>) -> ExprId;
}

impl Lower for Expr {
    fn lower_into(&self, arena: &mut Arena, scope: &Scope, errors: &mut Vec<LowerError>) -> ExprId {
        lower(arena, self, scope, errors)
    }
}

/// Lowers `expr`, pushing every error found (the result is then undefined, but lowering goes on
/// to report the others).
pub fn lower(
    arena: &mut Arena,
    expr: &Expr,
    scope: &Scope,
    errors: &mut Vec<LowerError>,
) -> ExprId {
    let before = errors.len();
    TOO_DEEP_REPORTED.with(|r| r.set(false));
    let e = lower_inner(arena, expr, scope, errors);
    if arena.is_undefined(e) && errors.len() == before {
        let why = arena
            .problems()
            .last()
            .cloned()
            .unwrap_or_else(|| "undefined value".to_string());
        errors.push(LowerError::new(
            expr,
            format!("this expression is undefined: {why}"),
        ));
    }
    e
}

/// The deepest nesting of the expression tree (each parenthesis, call, operator chain is a
/// level) the language accepts; deeper input is an error
/// (not a stack overflow). The runtime entry point runs on a thread with a stack large enough for
/// it.
pub const MAX_NESTING: usize = 50_000;

thread_local! {
    static DEPTH: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    static TOO_DEEP_REPORTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn lower_inner(
    arena: &mut Arena,
    expr: &Expr,
    scope: &Scope,
    errors: &mut Vec<LowerError>,
) -> ExprId {
    let depth = DEPTH.with(|d| {
        let v = d.get() + 1;
        d.set(v);
        v
    });
    let out = if depth > MAX_NESTING {
        if !TOO_DEEP_REPORTED.with(|r| r.replace(true)) {
            errors.push(LowerError::new(
                expr,
                format!("this expression is nested deeper than {MAX_NESTING} levels"),
            ));
        }
        arena.undefined()
    } else {
        lower_node(arena, expr, scope, errors)
    };
    DEPTH.with(|d| d.set(d.get().saturating_sub(1)));
    out
}

fn lower_node(
    arena: &mut Arena,
    expr: &Expr,
    scope: &Scope,
    errors: &mut Vec<LowerError>,
) -> ExprId {
    let undefined = arena.undefined();
    match expr {
        Expr::Lit(lit) => lower_literal(arena, &lit.lit, false, errors),
        Expr::Paren(p) => lower_inner(arena, &p.expr, scope, errors),
        Expr::Group(g) => lower_inner(arena, &g.expr, scope, errors),
        Expr::Path(p) if p.qself.is_none() => {
            let segments: Vec<String> = p
                .path
                .segments
                .iter()
                .map(|s| s.ident.to_string())
                .collect();
            if p.path.segments.iter().any(|s| !s.arguments.is_none()) {
                errors.push(LowerError::new(
                    expr,
                    format!("generic arguments are not supported here; {SUPPORTED}"),
                ));
                return undefined;
            }
            if segments.len() > 1 {
                let joined = segments.join("::");
                if matches!(
                    joined.as_str(),
                    "std::f64::consts::PI"
                        | "core::f64::consts::PI"
                        | "f64::consts::PI"
                        | "consts::PI"
                ) {
                    return arena.pi();
                }
                errors.push(LowerError::new(
                    expr,
                    format!("unknown path `{joined}`; {SUPPORTED}"),
                ));
                return undefined;
            }
            // A syn path has at least one segment, and this one has exactly one.
            lower_name(arena, &p.path.segments[0].ident, scope, errors)
        }
        Expr::Unary(u) => match u.op {
            UnOp::Neg(_) => {
                if let Expr::Lit(lit) = &*u.expr {
                    return lower_literal(arena, &lit.lit, true, errors);
                }
                let x = lower_inner(arena, &u.expr, scope, errors);
                arena.neg(x)
            }
            _ => {
                errors.push(LowerError::new(
                    &u.op,
                    format!(
                        "the operator `{}` is not supported; only unary `-` is; {SUPPORTED}",
                        u.op.to_token_stream()
                    ),
                ));
                lower_inner(arena, &u.expr, scope, errors);
                undefined
            }
        },
        Expr::Binary(b) if matches!(b.op, BinOp::Add(_) | BinOp::Sub(_)) => {
            // A chain `a + b - c + …` is flattened iteratively (syn nests it to the left), so a
            // sum of 100 000 terms is one canonical construction, not 100 000 nested ones.
            let mut terms = Vec::new();
            let mut current: &Expr = expr;
            while let Expr::Binary(bb) = strip_parens(current) {
                let negate = match bb.op {
                    BinOp::Add(_) => false,
                    BinOp::Sub(_) => true,
                    _ => break,
                };
                terms.push((negate, &*bb.right));
                current = &bb.left;
            }
            terms.push((false, current));
            let mut lowered = Vec::with_capacity(terms.len());
            for (negate, t) in terms.into_iter().rev() {
                let x = lower_inner(arena, t, scope, errors);
                lowered.push(if negate { arena.neg(x) } else { x });
            }
            arena.add(&lowered)
        }
        Expr::Binary(b) if matches!(b.op, BinOp::Mul(_)) => {
            let mut factors = Vec::new();
            let mut current: &Expr = expr;
            while let Expr::Binary(bb) = strip_parens(current) {
                if !matches!(bb.op, BinOp::Mul(_)) {
                    break;
                }
                factors.push(&*bb.right);
                current = &bb.left;
            }
            factors.push(current);
            let mut lowered = Vec::with_capacity(factors.len());
            for f in factors.into_iter().rev() {
                lowered.push(lower_inner(arena, f, scope, errors));
            }
            arena.mul(&lowered)
        }
        Expr::Binary(b) => {
            let l = lower_inner(arena, &b.left, scope, errors);
            let r = lower_inner(arena, &b.right, scope, errors);
            let out = match b.op {
                BinOp::Add(_) => arena.add2(l, r),
                BinOp::Sub(_) => arena.sub(l, r),
                BinOp::Mul(_) => arena.mul2(l, r),
                BinOp::Div(_) => {
                    if arena.is_zero(r) {
                        errors.push(LowerError::new(
                            &*b.right,
                            "division by zero: this divisor is identically 0",
                        ));
                        return undefined;
                    }
                    arena.div(l, r)
                }
                _ => {
                    errors.push(LowerError::new(
                        &b.op,
                        format!(
                            "the operator `{}` is not supported (powers are `x.powi(n)` or `x.powf(y)`); {SUPPORTED}",
                            b.op.to_token_stream()
                        ),
                    ));
                    return undefined;
                }
            };
            if arena.is_undefined(out) && !arena.is_undefined(l) && !arena.is_undefined(r) {
                let why = arena.problems().last().cloned().unwrap_or_default();
                errors.push(LowerError::new(
                    expr,
                    format!("this expression is undefined: {why}"),
                ));
            }
            out
        }
        Expr::MethodCall(m) => {
            if m.turbofish.is_some() {
                errors.push(LowerError::new(
                    expr,
                    format!("turbofish `::<…>` is not supported; {SUPPORTED}"),
                ));
                return undefined;
            }
            let name = m.method.to_string();
            let receiver = lower_inner(arena, &m.receiver, scope, errors);
            let args: Vec<&Expr> = m.args.iter().collect();
            apply_function(
                arena, &name, &m.method, receiver, &args, expr, scope, errors,
            )
        }
        Expr::Call(c) => {
            let Expr::Path(p) = &*c.func else {
                errors.push(LowerError::new(
                    &*c.func,
                    format!("only named functions can be called; {SUPPORTED}"),
                ));
                return undefined;
            };
            let Some(ident) = p.path.get_ident() else {
                errors.push(LowerError::new(
                    &*c.func,
                    format!(
                        "unknown function `{}`; {SUPPORTED}",
                        p.path.to_token_stream()
                    ),
                ));
                return undefined;
            };
            let name = ident.to_string();
            let args: Vec<&Expr> = c.args.iter().collect();
            if name == "dot" {
                return lower_dot(arena, &args, expr, scope, errors);
            }
            let Some((first, rest)) = args.split_first() else {
                errors.push(LowerError::new(
                    expr,
                    format!("`{name}` needs an argument, as in `{name}(x)`"),
                ));
                return undefined;
            };
            let x = lower_inner(arena, first, scope, errors);
            apply_function(arena, &name, ident, x, rest, expr, scope, errors)
        }
        other => {
            let what = match other {
                Expr::Closure(_) => "a closure",
                Expr::Index(_) => "indexing",
                Expr::If(_) => "`if`",
                Expr::Macro(_) => "a macro call",
                Expr::Assign(_) => "an assignment",
                Expr::Block(_) => "a block",
                Expr::Field(_) => {
                    "a field access (write the field's name alone: parameters are in scope)"
                }
                Expr::Match(_) => "`match`",
                Expr::Cast(_) => "a cast",
                Expr::Reference(_) => "a reference",
                Expr::Tuple(_) => "a tuple",
                Expr::Array(_) => "an array",
                Expr::Range(_) => "a range",
                Expr::Try(_) => "`?`",
                Expr::Let(_) => "`let`",
                Expr::Loop(_) | Expr::While(_) | Expr::ForLoop(_) => "a loop",
                _ => "this syntax",
            };
            errors.push(LowerError::new(
                other,
                format!("{what} is not supported in {}; {SUPPORTED}", scope.what),
            ));
            undefined
        }
    }
}

fn lower_literal(
    arena: &mut Arena,
    lit: &Lit,
    negative: bool,
    errors: &mut Vec<LowerError>,
) -> ExprId {
    let (digits, suffix) = match lit {
        Lit::Int(i) => (i.base10_digits().to_string(), i.suffix().to_string()),
        Lit::Float(f) => (f.base10_digits().to_string(), f.suffix().to_string()),
        other => {
            errors.push(LowerError::new(
                other,
                format!("only number literals are supported; {SUPPORTED}"),
            ));
            return arena.undefined();
        }
    };
    if !suffix.is_empty() && suffix != "f64" {
        errors.push(LowerError::new(lit, format!("the literal suffix `{suffix}` is not supported: every quantity is an f64 (write `2.0` or `2.0_f64`)")));
        return arena.undefined();
    }
    match Rational::from_decimal(&digits) {
        Some(r) => arena.number(if negative { -r } else { r }),
        None => {
            errors.push(LowerError::new(
                lit,
                format!("the literal `{digits}` cannot be represented exactly (numbers are exact rationals with 128-bit parts); make it a parameter (a struct field)"),
            ));
            arena.undefined()
        }
    }
}

fn lower_name(
    arena: &mut Arena,
    ident: &syn::Ident,
    scope: &Scope,
    errors: &mut Vec<LowerError>,
) -> ExprId {
    let text = ident.to_string();
    if text == "PI" {
        return arena.pi();
    }
    let Some(name) = scope.names.get(&text) else {
        let mut known: Vec<&String> = scope.names.keys().collect();
        known.sort();
        let known: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
        errors.push(LowerError::new(
            ident,
            format!(
                "unknown name `{text}`: the names in scope are {}, and `PI`",
                known.join(", ")
            ),
        ));
        return arena.undefined();
    };
    match name.kind {
        NameKind::Input if !scope.inputs => {
            errors.push(LowerError::new(ident, format!("the input `{text}` cannot appear in {}: inputs may appear in the potential energy, the dissipation and the forces", scope.what)));
            arena.undefined()
        }
        NameKind::Time if !scope.time => {
            errors.push(LowerError::new(
                ident,
                format!(
                    "time `t` cannot appear in {}: only forces may depend on time explicitly",
                    scope.what
                ),
            ));
            arena.undefined()
        }
        NameKind::Coordinate { .. } if !scope.coordinates => {
            errors.push(LowerError::new(
                ident,
                format!(
                    "the coordinate `{text}` cannot appear in {}: it may use parameters only",
                    scope.what
                ),
            ));
            arena.undefined()
        }
        _ => name.expr,
    }
}

fn lower_dot(
    arena: &mut Arena,
    args: &[&Expr],
    expr: &Expr,
    scope: &Scope,
    errors: &mut Vec<LowerError>,
) -> ExprId {
    if args.len() != 1 {
        errors.push(LowerError::new(
            expr,
            "`dot` takes exactly one coordinate, as in `dot(theta1)`",
        ));
        return arena.undefined();
    }
    let arg = args[0]; // args.len() == 1, checked above
    let ident = match arg {
        Expr::Path(p) => p.path.get_ident(),
        _ => None,
    };
    let Some(ident) = ident else {
        errors.push(LowerError::new(
            arg,
            "`dot` takes a coordinate's name, as in `dot(theta1)`",
        ));
        return arena.undefined();
    };
    let text = ident.to_string();
    match scope.names.get(&text).map(|n| n.kind) {
        Some(NameKind::Coordinate { velocity }) => {
            if !scope.velocities || !scope.coordinates {
                errors.push(LowerError::new(expr, format!("`dot({text})` cannot appear in {}: velocities may appear in the kinetic energy, the dissipation and the forces", scope.what)));
                return arena.undefined();
            }
            velocity
        }
        _ => {
            errors.push(LowerError::new(ident, format!("`dot({text})`: `{text}` is not a coordinate; `dot` takes one of the names in `coordinates(...)`")));
            arena.undefined()
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn apply_function(
    arena: &mut Arena,
    name: &str,
    at: &dyn ToTokens,
    x: ExprId,
    args: &[&Expr],
    whole: &Expr,
    scope: &Scope,
    errors: &mut Vec<LowerError>,
) -> ExprId {
    let undefined = arena.undefined();
    if let Some((f, _)) = Func::USER.iter().find(|(_, n)| *n == name) {
        if !args.is_empty() {
            errors.push(LowerError::new(
                whole,
                format!("`{name}` takes no further argument: write `x.{name}()` or `{name}(x)`"),
            ));
            return undefined;
        }
        let out = arena.func(*f, x);
        if arena.is_undefined(out) && !arena.is_undefined(x) {
            let why = arena.problems().last().cloned().unwrap_or_default();
            errors.push(LowerError::new(
                whole,
                format!("this expression is undefined: {why}"),
            ));
        }
        return out;
    }
    match name {
        "sqrt" => {
            if !args.is_empty() {
                errors.push(LowerError::new(
                    whole,
                    "`sqrt` takes no further argument: write `x.sqrt()` or `sqrt(x)`",
                ));
                return undefined;
            }
            arena.sqrt(x)
        }
        "powi" => {
            let [n] = args else {
                errors.push(LowerError::new(
                    whole,
                    "`powi` takes one integer exponent: write `x.powi(2)` or `powi(x, 2)`",
                ));
                return undefined;
            };
            match integer_literal(n) {
                Some(k) => {
                    let out = arena.powi(x, k);
                    if arena.is_undefined(out) && !arena.is_undefined(x) {
                        errors.push(LowerError::new(whole, "division by zero: a negative power of an expression that is identically 0"));
                    }
                    out
                }
                None => {
                    errors.push(LowerError::new(*n, format!("`powi` takes an integer literal such as `2` or `-1`, not `{}`; for other exponents use `powf`", n.to_token_stream())));
                    undefined
                }
            }
        }
        "powf" => {
            let [y] = args else {
                errors.push(LowerError::new(
                    whole,
                    "`powf` takes one exponent: write `x.powf(y)` or `powf(x, y)`",
                ));
                return undefined;
            };
            let y = lower_inner(arena, y, scope, errors);
            let out = arena.pow(x, y);
            if arena.is_undefined(out) && !arena.is_undefined(x) && !arena.is_undefined(y) {
                errors.push(LowerError::new(
                    whole,
                    "division by zero: a negative power of an expression that is identically 0",
                ));
            }
            out
        }
        _ => {
            errors.push(LowerError::new(
                at,
                format!("unknown function `{name}`; {SUPPORTED}"),
            ));
            undefined
        }
    }
}

/// `e` without the parentheses and invisible groups around it.
fn strip_parens(mut e: &Expr) -> &Expr {
    loop {
        match e {
            Expr::Paren(p) => e = &p.expr,
            Expr::Group(g) => e = &g.expr,
            _ => return e,
        }
    }
}

/// An integer literal, possibly negated or parenthesized (`2`, `-1`, `(3)`).
fn integer_literal(e: &Expr) -> Option<i128> {
    match e {
        Expr::Lit(l) => match &l.lit {
            Lit::Int(i) if i.suffix().is_empty() || ["i32", "i64"].contains(&i.suffix()) => {
                i.base10_digits().parse().ok()
            }
            _ => None,
        },
        Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => {
            integer_literal(&u.expr).and_then(i128::checked_neg)
        }
        Expr::Paren(p) => integer_literal(&p.expr),
        Expr::Group(g) => integer_literal(&g.expr),
        _ => None,
    }
}
