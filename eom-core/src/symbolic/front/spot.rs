//! Where a problem is, in terms of the model tree, and the problem itself.
//!
//! The key stage, lowering and the derivation report [`Diagnostic`]s at [`Spot`]s: a node of
//! the tree (or one token of it), an item's surroundings, a parameter, the attribute as a whole.
//! The reader that built the tree turns a spot back into what the user wrote: the macro's
//! tokens (so that a compile error points at the user's token), or the runtime text.

use super::tree::NodeId;

/// A part of a node.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) enum Part {
    /// The whole node.
    Whole,
    /// The operator of a binary or prefix operation, or the `=` of an assignment.
    Operator,
    /// The identifier of a name, or the first one of a path.
    Ident,
    /// The method's name of a method call.
    Method,
    /// The literal of a literal expression.
    Literal,
    /// The node's first token (a delimited group: its opening delimiter).
    FirstToken,
    /// The token right after the node's first child: the operator of a binary operation or
    /// assignment, the `.` of a method call, the opening parenthesis of a call.
    AfterFirstChild,
    /// The closing delimiter of a call, method call or bracketed node.
    Close,
    /// The token after argument `k` of a call: its comma, or the closing parenthesis.
    AfterArgument(u32),
}

/// Where a problem is.
#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub(crate) enum Spot {
    /// The attribute as a whole (a missing key).
    Attribute,
    /// A node, or a part of it.
    Node(NodeId, Part),
    /// Where the reader stopped reading a malformed item.
    Syntax(usize),
    /// The tokens a malformed item's error left unread inside brackets (read as an expression,
    /// or, `true`, as `key(arguments)` with its arguments read whole).
    Unread(usize, bool),
    /// The first token after an item's expression (before the next comma).
    Trailing(usize),
    /// The token after an item: its comma, or the end of the attribute.
    AfterItem(usize),
    /// The `k`-th parameter (a field of the struct).
    Parameter(usize),
}

impl Spot {
    /// The whole node `id`.
    pub(crate) fn node(id: NodeId) -> Spot {
        Spot::Node(id, Part::Whole)
    }
}

/// A problem found in a model, at its spot, as a sentence.
#[derive(Clone, PartialEq, Eq, Debug)]
pub(crate) struct Diagnostic {
    /// Where.
    pub at: Spot,
    /// What.
    pub message: String,
    /// A node whose source text the reader inserts into the message at this byte offset (for
    /// messages that quote what the user wrote, such as `powi`'s exponent).
    pub quote: Option<(usize, NodeId)>,
    /// A syntax error: it points at one token, the spot's first, as a parser's errors do
    /// (otherwise the error spans every token of its spot).
    pub syntax: bool,
}

impl Diagnostic {
    /// `message` at `at`.
    pub(crate) fn new(at: Spot, message: impl Into<String>) -> Self {
        Diagnostic {
            at,
            message: message.into(),
            quote: None,
            syntax: false,
        }
    }

    /// A syntax error `message` at `at` (at the spot's first token).
    pub(crate) fn syntax(at: Spot, message: impl Into<String>) -> Self {
        Diagnostic {
            syntax: true,
            ..Diagnostic::new(at, message)
        }
    }

    /// `before`, the source text of `node`, `after`, at `at`.
    pub(crate) fn quoting(at: Spot, before: &str, node: NodeId, after: &str) -> Self {
        Diagnostic {
            at,
            message: format!("{before}{after}"),
            quote: Some((before.len(), node)),
            syntax: false,
        }
    }

    /// The message with the quoted source text, given by `source_text`, in place.
    pub(crate) fn text(&self, source_text: impl FnOnce(NodeId) -> String) -> String {
        match self.quote {
            None => self.message.clone(),
            Some((at, node)) => {
                let mut text = self.message.clone();
                text.insert_str(at, &source_text(node));
                text
            }
        }
    }
}
