//! The shape of the code `#[lagrangian]` generates for a big model: bounded functions, not one
//! scope per `let`. A dev build of the 10-link spatial chain overflowed rustc's stack while it
//! wrote the debug information of `linearize_at`, one function of 16 941 nested `let`s; every
//! block of the generated code now binds at most a bounded number of locals.

use eom_core::symbolic::emit::{CHUNK_OPERATIONS, emit_impl};
use eom_core::symbolic::{Derivation, ModelSpec};
use proc_macro2::{Delimiter, TokenStream, TokenTree};

/// scripts/sympy_bodies.py's `chain_text(n)`: an n-link spatial chain, two angles per spherical
/// joint, each link a rigid body.
fn spatial_chain(n: usize) -> String {
    let coordinates: Vec<String> = (1..=n).map(|i| format!("a{i}, b{i}")).collect();
    let mut defines: Vec<String> = (1..=n)
        .map(|i| {
            let previous = if i > 1 {
                format!("link{} * ", i - 1)
            } else {
                String::new()
            };
            format!("link{i} = {previous}rot_x(a{i}) * rot_y(b{i})")
        })
        .collect();
    for i in 2..=n {
        let previous = if i > 2 {
            format!("joint{} + ", i - 1)
        } else {
            String::new()
        };
        defines.push(format!(
            "joint{i} = {previous}link{} * [0.0, 0.0, -l]",
            i - 1
        ));
    }
    let bodies: Vec<String> = (1..=n)
        .map(|i| {
            let joint = if i > 1 {
                format!("joint{i} + ")
            } else {
                String::new()
            };
            format!(
                "body(mass = m, at = {joint}link{i} * [0.0, 0.0, -l / 2.0], rotation = link{i}, \
                 inertia = [jx, jy, jz])"
            )
        })
        .collect();
    format!(
        "coordinates({}), define({}), {}, gravity = [0.0, 0.0, -g]",
        coordinates.join(", "),
        defines.join(", "),
        bodies.join(", ")
    )
}

fn generated(text: &str, parameters: &[&str]) -> TokenStream {
    let tokens: TokenStream = text.parse().unwrap_or_else(|e| panic!("{e}"));
    let (spec, errors) = ModelSpec::parse(tokens);
    assert!(errors.is_empty(), "the model text has errors");
    let parameters: Vec<_> = parameters
        .iter()
        .map(|p| proc_macro2::Ident::new(p, proc_macro2::Span::call_site()))
        .collect();
    let mut d = Derivation::new(&spec, &parameters).unwrap_or_else(|_| panic!("derivation"));
    let ty = proc_macro2::Ident::new("Chain", proc_macro2::Span::call_site());
    emit_impl(&mut d, &ty, &syn::parse_quote!(::eom)).unwrap_or_else(|e| panic!("{e}"))
}

/// The `let`s of every `{ … }` block (not counting those of the blocks inside it), and their
/// total.
fn lets_per_block(tokens: TokenStream, blocks: &mut Vec<usize>) -> usize {
    let mut here = 0;
    let mut total = 0;
    for t in tokens {
        match t {
            TokenTree::Ident(i) if i == "let" => here += 1,
            TokenTree::Group(g) => {
                let mut inner = Vec::new();
                total += lets_per_block(g.stream(), &mut inner);
                if g.delimiter() == Delimiter::Brace {
                    blocks.extend(inner);
                } else {
                    // `let`s inside parentheses or brackets belong to the enclosing block.
                    here += inner.iter().sum::<usize>();
                }
            }
            _ => {}
        }
    }
    blocks.push(here);
    total + here
}

#[test]
fn no_block_of_a_big_model_nests_one_scope_per_operation() {
    let code = generated(&spatial_chain(10), &["m", "l", "jx", "jy", "jz", "g"]);
    let mut blocks = Vec::new();
    let total = lets_per_block(code, &mut blocks);
    let largest = blocks.iter().copied().max().unwrap_or(0);
    // A chunk binds its operations and what it reads of the symbols and of earlier chunks.
    assert!(
        largest <= 2 * CHUNK_OPERATIONS,
        "a block of the generated code binds {largest} locals"
    );
    assert!(
        total > 10 * CHUNK_OPERATIONS,
        "the model is big: {total} lets"
    );
}

#[test]
fn small_models_keep_one_straight_line_body_per_method() {
    let code = generated(&spatial_chain(2), &["m", "l", "jx", "jy", "jz", "g"]);
    assert!(!code.to_string().contains("_chunk"));
}
