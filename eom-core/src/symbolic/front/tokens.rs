//! The reader of tokens: `syn` reads the attribute (the macro's tokens, or the runtime text
//! parsed into tokens) as the comma-separated list of expressions it is, and each expression
//! becomes nodes of the model tree. The syntax trees are kept beside the tree: a problem found
//! at a node is reported at the very tokens the user wrote there, so that a compile error
//! points at the user's token.

use super::keys::{self, Keys};
use super::spot::{Diagnostic, Part, Spot};
use super::tree::{Construct, Item, LiteralKind, Node, NodeId, NumberKind, Operator, Path, Tree};
use proc_macro2::{Ident, Span, TokenStream, TokenTree};
use quote::ToTokens;
use syn::ext::IdentExt;
use syn::parse::discouraged::Speculative;
use syn::parse::{Parse, ParseStream, Parser};
use syn::{BinOp, Expr, Lit, Token, UnOp};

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
        tokens.extend([TokenTree::Ident(Ident::new("x", span))]);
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

/// A parsed `#[lagrangian(...)]` attribute: its model tree, its keys, and the tokens each node
/// was read from.
#[derive(Debug, Clone)]
pub struct ModelSpec {
    tree: Tree<'static>,
    keys: Keys,
    source: TokenSource,
    /// `crate = "path"`.
    pub crate_path: Option<syn::Path>,
}

impl ModelSpec {
    /// Parses the attribute's tokens, returning the spec (as much as could be read) and every
    /// error found.
    pub fn parse(tokens: TokenStream) -> (ModelSpec, Vec<LowerError>) {
        let mut reader = Reader::default();
        let parser = |input: ParseStream| -> syn::Result<()> {
            while !input.is_empty() {
                reader.item(input);
                if input.is_empty() {
                    break;
                }
                let comma: Token![,] = input.parse()?;
                if let Some(item) = reader.source.items.last_mut() {
                    item.comma = Some(comma.span);
                }
                if input.is_empty() {
                    reader.tree.set_ends_with_comma();
                }
            }
            Ok(())
        };
        // Every item is read up to its comma, so the list itself does not fail to parse; what
        // `syn` would still say is reported after the rest.
        let read = parser.parse2(tokens);
        let (mut keys, diagnostics) = keys::read(&reader.tree);
        let mut errors = reader.source.errors(&reader.tree, &diagnostics, &[]);
        if let Err(e) = read {
            errors.push(LowerError::at(e.span(), e.to_string()));
        }
        let crate_path = keys.crate_path.take();
        let spec = ModelSpec {
            tree: reader.tree,
            keys,
            source: reader.source,
            crate_path,
        };
        (spec, errors)
    }

    /// The model tree.
    pub(crate) fn tree(&self) -> &Tree<'static> {
        &self.tree
    }

    /// The keys.
    pub(crate) fn keys(&self) -> &Keys {
        &self.keys
    }

    /// The problems `diagnostics` (found in this spec, with `parameters` the struct's fields) at
    /// the user's tokens.
    pub(crate) fn errors(
        &self,
        diagnostics: &[Diagnostic],
        parameters: &[Ident],
    ) -> Vec<LowerError> {
        self.source.errors(&self.tree, diagnostics, parameters)
    }
}

/// One expression read by `syn`, as a tree with its tokens (for [`lower`](crate::symbolic::lower::lower)).
pub(crate) fn expression(expr: &Expr) -> (Tree<'static>, NodeId, TokenSource) {
    let mut reader = Reader::default();
    let root = reader.expr(expr);
    reader.source.roots.push((root, Root::Expr(expr.clone())));
    (reader.tree, root, reader.source)
}

/// A syntax tree the model tree's nodes were read from.
#[derive(Debug, Clone)]
#[allow(
    clippy::large_enum_variant,
    reason = "one per item; the runtime's span locations (`span-locations`) make `Expr` larger"
)]
enum Root {
    /// An item (or a lone expression).
    Expr(Expr),
    /// The first word of a malformed item.
    Ident(Ident),
}

/// What a malformed or followed item left for messages.
#[derive(Debug, Clone, Default)]
struct ItemTokens {
    /// The comma after the item.
    comma: Option<Span>,
    /// The first token after the item's expression, before the comma.
    trailing: Option<Span>,
    /// Where `syn` stopped reading a malformed item.
    syntax: Option<Span>,
    /// The first token a malformed item's error left unread inside brackets (see
    /// [`Item::Malformed`]).
    unread: [Option<Span>; 2],
}

/// The tokens behind a tree: every root's syntax tree, and the items' surroundings.
#[derive(Debug, Clone, Default)]
pub(crate) struct TokenSource {
    /// By root node, in the tree's order.
    roots: Vec<(NodeId, Root)>,
    items: Vec<ItemTokens>,
}

/// Part of a syntax tree.
#[derive(Copy, Clone)]
enum Fragment<'s> {
    Expr(&'s Expr),
    Ident(&'s Ident),
}

impl TokenSource {
    /// `diagnostics` at the tokens they point at (`parameters`: the struct's fields).
    pub(crate) fn errors(
        &self,
        tree: &Tree,
        diagnostics: &[Diagnostic],
        parameters: &[Ident],
    ) -> Vec<LowerError> {
        if diagnostics.is_empty() {
            return Vec::new();
        }
        let parents = tree.parents();
        diagnostics
            .iter()
            .map(|d| {
                let message = d.text(|node| match self.fragment(tree, &parents, node) {
                    Some(Fragment::Expr(e)) => e.to_token_stream().to_string(),
                    Some(Fragment::Ident(i)) => i.to_string(),
                    None => String::new(),
                });
                let error = self.error_at(tree, &parents, d.at, parameters, message);
                if d.syntax {
                    // As a parser reports it: at the first token only.
                    let span = error.tokens.clone().into_iter().next().map(|t| t.span());
                    LowerError::at(span.unwrap_or_else(Span::call_site), error.message)
                } else {
                    error
                }
            })
            .collect()
    }

    fn error_at(
        &self,
        tree: &Tree,
        parents: &[Option<NodeId>],
        at: Spot,
        parameters: &[Ident],
        message: String,
    ) -> LowerError {
        let item = |k: usize| self.items.get(k);
        match at {
            Spot::Attribute => LowerError::at(Span::call_site(), message),
            Spot::Parameter(k) => match parameters.get(k) {
                Some(p) => LowerError::new(p, message),
                None => LowerError::at(Span::call_site(), message),
            },
            Spot::Syntax(k) => at_span(item(k).and_then(|i| i.syntax), message),
            Spot::Unread(k, whole) => {
                at_span(item(k).and_then(|i| i.unread[usize::from(whole)]), message)
            }
            Spot::Trailing(k) => at_span(item(k).and_then(|i| i.trailing), message),
            Spot::AfterItem(k) => at_span(item(k).and_then(|i| i.comma), message),
            Spot::Node(node, part) => match self.fragment(tree, parents, node) {
                Some(fragment) => part_error(fragment, part, message),
                None => {
                    debug_assert!(false, "every node has its tokens");
                    LowerError::at(Span::call_site(), message)
                }
            },
        }
    }

    /// The syntax `node` was read from: down from its root along the tree's parents.
    fn fragment<'s>(
        &'s self,
        tree: &Tree,
        parents: &[Option<NodeId>],
        node: NodeId,
    ) -> Option<Fragment<'s>> {
        let mut path = vec![node];
        while let Some(parent) = parents[path[path.len() - 1].index()] {
            path.push(parent);
        }
        let root = path.pop()?;
        let k = self.roots.binary_search_by_key(&root, |(r, _)| *r).ok()?;
        let mut at = match &self.roots[k].1 {
            Root::Expr(e) => Fragment::Expr(e),
            Root::Ident(i) => Fragment::Ident(i),
        };
        let mut parent = root;
        while let Some(child) = path.pop() {
            at = child_fragment(tree, at, parent, child)?;
            parent = child;
        }
        Some(at)
    }
}

fn at_span(span: Option<Span>, message: String) -> LowerError {
    LowerError::at(span.unwrap_or_else(Span::call_site), message)
}

/// The syntax of `child`, a child of `parent` whose syntax is `at`.
fn child_fragment<'s>(
    tree: &Tree,
    at: Fragment<'s>,
    parent: NodeId,
    child: NodeId,
) -> Option<Fragment<'s>> {
    let Fragment::Expr(e) = at else { return None };
    let position = |list| tree.nodes(list).iter().position(|&c| c == child);
    let e = match (tree.node(parent), e) {
        (Node::Paren(_), Expr::Paren(p)) => &*p.expr,
        (Node::Paren(_), Expr::Group(g)) => &*g.expr,
        (Node::Neg(_) | Node::Unary { .. }, Expr::Unary(u)) => &*u.expr,
        (Node::Binary { left, .. }, Expr::Binary(b)) => {
            if child == left {
                &*b.left
            } else {
                &*b.right
            }
        }
        (Node::Assign { target, .. }, Expr::Assign(a)) => {
            if child == target {
                &*a.left
            } else {
                &*a.right
            }
        }
        (
            Node::Call {
                callee, arguments, ..
            },
            Expr::Call(c),
        ) => {
            if child == callee {
                &*c.func
            } else {
                c.args.iter().nth(position(arguments)?)?
            }
        }
        (
            Node::Method {
                receiver,
                arguments,
                ..
            },
            Expr::MethodCall(m),
        ) => {
            if child == receiver {
                &*m.receiver
            } else {
                m.args.iter().nth(position(arguments)?)?
            }
        }
        (Node::Unsupported { .. }, Expr::Field(f)) => &*f.base,
        (Node::Unsupported { .. }, Expr::Index(i)) => &*i.expr,
        (Node::Unsupported { .. }, Expr::Cast(c)) => &*c.expr,
        (Node::Unsupported { .. }, Expr::Try(t)) => &*t.expr,
        (Node::Array(list), Expr::Array(a)) => a.elems.iter().nth(position(list)?)?,
        (Node::Tuple(list), Expr::Tuple(t)) => t.elems.iter().nth(position(list)?)?,
        _ => return None,
    };
    Some(Fragment::Expr(e))
}

/// The first (or, with `skip = 1`, the second) token of `tokens`, as a syntax error would
/// point at it (a delimited group: its opening delimiter).
fn token_span(tokens: TokenStream, skip: usize) -> Span {
    match tokens.into_iter().nth(skip) {
        Some(TokenTree::Group(g)) => g.span_open(),
        Some(t) => t.span(),
        None => Span::call_site(),
    }
}

/// An error at `part` of the syntax `at`.
fn part_error(at: Fragment, part: Part, message: String) -> LowerError {
    let e = match at {
        Fragment::Ident(i) => {
            return match part {
                Part::FirstToken | Part::AfterFirstChild => LowerError::at(i.span(), message),
                _ => LowerError::new(i, message),
            };
        }
        Fragment::Expr(e) => e,
    };
    let delimiters = |e: &Expr| match e {
        Expr::Call(c) => Some(c.paren_token.span),
        Expr::MethodCall(m) => Some(m.paren_token.span),
        Expr::Paren(p) => Some(p.paren_token.span),
        Expr::Tuple(t) => Some(t.paren_token.span),
        Expr::Array(a) => Some(a.bracket_token.span),
        _ => None,
    };
    match (part, e) {
        (Part::Whole, _) => LowerError::new(e, message),
        (Part::Operator, Expr::Binary(b)) => LowerError::new(&b.op, message),
        (Part::Operator, Expr::Unary(u)) => LowerError::new(&u.op, message),
        (Part::Operator, Expr::Assign(a)) => LowerError::new(&a.eq_token, message),
        (Part::Ident, Expr::Path(p)) => match p.path.segments.first() {
            Some(segment) => LowerError::new(&segment.ident, message),
            None => LowerError::new(e, message),
        },
        (Part::Method, Expr::MethodCall(m)) => LowerError::new(&m.method, message),
        (Part::Literal, Expr::Lit(l)) => LowerError::new(&l.lit, message),
        (Part::FirstToken, _) => LowerError::at(token_span(e.to_token_stream(), 0), message),
        (Part::AfterFirstChild, Expr::Binary(b)) => {
            LowerError::at(token_span(b.op.to_token_stream(), 0), message)
        }
        (Part::AfterFirstChild, Expr::Assign(a)) => LowerError::at(a.eq_token.span, message),
        (Part::AfterFirstChild, Expr::MethodCall(m)) => LowerError::at(m.dot_token.span, message),
        (Part::AfterFirstChild, Expr::Call(c)) => {
            LowerError::at(c.paren_token.span.open(), message)
        }
        (Part::AfterFirstChild, Expr::Field(f)) => LowerError::at(f.dot_token.span, message),
        (Part::AfterFirstChild, Expr::Index(i)) => {
            LowerError::at(i.bracket_token.span.open(), message)
        }
        (Part::AfterFirstChild, Expr::Cast(c)) => LowerError::at(c.as_token.span, message),
        (Part::AfterFirstChild, Expr::Try(t)) => LowerError::at(t.question_token.span, message),
        (Part::AfterFirstChild, Expr::Path(p)) => {
            LowerError::at(token_span(p.to_token_stream(), 1), message)
        }
        (Part::Close, _) if delimiters(e).is_some() => {
            let span = delimiters(e).map_or_else(Span::call_site, |d| d.close());
            LowerError::at(span, message)
        }
        (Part::AfterArgument(k), Expr::Call(c)) => LowerError::at(
            after_argument(&c.args, k, c.paren_token.span.close()),
            message,
        ),
        (Part::AfterArgument(k), Expr::MethodCall(m)) => LowerError::at(
            after_argument(&m.args, k, m.paren_token.span.close()),
            message,
        ),
        _ => {
            debug_assert!(false, "{part:?} is no part of {}", e.to_token_stream());
            LowerError::new(e, message)
        }
    }
}

/// The comma after argument `k`, or the closing parenthesis `close`.
fn after_argument(
    arguments: &syn::punctuated::Punctuated<Expr, Token![,]>,
    k: u32,
    close: Span,
) -> Span {
    match arguments.pairs().nth(k as usize) {
        Some(syn::punctuated::Pair::Punctuated(_, comma)) => comma.span,
        _ => close,
    }
}

/// Builds the tree and its token source.
#[derive(Default)]
struct Reader {
    tree: Tree<'static>,
    source: TokenSource,
}

impl Reader {
    /// One item, up to (not including) the next top-level comma: an expression, or else
    /// `key(arguments)` followed by what is no part of an expression.
    fn item(&mut self, input: ParseStream) {
        let mut tokens = ItemTokens::default();
        let read = read_item(input);
        match read {
            Ok((expr, ahead)) => {
                input.advance_to(&ahead);
                let node = self.expr(&expr);
                self.source.roots.push((node, Root::Expr(expr)));
                let trailing = !input.is_empty() && !input.peek(Token![,]);
                if trailing {
                    tokens.trailing = Some(input.error("").span());
                    skip_to_comma(input);
                }
                self.tree.push_item(Item::Entry { node, trailing });
            }
            Err(error) => {
                // The item's first word is its key, as far as there is one.
                let word = Ident::parse_any(&input.fork());
                let error = match &word {
                    Err(e) => e.clone(),
                    Ok(_) => error,
                };
                let key = word.ok().map(|ident| {
                    let node = self.tree.name(ident.to_string());
                    self.source.roots.push((node, Root::Ident(ident)));
                    node
                });
                let message = self.tree.string(error.to_string());
                tokens.syntax = Some(error.span());
                let unread = [false, true].map(|whole| {
                    unread_in_brackets(input, whole).map(|e| {
                        tokens.unread[usize::from(whole)] = Some(e.span());
                        self.tree.string(e.to_string())
                    })
                });
                skip_to_comma(input);
                self.tree.push_item(Item::Malformed {
                    key,
                    message,
                    unread,
                });
            }
        }
        self.source.items.push(tokens);
    }

    /// The nodes of `e`, children first.
    fn expr(&mut self, e: &Expr) -> NodeId {
        match e {
            Expr::Lit(l) => self.literal(&l.lit),
            Expr::Path(p) => self.path(p),
            Expr::Paren(p) => {
                let x = self.expr(&p.expr);
                self.tree.push(Node::Paren(x))
            }
            Expr::Group(g) => {
                let x = self.expr(&g.expr);
                self.tree.push(Node::Paren(x))
            }
            Expr::Unary(u) => {
                let operand = self.expr(&u.expr);
                match u.op {
                    UnOp::Neg(_) => self.tree.push(Node::Neg(operand)),
                    _ => {
                        let operator = self.tree.string(u.op.to_token_stream().to_string());
                        self.tree.push(Node::Unary { operator, operand })
                    }
                }
            }
            Expr::Binary(_) => self.binary(e),
            Expr::Call(c) => {
                let callee = self.expr(&c.func);
                let arguments: Vec<NodeId> = c.args.iter().map(|a| self.expr(a)).collect();
                let arguments = self.tree.list(&arguments);
                self.tree.push(Node::Call {
                    callee,
                    arguments,
                    trailing_comma: c.args.trailing_punct(),
                })
            }
            Expr::MethodCall(m) => {
                let receiver = self.expr(&m.receiver);
                let method = self.tree.string(m.method.to_string());
                let arguments: Vec<NodeId> = m.args.iter().map(|a| self.expr(a)).collect();
                let arguments = self.tree.list(&arguments);
                self.tree.push(Node::Method {
                    receiver,
                    method,
                    arguments,
                    turbofish: m.turbofish.is_some(),
                })
            }
            Expr::Assign(a) => {
                let target = self.expr(&a.left);
                let value = self.expr(&a.right);
                self.tree.push(Node::Assign { target, value })
            }
            Expr::Array(a) => {
                let elements: Vec<NodeId> = a.elems.iter().map(|x| self.expr(x)).collect();
                let elements = self.tree.list(&elements);
                self.tree.push(Node::Array(elements))
            }
            Expr::Tuple(t) => {
                let elements: Vec<NodeId> = t.elems.iter().map(|x| self.expr(x)).collect();
                let elements = self.tree.list(&elements);
                self.tree.push(Node::Tuple(elements))
            }
            other => {
                let first = match other {
                    Expr::Field(f) => Some(&*f.base),
                    Expr::Index(i) => Some(&*i.expr),
                    Expr::Cast(c) => Some(&*c.expr),
                    Expr::Try(t) => Some(&*t.expr),
                    _ => None,
                };
                let first = first.map(|e| self.expr(e));
                self.tree.push(Node::Unsupported {
                    construct: construct(other),
                    first,
                })
            }
        }
    }

    /// A chain of binary operations, nested to the left, read without recursion along the
    /// chain (a sum of 100 000 terms nests 100 000 deep).
    fn binary(&mut self, e: &Expr) -> NodeId {
        let mut chain = Vec::new();
        let mut at = e;
        while let Expr::Binary(b) = at {
            chain.push(b);
            at = &b.left;
        }
        let mut left = self.expr(at);
        for b in chain.into_iter().rev() {
            let right = self.expr(&b.right);
            let operator = match b.op {
                BinOp::Add(_) => Operator::Add,
                BinOp::Sub(_) => Operator::Sub,
                BinOp::Mul(_) => Operator::Mul,
                BinOp::Div(_) => Operator::Div,
                other => Operator::Other(self.tree.string(other.to_token_stream().to_string())),
            };
            left = self.tree.push(Node::Binary {
                operator,
                left,
                right,
            });
        }
        left
    }

    fn literal(&mut self, lit: &Lit) -> NodeId {
        match lit {
            Lit::Int(i) => self.tree.number(
                i.base10_digits().to_string(),
                i.suffix().to_string(),
                NumberKind::Integer,
            ),
            Lit::Float(f) => self.tree.number(
                f.base10_digits().to_string(),
                f.suffix().to_string(),
                NumberKind::Float,
            ),
            Lit::Str(s) => {
                let value = self.tree.string(s.value());
                self.tree.push(Node::Literal {
                    kind: LiteralKind::Str,
                    value,
                })
            }
            _ => {
                let value = self.tree.string("");
                self.tree.push(Node::Literal {
                    kind: LiteralKind::Other,
                    value,
                })
            }
        }
    }

    fn path(&mut self, p: &syn::ExprPath) -> NodeId {
        let path = &p.path;
        if p.qself.is_none()
            && let Some(ident) = path.get_ident()
        {
            return self.tree.name(ident.to_string());
        }
        let joined: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
        let joined = self.tree.string(joined.join("::"));
        let display = self.tree.string(path.to_token_stream().to_string());
        self.tree.push(Node::Path(Path {
            joined,
            display,
            segments: path.segments.len() as u32,
            leading_colon: path.leading_colon.is_some(),
            generic_arguments: path.segments.iter().any(|s| !s.arguments.is_none()),
            qualified: p.qself.is_some(),
        }))
    }
}

/// An item at `input` as an expression, read ahead (the caller advances to the returned
/// stream): the common shapes `key = value` and `key(arguments)` directly, then any other
/// expression — the same syntax tree either way, for less of `syn`'s work. When no expression
/// reads, `key(arguments)` followed by more (which the caller reports).
fn read_item<'s>(input: ParseStream<'s>) -> syn::Result<(Expr, syn::parse::ParseBuffer<'s>)> {
    let ends = |ahead: &syn::parse::ParseBuffer| ahead.is_empty() || ahead.peek(Token![,]);
    if input.peek(Ident::peek_any) {
        let ahead = input.fork();
        let direct =
            if input.peek2(Token![=]) && !input.peek2(Token![==]) && !input.peek2(Token![=>]) {
                value_item(&ahead)
            } else if input.peek2(syn::token::Paren) {
                call_item(&ahead)
            } else {
                Err(ahead.error("not a key"))
            };
        if let Ok(expr) = direct
            && ends(&ahead)
        {
            return Ok((expr, ahead));
        }
    }
    let ahead = input.fork();
    match ahead.parse::<Expr>() {
        Ok(expr) => Ok((expr, ahead)),
        Err(error) => {
            let call = input.fork();
            match call_item(&call) {
                Ok(expr) => Ok((expr, call)),
                Err(_) => Err(error),
            }
        }
    }
}

/// `key = value`, as the assignment expression it is.
fn value_item(input: ParseStream) -> syn::Result<Expr> {
    let key = Ident::parse_any(input)?;
    let eq_token: Token![=] = input.parse()?;
    let value: Expr = input.parse()?;
    Ok(Expr::Assign(syn::ExprAssign {
        attrs: Vec::new(),
        left: Box::new(key_path(key)),
        eq_token,
        right: Box::new(value),
    }))
}

/// A key as a path expression.
fn key_path(key: Ident) -> Expr {
    Expr::Path(syn::ExprPath {
        attrs: Vec::new(),
        qself: None,
        path: key.into(),
    })
}

/// `key(arguments)`, as a call expression.
fn call_item(input: ParseStream) -> syn::Result<Expr> {
    let key = Ident::parse_any(input)?;
    let content;
    let paren_token = syn::parenthesized!(content in input);
    let args = content.parse_terminated(Expr::parse, Token![,])?;
    Ok(Expr::Call(syn::ExprCall {
        attrs: Vec::new(),
        func: Box::new(key_path(key)),
        paren_token,
        args,
    }))
}

/// What `syn` says of the tokens that an error in reading the item at `input` leaves unread
/// inside brackets ("unexpected token, expected `)`"), or `None`: the item read as an
/// expression, or (`whole`) as `key(arguments)` whose arguments are read whole — the rest of
/// its parentheses consumed after an error, so that only deeper brackets count.
fn unread_in_brackets(input: ParseStream, whole: bool) -> Option<syn::Error> {
    let ahead = input.fork();
    let mut item = TokenStream::new();
    while !ahead.is_empty() && !ahead.peek(Token![,]) {
        item.extend(ahead.parse::<TokenTree>());
    }
    let read = |stream: ParseStream| -> syn::Result<()> {
        if whole {
            Ident::parse_any(stream)?;
            let content;
            syn::parenthesized!(content in stream);
            if content.parse_terminated(Expr::parse, Token![,]).is_err() {
                content.parse::<TokenStream>()?;
            }
        } else {
            let _ = stream.parse::<Expr>();
        }
        stream.parse::<TokenStream>()?;
        Ok(())
    };
    read.parse2(item).err()
}

/// Consumes tokens up to the next top-level comma.
fn skip_to_comma(input: ParseStream) {
    while !input.is_empty() && !input.peek(Token![,]) {
        let _ = input.parse::<TokenTree>();
    }
}

/// What an expression the tree keeps as a leaf is.
fn construct(e: &Expr) -> Construct {
    match e {
        Expr::Closure(_) => Construct::Closure,
        Expr::Index(_) => Construct::Index,
        Expr::If(_) => Construct::If,
        Expr::Macro(_) => Construct::Macro,
        Expr::Block(_) => Construct::Block,
        Expr::Field(_) => Construct::Field,
        Expr::Match(_) => Construct::Match,
        Expr::Cast(_) => Construct::Cast,
        Expr::Reference(_) => Construct::Reference,
        Expr::Range(_) => Construct::Range,
        Expr::Try(_) => Construct::Try,
        Expr::Let(_) => Construct::Let,
        Expr::Loop(_) | Expr::While(_) | Expr::ForLoop(_) => Construct::Loop,
        _ => Construct::Other,
    }
}
