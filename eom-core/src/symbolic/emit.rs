//! The `#[lagrangian]` impl as tokens. Its skeleton — the trait's items, their signatures and
//! names — is built with `quote!` in one function, `impl_block`, for the real impl and for the
//! stub the macro emits beside `compile_error!`. The bodies are straight-line arithmetic from the
//! compiled tapes: shared subexpressions bound once, zero entries skipped, every literal typed,
//! no allocation beyond the returned values. The tapes' statements are printed by
//! [`Tape::emit_rust`] and parsed (see `Emitter::tape`); the rest is built as tokens.
//!
//! Generated code names every runtime item through the support module `<crate>::__private`
//! (`use ::eom::__private as __eom;`, or the user's `crate = "path"`), and binds its locals
//! with a `__` prefix: the parameters `__p{k}`, the coordinates `__q{i}`, the velocities
//! `__v{i}`, the inputs `__u{k}`, time `__time`, the tapes' slots `__t{k}`.
//!
//! Invariant of the slicing below: a tape has exactly the roots it was compiled from (`2n`
//! then one per entry for a linearization, `n(n+1)/2 + n` for the accelerations), and the
//! generated code indexes `q`, `dq`, `u` only after their lengths are checked
//! (`Emitter::read_inputs`).

mod chunks;
mod constraint_items;

pub use chunks::CHUNK_OPERATIONS;

use super::constraints::ConstraintProgram;
use super::derive::Derivation;
use super::program::{
    EquilibriumProgram, LinearizationProgram, NonlinearProgram, Variable, variables,
};
use super::text::SymbolicText;
use crate::symbolic::sym::Tape;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{ToTokens, format_ident, quote, quote_spanned};

/// Up to this many coordinates, `accelerations` keeps M(q) and its factors in stack arrays
/// (3 n² values: 24 KiB at 32); above, in one heap allocation per call.
pub const STACK_DOF: usize = 32;

/// The trait's constants: coordinate, input and parameter names (`DOF` is the number of
/// coordinates).
struct Names<'a> {
    coordinates: &'a [String],
    inputs: &'a [String],
    parameters: &'a [String],
}

/// The body of each method of the trait.
struct Bodies {
    parameter_values: TokenStream,
    equilibrium: TokenStream,
    linearize: TokenStream,
    linearize_at: TokenStream,
    mass_matrix_at: TokenStream,
    forcing_at: TokenStream,
    generalized_forces: TokenStream,
    accelerations: TokenStream,
    energy: TokenStream,
    jacobi_integral: TokenStream,
    symbolic: TokenStream,
    /// The constraint items (empty without constraints).
    constraint_items: TokenStream,
    /// Items beside the impl, which its bodies call (`__mass_and_forcing`).
    support: TokenStream,
    /// Modules at the level of the user's module, beside the `const _` block: the chunk
    /// functions of `__mass_and_forcing` (see [`chunks::chunked_in`]).
    modules: TokenStream,
}

impl Bodies {
    /// The stub's: nothing runs, because the crate does not compile.
    fn unreachable() -> Bodies {
        let body = quote!(::core::unreachable!());
        Bodies {
            parameter_values: body.clone(),
            equilibrium: body.clone(),
            linearize: body.clone(),
            linearize_at: body.clone(),
            mass_matrix_at: body.clone(),
            forcing_at: body.clone(),
            generalized_forces: body.clone(),
            accelerations: body.clone(),
            energy: body.clone(),
            jacobi_integral: body.clone(),
            symbolic: body,
            constraint_items: TokenStream::new(),
            support: TokenStream::new(),
            modules: TokenStream::new(),
        }
    }
}

/// The impl of the `Lagrangian` trait for `ty`, inside `const _: () = { … };` so that nothing it
/// names can collide with the user's items. The one place where the trait's items are spelled.
fn impl_block(ty: &Ident, krate: &syn::Path, names: &Names, bodies: Bodies) -> TokenStream {
    let Names {
        coordinates,
        inputs,
        parameters,
    } = names;
    let dof = Literal::usize_unsuffixed(coordinates.len());
    let Bodies {
        parameter_values,
        equilibrium,
        linearize,
        linearize_at,
        mass_matrix_at,
        forcing_at,
        generalized_forces,
        accelerations,
        energy,
        jacobi_integral,
        symbolic,
        constraint_items,
        support,
        modules,
    } = bodies;
    // Errors about the impl itself (a second impl of the trait) point at the struct.
    let header = quote_spanned!(ty.span()=> impl __eom::Lagrangian for #ty);
    quote! {
        #modules
        const _: () = {
            use #krate::__private as __eom;
            #support
            #[automatically_derived]
            #[allow(unused, clippy::all, clippy::pedantic, clippy::nursery)]
            #header {
                const COORDINATES: &'static [&'static str] = &[#(#coordinates),*];
                const INPUTS: &'static [&'static str] = &[#(#inputs),*];
                const PARAMETERS: &'static [&'static str] = &[#(#parameters),*];
                const DOF: usize = #dof;
                fn parameter_values(&self) -> ::std::vec::Vec<f64> {
                    #parameter_values
                }
                fn equilibrium(&self)
                    -> ::core::result::Result<__eom::DVector<f64>, __eom::Error> {
                    #equilibrium
                }
                fn linearize(&self) -> ::core::result::Result<__eom::LinearModel, __eom::Error> {
                    #linearize
                }
                fn linearize_at(&self, q: &[f64], u: &[f64])
                    -> ::core::result::Result<__eom::OperatingPoint, __eom::Error> {
                    #linearize_at
                }
                fn mass_matrix_at(&self, q: &[f64])
                    -> ::core::result::Result<__eom::DMatrix<f64>, __eom::Error> {
                    #mass_matrix_at
                }
                fn forcing_at(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64])
                    -> ::core::result::Result<__eom::DVector<f64>, __eom::Error> {
                    #forcing_at
                }
                fn generalized_forces(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64])
                    -> ::core::result::Result<__eom::DVector<f64>, __eom::Error> {
                    #generalized_forces
                }
                fn accelerations(&self, t: f64, q: &[f64], dq: &[f64], u: &[f64])
                    -> ::core::result::Result<__eom::DVector<f64>, __eom::Error> {
                    #accelerations
                }
                fn energy(&self, q: &[f64], dq: &[f64])
                    -> ::core::result::Result<f64, __eom::Error> {
                    #energy
                }
                fn jacobi_integral(&self, q: &[f64], dq: &[f64])
                    -> ::core::result::Result<f64, __eom::Error> {
                    #jacobi_integral
                }
                fn symbolic() -> __eom::SymbolicText {
                    #symbolic
                }
                #constraint_items
            }
        };
    }
}

/// An identifier of the generated code; a raw one (`r#type`) for a name written raw.
fn ident(name: &str) -> Ident {
    match name.strip_prefix("r#") {
        Some(raw) => Ident::new_raw(raw, Span::call_site()),
        None => Ident::new(name, Span::call_site()),
    }
}

fn index(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// Which of a method's arguments [`Emitter::read_inputs`] checks and binds.
#[derive(Copy, Clone)]
struct Reads {
    q: bool,
    dq: bool,
    u: bool,
    t: bool,
}

const PARAMETERS_ONLY: Reads = Reads {
    q: false,
    dq: false,
    u: false,
    t: false,
};

struct Emitter<'a> {
    vars: Vec<Option<Variable>>,
    d: &'a Derivation,
}

impl Emitter<'_> {
    fn symbol_tokens(&self, s: usize) -> TokenStream {
        match self.vars.get(s).copied().flatten() {
            Some(v) => format_ident!("{}", v.rust_name()).into_token_stream(),
            None => quote!(f64::NAN),
        }
    }

    /// The statements of `tape` with every symbol as its bound local, and its roots. The
    /// statements are printed and parsed once: measured on the 50-mass chain and the 8-link
    /// pendulum, that expands no slower than building each token (the tapes are the bulk of the
    /// generated code), while the short roots and everything around them are tokens.
    ///
    /// A tape of more than [`chunks::CHUNK_OPERATIONS`] operations is emitted as chunk
    /// functions (see [`chunks`]), its roots read from the array they fill.
    fn tape(&self, tape: &Tape, prefix: &str) -> syn::Result<(TokenStream, Vec<TokenStream>)> {
        let (mut code, body, roots) = self.tape_parts(tape, prefix, None)?;
        code.extend(body);
        Ok((code, roots))
    }

    /// [`Emitter::tape`] for the hot path's tape: a chunked one has its chunk functions in
    /// modules named `{base}{g}` (returned first, to place beside the impl), so that rustc
    /// compiles them as codegen units of their own, in parallel.
    fn tape_in_modules(
        &self,
        tape: &Tape,
        prefix: &str,
        base: &str,
    ) -> syn::Result<(TokenStream, TokenStream, Vec<TokenStream>)> {
        self.tape_parts(tape, prefix, Some(base))
    }

    /// The chunk functions (empty for a tape of at most [`chunks::CHUNK_OPERATIONS`]
    /// operations; nested items, or modules named `{base}{g}` when `base` is given), the
    /// statements and the roots of `tape`.
    fn tape_parts(
        &self,
        tape: &Tape,
        prefix: &str,
        base: Option<&str>,
    ) -> syn::Result<(TokenStream, TokenStream, Vec<TokenStream>)> {
        let vars = &self.vars;
        let (text, roots) = tape.emit_rust(prefix, &|s| match vars.get(s).copied().flatten() {
            Some(v) => v.rust_name(),
            None => "f64::NAN".to_string(),
        });
        let bug = |e: &dyn std::fmt::Display| {
            syn::Error::new(
                Span::call_site(),
                format!("eom generated invalid code (a bug in eom): {e}"),
            )
        };
        let chunked = chunks::chunked_in(prefix, &text, &roots, base).map_err(|e| bug(&e))?;
        let Some(chunked) = chunked else {
            let code = text.parse::<TokenStream>().map_err(|e| bug(&e))?;
            let roots = tape.root_tokens(prefix, &|s| self.symbol_tokens(s));
            return Ok((TokenStream::new(), code, roots));
        };
        let functions = chunked
            .functions
            .parse::<TokenStream>()
            .map_err(|e| bug(&e))?;
        let code = chunked.body.parse::<TokenStream>().map_err(|e| bug(&e))?;
        let roots = chunked
            .roots
            .iter()
            .map(|r| r.parse::<TokenStream>().map_err(|e| bug(&e)))
            .collect::<syn::Result<_>>()?;
        Ok((functions, code, roots))
    }

    /// The statements of a tape of a rarely called method, and its roots: a tape of more than
    /// [`CHUNK_OPERATIONS`] operations as data (three byte strings, see
    /// [`crate::symbolic::sym::EncodedTape`]) that `__private::eval_encoded` evaluates into
    /// `{prefix}_out`, its roots read from there — the same numbers as the runtime's
    /// [`Tape::eval`], bit for bit, for a fraction of the compile time of straight-line code;
    /// a smaller one as [`Emitter::tape`] emits it.
    fn data_tape(&self, tape: &Tape, prefix: &str) -> syn::Result<(TokenStream, Vec<TokenStream>)> {
        let Some((code, out, count)) = self.encoded_tape(tape, prefix) else {
            return self.tape(tape, prefix);
        };
        let roots = (0..count)
            .map(|k| {
                let k = index(k);
                quote!(#out[#k])
            })
            .collect();
        Ok((code, roots))
    }

    /// The statements of [`Emitter::data_tape`] for a tape it encodes as data, the name of the
    /// vector they fill with the roots in order, and the roots' count; `None` for a tape
    /// emitted as code.
    fn encoded_tape(&self, tape: &Tape, prefix: &str) -> Option<(TokenStream, Ident, usize)> {
        let encoded = match tape.encode() {
            Some(encoded) if tape.len() > CHUNK_OPERATIONS => encoded,
            _ => return None,
        };
        let code = Literal::byte_string(&encoded.code_bytes());
        let constants = Literal::byte_string(&encoded.constant_bytes());
        let root_words = Literal::byte_string(&encoded.root_bytes());
        let symbols = encoded.symbols.iter().map(|&s| self.symbol_tokens(s));
        let out = format_ident!("{}_out", prefix);
        let count = index(encoded.roots.len());
        Some((
            quote! {
                let mut #out: ::std::vec::Vec<f64> = ::std::vec![0.0f64; #count];
                __eom::eval_encoded(#code, #constants, #root_words, &[#(#symbols),*], &mut #out);
            },
            out,
            encoded.roots.len(),
        ))
    }

    /// Binds the parameters and the `q`, `dq`, `u`, `t` asked for, after checking them: one
    /// branch-free test (lengths, and `Σ 0·x` finite, which holds exactly when every value is
    /// finite) on the hot path; only when it fails, the checks that name the value at fault.
    fn read_inputs(&self, reads: Reads) -> TokenStream {
        self.inputs(reads, true)
    }

    /// The checks of [`Emitter::read_inputs`], binding the parameters only: for a body that
    /// hands `q`, `dq`, `u`, `t` to `__mass_and_forcing`.
    fn check_inputs(&self, reads: Reads) -> TokenStream {
        self.inputs(reads, false)
    }

    fn inputs(&self, reads: Reads, bind_vectors: bool) -> TokenStream {
        let n = self.d.coordinates.len();
        let r = self.d.inputs.len();
        let fields: Vec<Ident> = self.d.parameters.iter().map(|p| ident(p)).collect();
        let parameters: Vec<Ident> = (0..fields.len())
            .map(|k| format_ident!("__p{}", k))
            .collect();
        let time = reads.t.then(|| quote!(t));
        let vectors = [
            (
                reads.q,
                "coordinate",
                quote!(Self::COORDINATES),
                quote!(q),
                "__q",
                n,
            ),
            (
                reads.dq,
                "velocity",
                quote!(Self::COORDINATES),
                quote!(dq),
                "__v",
                n,
            ),
            (reads.u, "input", quote!(Self::INPUTS), quote!(u), "__u", r),
        ];
        let vectors = vectors.iter().filter(|v| v.0);
        let mut fast = quote!(__eom::all_finite(&[#(#parameters,)* #time]));
        let mut checks = TokenStream::new();
        let mut binds = TokenStream::new();
        for (_, what, names, slice, prefix, count) in vectors {
            let length = index(*count);
            fast.extend(quote!(&& #slice.len() == #length && __eom::all_finite(#slice)));
            checks.extend(quote!(__eom::check_vector(#what, #names, #slice)?;));
            if !bind_vectors {
                continue;
            }
            for i in 0..*count {
                let local = format_ident!("{}{}", prefix, i);
                let i = index(i);
                binds.extend(quote!(let #local: f64 = #slice[#i];));
            }
        }
        let check_time = reads.t.then(|| quote!(__eom::check_time(t)?;));
        let bind_time = (reads.t && bind_vectors).then(|| quote!(let __time: f64 = t;));
        quote! {
            #(let #parameters: f64 = self.#fields;)*
            if !(#fast) {
                __eom::check_parameters(Self::PARAMETERS, &[#(#parameters),*])?;
                #check_time
                #checks
            }
            #bind_time
            #binds
        }
    }

    /// `target[i][j] = m_ij` (and its mirror) for the nonzero roots of an upper triangle, row
    /// by row; `at(i, j)` is the place of entry (i, j).
    fn symmetric_fill(
        &self,
        tape: &Tape,
        roots: &[TokenStream],
        at: &dyn Fn(usize, usize) -> TokenStream,
    ) -> TokenStream {
        let n = self.d.coordinates.len();
        let mut out = TokenStream::new();
        let mut k = 0;
        for i in 0..n {
            for j in i..n {
                let (value, zero) = (&roots[k], tape.is_zero_root(k));
                k += 1;
                if zero {
                    continue;
                }
                let (upper, lower) = (at(i, j), at(j, i));
                out.extend(quote!(#upper = #value;));
                if i != j {
                    out.extend(quote!(#lower = #upper;));
                }
            }
        }
        out
    }

    /// The tape of `program`, then its entry table as a `const` and its root values as one
    /// slice `__values`: what `__private::linearize_at_equilibrium` and
    /// `__private::assemble_operating_point` take. A tape encoded as data fills a vector with
    /// its roots in order, which is `__values` as it stands (copying it into an array of
    /// thousands of indexed reads cost the 400-mass chain's build about 0.4 s of type checking
    /// and code generation).
    fn linear_values(&self, program: &LinearizationProgram) -> syn::Result<TokenStream> {
        let entries = program.entries.iter().map(|(kind, i, j)| {
            let kind = ident(&format!("{kind:?}"));
            let (i, j) = (index(*i), index(*j));
            quote!((__eom::MatrixKind::#kind, #i, #j))
        });
        let (code, values) = match self.encoded_tape(&program.tape, "__t") {
            Some((code, out, _)) => (code, quote!(let __values: ::std::vec::Vec<f64> = #out;)),
            None => {
                let (code, roots) = self.tape(&program.tape, "__t")?;
                let count = index(roots.len());
                (code, quote!(let __values: [f64; #count] = [#(#roots),*];))
            }
        };
        Ok(quote! {
            #code
            const __ENTRIES: &[(__eom::MatrixKind, usize, usize)] = &[#(#entries),*];
            #values
        })
    }

    fn parameter_values(&self) -> TokenStream {
        let fields = self.d.parameters.iter().map(|p| ident(p));
        quote!(::std::vec![#(self.#fields),*])
    }

    fn equilibrium(&self, program: &EquilibriumProgram) -> syn::Result<TokenStream> {
        let read = self.read_inputs(PARAMETERS_ONLY);
        Ok(match program {
            EquilibriumProgram::Declared(tape) => {
                let (code, roots) = self.tape(tape, "__e")?;
                quote! {
                    #read
                    #code
                    ::core::result::Result::Ok(__eom::DVector::from_vec(::std::vec![#(#roots),*]))
                }
            }
            EquilibriumProgram::Solved(tape) => {
                let (code, roots) = self.tape(tape, "__e")?;
                let n = index(self.d.coordinates.len());
                let r = index(self.d.inputs.len());
                quote! {
                    #read
                    #code
                    let __guess: [f64; #n] = [#(#roots),*];
                    let __no_input = [0.0f64; #r];
                    __eom::newton_equilibrium(&__guess, |__q| self.linearize_at(__q, &__no_input))
                }
            }
        })
    }

    fn linearize(&self, program: Option<&LinearizationProgram>) -> syn::Result<TokenStream> {
        let Some(program) = program else {
            let r = index(self.d.inputs.len());
            // Newton's method has checked its result (`NEWTON_TOLERANCE`: the residual, or
            // the step where f and its scale vanish together, which the relative residual
            // test of `check_equilibrium` would reject).
            return Ok(quote! {
                let __q = self.equilibrium()?;
                let __point = self.linearize_at(__q.as_slice(), &[0.0f64; #r])?;
                ::core::result::Result::Ok(__point.model)
            });
        };
        if let Some((entry, expression)) = &self.d.time_dependence {
            // Prescribed motion that stays in the matrices: the model still has its nonlinear
            // functions, so this is the run-time error of `linearize`, not a compile error.
            return Ok(quote! {
                ::core::result::Result::Err(__eom::Error::TimeDependentMatrix {
                    entry: ::std::string::String::from(#entry),
                    expression: ::std::string::String::from(#expression),
                })
            });
        }
        let read = self.read_inputs(PARAMETERS_ONLY);
        let values = self.linear_values(program)?;
        Ok(quote! {
            #read
            #values
            __eom::linearize_at_equilibrium(__ENTRIES, &__values, Self::COORDINATES, Self::INPUTS)
        })
    }

    fn linearize_at(&self, program: &LinearizationProgram) -> syn::Result<TokenStream> {
        let read = self.read_inputs(Reads {
            q: true,
            u: true,
            ..PARAMETERS_ONLY
        });
        let values = self.linear_values(program)?;
        Ok(quote! {
            #read
            #values
            __eom::assemble_operating_point(
                __ENTRIES, &__values, Self::COORDINATES, Self::INPUTS, q, u,
            )
        })
    }

    fn mass_matrix_at(&self, tape: &Tape) -> syn::Result<TokenStream> {
        let read = self.read_inputs(Reads {
            q: true,
            ..PARAMETERS_ONLY
        });
        let (code, roots) = self.tape(tape, "__t")?;
        let fill = self.symmetric_fill(tape, &roots, &|i, j| {
            let (i, j) = (index(i), index(j));
            quote!(__m[(#i, #j)])
        });
        let n = index(self.d.coordinates.len());
        Ok(quote! {
            #read
            #code
            let mut __m: __eom::DMatrix<f64> = __eom::DMatrix::zeros(#n, #n);
            #fill
            if !__eom::all_finite(__m.as_slice()) {
                // Column-major storage of a symmetric matrix reads as row-major.
                __eom::check_mass_and_forcing(
                    ::core::option::Option::Some(__m.as_slice()), &[], Self::COORDINATES, 0.0, q, &[],
                )?;
            }
            ::core::result::Result::Ok(__m)
        })
    }

    /// A body returning the roots of `tape` as a vector, at `(t, q, q̇, u)`; when `forcing`,
    /// a non-finite entry is an error naming its coordinate.
    fn vector_at_state(&self, tape: &Tape, forcing: bool) -> syn::Result<TokenStream> {
        let read = self.read_inputs(Reads {
            q: true,
            dq: true,
            u: true,
            t: true,
        });
        // f is on a constrained model's hot path; Q is not.
        let (code, roots) = if forcing {
            self.tape(tape, "__t")?
        } else {
            self.data_tape(tape, "__t")?
        };
        let check = forcing.then(|| {
            quote! {
                if !__eom::all_finite(__f.as_slice()) {
                    __eom::check_mass_and_forcing(
                        ::core::option::Option::None, __f.as_slice(), Self::COORDINATES, t, q, dq,
                    )?;
                }
            }
        });
        Ok(quote! {
            #read
            #code
            let __f = __eom::DVector::from_vec(::std::vec![#(#roots),*]);
            #check
            ::core::result::Result::Ok(__f)
        })
    }

    /// `fn __mass_and_forcing(this, t, q, dq, u, mass, rhs)`, beside the impl: the one tape of
    /// M(q) and f (`NonlinearProgram::accelerations`), writing M(q) row-major into `mass`
    /// (n² values, both triangles, its zeros left alone; nothing when `mass` is empty) and f
    /// into `rhs`. `accelerations`, `mass_matrix_at` and `forcing_at` call it after checking
    /// the inputs, so that its operations are compiled once. A chunked tape stays a call
    /// (`#[inline(never)]`); a small one is inlined into the hot path.
    fn mass_and_forcing(&self, ty: &Ident, tape: &Tape) -> syn::Result<(TokenStream, TokenStream)> {
        let n = self.d.coordinates.len();
        let base = format!("__eom_{}_chunks", syn::ext::IdentExt::unraw(ty));
        let (modules, code, roots) = self.tape_in_modules(tape, "__t", &base)?;
        let upper = n * (n + 1) / 2;
        let fill = self.symmetric_fill(tape, &roots[..upper], &|i, j| {
            let k = index(i * n + j);
            quote!(__mass[#k])
        });
        let rhs = roots[upper..].iter().enumerate().map(|(i, v)| {
            let i = index(i);
            quote!(__rhs[#i] = #v;)
        });
        let fields: Vec<Ident> = self.d.parameters.iter().map(|p| ident(p)).collect();
        let parameters: Vec<Ident> = (0..fields.len())
            .map(|k| format_ident!("__p{}", k))
            .collect();
        let mut binds = TokenStream::new();
        for (slice, prefix, count) in [
            (quote!(q), "__q", n),
            (quote!(dq), "__v", n),
            (quote!(u), "__u", self.d.inputs.len()),
        ] {
            for i in 0..count {
                let local = format_ident!("{}{}", prefix, i);
                let i = index(i);
                binds.extend(quote!(let #local: f64 = #slice[#i];));
            }
        }
        let inline = if tape.len() > CHUNK_OPERATIONS {
            quote!(#[inline(never)])
        } else {
            quote!(#[inline])
        };
        let function = quote! {
            #inline
            #[allow(unused, clippy::all, clippy::pedantic, clippy::nursery)]
            fn __mass_and_forcing(
                __this: &#ty, t: f64, q: &[f64], dq: &[f64], u: &[f64],
                __mass: &mut [f64], __rhs: &mut [f64],
            ) {
                #(let #parameters: f64 = __this.#fields;)*
                let __time: f64 = t;
                #binds
                #code
                if !__mass.is_empty() {
                    #fill
                }
                #(#rhs)*
            }
        };
        Ok((modules, function))
    }

    /// `mass_matrix_at` through `__mass_and_forcing`, at q̇ = 0, u = 0, t = 0 (M(q) reads
    /// none of them).
    fn shared_mass_matrix_at(&self) -> TokenStream {
        let check = self.check_inputs(Reads {
            q: true,
            ..PARAMETERS_ONLY
        });
        let (n, r) = (index(self.d.coordinates.len()), index(self.d.inputs.len()));
        quote! {
            #check
            let mut __m: __eom::DMatrix<f64> = __eom::DMatrix::zeros(#n, #n);
            let mut __rhs = [0.0f64; #n];
            // Column-major storage of a symmetric matrix reads as row-major.
            __mass_and_forcing(
                self, 0.0, q, &[0.0f64; #n], &[0.0f64; #r], __m.as_mut_slice(), &mut __rhs,
            );
            if !__eom::all_finite(__m.as_slice()) {
                __eom::check_mass_and_forcing(
                    ::core::option::Option::Some(__m.as_slice()), &[], Self::COORDINATES, 0.0, q, &[],
                )?;
            }
            ::core::result::Result::Ok(__m)
        }
    }

    /// `forcing_at` through `__mass_and_forcing`, which then writes f only.
    fn shared_forcing_at(&self) -> TokenStream {
        let check = self.check_inputs(Reads {
            q: true,
            dq: true,
            u: true,
            t: true,
        });
        let n = index(self.d.coordinates.len());
        quote! {
            #check
            let mut __rhs: ::std::vec::Vec<f64> = ::std::vec![0.0f64; #n];
            __mass_and_forcing(self, t, q, dq, u, &mut [], &mut __rhs);
            let __f = __eom::DVector::from_vec(__rhs);
            if !__eom::all_finite(__f.as_slice()) {
                __eom::check_mass_and_forcing(
                    ::core::option::Option::None, __f.as_slice(), Self::COORDINATES, t, q, dq,
                )?;
            }
            ::core::result::Result::Ok(__f)
        }
    }

    /// The hot path: M(q) and f from `__mass_and_forcing`, one solve, no allocation but the
    /// result — on stack arrays up to [`STACK_DOF`] coordinates, above in one heap buffer
    /// (three n × n stack arrays of a 300-coordinate chain overflow a thread's default 2 MiB
    /// stack).
    fn accelerations(&self) -> TokenStream {
        let check = self.check_inputs(Reads {
            q: true,
            dq: true,
            u: true,
            t: true,
        });
        let n = self.d.coordinates.len();
        // The hot path tests q̈ only (one branch-free sum): a non-finite M(q) or f makes the
        // solve fail or q̈ non-finite, and only then are M(q) and f (kept in `__f`) examined,
        // so that the error names the entry at fault rather than a singular mass matrix.
        let finish = |mass: TokenStream, solve: TokenStream| {
            quote! {
                let __solved = #solve;
                if __solved.is_err() || !__eom::all_finite(&__rhs[..]) {
                    __eom::check_mass_and_forcing(
                        ::core::option::Option::Some(#mass), &__f[..], Self::COORDINATES, t, q, dq,
                    )?;
                    __solved?;
                    __eom::check_accelerations(&__rhs[..], Self::COORDINATES, t, q, dq)?;
                }
                ::core::result::Result::Ok(__eom::DVector::from_column_slice(&__rhs[..]))
            }
        };
        if n <= STACK_DOF {
            let finish = finish(
                quote!(__mass.as_flattened()),
                quote!(__eom::solve_mass_array(
                    &__mass,
                    &mut __rhs,
                    Self::COORDINATES,
                    q
                )),
            );
            let n = index(n);
            return quote! {
                #check
                let mut __mass = [[0.0f64; #n]; #n];
                let mut __rhs = [0.0f64; #n];
                __mass_and_forcing(self, t, q, dq, u, __mass.as_flattened_mut(), &mut __rhs);
                let __f = __rhs;
                #finish
            };
        }
        // M(q) is factored in place, so it is tested before (n² additions beside the n³/6 of
        // the factorization); q̈ after.
        let finish = finish(
            quote!(&[][..]),
            quote!(__eom::solve_mass(
                __mass,
                __rhs,
                __diagonal,
                Self::COORDINATES,
                q
            )),
        );
        let (squares, size) = (index(n * n), index(n * n + 2 * n));
        let n = index(n);
        quote! {
            #check
            let mut __buffer: ::std::vec::Vec<f64> = ::std::vec![0.0f64; #size];
            let (__mass, __rest) = __buffer.split_at_mut(#squares);
            let (__rhs, __diagonal) = __rest.split_at_mut(#n);
            __mass_and_forcing(self, t, q, dq, u, __mass, __rhs);
            if !(__eom::all_finite(__mass) && __eom::all_finite(__rhs)) {
                __eom::check_mass_and_forcing(
                    ::core::option::Option::Some(__mass), __rhs, Self::COORDINATES, t, q, dq,
                )?;
            }
            let __f: &[f64] = &[];
            #finish
        }
    }

    /// A body returning the one root of `tape` at `(q, q̇)`: T + V, or Jacobi's integral.
    fn energy(&self, tape: &Tape) -> syn::Result<TokenStream> {
        let read = self.read_inputs(Reads {
            q: true,
            dq: true,
            ..PARAMETERS_ONLY
        });
        let (code, roots) = self.data_tape(tape, "__t")?;
        let total = &roots[0];
        Ok(quote! {
            #read
            #code
            ::core::result::Result::Ok(#total)
        })
    }

    /// Every string in one constant (thousands of `String::from` calls would make the user's
    /// release build crawl).
    fn symbolic(&self) -> TokenStream {
        let text = SymbolicText::of(self.d);
        // Only the nonzero entries: the n × n matrices' zeros would make the constant, and the
        // user's build, grow as n² (960 000 strings for a chain of 400).
        let (len, at, texts) = text.to_sparse_flat();
        let at = at.into_iter().map(Literal::u32_unsuffixed);
        let len = index(len);
        let n = index(self.d.coordinates.len());
        let r = index(self.d.inputs.len());
        let has_equilibrium = !text.equilibrium().is_empty();
        let has_linear = self.d.linearized.is_some();
        quote! {
            const __TEXT: &[&str] = &[#(#texts),*];
            const __AT: &[u32] = &[#(#at),*];
            __eom::SymbolicText::from_sparse_flat(
                #n, #r, #has_equilibrium, #has_linear, #len, __AT, __TEXT,
            )
        }
    }
}

/// The whole impl for the struct `ty`, naming runtime items through `krate` (e.g. `::eom`).
///
/// # Errors
/// A mass matrix that depends on the velocities ([`Derivation::check_mass_matrix`]: the macro
/// reports it at the kinetic energy first); otherwise only a bug of eom, generated text that is
/// not Rust tokens.
pub fn emit_impl(d: &mut Derivation, ty: &Ident, krate: &syn::Path) -> syn::Result<TokenStream> {
    d.check_mass_matrix()
        .map_err(|message| syn::Error::new(Span::call_site(), message))?;
    let nonlinear = NonlinearProgram::new(d);
    let constraints = ConstraintProgram::new(d);
    let d: &Derivation = d;
    let e = Emitter {
        vars: variables(d),
        d,
    };
    // A constrained model has its own `linearize`, `accelerations` and (when it solves for
    // its equilibrium) `equilibrium`: the unconstrained ones are not compiled at all.
    let (equilibrium, linearize, accelerations, (modules, support)) = if constraints.is_some() {
        let equilibrium = match e.constrained_equilibrium(&nonlinear.equilibrium)? {
            Some(body) => body,
            None => e.equilibrium(&nonlinear.equilibrium)?,
        };
        (
            equilibrium,
            e.constrained_linearize(),
            e.constrained_accelerations(),
            (TokenStream::new(), TokenStream::new()),
        )
    } else {
        let linear = LinearizationProgram::new(d);
        (
            e.equilibrium(&nonlinear.equilibrium)?,
            e.linearize(linear.as_ref())?,
            e.accelerations(),
            e.mass_and_forcing(ty, &nonlinear.accelerations)?,
        )
    };
    let mass_matrix_at = match &nonlinear.mass {
        Some(tape) => e.mass_matrix_at(tape)?,
        None => e.shared_mass_matrix_at(),
    };
    let forcing_at = match &nonlinear.forcing {
        Some(tape) => e.vector_at_state(tape, true)?,
        None => e.shared_forcing_at(),
    };
    let bodies = Bodies {
        parameter_values: e.parameter_values(),
        equilibrium,
        linearize,
        linearize_at: e.linearize_at(&nonlinear.operating_point)?,
        mass_matrix_at,
        forcing_at,
        generalized_forces: e.vector_at_state(&nonlinear.generalized_forces, false)?,
        accelerations,
        energy: e.energy(&nonlinear.energy)?,
        // Jacobi's integral is T + V when T has no terms linear in or free of q̇ and the two
        // compile to the same operations (a chain of masses): one body, which the other calls.
        jacobi_integral: if nonlinear.jacobi_integral == nonlinear.energy {
            quote!(<Self as __eom::Lagrangian>::energy(self, q, dq))
        } else {
            e.energy(&nonlinear.jacobi_integral)?
        },
        symbolic: e.symbolic(),
        constraint_items: e.constraint_items(constraints.as_ref())?,
        support,
        modules,
    };
    let names = Names {
        coordinates: &d.coordinates,
        inputs: &d.inputs,
        parameters: &d.parameters,
    };
    Ok(impl_block(ty, krate, &names, bodies))
}

/// The stub impl emitted beside `compile_error!`, so that one mistake gives one error: the
/// same items, no names, every body `unreachable!()`.
pub fn emit_stub(ty: &Ident, krate: &syn::Path) -> TokenStream {
    let names = Names {
        coordinates: &[],
        inputs: &[],
        parameters: &[],
    };
    impl_block(ty, krate, &names, Bodies::unreachable())
}
