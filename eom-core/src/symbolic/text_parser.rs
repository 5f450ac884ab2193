//! The runtime entry point's own reader of the attribute text: the keys and the expression
//! language read straight from the string into a [`ModelSpec<TextExpr>`], without the token trees
//! and syntax trees of `syn` (whose general parser costs more than deriving a small model).
//!
//! It accepts a subset of what `syn` and [`lower`](crate::symbolic::lower) accept, and lowers it in the
//! same order through the same constructors, so the arena, its ids and the matrices are
//! identical to the general path's. Anything else returns `None` and the caller takes the
//! general path, which reports errors at their tokens: any error at all, comments, string
//! literals, literal forms other than `12`, `1.5`, `2.5e-3` (with an optional `f64` suffix),
//! keywords, `crate = "…"`, and nesting deeper than [`MAX_DEPTH`]. Because nesting is bounded,
//! this path runs on the caller's thread (the general path needs a thread with a large stack).

use super::derive::Derivation;
use super::keyword as kw;
use super::spec::{Assignment, EquilibriumSpec, ForceSpec, ModelSpec};
use crate::symbolic::lower::{Lower, LowerError, NameKind, Scope};
use crate::symbolic::sym::{Arena, ExprId, Func, Rational};
use proc_macro2::{Ident, Span};

/// The deepest nesting (of parentheses, unary minus, calls, divisions) read here; deeper input
/// takes the general path.
pub const MAX_DEPTH: usize = 96;

/// Rust's keywords (strict, reserved and weak ones that matter) and `_`: never names here.
fn is_keyword(word: &str) -> bool {
    matches!(
        word,
        "_" | "as"
            | "async"
            | "await"
            | "break"
            | "const"
            | "continue"
            | "crate"
            | "dyn"
            | "else"
            | "enum"
            | "extern"
            | "false"
            | "fn"
            | "for"
            | "if"
            | "impl"
            | "in"
            | "let"
            | "loop"
            | "match"
            | "mod"
            | "move"
            | "mut"
            | "pub"
            | "ref"
            | "return"
            | "self"
            | "Self"
            | "static"
            | "struct"
            | "super"
            | "trait"
            | "true"
            | "type"
            | "unsafe"
            | "use"
            | "where"
            | "while"
            | "abstract"
            | "become"
            | "box"
            | "do"
            | "final"
            | "gen"
            | "macro"
            | "override"
            | "priv"
            | "try"
            | "typeof"
            | "unsized"
            | "virtual"
            | "yield"
            | "union"
    )
}

/// The paths that name π.
const PI_PATHS: &[&str] = &[
    "std::f64::consts::PI",
    "core::f64::consts::PI",
    "f64::consts::PI",
    "consts::PI",
];

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Token<'a> {
    Ident(&'a str),
    /// A number literal: its digits (without suffix) and whether it is an integer literal
    /// without suffix (the only kind `powi` takes).
    Number {
        digits: &'a str,
        plain_integer: bool,
    },
    Punct(u8),
    /// `::`.
    PathSeparator,
}

fn tokenize(text: &str) -> Option<Vec<Token<'_>>> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::with_capacity(text.len() / 3);
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            let word = &text[start..i];
            if is_keyword(word) {
                return None;
            }
            tokens.push(Token::Ident(word));
        } else if c.is_ascii_digit() {
            let start = i;
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
            let mut plain_integer = true;
            if i + 1 < bytes.len() && bytes[i] == b'.' && bytes[i + 1].is_ascii_digit() {
                plain_integer = false;
                i += 1;
                while i < bytes.len() && bytes[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
                let mut j = i + 1;
                if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
                    j += 1;
                }
                if j < bytes.len() && bytes[j].is_ascii_digit() {
                    plain_integer = false;
                    i = j;
                    while i < bytes.len() && bytes[i].is_ascii_digit() {
                        i += 1;
                    }
                } else {
                    return None;
                }
            }
            let digits = &text[start..i];
            // An optional `f64` / `_f64` suffix; any other letter, `_` or `.` right after the
            // digits (`2.`, `2.x`, `1_000`, `2i32`) is left to the general path.
            let rest = &text[i..];
            let suffix = if rest.starts_with("_f64") {
                4
            } else if rest.starts_with("f64") {
                3
            } else {
                0
            };
            i += suffix;
            if suffix > 0 {
                plain_integer = false;
            }
            if i < bytes.len()
                && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_' || bytes[i] == b'.')
            {
                return None;
            }
            tokens.push(Token::Number {
                digits,
                plain_integer,
            });
        } else if c == b':' {
            if i + 1 < bytes.len() && bytes[i + 1] == b':' {
                tokens.push(Token::PathSeparator);
                i += 2;
            } else {
                return None;
            }
        } else if b"+-*/(),=.".contains(&c) {
            // `//` and `/*` open comments, `==` and `..` are other operators.
            let next = bytes.get(i + 1).copied();
            if (c == b'/' && matches!(next, Some(b'/' | b'*')))
                || (c == b'=' && next == Some(b'='))
                || (c == b'.' && next == Some(b'.'))
            {
                return None;
            }
            tokens.push(Token::Punct(c));
            i += 1;
        } else {
            return None;
        }
    }
    Some(tokens)
}

/// A binary operator of the language.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
}

/// A node of a [`TextExpr`], shaped like the `syn::Expr` the general parser would build
/// (left-nested operator chains, parentheses kept), so that lowering can follow the same order.
#[derive(Clone, Debug)]
enum TextNode<'a> {
    /// A number literal; `integer` when it is an integer literal without suffix.
    Number {
        value: Rational,
        integer: Option<i128>,
    },
    Name(&'a str),
    Pi,
    Paren(usize),
    Neg(usize),
    Binary(BinaryOp, usize, usize),
    Method {
        name: &'a str,
        receiver: usize,
        args: Vec<usize>,
    },
    Call {
        name: &'a str,
        args: Vec<usize>,
    },
}

/// An expression read by this module: its nodes, children before parents, the root last.
#[derive(Clone, Debug)]
pub struct TextExpr<'a> {
    nodes: Vec<TextNode<'a>>,
}

struct Parser<'a> {
    tokens: Vec<Token<'a>>,
    at: usize,
}

/// The reason to leave this path (the general one reports what is wrong).
struct Unsupported;

type Parsed<T> = Result<T, Unsupported>;

impl<'a> Parser<'a> {
    fn peek(&self) -> Option<Token<'a>> {
        self.tokens.get(self.at).copied()
    }
    fn peek_at(&self, k: usize) -> Option<Token<'a>> {
        self.tokens.get(self.at + k).copied()
    }
    fn is_punct(&self, c: u8) -> bool {
        self.peek() == Some(Token::Punct(c))
    }
    fn expect_punct(&mut self, c: u8) -> Parsed<()> {
        if self.is_punct(c) {
            self.at += 1;
            Ok(())
        } else {
            Err(Unsupported)
        }
    }
    fn ident(&mut self) -> Parsed<&'a str> {
        match self.peek() {
            Some(Token::Ident(name)) => {
                self.at += 1;
                Ok(name)
            }
            _ => Err(Unsupported),
        }
    }

    /// An expression up to the next `,` or `)` (or the end).
    fn expression(&mut self) -> Parsed<TextExpr<'a>> {
        let mut nodes = Vec::new();
        self.additive(&mut nodes, 0)?;
        match self.peek() {
            None | Some(Token::Punct(b',' | b')')) => Ok(TextExpr { nodes }),
            _ => Err(Unsupported),
        }
    }

    fn push(nodes: &mut Vec<TextNode<'a>>, node: TextNode<'a>) -> usize {
        nodes.push(node);
        nodes.len() - 1
    }

    fn additive(&mut self, nodes: &mut Vec<TextNode<'a>>, depth: usize) -> Parsed<usize> {
        let mut left = self.multiplicative(nodes, depth)?;
        loop {
            let op = match self.peek() {
                Some(Token::Punct(b'+')) => BinaryOp::Add,
                Some(Token::Punct(b'-')) => BinaryOp::Sub,
                _ => return Ok(left),
            };
            self.at += 1;
            let right = self.multiplicative(nodes, depth)?;
            left = Self::push(nodes, TextNode::Binary(op, left, right));
        }
    }

    fn multiplicative(&mut self, nodes: &mut Vec<TextNode<'a>>, depth: usize) -> Parsed<usize> {
        let mut left = self.unary(nodes, depth)?;
        // Divisions nest to the left and are lowered recursively: count them as depth.
        let mut divisions = 0;
        loop {
            let op = match self.peek() {
                Some(Token::Punct(b'*')) => BinaryOp::Mul,
                Some(Token::Punct(b'/')) => BinaryOp::Div,
                _ => return Ok(left),
            };
            if op == BinaryOp::Div {
                divisions += 1;
                if depth + divisions > MAX_DEPTH {
                    return Err(Unsupported);
                }
            }
            self.at += 1;
            let right = self.unary(nodes, depth)?;
            left = Self::push(nodes, TextNode::Binary(op, left, right));
        }
    }

    fn unary(&mut self, nodes: &mut Vec<TextNode<'a>>, depth: usize) -> Parsed<usize> {
        if depth > MAX_DEPTH {
            return Err(Unsupported);
        }
        if self.is_punct(b'-') {
            self.at += 1;
            let operand = self.unary(nodes, depth + 1)?;
            return Ok(Self::push(nodes, TextNode::Neg(operand)));
        }
        let mut e = self.primary(nodes, depth)?;
        // Method calls nest their receiver: each one is a level.
        let mut calls = 0;
        while self.is_punct(b'.') {
            self.at += 1;
            let name = self.ident()?;
            if !self.is_punct(b'(') {
                return Err(Unsupported); // a field access
            }
            calls += 1;
            if depth + calls > MAX_DEPTH {
                return Err(Unsupported);
            }
            let args = self.arguments(nodes, depth + calls)?;
            e = Self::push(
                nodes,
                TextNode::Method {
                    name,
                    receiver: e,
                    args,
                },
            );
        }
        Ok(e)
    }

    /// After an item of a parenthesized list: a `,` (consumed) or the closing `)` (left for the
    /// caller).
    fn list_separator(&mut self) -> Parsed<()> {
        if self.is_punct(b',') {
            self.at += 1;
            Ok(())
        } else if self.is_punct(b')') {
            Ok(())
        } else {
            Err(Unsupported)
        }
    }

    /// `( expr, … )` with an optional trailing comma.
    fn arguments(&mut self, nodes: &mut Vec<TextNode<'a>>, depth: usize) -> Parsed<Vec<usize>> {
        self.expect_punct(b'(')?;
        let mut args = Vec::new();
        while !self.is_punct(b')') {
            args.push(self.additive(nodes, depth + 1)?);
            self.list_separator()?;
        }
        self.at += 1;
        Ok(args)
    }

    fn primary(&mut self, nodes: &mut Vec<TextNode<'a>>, depth: usize) -> Parsed<usize> {
        match self.peek() {
            Some(Token::Number {
                digits,
                plain_integer,
            }) => {
                self.at += 1;
                let value = Rational::from_decimal(digits).ok_or(Unsupported)?;
                let integer = if plain_integer {
                    Some(digits.parse::<i128>().map_err(|_| Unsupported)?)
                } else {
                    None
                };
                Ok(Self::push(nodes, TextNode::Number { value, integer }))
            }
            Some(Token::Punct(b'(')) => {
                self.at += 1;
                let inner = self.additive(nodes, depth + 1)?;
                self.expect_punct(b')')?;
                Ok(Self::push(nodes, TextNode::Paren(inner)))
            }
            Some(Token::Ident(first)) => {
                self.at += 1;
                if self.peek() == Some(Token::PathSeparator) {
                    let mut path = first.to_string();
                    while self.peek() == Some(Token::PathSeparator) {
                        self.at += 1;
                        path.push_str("::");
                        path.push_str(self.ident()?);
                    }
                    if PI_PATHS.contains(&path.as_str()) && !self.is_punct(b'(') {
                        return Ok(Self::push(nodes, TextNode::Pi));
                    }
                    return Err(Unsupported);
                }
                if self.is_punct(b'(') {
                    let args = self.arguments(nodes, depth + 1)?;
                    return Ok(Self::push(nodes, TextNode::Call { name: first, args }));
                }
                Ok(Self::push(nodes, TextNode::Name(first)))
            }
            _ => Err(Unsupported),
        }
    }

    /// `( name, … )` with an optional trailing comma.
    fn name_list(&mut self) -> Parsed<Vec<Ident>> {
        self.expect_punct(b'(')?;
        let mut names = Vec::new();
        while !self.is_punct(b')') {
            names.push(ident(self.ident()?));
            self.list_separator()?;
        }
        self.at += 1;
        Ok(names)
    }

    /// `name = expr, …` up to the closing parenthesis (consumed).
    fn assignments(&mut self) -> Parsed<Vec<Assignment<TextExpr<'a>>>> {
        let mut out = Vec::new();
        while !self.is_punct(b')') {
            let name = ident(self.ident()?);
            self.expect_punct(b'=')?;
            let value = self.expression()?;
            out.push(Assignment { name, value });
            self.list_separator()?;
        }
        self.at += 1;
        Ok(out)
    }

    fn spec(&mut self) -> Parsed<ModelSpec<TextExpr<'a>>> {
        let mut spec = ModelSpec::default();
        let mut seen: Vec<&str> = Vec::new();
        while self.peek().is_some() {
            let key = self.ident()?;
            let repeatable = key == kw::FORCE || key == kw::GENERALIZED_FORCE;
            if !repeatable && seen.contains(&key) {
                return Err(Unsupported);
            }
            seen.push(key);
            match key {
                kw::COORDINATES => {
                    let names = self.name_list()?;
                    if names.is_empty() {
                        return Err(Unsupported);
                    }
                    spec.coordinates = Some((ident(key), names));
                }
                kw::INPUTS => spec.inputs = self.name_list()?,
                kw::KINETIC | kw::POTENTIAL | kw::DISSIPATION => {
                    self.expect_punct(b'=')?;
                    let value = Some(self.expression()?);
                    match key {
                        kw::KINETIC => spec.kinetic = value,
                        kw::POTENTIAL => spec.potential = value,
                        _ => spec.dissipation = value,
                    }
                }
                kw::FORCE => {
                    self.expect_punct(b'(')?;
                    let force = self.expression()?;
                    self.expect_punct(b',')?;
                    if self.ident()? != kw::ALONG {
                        return Err(Unsupported);
                    }
                    self.expect_punct(b'=')?;
                    let along = self.expression()?;
                    if self.is_punct(b',') {
                        self.at += 1;
                    }
                    self.expect_punct(b')')?;
                    spec.forces.push(ForceSpec { force, along });
                }
                kw::GENERALIZED_FORCE => {
                    self.expect_punct(b'(')?;
                    let list = self.assignments()?;
                    spec.generalized_forces.extend(list);
                }
                kw::EQUILIBRIUM => {
                    self.expect_punct(b'(')?;
                    let solve = self.peek() == Some(Token::Ident(kw::SOLVE))
                        && self.peek_at(1) == Some(Token::Punct(b'('));
                    spec.equilibrium = Some(if solve {
                        self.at += 2;
                        let guesses = self.assignments()?;
                        self.expect_punct(b')')?;
                        EquilibriumSpec::Solve(guesses)
                    } else {
                        EquilibriumSpec::Given(self.assignments()?)
                    });
                }
                _ => return Err(Unsupported),
            }
            match self.peek() {
                None => break,
                Some(Token::Punct(b',')) => self.at += 1,
                _ => return Err(Unsupported),
            }
        }
        Ok(spec)
    }
}

fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// Reads `attribute` into a spec, or `None` when it is not in the subset read here.
pub fn parse(attribute: &str) -> Option<ModelSpec<TextExpr<'_>>> {
    let tokens = tokenize(attribute)?;
    let mut parser = Parser { tokens, at: 0 };
    parser.spec().ok()
}

/// The derivation of the model, or `None` when the text is not in the subset read here or
/// anything about it is wrong (the general path then says what).
pub fn derive(attribute: &str, parameters: &[String]) -> Option<Derivation> {
    let spec = parse(attribute)?;
    let mut idents = Vec::with_capacity(parameters.len());
    for p in parameters {
        // A name here is exactly one identifier of the tokenizer (no keyword, no spaces).
        if !matches!(tokenize(p).as_deref(), Some([Token::Ident(name)]) if name == p) {
            return None;
        }
        idents.push(ident(p));
    }
    // A panic would be a bug; the general path reports it as an error instead of unwinding
    // into the caller.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        Derivation::new(&spec, &idents).ok()
    }))
    .ok()
    .flatten()
}

impl Lower for TextExpr<'_> {
    fn lower_into(&self, arena: &mut Arena, scope: &Scope, errors: &mut Vec<LowerError>) -> ExprId {
        let Some(root) = self.nodes.len().checked_sub(1) else {
            return fail(arena, errors);
        };
        let mut lowering = Lowering {
            nodes: &self.nodes,
            arena,
            scope,
            failed: false,
        };
        let e = lowering.inner(root, 0);
        if lowering.failed || lowering.arena.is_undefined(e) {
            return fail(lowering.arena, errors);
        }
        e
    }
}

/// Marks the lowering as failed: the derivation then returns an error and the caller takes the
/// general path.
fn fail(arena: &mut Arena, errors: &mut Vec<LowerError>) -> ExprId {
    errors.push(LowerError::at(
        Span::call_site(),
        "left to the general parser",
    ));
    arena.undefined()
}

/// The lowering of one [`TextExpr`]: `lower.rs`'s `lower_node` case by case, in its order.
struct Lowering<'n, 'a, 's> {
    nodes: &'n [TextNode<'n>],
    arena: &'a mut Arena,
    scope: &'s Scope<'s>,
    failed: bool,
}

impl Lowering<'_, '_, '_> {
    fn undefined(&mut self) -> ExprId {
        self.failed = true;
        self.arena.undefined()
    }

    fn strip_parens(&self, mut k: usize) -> usize {
        while let TextNode::Paren(inner) = self.nodes[k] {
            k = inner;
        }
        k
    }

    fn inner(&mut self, k: usize, depth: usize) -> ExprId {
        if depth > 2 * MAX_DEPTH || self.failed {
            return self.undefined();
        }
        let nodes = self.nodes;
        match &nodes[k] {
            TextNode::Number { value, .. } => self.arena.number(*value),
            TextNode::Paren(inner) => self.inner(*inner, depth + 1),
            TextNode::Pi => self.arena.pi(),
            TextNode::Name(name) => self.name(name),
            TextNode::Neg(operand) => {
                if let TextNode::Number { value, .. } = self.nodes[*operand] {
                    return self.arena.number(-value);
                }
                let x = self.inner(*operand, depth + 1);
                self.arena.neg(x)
            }
            TextNode::Binary(BinaryOp::Add | BinaryOp::Sub, ..) => {
                let mut terms = Vec::new();
                let mut current = k;
                while let TextNode::Binary(op, left, right) = self.nodes[self.strip_parens(current)]
                {
                    let negate = match op {
                        BinaryOp::Add => false,
                        BinaryOp::Sub => true,
                        _ => break,
                    };
                    terms.push((negate, right));
                    current = left;
                }
                terms.push((false, current));
                let mut lowered = Vec::with_capacity(terms.len());
                for (negate, t) in terms.into_iter().rev() {
                    let x = self.inner(t, depth + 1);
                    lowered.push(if negate { self.arena.neg(x) } else { x });
                }
                self.arena.add(&lowered)
            }
            TextNode::Binary(BinaryOp::Mul, ..) => {
                let mut factors = Vec::new();
                let mut current = k;
                while let TextNode::Binary(BinaryOp::Mul, left, right) =
                    self.nodes[self.strip_parens(current)]
                {
                    factors.push(right);
                    current = left;
                }
                factors.push(current);
                let mut lowered = Vec::with_capacity(factors.len());
                for f in factors.into_iter().rev() {
                    lowered.push(self.inner(f, depth + 1));
                }
                self.arena.mul(&lowered)
            }
            TextNode::Binary(BinaryOp::Div, left, right) => {
                let (left, right) = (*left, *right);
                let l = self.inner(left, depth + 1);
                let r = self.inner(right, depth + 1);
                if self.arena.is_zero(r) {
                    return self.undefined();
                }
                let out = self.arena.div(l, r);
                if self.arena.is_undefined(out) {
                    return self.undefined();
                }
                out
            }
            TextNode::Method {
                name,
                receiver,
                args,
            } => {
                let x = self.inner(*receiver, depth + 1);
                self.function(name, x, args, depth)
            }
            TextNode::Call { name, args } => {
                if *name == "dot" {
                    return self.dot(args);
                }
                let Some((&first, rest)) = args.split_first() else {
                    return self.undefined();
                };
                let x = self.inner(first, depth + 1);
                self.function(name, x, rest, depth)
            }
        }
    }

    fn name(&mut self, text: &str) -> ExprId {
        if text == "PI" {
            return self.arena.pi();
        }
        let Some(name) = self.scope.names.get(text) else {
            return self.undefined();
        };
        let allowed = match name.kind {
            NameKind::Input => self.scope.inputs,
            NameKind::Time => self.scope.time,
            NameKind::Coordinate { .. } => self.scope.coordinates,
            NameKind::Parameter => true,
        };
        if allowed { name.expr } else { self.undefined() }
    }

    fn dot(&mut self, args: &[usize]) -> ExprId {
        let [arg] = args else {
            return self.undefined();
        };
        let TextNode::Name(text) = &self.nodes[*arg] else {
            return self.undefined();
        };
        match self.scope.names.get(*text).map(|n| n.kind) {
            Some(NameKind::Coordinate { velocity })
                if self.scope.velocities && self.scope.coordinates =>
            {
                velocity
            }
            _ => self.undefined(),
        }
    }

    /// `powi`'s exponent: an integer literal, possibly negated or parenthesized.
    fn integer_literal(&self, k: usize) -> Option<i128> {
        match &self.nodes[k] {
            TextNode::Number { integer, .. } => *integer,
            TextNode::Neg(inner) => self.integer_literal(*inner).and_then(i128::checked_neg),
            TextNode::Paren(inner) => self.integer_literal(*inner),
            _ => None,
        }
    }

    fn function(&mut self, name: &str, x: ExprId, args: &[usize], depth: usize) -> ExprId {
        if let Some((f, _)) = Func::USER.iter().find(|(_, n)| *n == name) {
            if !args.is_empty() {
                return self.undefined();
            }
            let out = self.arena.func(*f, x);
            if self.arena.is_undefined(out) {
                return self.undefined();
            }
            return out;
        }
        match (name, args) {
            ("sqrt", []) => self.arena.sqrt(x),
            ("powi", [n]) => match self.integer_literal(*n) {
                Some(k) => {
                    let out = self.arena.powi(x, k);
                    if self.arena.is_undefined(out) {
                        return self.undefined();
                    }
                    out
                }
                None => self.undefined(),
            },
            ("powf", [y]) => {
                let y = self.inner(*y, depth + 1);
                let out = self.arena.pow(x, y);
                if self.arena.is_undefined(out) {
                    return self.undefined();
                }
                out
            }
            _ => self.undefined(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_keys_and_the_language() {
        let spec = parse(
            "coordinates(x, th,), inputs(u), kinetic = m / 2.0 * dot(x).powi(2) + 1.5e-3 * dot(th).powi(2), \
             potential = k / 2.0 * (x - th).powi(2) - m * g * th.cos(), dissipation = c * sin(x), \
             force(u, along = x), generalized_force(th = -2f64 * u), equilibrium(x = 0.0, th = std::f64::consts::PI)",
        )
        .unwrap_or_else(|| panic!("in the subset"));
        assert_eq!(spec.coordinates.map(|(_, c)| c.len()), Some(2));
        assert_eq!(spec.inputs.len(), 1);
        assert_eq!(spec.forces.len(), 1);
        assert_eq!(spec.generalized_forces.len(), 1);
        assert!(matches!(spec.equilibrium, Some(EquilibriumSpec::Given(ref v)) if v.len() == 2));
        assert!(
            parse("coordinates(x), kinetic = dot(x).powi(2), equilibrium(solve(x = 1.0))")
                .is_some_and(|s| matches!(s.equilibrium, Some(EquilibriumSpec::Solve(_))))
        );
    }

    #[test]
    fn leaves_everything_else_to_the_general_parser() {
        for text in [
            "coordinates(x), kinetic = dot(x) % 2.0",
            "coordinates(x), kinetic = dot(x) // a comment",
            "coordinates(x), kinetic = 1_000.0 * dot(x)",
            "coordinates(x), kinetic = 2. * dot(x)",
            "coordinates(x), kinetic = 2i32 * dot(x)",
            "coordinates(x), kinetic = dot(x).abs",
            "coordinates(x), kinetic = self.m * dot(x)",
            "coordinates(x), kinetic = dot(x), crate = \"::eom\"",
            "coordinates(x), kinetic = dot(x), kinetic = dot(x)",
            "coordinates(x), kinetic = dot(x) ==",
            "coordinates(x), kinetic = (((dot(x)))",
            "coordinates(x), kinetic = dot(x), unknown = 1.0",
            "coordinates(), kinetic = dot(x)",
            "coordinates(x), kinetic = x::<f64>",
            "coordinates(x), kinetic = dot(x) / 0.0",
            "coordinates(x), kinetic = dot(x), potential = dot(x)",
            "coordinates(x), kinetic = θ",
        ] {
            assert!(derive(text, &["m".to_string()]).is_none(), "{text}");
        }
        let deep = format!(
            "coordinates(x), kinetic = {}dot(x){}",
            "(".repeat(MAX_DEPTH + 5),
            ")".repeat(MAX_DEPTH + 5)
        );
        assert!(derive(&deep, &[]).is_none());
    }
}
