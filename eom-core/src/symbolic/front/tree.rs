//! The model tree: the attribute as it was written, whatever read it.
//!
//! `#[lagrangian(...)]` is a comma-separated list of Rust expressions — `key = value`,
//! `key(arguments)` — and the tree holds exactly that: a list of [`Item`]s whose nodes are
//! expressions of any shape the syntax allows (calls of any name with any arguments, method
//! calls, keyword arguments `name = value`, arrays, tuples, operators the language rejects), so
//! that a new key or a new operation needs new lowering code, never a new reader. What the keys
//! mean is the business of [`keys`](super::keys); what the expressions mean, of
//! [`lower`](crate::symbolic::lower).
//!
//! The nodes sit in one `Vec`, children before their parents (the order the source reads them,
//! and the order lowering visits them); argument lists share one pool, strings one table. A
//! tree says nothing about where a node was written: each reader keeps that beside it and
//! turns a [`Spot`](super::spot::Spot) back into the user's tokens or text.

use std::borrow::Cow;

/// A node of a [`Tree`].
#[derive(Copy, Clone, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub(crate) struct NodeId(u32);

impl NodeId {
    /// The position in the tree.
    pub(crate) fn index(self) -> usize {
        self.0 as usize
    }
}

/// A string of a [`Tree`] (a name, a literal's digits, an operator's text).
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) struct Str(u32);

/// A run of nodes in a [`Tree`]'s list pool (the arguments of a call, the elements of an array).
#[derive(Copy, Clone, PartialEq, Eq, Debug, Default)]
pub(crate) struct List {
    start: u32,
    len: u32,
}

impl List {
    /// Number of nodes.
    pub(crate) fn len(self) -> usize {
        self.len as usize
    }
}

/// A binary operator: the four of the language, or any other one Rust has (kept to be reported).
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) enum Operator {
    /// `+`.
    Add,
    /// `-`.
    Sub,
    /// `*`.
    Mul,
    /// `/`.
    Div,
    /// Any other operator (`%`, `^`, `==`, `+=`, …), as written.
    Other(Str),
}

/// Whether a number literal is an integer literal (`2`, `2f64`) or a float one (`2.0`, `1e3`).
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) enum NumberKind {
    /// An integer literal.
    Integer,
    /// A float literal.
    Float,
}

/// A literal that is not a number.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) enum LiteralKind {
    /// A string literal; its value is the node's string.
    Str,
    /// Any other (byte, char, bool, …).
    Other,
}

/// A construct the tree keeps as a leaf, without its inside, only to report it.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) enum Construct {
    /// `|x| …`.
    Closure,
    /// `a[i]`.
    Index,
    /// `if …`.
    If,
    /// `m!(…)`.
    Macro,
    /// `{ … }`.
    Block,
    /// `a.b`.
    Field,
    /// `match …`.
    Match,
    /// `x as T`.
    Cast,
    /// `&x`.
    Reference,
    /// `a..b`.
    Range,
    /// `x?`.
    Try,
    /// `let …`.
    Let,
    /// `loop`, `while`, `for`.
    Loop,
    /// Anything else.
    Other,
}

impl Construct {
    /// What it is, for messages ("a closure is not supported in …").
    pub(crate) fn description(self) -> &'static str {
        match self {
            Construct::Closure => "a closure",
            Construct::Index => "indexing",
            Construct::If => "`if`",
            Construct::Macro => "a macro call",
            Construct::Block => "a block",
            Construct::Field => {
                "a field access (write the field's name alone: parameters are in scope)"
            }
            Construct::Match => "`match`",
            Construct::Cast => "a cast",
            Construct::Reference => "a reference",
            Construct::Range => "a range",
            Construct::Try => "`?`",
            Construct::Let => "`let`",
            Construct::Loop => "a loop",
            Construct::Other => "this syntax",
        }
    }
}

/// A path of more than one plain name (`std::f64::consts::PI`), or one with what a name
/// cannot have (a leading `::`, generic arguments, a qualified self type).
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) struct Path {
    /// The segments' names joined by `::` (without generic arguments or a leading `::`).
    pub joined: Str,
    /// The path as its tokens print (`f64 :: sin`), for messages.
    pub display: Str,
    /// Number of segments.
    pub segments: u32,
    /// Written with a leading `::`.
    pub leading_colon: bool,
    /// Some segment has generic arguments (`x::<f64>`).
    pub generic_arguments: bool,
    /// Qualified (`<T as X>::y`).
    pub qualified: bool,
}

/// An expression, children by [`NodeId`].
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) enum Node {
    /// A number literal: its decimal digits exactly as written (without `_`, exponent `e`
    /// lowercase), its suffix (empty for none).
    Number {
        /// The digits.
        digits: Str,
        /// The suffix (`f64`), or empty.
        suffix: Str,
        /// Integer or float literal.
        kind: NumberKind,
    },
    /// Any other literal.
    Literal {
        /// Which.
        kind: LiteralKind,
        /// A string literal's value (empty for the others).
        value: Str,
    },
    /// A plain name.
    Name(Str),
    /// Any other path.
    Path(Path),
    /// `-x`.
    Neg(NodeId),
    /// A prefix operator the language rejects (`!x`, `*x`), with its text.
    Unary {
        /// `!` or `*`.
        operator: Str,
        /// The operand.
        operand: NodeId,
    },
    /// `left op right`.
    Binary {
        /// The operator.
        operator: Operator,
        /// Left operand.
        left: NodeId,
        /// Right operand.
        right: NodeId,
    },
    /// `(x)` (and the invisible groups of macro expansions).
    Paren(NodeId),
    /// `callee(arguments)`.
    Call {
        /// What is called (a name, for everything the language has).
        callee: NodeId,
        /// The arguments.
        arguments: List,
        /// Whether a comma follows the last argument.
        trailing_comma: bool,
    },
    /// `receiver.method(arguments)`.
    Method {
        /// The receiver.
        receiver: NodeId,
        /// The method's name.
        method: Str,
        /// The arguments.
        arguments: List,
        /// Written with `::<…>`.
        turbofish: bool,
    },
    /// `target = value`: a keyword argument when the target is a name.
    Assign {
        /// What is assigned to.
        target: NodeId,
        /// The value.
        value: NodeId,
    },
    /// `[a, b, …]`.
    Array(List),
    /// `(a, b, …)`, `()` and `(a,)`.
    Tuple(List),
    /// A construct kept only to be reported, with the operand it starts with when it has one
    /// (`a` in `a.b`, `a[i]`, `a as T`, `a?`), which tells where its source text starts.
    Unsupported {
        /// What it is.
        construct: Construct,
        /// Its first operand.
        first: Option<NodeId>,
    },
}

/// A top-level element of the attribute, between its commas.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) enum Item {
    /// An expression (`key = value`, `key(arguments)`, or something else to report), and
    /// whether more tokens followed it before the next comma.
    Entry {
        /// The expression.
        node: NodeId,
        /// Tokens followed it.
        trailing: bool,
    },
    /// What the reader could not read as an expression: its first word (when it is one, the
    /// key) and the reader's message.
    Malformed {
        /// The first word, a [`Node::Name`].
        key: Option<NodeId>,
        /// The reader's message.
        message: Str,
        /// The reader's message about tokens its error left unread inside brackets, if any:
        /// read as an expression, and read as `key(arguments)` whose arguments are read whole.
        unread: [Option<Str>; 2],
    },
}

/// The model tree of an attribute (see the module documentation). Two trees are equal when
/// they hold the same nodes in the same order, the same strings and the same items, whoever
/// read them.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Tree<'a> {
    nodes: Vec<Node>,
    lists: Vec<NodeId>,
    strings: Vec<Cow<'a, str>>,
    items: Vec<Item>,
    ends_with_comma: bool,
}

impl<'a> Tree<'a> {
    /// An empty tree with room for about `nodes` nodes.
    pub(crate) fn with_capacity(nodes: usize) -> Self {
        Tree {
            nodes: Vec::with_capacity(nodes),
            lists: Vec::with_capacity(nodes / 4),
            strings: Vec::with_capacity(nodes),
            items: Vec::new(),
            ends_with_comma: false,
        }
    }

    // ── Building (readers) ────────────────────────────────────────────────────────────────

    /// Adds a string.
    pub(crate) fn string(&mut self, text: impl Into<Cow<'a, str>>) -> Str {
        self.strings.push(text.into());
        Str(self.strings.len() as u32 - 1)
    }

    /// Adds a node (its children must already be in the tree).
    pub(crate) fn push(&mut self, node: Node) -> NodeId {
        debug_assert!(
            self.children(node).all(|c| c.index() < self.nodes.len()),
            "children come before their parent"
        );
        self.nodes.push(node);
        NodeId(self.nodes.len() as u32 - 1)
    }

    /// Adds `Node::Name(text)`.
    pub(crate) fn name(&mut self, text: impl Into<Cow<'a, str>>) -> NodeId {
        let s = self.string(text);
        self.push(Node::Name(s))
    }

    /// Adds a number literal.
    pub(crate) fn number(
        &mut self,
        digits: impl Into<Cow<'a, str>>,
        suffix: impl Into<Cow<'a, str>>,
        kind: NumberKind,
    ) -> NodeId {
        let digits = self.string(digits);
        let suffix = self.string(suffix);
        self.push(Node::Number {
            digits,
            suffix,
            kind,
        })
    }

    /// Moves `nodes` into the list pool.
    pub(crate) fn list(&mut self, nodes: &[NodeId]) -> List {
        let start = self.lists.len() as u32;
        self.lists.extend_from_slice(nodes);
        List {
            start,
            len: nodes.len() as u32,
        }
    }

    /// Moves `scratch[from..]` into the list pool and truncates `scratch` to `from` (the readers'
    /// shared stack of argument lists being read).
    pub(crate) fn list_from(&mut self, scratch: &mut Vec<NodeId>, from: usize) -> List {
        let list = self.list(&scratch[from..]);
        scratch.truncate(from);
        list
    }

    /// Adds a top-level item.
    pub(crate) fn push_item(&mut self, item: Item) {
        self.items.push(item);
    }

    /// Records that a comma follows the last item.
    pub(crate) fn set_ends_with_comma(&mut self) {
        self.ends_with_comma = true;
    }

    // ── Reading (keys, lowering, locations) ───────────────────────────────────────────────

    /// The node `id`.
    pub(crate) fn node(&self, id: NodeId) -> Node {
        self.nodes[id.index()]
    }

    /// The string `s`.
    pub(crate) fn str(&self, s: Str) -> &str {
        &self.strings[s.0 as usize]
    }

    /// The nodes of a list.
    pub(crate) fn nodes(&self, list: List) -> &[NodeId] {
        &self.lists[list.start as usize..(list.start + list.len) as usize]
    }

    /// The top-level items, in order.
    pub(crate) fn items(&self) -> &[Item] {
        &self.items
    }

    /// Whether a comma follows the last item.
    pub(crate) fn ends_with_comma(&self) -> bool {
        self.ends_with_comma
    }

    /// The text of a [`Node::Name`], or `None` for any other node.
    pub(crate) fn name_of(&self, id: NodeId) -> Option<&str> {
        match self.node(id) {
            Node::Name(s) => Some(self.str(s)),
            _ => None,
        }
    }

    /// The children of `node`, in source order.
    pub(crate) fn children(&self, node: Node) -> impl Iterator<Item = NodeId> + '_ {
        let (fixed, list): ([Option<NodeId>; 2], List) = match node {
            Node::Number { .. } | Node::Literal { .. } | Node::Name(_) | Node::Path(_) => {
                ([None, None], List::default())
            }
            Node::Unsupported { first, .. } => ([first, None], List::default()),
            Node::Neg(x) | Node::Paren(x) | Node::Unary { operand: x, .. } => {
                ([Some(x), None], List::default())
            }
            Node::Binary { left, right, .. } => ([Some(left), Some(right)], List::default()),
            Node::Assign { target, value } => ([Some(target), Some(value)], List::default()),
            Node::Call {
                callee, arguments, ..
            } => ([Some(callee), None], arguments),
            Node::Method {
                receiver,
                arguments,
                ..
            } => ([Some(receiver), None], arguments),
            Node::Array(list) | Node::Tuple(list) => ([None, None], list),
        };
        fixed
            .into_iter()
            .flatten()
            .chain(self.nodes(list).iter().copied())
    }

    /// The leaf where `id`'s source text starts: down the first child of operators, calls,
    /// method calls, assignments and the constructs that start with an operand (`x` in
    /// `x.sin() + 1`). Parenthesized, bracketed and prefix-operator nodes start with their own
    /// token and are their own leaf.
    pub(crate) fn first_leaf(&self, mut id: NodeId) -> NodeId {
        while let Some(first) = self.first_operand(id) {
            id = first;
        }
        id
    }

    /// The child `id`'s source text starts with, if it starts with a child.
    pub(crate) fn first_operand(&self, id: NodeId) -> Option<NodeId> {
        match self.node(id) {
            Node::Binary { left: x, .. }
            | Node::Call { callee: x, .. }
            | Node::Method { receiver: x, .. }
            | Node::Assign { target: x, .. } => Some(x),
            Node::Unsupported { first, .. } => first,
            _ => None,
        }
    }

    /// The parent of every node that has one (`None` for roots), in one pass.
    pub(crate) fn parents(&self) -> Vec<Option<NodeId>> {
        let mut parents = vec![None; self.nodes.len()];
        for (i, &node) in self.nodes.iter().enumerate() {
            for child in self.children(node) {
                parents[child.index()] = Some(NodeId(i as u32));
            }
        }
        parents
    }
}
