//! The `#[lagrangian(...)]` attribute of [eom](https://docs.rs/eom): a thin shim. It parses the
//! struct, hands the attribute to eom-core's parser and derivation (the same code path as the
//! runtime entry point), and turns the result into tokens — or into errors at the user's tokens,
//! all at once, beside a stub impl so that no cascade follows.

use eom_core::symbolic::LowerError;
use eom_core::symbolic::emit::{emit_impl, emit_stub};
use eom_core::symbolic::{Derivation, ModelSpec};
use proc_macro::TokenStream;
use proc_macro2::Ident;
use syn::{Fields, Item, Type};

/// Derives the equations of motion of a mechanical model from its energies; see the eom README
/// for the keys and the expression language.
#[proc_macro_attribute]
pub fn lagrangian(attr: TokenStream, item: TokenStream) -> TokenStream {
    expand(attr.into(), item.into()).into()
}

fn expand(
    attr: proc_macro2::TokenStream,
    item: proc_macro2::TokenStream,
) -> proc_macro2::TokenStream {
    let parsed: Item = match syn::parse2(item.clone()) {
        Ok(i) => i,
        Err(e) => return e.into_compile_error(),
    };
    let (spec, mut errors) = ModelSpec::parse(attr);
    let krate: syn::Path = spec
        .crate_path
        .clone()
        .unwrap_or_else(|| syn::parse_quote!(::eom));
    let mut parameters = Vec::new();
    let mut generic = false;
    let ty = match &parsed {
        Item::Struct(s) => {
            if !s.generics.params.is_empty() {
                generic = true;
                errors.push(LowerError::new(&s.generics, "`#[lagrangian]` does not support generic structs: the parameters are plain `f64` fields"));
            }
            match &s.fields {
                Fields::Named(named) => {
                    for f in &named.named {
                        let is_f64 = matches!(&f.ty, Type::Path(p) if p.qself.is_none() && p.path.is_ident("f64"));
                        if !is_f64 {
                            errors.push(LowerError::new(&f.ty, format!(
                                "the field `{}` must be `f64`: every field of a `#[lagrangian]` struct is a parameter of the model",
                                f.ident.as_ref().map(ToString::to_string).unwrap_or_default()
                            )));
                        }
                        if let Some(id) = &f.ident {
                            parameters.push(id.clone());
                        }
                    }
                }
                Fields::Unnamed(u) => errors.push(LowerError::new(u, "`#[lagrangian]` needs a struct with named `f64` fields (the parameters), not a tuple struct")),
                Fields::Unit => {}
            }
            s.ident.clone()
        }
        Item::Enum(e) => {
            errors.push(LowerError::new(&e.enum_token, "`#[lagrangian]` goes on a struct with named `f64` fields (the parameters), not on an enum"));
            return with_errors(item, &errors, None, &krate);
        }
        other => {
            errors.push(LowerError::new(
                other,
                "`#[lagrangian]` goes on a struct with named `f64` fields (the parameters)",
            ));
            return with_errors(item, &errors, None, &krate);
        }
    };
    let stub = if generic { None } else { Some(&ty) };
    // The derivation runs even after errors in the attribute or the struct, so that every
    // problem is reported at once.
    let mut derivation = match Derivation::new(&spec, &parameters) {
        Ok(d) if errors.is_empty() => d,
        Ok(_) => return with_errors(item, &errors, stub, &krate),
        Err(errs) => {
            errors.extend(errs);
            return with_errors(item, &errors, stub, &krate);
        }
    };
    match emit_impl(&mut derivation, &ty, &krate) {
        Ok(generated) => {
            let mut out = item;
            out.extend(generated);
            out
        }
        Err(e) => {
            let mut out = item;
            out.extend(e.into_compile_error());
            out.extend(emit_stub(&ty, &krate));
            out
        }
    }
}

fn with_errors(
    item: proc_macro2::TokenStream,
    errors: &[LowerError],
    ty: Option<&Ident>,
    krate: &syn::Path,
) -> proc_macro2::TokenStream {
    let mut out = item;
    for e in errors {
        out.extend(e.to_syn().into_compile_error());
    }
    if let Some(ty) = ty {
        out.extend(emit_stub(ty, krate));
    }
    out
}
