//! The items of a constrained model's impl: the constraint names, the `independent(...)`
//! coordinates and the bodies that evaluate `φ`, `Φ_q`, the curvature γ and the Hessians
//! `∂²φ_k/∂q²` from the tapes of [`ConstraintProgram`], and the bodies of `linearize`,
//! `accelerations` and a solved `equilibrium` that route through the constrained algorithms
//! of the runtime (the reduced model, the augmented system, Newton's method on q and λ).

use super::{Emitter, PARAMETERS_ONLY, Reads, index};
use crate::symbolic::constraints::ConstraintProgram;
use crate::symbolic::program::EquilibriumProgram;
use proc_macro2::TokenStream;
use quote::quote;

impl Emitter<'_> {
    /// The constraint items of the impl (empty without constraints).
    pub(super) fn constraint_items(
        &self,
        program: Option<&ConstraintProgram>,
    ) -> syn::Result<TokenStream> {
        let Some(program) = program else {
            return Ok(TokenStream::new());
        };
        let c = &self.d.constraints;
        let names = c.names();
        let independent = match c.independent() {
            Some(list) => {
                let list = list.iter().map(|&i| &self.d.coordinates[i]);
                quote!(::core::option::Option::Some(&[#(#list),*]))
            }
            None => quote!(::core::option::Option::None),
        };
        let (m, n) = (index(program.constraints), index(program.coordinates));
        let at_q = self.read_inputs(Reads {
            q: true,
            ..PARAMETERS_ONLY
        });
        let at_state = self.read_inputs(Reads {
            q: true,
            dq: true,
            ..PARAMETERS_ONLY
        });
        let (values_code, values) = self.tape(&program.values, "__t")?;
        let (curvature_code, curvature) = self.tape(&program.curvature, "__t")?;
        let (hessians_code, hessians) = self.tape(&program.hessians, "__t")?;
        let (values_count, hessians_count) = (index(values.len()), index(hessians.len()));
        Ok(quote! {
            const CONSTRAINTS: &'static [&'static str] = &[#(#names),*];
            const INDEPENDENT: ::core::option::Option<&'static [&'static str]> = #independent;
            fn constraints_at(&self, q: &[f64])
                -> ::core::result::Result<__eom::ConstraintValues, __eom::Error> {
                #at_q
                #values_code
                let __values: [f64; #values_count] = [#(#values),*];
                ::core::result::Result::Ok(__eom::ConstraintValues::from_values(&__values, #m, #n))
            }
            fn constraint_curvature(&self, q: &[f64], dq: &[f64])
                -> ::core::result::Result<__eom::DVector<f64>, __eom::Error> {
                #at_state
                #curvature_code
                ::core::result::Result::Ok(__eom::DVector::from_vec(::std::vec![#(#curvature),*]))
            }
            fn constraint_hessians(&self, q: &[f64])
                -> ::core::result::Result<::std::vec::Vec<__eom::DMatrix<f64>>, __eom::Error> {
                #at_q
                #hessians_code
                let __values: [f64; #hessians_count] = [#(#hessians),*];
                ::core::result::Result::Ok(__eom::hessians_from_values(&__values, #m, #n))
            }
        })
    }

    /// `linearize` of a constrained model: the reduced model of
    /// `Lagrangian::constrained_linearization`.
    pub(super) fn constrained_linearize(&self) -> TokenStream {
        quote! {
            <Self as __eom::Lagrangian>::constrained_linearization(self).map(|__l| __l.model)
        }
    }

    /// `accelerations` of a constrained model: q̈ of the augmented system.
    pub(super) fn constrained_accelerations(&self) -> TokenStream {
        quote! {
            <Self as __eom::Lagrangian>::accelerations_and_multipliers(self, t, q, dq, u)
                .map(|__a| __a.accelerations)
        }
    }

    /// `equilibrium` of a constrained model: the declared one as for any model, or Newton's
    /// method on q and λ from the guess of `equilibrium(solve(...))`.
    pub(super) fn constrained_equilibrium(
        &self,
        program: &EquilibriumProgram,
    ) -> syn::Result<Option<TokenStream>> {
        let EquilibriumProgram::Solved(tape) = program else {
            return Ok(None);
        };
        let read = self.read_inputs(PARAMETERS_ONLY);
        let (code, roots) = self.tape(tape, "__e")?;
        let n = index(self.d.coordinates.len());
        Ok(Some(quote! {
            #read
            #code
            let __guess: [f64; #n] = [#(#roots),*];
            __eom::constrained_equilibrium(self, &__guess)
        }))
    }
}
