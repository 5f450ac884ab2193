//! What `#[lagrangian]`'s expansion costs and produces, without a compiler in the loop: reads a
//! Rust file holding one `#[eom::lagrangian(...)]` struct, runs the macro's pipeline (parse,
//! derivation, `emit_impl`) timing each stage, and prints the size of the generated code
//! (bytes, `let`s, tokens, functions).
//!   cargo run -p eom-core --example expansion_size -- path/to/main.rs
//! Built in the dev profile, it runs at opt-level 0 like a proc macro under Cargo's default
//! `build-override`; with `--release`, like one built at opt-level 3.

use eom_core::symbolic::emit::emit_impl;
use eom_core::symbolic::{Derivation, ModelSpec};
use proc_macro2::{TokenStream, TokenTree};
use std::time::Instant;

fn count_tokens(tokens: TokenStream) -> usize {
    tokens
        .into_iter()
        .map(|t| match t {
            TokenTree::Group(g) => 1 + count_tokens(g.stream()),
            _ => 1,
        })
        .sum()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: expansion_size FILE.rs")?;
    let source = std::fs::read_to_string(&path)?;
    let file = syn::parse_file(&source)?;
    let (attr, item) = file
        .items
        .iter()
        .find_map(|item| match item {
            syn::Item::Struct(s) => s
                .attrs
                .iter()
                .find(|a| {
                    a.path()
                        .segments
                        .last()
                        .is_some_and(|s| s.ident == "lagrangian")
                })
                .map(|a| (a, s)),
            _ => None,
        })
        .ok_or("no #[lagrangian] struct")?;
    let syn::Meta::List(list) = &attr.meta else {
        return Err("#[lagrangian] without arguments".into());
    };
    let parameters: Vec<_> = item.fields.iter().filter_map(|f| f.ident.clone()).collect();
    let start = Instant::now();
    let (spec, errors) = ModelSpec::parse(list.tokens.clone());
    if !errors.is_empty() {
        return Err(format!("{} errors in the attribute", errors.len()).into());
    }
    let parsed = start.elapsed();
    let mut derivation = Derivation::new(&spec, &parameters)
        .map_err(|e| format!("{} errors in the derivation", e.len()))?;
    let derived = start.elapsed();
    let krate: syn::Path = syn::parse_quote!(::eom);
    let tokens = emit_impl(&mut derivation, &item.ident, &krate)?;
    let emitted = start.elapsed();
    let text = tokens.to_string();
    let stringified = start.elapsed();
    let lets = text.matches("let ").count();
    let fns = text.matches("fn ").count();
    println!(
        "parse {:.3} s, derive {:.3} s, emit {:.3} s, to_string {:.3} s",
        parsed.as_secs_f64(),
        (derived - parsed).as_secs_f64(),
        (emitted - derived).as_secs_f64(),
        (stringified - emitted).as_secs_f64(),
    );
    println!(
        "emitted {} bytes, {} lets, {} fns, {} tokens",
        text.len(),
        lets,
        fns,
        count_tokens(tokens)
    );
    // The impl's methods in the order `impl_block` writes them: each one's share of the text
    // (its chunk functions included).
    let methods = [
        "parameter_values",
        "equilibrium",
        "linearize",
        "linearize_at",
        "mass_matrix_at",
        "forcing_at",
        "generalized_forces",
        "accelerations",
        "energy",
        "jacobi_integral",
        "symbolic",
        "constraints_at",
        "constraint_curvature",
        "constraint_hessians",
    ];
    let mut starts: Vec<(usize, &str)> = methods
        .iter()
        .filter_map(|m| text.find(&format!("fn {m} (")).map(|at| (at, *m)))
        .collect();
    starts.sort_unstable();
    for (k, &(at, name)) in starts.iter().enumerate() {
        let end = starts.get(k + 1).map_or(text.len(), |&(next, _)| next);
        let body = &text[at..end];
        println!(
            "  {name:<20} {:>9} bytes {:>7} lets {:>4} chunk fns",
            body.len(),
            body.matches("let ").count(),
            body.matches("fn ").count() - 1
        );
    }
    if let Some(out) = std::env::args().nth(2) {
        std::fs::write(out, text)?;
    }
    Ok(())
}
