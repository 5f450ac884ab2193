//! The runtime entry point's own reader of the attribute text: a producer of the model tree
//! straight from the string, without the token trees and syntax trees of `syn` (whose general
//! parser costs more than deriving a small model).
//!
//! It reads a subset of what `syn` reads, and builds exactly the tree the reader of tokens
//! ([`ModelSpec`](crate::symbolic::ModelSpec)) builds for it — the same nodes in the same
//! order — so that the one key stage and the one lowering make the same arena, ids and
//! matrices of it.
//! Anything else returns `None` and the caller takes the general path, which reports errors at
//! their tokens: comments, string literals, literal forms other than `12`, `1.5`, `2.5e-3`
//! (with an optional `f64` suffix), keywords, operators other than `+ - * / =`, and nesting
//! deeper than [`MAX_DEPTH`]. Any problem the key stage or the derivation finds in what it read
//! is left to the general path too. Because nesting is bounded, this path runs on the caller's
//! thread (the general path needs a thread with a large stack).

use super::keys;
use super::keyword::is_rust_keyword;
use super::spot::Spot;
use super::tree::{Item, List, Node, NodeId, NumberKind, Operator, Path, Tree};
use crate::symbolic::derive::Derivation;

/// The deepest nesting (of parentheses, brackets, unary minus, calls, divisions) read here;
/// deeper input takes the general path.
pub const MAX_DEPTH: usize = 96;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind<'a> {
    Ident(&'a str),
    /// A number literal: its digits and suffix (without the `_` before it).
    Number {
        digits: &'a str,
        suffix: &'a str,
        kind: NumberKind,
    },
    Punct(u8),
    /// `::`.
    PathSeparator,
}

#[derive(Clone, Copy, Debug)]
struct Token<'a> {
    kind: Kind<'a>,
    start: u32,
    end: u32,
}

fn tokenize(text: &str) -> Option<Vec<Token<'_>>> {
    // Offsets are `u32`.
    u32::try_from(text.len()).ok()?;
    let bytes = text.as_bytes();
    let mut tokens = Vec::with_capacity(text.len() / 3);
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        let start = i;
        let kind = if c.is_ascii_whitespace() {
            i += 1;
            continue;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            let word = &text[start..i];
            // Rust's keywords, and the weak ones `syn` may read otherwise than as names.
            if is_rust_keyword(word) || matches!(word, "gen" | "union") {
                return None;
            }
            Kind::Ident(word)
        } else if c.is_ascii_digit() {
            let (kind, end) = number(text, start)?;
            i = end;
            kind
        } else if c == b':' {
            if bytes.get(i + 1) != Some(&b':') {
                return None;
            }
            i += 2;
            Kind::PathSeparator
        } else if b"+-*/(),=.[]".contains(&c) {
            // `//` and `/*` open comments, `==` and `..` are other operators.
            let next = bytes.get(i + 1).copied();
            if (c == b'/' && matches!(next, Some(b'/' | b'*')))
                || (c == b'=' && next == Some(b'='))
                || (c == b'.' && next == Some(b'.'))
            {
                return None;
            }
            i += 1;
            Kind::Punct(c)
        } else {
            return None;
        };
        tokens.push(Token {
            kind,
            start: start as u32,
            end: i as u32,
        });
    }
    Some(tokens)
}

/// The number literal at `start`: its token and where it ends. Forms `syn` would spell
/// otherwise (`1E3`, `1e+3`, `012`, `1_000`) are left to it.
fn number(text: &str, start: usize) -> Option<(Kind<'_>, usize)> {
    let bytes = text.as_bytes();
    let mut i = start;
    while i < bytes.len() && bytes[i].is_ascii_digit() {
        i += 1;
    }
    let mut kind = NumberKind::Integer;
    if i + 1 < bytes.len() && bytes[i] == b'.' && bytes[i + 1].is_ascii_digit() {
        kind = NumberKind::Float;
        i += 1;
        while i < bytes.len() && bytes[i].is_ascii_digit() {
            i += 1;
        }
    }
    if i < bytes.len() && bytes[i] == b'e' {
        let mut j = i + 1;
        // `syn` writes `1e+3` as `1e3`: left to it.
        if j < bytes.len() && bytes[j] == b'-' {
            j += 1;
        }
        if j < bytes.len() && bytes[j].is_ascii_digit() {
            kind = NumberKind::Float;
            i = j;
            while i < bytes.len() && bytes[i].is_ascii_digit() {
                i += 1;
            }
        } else {
            return None;
        }
    }
    let digits = &text[start..i];
    if kind == NumberKind::Integer && digits.len() > 1 && digits.starts_with('0') {
        return None;
    }
    // An optional `f64` / `_f64` suffix; any other letter, `_` or `.` right after the digits
    // (`2.`, `2.x`, `1_000`, `2i32`, `1E3`) is left to the general path.
    let rest = &text[i..];
    let (skip, suffix) = if rest.starts_with("_f64") {
        (4, &rest[1..4])
    } else if rest.starts_with("f64") {
        (3, &rest[..3])
    } else {
        (0, "")
    };
    i += skip;
    if i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_' || bytes[i] == b'.')
    {
        return None;
    }
    Some((
        Kind::Number {
            digits,
            suffix,
            kind,
        },
        i,
    ))
}

/// A model tree read from text, with the byte range each node was read from.
///
/// The ranges locate a problem in the text; the fast path reports none (it leaves every
/// problem to the general path, which reports it at its tokens), so outside the tests that
/// check the reader they are recorded but not read.
#[derive(Clone, Debug)]
pub(crate) struct TextModel<'a> {
    #[cfg_attr(not(test), allow(dead_code))]
    text: &'a str,
    tree: Tree<'a>,
    #[cfg_attr(not(test), allow(dead_code))]
    ranges: Vec<(u32, u32)>,
}

impl<'a> TextModel<'a> {
    /// The tree.
    pub(crate) fn tree(&self) -> &Tree<'a> {
        &self.tree
    }

    /// The text a spot points at: a node's source text (the whole node for any of its parts);
    /// empty for spots outside the tree (this reader reads no malformed item).
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn text_at(&self, spot: Spot) -> &'a str {
        match spot {
            Spot::Node(node, _) => {
                let (start, end) = self.ranges[node.index()];
                &self.text[start as usize..end as usize]
            }
            _ => "",
        }
    }
}

/// The reason to leave this path (the general one reports what is wrong).
struct Unsupported;

type Parsed<T> = Result<T, Unsupported>;

struct Reader<'a> {
    tokens: Vec<Token<'a>>,
    at: usize,
    tree: Tree<'a>,
    ranges: Vec<(u32, u32)>,
    /// The argument lists being read, innermost last.
    scratch: Vec<NodeId>,
}

impl<'a> Reader<'a> {
    fn peek(&self) -> Option<Kind<'a>> {
        self.tokens.get(self.at).map(|t| t.kind)
    }
    fn peek_at(&self, k: usize) -> Option<Kind<'a>> {
        self.tokens.get(self.at + k).map(|t| t.kind)
    }
    fn is_punct(&self, c: u8) -> bool {
        self.peek() == Some(Kind::Punct(c))
    }
    /// Where the next token starts.
    fn start(&self) -> u32 {
        self.tokens.get(self.at).map_or(0, |t| t.start)
    }
    /// Where the last token read ends.
    fn end(&self) -> u32 {
        self.at
            .checked_sub(1)
            .and_then(|k| self.tokens.get(k))
            .map_or(0, |t| t.end)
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
            Some(Kind::Ident(name)) => {
                self.at += 1;
                Ok(name)
            }
            _ => Err(Unsupported),
        }
    }

    /// Adds `node`, read from `start` to the last token read.
    fn push(&mut self, node: Node, start: u32) -> NodeId {
        self.ranges.push((start, self.end()));
        self.tree.push(node)
    }

    /// The items of the attribute.
    fn attribute(&mut self) -> Parsed<()> {
        while self.peek().is_some() {
            let node = self.argument(0)?;
            self.tree.push_item(Item::Entry {
                node,
                trailing: false,
            });
            match self.peek() {
                None => break,
                Some(Kind::Punct(b',')) => {
                    self.at += 1;
                    if self.peek().is_none() {
                        self.tree.set_ends_with_comma();
                    }
                }
                _ => return Err(Unsupported),
            }
        }
        Ok(())
    }

    /// An element of a comma-separated list: `name = expr` or `expr`.
    fn argument(&mut self, depth: usize) -> Parsed<NodeId> {
        if let (Some(Kind::Ident(name)), Some(Kind::Punct(b'='))) = (self.peek(), self.peek_at(1)) {
            let start = self.start();
            self.at += 1;
            let target = self.name(name, start);
            self.at += 1;
            let value = self.additive(depth)?;
            return Ok(self.push(Node::Assign { target, value }, start));
        }
        self.additive(depth)
    }

    fn name(&mut self, text: &'a str, start: u32) -> NodeId {
        self.ranges.push((start, self.end()));
        self.tree.name(text)
    }

    fn additive(&mut self, depth: usize) -> Parsed<NodeId> {
        let start = self.start();
        let mut left = self.multiplicative(depth)?;
        loop {
            let operator = match self.peek() {
                Some(Kind::Punct(b'+')) => Operator::Add,
                Some(Kind::Punct(b'-')) => Operator::Sub,
                _ => return Ok(left),
            };
            self.at += 1;
            let right = self.multiplicative(depth)?;
            left = self.push(
                Node::Binary {
                    operator,
                    left,
                    right,
                },
                start,
            );
        }
    }

    fn multiplicative(&mut self, depth: usize) -> Parsed<NodeId> {
        let start = self.start();
        let mut left = self.unary(depth)?;
        // Divisions nest to the left and are lowered recursively: count them as depth.
        let mut divisions = 0;
        loop {
            let operator = match self.peek() {
                Some(Kind::Punct(b'*')) => Operator::Mul,
                Some(Kind::Punct(b'/')) => Operator::Div,
                _ => return Ok(left),
            };
            if operator == Operator::Div {
                divisions += 1;
                if depth + divisions > MAX_DEPTH {
                    return Err(Unsupported);
                }
            }
            self.at += 1;
            let right = self.unary(depth)?;
            left = self.push(
                Node::Binary {
                    operator,
                    left,
                    right,
                },
                start,
            );
        }
    }

    fn unary(&mut self, depth: usize) -> Parsed<NodeId> {
        if depth > MAX_DEPTH {
            return Err(Unsupported);
        }
        let start = self.start();
        if self.is_punct(b'-') {
            self.at += 1;
            let operand = self.unary(depth + 1)?;
            return Ok(self.push(Node::Neg(operand), start));
        }
        let mut e = self.primary(depth)?;
        // Method calls nest their receiver: each one is a level.
        let mut calls = 0;
        while self.is_punct(b'.') {
            self.at += 1;
            let method = self.ident()?;
            if !self.is_punct(b'(') {
                return Err(Unsupported); // a field access
            }
            calls += 1;
            if depth + calls > MAX_DEPTH {
                return Err(Unsupported);
            }
            let method = self.tree.string(method);
            let (arguments, _) = self.arguments(depth + calls)?;
            e = self.push(
                Node::Method {
                    receiver: e,
                    method,
                    arguments,
                    turbofish: false,
                },
                start,
            );
        }
        Ok(e)
    }

    /// The elements of a list up to `close` (consumed), its opening delimiter read, with an
    /// optional trailing comma: arguments (`name = expr` or `expr`) or expressions, at `depth`;
    /// `scratch[from..]` holds the elements read before. Also returns whether a comma followed
    /// the last element.
    fn elements(
        &mut self,
        close: u8,
        depth: usize,
        arguments: bool,
        from: usize,
    ) -> Parsed<(List, bool)> {
        let mut trailing_comma = from < self.scratch.len();
        while !self.is_punct(close) {
            let element = if arguments {
                self.argument(depth)?
            } else {
                self.additive(depth)?
            };
            self.scratch.push(element);
            trailing_comma = self.is_punct(b',');
            if trailing_comma {
                self.at += 1;
            } else if !self.is_punct(close) {
                return Err(Unsupported);
            }
        }
        self.at += 1;
        Ok((self.tree.list_from(&mut self.scratch, from), trailing_comma))
    }

    /// `( arguments )` at `depth`.
    fn arguments(&mut self, depth: usize) -> Parsed<(List, bool)> {
        self.expect_punct(b'(')?;
        let from = self.scratch.len();
        self.elements(b')', depth + 1, true, from)
    }

    fn primary(&mut self, depth: usize) -> Parsed<NodeId> {
        let start = self.start();
        match self.peek() {
            Some(Kind::Number {
                digits,
                suffix,
                kind,
            }) => {
                self.at += 1;
                self.ranges.push((start, self.end()));
                Ok(self.tree.number(digits, suffix, kind))
            }
            Some(Kind::Punct(b'(')) => {
                // `(x)`, or a tuple: `()`, `(x,)`, `(x, y)`.
                self.at += 1;
                let from = self.scratch.len();
                if !self.is_punct(b')') {
                    let first = self.additive(depth + 1)?;
                    if self.is_punct(b')') {
                        self.at += 1;
                        return Ok(self.push(Node::Paren(first), start));
                    }
                    self.expect_punct(b',')?;
                    self.scratch.push(first);
                }
                let (elements, _) = self.elements(b')', depth + 1, false, from)?;
                Ok(self.push(Node::Tuple(elements), start))
            }
            Some(Kind::Punct(b'[')) => {
                self.at += 1;
                let from = self.scratch.len();
                let (elements, _) = self.elements(b']', depth + 1, false, from)?;
                Ok(self.push(Node::Array(elements), start))
            }
            Some(Kind::Ident(first)) => {
                self.at += 1;
                let callee = if self.peek() == Some(Kind::PathSeparator) {
                    self.path(first, start)?
                } else {
                    self.name(first, start)
                };
                if !self.is_punct(b'(') {
                    return Ok(callee);
                }
                let (arguments, trailing_comma) = self.arguments(depth + 1)?;
                Ok(self.push(
                    Node::Call {
                        callee,
                        arguments,
                        trailing_comma,
                    },
                    start,
                ))
            }
            _ => Err(Unsupported),
        }
    }

    /// `first::second::…`, `first` read.
    fn path(&mut self, first: &'a str, start: u32) -> Parsed<NodeId> {
        let mut joined = first.to_string();
        let mut display = first.to_string();
        let mut segments = 1;
        while self.peek() == Some(Kind::PathSeparator) {
            self.at += 1;
            let segment = self.ident()?;
            joined.push_str("::");
            joined.push_str(segment);
            display.push_str(" :: ");
            display.push_str(segment);
            segments += 1;
        }
        let joined = self.tree.string(joined);
        let display = self.tree.string(display);
        Ok(self.push(
            Node::Path(Path {
                joined,
                display,
                segments,
                leading_colon: false,
                generic_arguments: false,
                qualified: false,
            }),
            start,
        ))
    }
}

/// Reads `attribute` into a model tree, or `None` when it is not in the subset read here.
pub(crate) fn read(attribute: &str) -> Option<TextModel<'_>> {
    let tokens = tokenize(attribute)?;
    let mut reader = Reader {
        tree: Tree::with_capacity(tokens.len()),
        ranges: Vec::with_capacity(tokens.len()),
        tokens,
        at: 0,
        scratch: Vec::new(),
    };
    reader.attribute().ok()?;
    Some(TextModel {
        text: attribute,
        tree: reader.tree,
        ranges: reader.ranges,
    })
}

/// The derivation of the model, or `None` when the text is not in the subset read here or
/// anything about it is wrong (the general path then says what).
pub fn derive(attribute: &str, parameters: &[String]) -> Option<Derivation> {
    let model = read(attribute)?;
    let (keys, problems) = keys::read(model.tree());
    if !problems.is_empty() {
        return None;
    }
    for p in parameters {
        // A name here is exactly one identifier of the tokenizer (no keyword, no spaces).
        if !matches!(tokenize(p).as_deref(), Some([Token { kind: Kind::Ident(name), .. }]) if name == p)
        {
            return None;
        }
    }
    // A panic would be a bug; the general path reports it as an error instead of unwinding
    // into the caller.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        Derivation::from_tree(model.tree(), &keys, parameters).ok()
    }))
    .ok()
    .flatten()
}
