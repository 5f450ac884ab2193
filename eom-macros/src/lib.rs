//! The `#[lagrangian]` attribute.
use proc_macro::TokenStream;

/// Derives equations of motion from energies.
#[proc_macro_attribute]
pub fn lagrangian(_attr: TokenStream, item: TokenStream) -> TokenStream {
    item
}
