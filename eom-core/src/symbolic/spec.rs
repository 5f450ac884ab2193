//! The model as the user declared it: the keys of `#[lagrangian(...)]`, parsed with their spans.
//! Parsing reports every problem at once, each at its own token, and goes on after an error.

use super::keyword as kw;
use crate::symbolic::lower::LowerError;
use proc_macro2::{Ident, TokenStream, TokenTree};
use syn::ext::IdentExt;
use syn::parse::{ParseStream, Parser};
use syn::punctuated::Punctuated;
use syn::{Expr, LitStr, Token};

/// `force(F, along = x)`.
#[derive(Debug, Clone)]
pub struct ForceSpec<E = Expr> {
    /// The force F.
    pub force: E,
    /// The displacement x(q) of its point of application along its direction.
    pub along: E,
}

/// `name = expr`.
#[derive(Debug, Clone)]
pub struct Assignment<E = Expr> {
    /// The coordinate named.
    pub name: Ident,
    /// The expression.
    pub value: E,
}

/// Where to linearize.
#[derive(Debug, Clone)]
pub enum EquilibriumSpec<E = Expr> {
    /// `equilibrium(q = expr, …)`: given in closed form (unnamed coordinates are 0).
    Given(Vec<Assignment<E>>),
    /// `equilibrium(solve(q = guess, …))`: found at run time by Newton's method from the guess.
    Solve(Vec<Assignment<E>>),
}

/// A parsed `#[lagrangian(...)]` attribute, its expressions as `E`: syntax trees (`syn::Expr`)
/// from the macro and the general parser, or the runtime's own [`TextExpr`](super::text_parser::TextExpr).
#[derive(Debug, Clone)]
pub struct ModelSpec<E = Expr> {
    /// `coordinates(...)`, in order (None if the key is missing).
    pub coordinates: Option<(Ident, Vec<Ident>)>,
    /// `inputs(...)`.
    pub inputs: Vec<Ident>,
    /// `kinetic = …`.
    pub kinetic: Option<E>,
    /// `potential = …`.
    pub potential: Option<E>,
    /// `dissipation = …`.
    pub dissipation: Option<E>,
    /// Every `force(...)`.
    pub forces: Vec<ForceSpec<E>>,
    /// Every `generalized_force(...)` entry.
    pub generalized_forces: Vec<Assignment<E>>,
    /// `equilibrium(...)`.
    pub equilibrium: Option<EquilibriumSpec<E>>,
    /// `crate = "path"`.
    pub crate_path: Option<syn::Path>,
}

impl<E> Default for ModelSpec<E> {
    fn default() -> Self {
        ModelSpec {
            coordinates: None,
            inputs: Vec::new(),
            kinetic: None,
            potential: None,
            dissipation: None,
            forces: Vec::new(),
            generalized_forces: Vec::new(),
            equilibrium: None,
            crate_path: None,
        }
    }
}

impl ModelSpec {
    /// Parses the attribute's tokens, returning the spec (as much as could be read) and every
    /// error found.
    pub fn parse(tokens: TokenStream) -> (ModelSpec, Vec<LowerError>) {
        let mut spec = ModelSpec::default();
        let mut errors = Vec::new();
        let parser = |input: ParseStream| -> syn::Result<()> {
            let mut seen: Vec<String> = Vec::new();
            while !input.is_empty() {
                if let Err(e) = parse_item(input, &mut spec, &mut seen, &mut errors) {
                    errors.push(LowerError::at(e.span(), e.to_string()));
                    // Recover: skip to the next top-level comma.
                    while !input.is_empty() && !input.peek(Token![,]) {
                        input.parse::<TokenTree>()?;
                    }
                }
                if input.is_empty() {
                    break;
                }
                input.parse::<Token![,]>()?;
            }
            Ok(())
        };
        if let Err(e) = parser.parse2(tokens) {
            errors.push(LowerError::at(e.span(), e.to_string()));
        }
        (spec, errors)
    }
}

fn parse_item(
    input: ParseStream,
    spec: &mut ModelSpec,
    seen: &mut Vec<String>,
    errors: &mut Vec<LowerError>,
) -> syn::Result<()> {
    let key = Ident::parse_any(input)?;
    let name = key.to_string();
    if !kw::ALL.contains(&name.as_str()) {
        // Consume the rest of the item, then report.
        while !input.is_empty() && !input.peek(Token![,]) {
            input.parse::<TokenTree>()?;
        }
        return Err(syn::Error::new(
            key.span(),
            format!(
                "unknown key `{name}`; the keys are {}",
                kw::ALL.map(|k| format!("`{k}`")).join(", ")
            ),
        ));
    }
    let repeatable = name == kw::FORCE || name == kw::GENERALIZED_FORCE;
    if !repeatable && seen.contains(&name) {
        errors.push(LowerError::new(
            &key,
            format!("duplicate key `{name}`: each key may appear once (only `force` and `generalized_force` may repeat)"),
        ));
    }
    seen.push(name.clone());
    match name.as_str() {
        kw::COORDINATES | kw::INPUTS => {
            let content;
            syn::parenthesized!(content in input);
            let names: Punctuated<Ident, Token![,]> =
                content.parse_terminated(Ident::parse, Token![,])?;
            let names: Vec<Ident> = names.into_iter().collect();
            if name == kw::COORDINATES {
                if names.is_empty() {
                    errors.push(LowerError::new(&key, "`coordinates()` is empty: name at least one generalized coordinate, as in `coordinates(x, theta)`"));
                }
                spec.coordinates.get_or_insert((key, names));
            } else {
                spec.inputs.extend(names);
            }
        }
        kw::KINETIC | kw::POTENTIAL | kw::DISSIPATION => {
            input.parse::<Token![=]>().map_err(|e| {
                syn::Error::new(e.span(), format!("expected `{name} = <expression>`"))
            })?;
            let value: Expr = input.parse()?;
            let slot = match name.as_str() {
                kw::KINETIC => &mut spec.kinetic,
                kw::POTENTIAL => &mut spec.potential,
                _ => &mut spec.dissipation,
            };
            slot.get_or_insert(value);
        }
        kw::FORCE => {
            let content;
            syn::parenthesized!(content in input);
            let force = drained(&content, parse_force(&content))?;
            spec.forces.push(force);
        }
        kw::GENERALIZED_FORCE => {
            let content;
            syn::parenthesized!(content in input);
            let list = drained(&content, parse_assignments(&content))?;
            spec.generalized_forces.extend(list);
        }
        kw::EQUILIBRIUM => {
            let content;
            syn::parenthesized!(content in input);
            let equilibrium = drained(&content, parse_equilibrium(&content))?;
            spec.equilibrium.get_or_insert(equilibrium);
        }
        kw::CRATE => {
            input.parse::<Token![=]>()?;
            let path: LitStr = input.parse()?;
            let parsed: syn::Path = path.parse().map_err(|_| {
                syn::Error::new(
                    path.span(),
                    "`crate = \"…\"` takes a path such as `\"::eom\"`",
                )
            })?;
            spec.crate_path.get_or_insert(parsed);
        }
        _ => {}
    }
    Ok(())
}

/// On an error inside parentheses, consumes what is left there (so that syn adds no
/// "unexpected token" error of its own) and passes the error on.
fn drained<T>(content: ParseStream, result: syn::Result<T>) -> syn::Result<T> {
    if result.is_err() {
        let _ = content.parse::<TokenStream>();
    }
    result
}

/// `F, along = x`.
fn parse_force(content: ParseStream) -> syn::Result<ForceSpec> {
    let force: Expr = content.parse()?;
    if content.is_empty() {
        return Err(syn::Error::new_spanned(
            &force,
            "`force` needs the displacement of its point along the force: write `force(F, along = x)`",
        ));
    }
    content.parse::<Token![,]>()?;
    let along_key = Ident::parse_any(content)?;
    if along_key != kw::ALONG {
        return Err(syn::Error::new(
            along_key.span(),
            format!(
                "expected `along = x` after the force, found `{along_key}`: write `force(F, along = x)`"
            ),
        ));
    }
    content.parse::<Token![=]>()?;
    let along: Expr = content.parse()?;
    if !content.is_empty() {
        content.parse::<Token![,]>()?;
        if !content.is_empty() {
            return Err(content.error("`force` takes two parts: `force(F, along = x)`"));
        }
    }
    Ok(ForceSpec { force, along })
}

/// `q = expr, …` or `solve(q = guess, …)`.
fn parse_equilibrium(content: ParseStream) -> syn::Result<EquilibriumSpec> {
    let fork = content.fork();
    let is_solve =
        Ident::parse_any(&fork).is_ok_and(|i| i == kw::SOLVE) && fork.peek(syn::token::Paren);
    if is_solve {
        Ident::parse_any(content)?;
        let inner;
        syn::parenthesized!(inner in content);
        let guesses = drained(&inner, parse_assignments(&inner))?;
        Ok(EquilibriumSpec::Solve(guesses))
    } else {
        Ok(EquilibriumSpec::Given(parse_assignments(content)?))
    }
}

fn parse_assignments(content: ParseStream) -> syn::Result<Vec<Assignment>> {
    let mut out = Vec::new();
    while !content.is_empty() {
        let name: Ident = content.parse()?;
        content
            .parse::<Token![=]>()
            .map_err(|e| syn::Error::new(e.span(), format!("expected `{name} = <expression>`")))?;
        let value: Expr = content.parse()?;
        out.push(Assignment { name, value });
        if content.is_empty() {
            break;
        }
        content.parse::<Token![,]>()?;
    }
    Ok(out)
}

use syn::parse::Parse;
