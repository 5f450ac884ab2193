//! Tests of the front end: both readers build the same tree, locations point at what the user
//! wrote, and the key stage says what the keys need.

use super::spot::{Diagnostic, Part, Spot};
use super::text_parser;
use super::tokens::{self, ModelSpec};
use super::tree::{Item, Node, NodeId, Tree};
use proptest::prelude::*;

/// The tree `syn`'s reader builds for `text`.
fn by_tokens(text: &str) -> ModelSpec {
    let tokens = text
        .parse::<proc_macro2::TokenStream>()
        .unwrap_or_else(|e| panic!("{text}: {e}"));
    ModelSpec::parse(tokens).0
}

/// The errors `syn`'s reader reports for `text`, as the runtime shows them.
fn messages(text: &str) -> Vec<String> {
    let tokens = text
        .parse::<proc_macro2::TokenStream>()
        .unwrap_or_else(|e| panic!("{text}: {e}"));
    let (_, errors) = ModelSpec::parse(tokens);
    errors.into_iter().map(|e| e.message).collect()
}

/// Node `x` of `a` and node `y` of `b` are the same expression.
fn same_subtree(a: &Tree, x: NodeId, b: &Tree, y: NodeId) -> bool {
    let (p, q) = (a.node(x), b.node(y));
    let strings_equal = match (p, q) {
        (Node::Name(s), Node::Name(t)) => a.str(s) == b.str(t),
        (
            Node::Number {
                digits: d,
                suffix: s,
                kind: k,
            },
            Node::Number {
                digits: e,
                suffix: t,
                kind: l,
            },
        ) => a.str(d) == b.str(e) && a.str(s) == b.str(t) && k == l,
        (Node::Path(p), Node::Path(q)) => {
            a.str(p.joined) == b.str(q.joined) && a.str(p.display) == b.str(q.display)
        }
        (Node::Method { method: m, .. }, Node::Method { method: n, .. }) => a.str(m) == b.str(n),
        (Node::Binary { operator: o, .. }, Node::Binary { operator: r, .. }) => {
            std::mem::discriminant(&o) == std::mem::discriminant(&r)
        }
        _ => std::mem::discriminant(&p) == std::mem::discriminant(&q),
    };
    let children: Vec<_> = a.children(p).collect();
    let others: Vec<_> = b.children(q).collect();
    strings_equal
        && children.len() == others.len()
        && children
            .iter()
            .zip(&others)
            .all(|(&c, &d)| same_subtree(a, c, b, d))
}

/// The root node of the single item of `tree`.
fn single_root(tree: &Tree) -> NodeId {
    match tree.items() {
        [Item::Entry { node, .. }] => *node,
        other => panic!("one item expected: {other:?}"),
    }
}

/// Texts in the direct reader's subset, old keys and new: every shape the tree carries.
const TEXTS: [&str; 12] = [
    "coordinates(x, th,), inputs(u), kinetic = m / 2.0 * dot(x).powi(2) + 1.5e-3 * dot(th).powi(2), \
     potential = k / 2.0 * (x - th).powi(2) - m * g * th.cos(), dissipation = c * sin(x), \
     force(u, along = x), generalized_force(th = -2f64 * u), equilibrium(x = 0.0, th = std::f64::consts::PI)",
    "coordinates(x), kinetic = dot(x).powi(2), equilibrium(solve(x = 1.0))",
    "coordinates(x), kinetic = 2_f64 * 2.0_f64 * 1e3 * 2.5e-3 * 1e2 * 0 * 170141183460469231731687303715884105727 * dot(x),",
    "coordinates(x), kinetic = -(-x) - -2.0 / (x / y / z) * f(a, b = 1,) * a::b(x)",
    "coordinates(theta, alpha), inputs(tau), define(arm = rot_z(theta), rod = arm * rot_x(alpha), \
     tip = arm * [r, 0.0, 0.0], centre = tip + rod * [0.0, 0.0, l]), kinetic = ja / 2.0 * dot(theta).powi(2), \
     body(mass = m, at = centre, rotation = rod, inertia = [jp, jp, 0.0]), gravity = [0.0, 0.0, -g], \
     torque(tau, on = arm, axis = [0.0, 0.0, 1.0]), equilibrium(alpha = PI)",
    "particle(mass = m, at = [x, y]), spring(k, between = (p1, p2), rest = l0), damper(c, between = (p1, p2))",
    "constraints(x.powi(2) + y.powi(2) - l.powi(2)), independent(x), force(f, at = p)",
    "inertia = [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]], v = R.transpose() * inner(v, w) * cross(v, w).x()",
    "e = (), f = (a,), g = (a, b,), h = [], i = [a,], j = dot(r.sin() * q)",
    "kinetic = m, kinetic = m",
    "unknown(1.0), coordinates()",
    "",
];

#[test]
fn both_readers_build_the_same_tree() {
    for text in TEXTS {
        let direct = text_parser::read(text).unwrap_or_else(|| panic!("declined: {text}"));
        assert_eq!(direct.tree(), by_tokens(text).tree(), "{text}");
    }
}

#[test]
fn the_direct_reader_leaves_everything_else_to_syn() {
    for text in [
        "coordinates(x), kinetic = dot(x) % 2.0",
        "coordinates(x), kinetic = dot(x) // a comment",
        "coordinates(x), kinetic = 1_000.0 * dot(x)",
        "coordinates(x), kinetic = 2. * dot(x)",
        "coordinates(x), kinetic = 2i32 * dot(x)",
        "coordinates(x), kinetic = 1E3 * dot(x)",
        "coordinates(x), kinetic = 012 * dot(x)",
        "coordinates(x), kinetic = 1e+3 * dot(x)",
        "coordinates(x), kinetic = dot(x).abs",
        "coordinates(x), kinetic = self.m * dot(x)",
        "coordinates(x), kinetic = dot(x), crate = \"::eom\"",
        "coordinates(x), kinetic = dot(x) ==",
        "coordinates(x), kinetic = (((dot(x)))",
        "coordinates(x), kinetic = x::<f64>",
        "coordinates(x), kinetic = θ",
        "coordinates(x), kinetic = (k = x)",
        "coordinates(x), kinetic = a = b = c",
        "coordinates(x) kinetic = m",
    ] {
        assert!(text_parser::read(text).is_none(), "{text}");
    }
    let deep = format!(
        "coordinates(x), kinetic = {}dot(x){}",
        "(".repeat(text_parser::MAX_DEPTH + 5),
        ")".repeat(text_parser::MAX_DEPTH + 5)
    );
    assert!(text_parser::read(&deep).is_none());
}

#[test]
fn what_the_direct_reader_reads_but_cannot_derive_it_leaves_to_the_general_path() {
    let params = ["m".to_string()];
    for text in [
        "coordinates(x), kinetic = dot(x), kinetic = dot(x)",
        "coordinates(x), kinetic = dot(x), unknown = 1.0",
        "coordinates(), kinetic = dot(x)",
        "coordinates(x), kinetic = dot(x) / 0.0",
        "coordinates(x), kinetic = dot(x), potential = dot(x)",
        "coordinates(x), kinetic = [dot(x), 1.0]",
        "coordinates(x), kinetic = m * dot(x), force(m, at = x)",
    ] {
        assert!(text_parser::read(text).is_some(), "{text}");
        assert!(text_parser::derive(text, &params).is_none(), "{text}");
    }
}

#[test]
fn direct_locations_point_at_the_text_of_their_node() {
    for text in TEXTS {
        let model = text_parser::read(text).unwrap_or_else(|| panic!("declined: {text}"));
        let tree = model.tree();
        for item in tree.items() {
            let Item::Entry { node, .. } = item else {
                continue;
            };
            visit(tree, *node, &mut |n| {
                let source = model.text_at(Spot::node(n));
                let again = text_parser::read(source)
                    .unwrap_or_else(|| panic!("`{source}` (a node of `{text}`) is not readable"));
                assert!(
                    same_subtree(tree, n, again.tree(), single_root(again.tree())),
                    "`{source}` is not its node in `{text}`"
                );
            });
        }
    }
}

/// Calls `f` on `node` and every node below it.
fn visit(tree: &Tree, node: NodeId, f: &mut impl FnMut(NodeId)) {
    f(node);
    for child in tree.children(tree.node(node)).collect::<Vec<_>>() {
        visit(tree, child, f);
    }
}

#[test]
fn token_locations_point_at_the_tokens_of_their_node() {
    let texts = TEXTS.iter().copied().chain([
        "kinetic = (|y: f64| y)(x) + k[0] * if a { b } else { c } + x as f64 + x.y - max!(x, 1)",
        "potential = <T>::sin(x) + ::x + f64::sin(x) + !x + x ^ 2 + x.powi::<i32>(2) + \"s\"",
    ]);
    for text in texts {
        let spec = by_tokens(text);
        let tree = spec.tree();
        for item in tree.items() {
            let Item::Entry { node, .. } = item else {
                continue;
            };
            visit(tree, *node, &mut |n| {
                let error = &spec.errors(&[Diagnostic::new(Spot::node(n), "m")], &[])[0];
                let snippet = error.snippet();
                let expr: syn::Expr = syn::parse_str(&snippet)
                    .unwrap_or_else(|e| panic!("`{snippet}` of `{text}`: {e}"));
                let (again, root, _) = tokens::expression(&expr);
                assert!(
                    same_subtree(tree, n, &again, root),
                    "`{snippet}` is not its node in `{text}`"
                );
            });
        }
    }
}

#[test]
fn parts_of_a_node_are_its_tokens() {
    let spec = by_tokens("kinetic = x ^ 2 + y.abs() + sin(z) + 1.5f32");
    let tree = spec.tree();
    let snippet = |spot: Spot| spec.errors(&[Diagnostic::new(spot, "m")], &[])[0].snippet();
    let mut seen = Vec::new();
    visit(tree, single_root(tree), &mut |n| seen.push(n));
    let find = |f: &dyn Fn(Node) -> bool| {
        *seen
            .iter()
            .find(|&&n| f(tree.node(n)))
            .unwrap_or_else(|| panic!("no such node"))
    };
    let xor = find(&|n| {
        matches!(
            n,
            Node::Binary {
                operator: super::tree::Operator::Other(_),
                ..
            }
        )
    });
    assert_eq!(snippet(Spot::Node(xor, Part::Operator)), "^");
    let method = find(&|n| matches!(n, Node::Method { .. }));
    assert_eq!(snippet(Spot::Node(method, Part::Method)), "abs");
    assert_eq!(snippet(Spot::node(method)), "y . abs ()");
    let call = find(&|n| matches!(n, Node::Call { .. }));
    let Node::Call { callee, .. } = tree.node(call) else {
        unreachable!()
    };
    assert_eq!(snippet(Spot::Node(callee, Part::Ident)), "sin");
    let literal = find(&|n| {
        matches!(
            n,
            Node::Number {
                kind: super::tree::NumberKind::Float,
                ..
            }
        )
    });
    assert_eq!(snippet(Spot::Node(literal, Part::Literal)), "1.5f32");
}

#[test]
fn the_key_stage_words_syntax_errors_as_syn_does() {
    let base = "coordinates(x), inputs(f), kinetic = m * dot(x).powi(2)";
    for (item, expected) in [
        (
            "force(f)",
            vec![
                "`force` needs the displacement of its point along the force: write `force(F, along = x)`",
            ],
        ),
        ("force(f,)", vec!["unexpected end of input, expected ident"]),
        (
            "force()",
            vec!["unexpected end of input, expected an expression"],
        ),
        (
            "force(f, on = x)",
            vec!["expected `along = x` after the force, found `on`: write `force(F, along = x)`"],
        ),
        ("force(f, along)", vec!["expected `=`"]),
        (
            "force(f, along = x, 3)",
            vec!["`force` takes two parts: `force(F, along = x)`"],
        ),
        ("force = x", vec!["expected parentheses"]),
        (
            "force",
            vec!["unexpected end of input, expected parentheses"],
        ),
        (
            "coordinates(y + 1)",
            vec![
                "duplicate key `coordinates`: each key may appear once (only `force`, `generalized_force`, `particle`, `body`, `spring`, `damper` and `torque` may repeat)",
                "expected `,`",
                "unexpected token, expected `)`",
            ],
        ),
        (
            "inputs(self)",
            vec![
                "duplicate key `inputs`: each key may appear once (only `force`, `generalized_force`, `particle`, `body`, `spring`, `damper` and `torque` may repeat)",
                "expected identifier, found keyword `self`",
                "unexpected token, expected `)`",
            ],
        ),
        (
            "kinetic(x)",
            vec![
                "duplicate key `kinetic`: each key may appear once (only `force`, `generalized_force`, `particle`, `body`, `spring`, `damper` and `torque` may repeat)",
                "expected `kinetic = <expression>`",
            ],
        ),
        ("potential", vec!["expected `potential = <expression>`"]),
        ("generalized_force(x)", vec!["expected `x = <expression>`"]),
        (
            "generalized_force(a.b = 1)",
            vec!["expected `a = <expression>`"],
        ),
        (
            "equilibrium(solve(x = 1.0), y = 2)",
            vec!["unexpected token, expected `)`"],
        ),
        (
            "crate = \"not a path\"",
            vec!["`crate = \"…\"` takes a path such as `\"::eom\"`"],
        ),
        ("crate = 1", vec!["expected string literal"]),
        ("1 = x", vec!["expected ident"]),
        ("potential = x y, dissipation = x", vec!["expected `,`"]),
        (
            "pendulum(mass = m, at = [x, 0.0])",
            vec![
                "unknown key `pendulum`; the keys are `coordinates`, `inputs`, `define`, `kinetic`, `potential`, `dissipation`, `particle`, `body`, `gravity`, `spring`, `damper`, `force`, `torque`, `generalized_force`, `constraints`, `independent`, `equilibrium`, `crate`",
            ],
        ),
        (
            "body(mass = m, rotation = rot(x), inertia = j)",
            vec![
                "`body` needs `at = c`, the position of its centre of mass: write `body(mass = m, at = c, rotation = R, inertia = I)`",
            ],
        ),
        (
            "spring(k, between = (x))",
            vec![
                "`between` takes two points, as in `between = (p1, p2)`: write `spring(k, between = (p1, p2), rest = l0)`",
            ],
        ),
        (
            "torque(tau, on = rot(x), about = 1.0)",
            vec!["`torque` takes `on`, `axis`, not `about`: write `torque(tau, on = R, axis = a)`"],
        ),
    ] {
        let text = format!("{base}, {item}");
        assert_eq!(messages(&text), expected, "{text}");
    }
}

#[test]
fn the_language_lists_its_functions_once() {
    assert_eq!(
        crate::symbolic::lower::SUPPORTED.as_str(),
        "the expression language has numbers, the struct's fields (parameters), coordinates, `dot(q)` for a coordinate's velocity, inputs, `t`, `PI`, `+ - * /`, unary `-`, parentheses, and the functions sin cos tan asin acos atan sinh cosh tanh exp ln sqrt powi powf, written `x.sin()` or `sin(x)`"
    );
}

/// Expressions of the language and beyond it, mostly in the direct reader's subset.
fn expression() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        prop::sample::select(vec![
            "x",
            "y",
            "m",
            "PI",
            "t",
            "dot",
            "std::f64::consts::PI",
            "a::b",
            "2.0",
            "0.5",
            "3",
            "1e3",
            "2.5e-3",
            "2f64",
            "7_f64",
            "1.5f32",
            "012",
            "1E3",
            "self",
            "\"s\"",
        ])
        .prop_map(str::to_string),
        prop::sample::select(vec!["x", "y", "q"]).prop_map(|q| format!("dot({q})")),
    ];
    leaf.prop_recursive(5, 48, 4, |inner| {
        prop_oneof![
            (
                inner.clone(),
                prop::sample::select(vec!["+", "-", "*", "/", "%", "^", "=="]),
                inner.clone()
            )
                .prop_map(|(a, o, b)| format!("{a} {o} {b}")),
            inner.clone().prop_map(|a| format!("-{a}")),
            inner.clone().prop_map(|a| format!("({a})")),
            (
                inner.clone(),
                prop::sample::select(vec!["sin", "cos", "sqrt", "abs"])
            )
                .prop_map(|(a, f)| format!("({a}).{f}()")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a}).powf({b})")),
            (inner.clone(), -3i32..4).prop_map(|(a, n)| format!("{a}.powi({n})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("f({a}, {b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("[{a}, {b}]")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a}, {b})")),
            inner.clone().prop_map(|a| format!("({a},)")),
            inner.clone().prop_map(|a| format!("g(name = {a})")),
            inner.prop_map(|a| format!("{a}.x")),
        ]
    })
}

/// Attributes: keys old and new, with expressions as values and arguments.
fn attribute() -> impl Strategy<Value = String> {
    let item = prop_oneof![
        (
            prop::sample::select(vec!["kinetic", "potential", "gravity", "crate"]),
            expression()
        )
            .prop_map(|(k, e)| format!("{k} = {e}")),
        (
            prop::sample::select(vec!["coordinates", "force", "define", "spring", "solve"]),
            prop::collection::vec(
                prop_oneof![
                    expression(),
                    (prop::sample::select(vec!["along", "at", "x"]), expression())
                        .prop_map(|(n, e)| format!("{n} = {e}"))
                ],
                0..3
            )
        )
            .prop_map(|(k, args)| format!("{k}({})", args.join(", "))),
        expression(),
    ];
    (prop::collection::vec(item, 0..4), any::<bool>()).prop_map(|(items, comma)| {
        let mut text = items.join(", ");
        if comma && !text.is_empty() {
            text.push(',');
        }
        text
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Whatever the direct reader reads, `syn`'s reader reads into the same tree.
    #[test]
    fn the_direct_reader_builds_syns_tree(text in attribute()) {
        if let Some(direct) = text_parser::read(&text) {
            let spec = by_tokens(&text);
            prop_assert_eq!(direct.tree(), spec.tree(), "{}", text);
        }
    }
}
