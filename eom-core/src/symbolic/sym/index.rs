//! The arena's index: hash-consing without building a node first. A [`NodeKey`] borrows the
//! parts of a node (the terms or factors still in a construction's buffer), is hashed and
//! compared against the stored nodes, and becomes a [`Node`] — allocating its slice — only
//! when no equal node exists.

use super::node::{ExprId, Func, Node, SymbolId};
use super::rational::Rational;
use rustc_hash::FxHasher;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// A node's contents, borrowed.
#[derive(Clone, Copy, Debug)]
pub(crate) enum NodeKey<'a> {
    Number(Rational),
    Pi,
    Symbol(SymbolId),
    Add(Rational, &'a [(ExprId, Rational)]),
    Mul(Rational, &'a [ExprId]),
    Pow(ExprId, ExprId),
    Func(Func, ExprId),
    Undefined,
}

impl<'a> NodeKey<'a> {
    /// The key of a stored node.
    pub(crate) fn of(node: &'a Node) -> NodeKey<'a> {
        match node {
            Node::Number(r) => NodeKey::Number(*r),
            Node::Pi => NodeKey::Pi,
            Node::Symbol(s) => NodeKey::Symbol(*s),
            Node::Add { constant, terms } => NodeKey::Add(*constant, terms),
            Node::Mul { coeff, factors } => NodeKey::Mul(*coeff, factors),
            Node::Pow(b, x) => NodeKey::Pow(*b, *x),
            Node::Func(f, a) => NodeKey::Func(*f, *a),
            Node::Undefined => NodeKey::Undefined,
        }
    }

    /// The hash of the contents (the same for a key and the node made from it).
    pub(crate) fn hash(&self) -> u64 {
        let mut h = FxHasher::default();
        match *self {
            NodeKey::Number(r) => (0u8, r).hash(&mut h),
            NodeKey::Pi => 1u8.hash(&mut h),
            NodeKey::Symbol(s) => (2u8, s).hash(&mut h),
            NodeKey::Add(c, terms) => (3u8, c, terms).hash(&mut h),
            NodeKey::Mul(c, factors) => (4u8, c, factors).hash(&mut h),
            NodeKey::Pow(b, x) => (5u8, b, x).hash(&mut h),
            NodeKey::Func(f, a) => (6u8, f, a).hash(&mut h),
            NodeKey::Undefined => 7u8.hash(&mut h),
        }
        h.finish()
    }

    /// Whether `node` has exactly these contents.
    pub(crate) fn matches(&self, node: &Node) -> bool {
        match (*self, node) {
            (NodeKey::Number(a), Node::Number(b)) => a == *b,
            (NodeKey::Pi, Node::Pi) | (NodeKey::Undefined, Node::Undefined) => true,
            (NodeKey::Symbol(a), Node::Symbol(b)) => a == *b,
            (NodeKey::Add(c, t), Node::Add { constant, terms }) => {
                c == *constant && t == &terms[..]
            }
            (NodeKey::Mul(c, f), Node::Mul { coeff, factors }) => c == *coeff && f == &factors[..],
            (NodeKey::Pow(b, x), Node::Pow(b2, x2)) => b == *b2 && x == *x2,
            (NodeKey::Func(f, a), Node::Func(f2, a2)) => f == *f2 && a == *a2,
            _ => false,
        }
    }

    /// The node, owning its slice.
    pub(crate) fn to_node(self) -> Node {
        match self {
            NodeKey::Number(r) => Node::Number(r),
            NodeKey::Pi => Node::Pi,
            NodeKey::Symbol(s) => Node::Symbol(s),
            NodeKey::Add(constant, terms) => Node::Add {
                constant,
                terms: Arc::from(terms),
            },
            NodeKey::Mul(coeff, factors) => Node::Mul {
                coeff,
                factors: Arc::from(factors),
            },
            NodeKey::Pow(b, x) => Node::Pow(b, x),
            NodeKey::Func(f, a) => Node::Func(f, a),
            NodeKey::Undefined => Node::Undefined,
        }
    }
}
