//! A big tape (more than [`CHUNK_OPERATIONS`] operations) as a sequence of chunk functions of
//! at most [`OPERATIONS_PER_CHUNK`] operations each, so that the shape of the generated code
//! stays bounded however big the model is.
//!
//! Every `let` opens a scope: one function with tens of thousands of `let`s nests that many
//! scopes, which overflows rustc's stack when it writes the debug information of a dev build,
//! and LLVM's passes over one huge function grow faster than its size. Chunked, a tape of `N`
//! operations is `⌈N / OPERATIONS_PER_CHUNK⌉` functions marked `#[inline(never)]`, each
//!
//! ```text
//! #[inline(never)]
//! fn __t_chunk{c}(__y: &__t_Symbols, __live: &mut __t_Live) {
//!     let __q0: f64 = __y.s0;          // the symbols the chunk reads
//!     let __t12: f64 = __live.s3;      // the values of earlier chunks it reads
//!     let __t1000: f64 = …;            // its operations, as the tape prints them
//!     __live.s5 = __t1000;             // its values read later (or a root)
//! }
//! ```
//!
//! called in order from the method's body, which binds `__t_symbols` (the symbols the tape
//! reads) and `__t_live` (every value that crosses a chunk boundary or is a root), and reads the
//! roots from `__t_live`. The operations are the tape's own text, unchanged and in order, and a
//! value stored in an `f64` reads back exactly: the numbers are those of the unchunked code
//! (and of [`crate::symbolic::sym::Tape::eval`]), bit for bit.
//!
//! The values that cross, and the symbols, are the named fields `s0, s1, …` of structs of their
//! own (`{prefix}_Live`, `{prefix}_Symbols`, declared beside the chunks), not the places of
//! `f64` arrays: rustc type-checks an index into an array through the `Index` trait, once per
//! access, and a tape of 12 000 operations makes as many accesses as operations — half of the
//! type checking of the 10-link spatial chain's crate, about 1 s of its release build, which
//! field accesses do not cost.
//!
//! A tape of at most `CHUNK_OPERATIONS` operations is emitted as it stands, so small models
//! keep the straight-line code of one function that the optimizer sees whole.
//!
//! The hot path's tape (`__mass_and_forcing`) has its chunk functions in modules of their own
//! beside the impl ([`chunked_in`]): rustc puts the items of one module into one codegen unit,
//! and optimizes codegen units in parallel, while nested in one function body they would all
//! be one unit on one thread.

use std::collections::HashMap;
use std::fmt::Write;

/// The size above which a tape is chunked (a smaller one is emitted as it stands).
pub const CHUNK_OPERATIONS: usize = 1000;

/// Operations per chunk function of a chunked tape. LLVM's code generation grows faster than a
/// function's size, so a chunk smaller than [`CHUNK_OPERATIONS`] builds faster.
pub const OPERATIONS_PER_CHUNK: usize = 250;

/// Chunk functions per module when [`chunked_in`] places them in modules of their own.
pub const CHUNKS_PER_MODULE: usize = 8;

/// One statement of a printed tape: `let {prefix}{k}: f64 = {rhs};`.
struct Statement<'a> {
    line: &'a str,
    /// The slots of the tape it reads.
    slots: Vec<usize>,
    /// The other locals it reads (the symbols: `__q0`, `__p1`, `__time`, …).
    symbols: Vec<&'a str>,
}

/// The identifiers of `text` that start with `__`.
fn locals(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|word| word.starts_with("__"))
}

/// The slot a local names, when it is `{prefix}{k}`.
fn slot(prefix: &str, local: &str) -> Option<usize> {
    let digits = local.strip_prefix(prefix)?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// Reads the statements of `code` as [`Tape::emit_rust`](crate::symbolic::sym::Tape::emit_rust)
/// prints them, statement `k` defining slot `k`.
fn statements<'a>(prefix: &str, code: &'a str) -> Result<Vec<Statement<'a>>, String> {
    code.lines()
        .enumerate()
        .map(|(k, line)| {
            let head = format!("let {prefix}{k}: f64 = ");
            let rhs = line
                .strip_prefix(&head)
                .filter(|rest| rest.ends_with(';'))
                .ok_or_else(|| format!("statement {k} of a tape is not `{head}…;`: {line}"))?;
            let (mut slots, mut symbols) = (Vec::new(), Vec::new());
            for local in locals(rhs) {
                match slot(prefix, local) {
                    Some(j) if j < k => slots.push(j),
                    Some(j) => {
                        return Err(format!("statement {k} of a tape reads slot {j}: {line}"));
                    }
                    None => symbols.push(local),
                }
            }
            Ok(Statement {
                line,
                slots,
                symbols,
            })
        })
        .collect()
}

/// A chunked tape whose chunk functions are items of their own (see [`chunked_in`]).
pub struct Chunked {
    /// The chunk functions: nested in the body, or `mod` items to place beside the impl.
    pub functions: String,
    /// The statements binding the symbols and calling the chunks in order.
    pub body: String,
    /// The roots' new expressions.
    pub roots: Vec<String>,
}

/// The chunked form of a printed tape (`code`, its root expressions `roots`), or `None` when it
/// has at most [`CHUNK_OPERATIONS`] operations and is emitted as it stands: the chunk
/// functions, the statements calling them and the roots' new expressions. The functions are
/// nested items (to place before the statements) when `modules` is `None`, and in modules
/// named `{base}{g}` when it is `Some(base)` (chunks `g·CHUNKS_PER_MODULE …` in module `g`),
/// to place at the level of the user's module. rustc compiles the items of
/// one module (outside any function) as one codegen unit, and codegen units in parallel: the
/// chunks of one function body all land in the unit of the user's module, compiled by one
/// thread, while modules of their own spread them over the cores the build has.
///
/// # Errors
/// Text that is not the tape's statements as printed (a bug of eom).
pub fn chunked_in(
    prefix: &str,
    code: &str,
    roots: &[String],
    modules: Option<&str>,
) -> Result<Option<Chunked>, String> {
    let statements = statements(prefix, code)?;
    if statements.len() <= CHUNK_OPERATIONS {
        return Ok(None);
    }
    let chunk_of = |k: usize| k / OPERATIONS_PER_CHUNK;
    // The places in `__live` of the values read outside their chunk, and of the roots.
    let mut live: HashMap<usize, usize> = HashMap::new();
    let place = |k: usize, live: &mut HashMap<usize, usize>| {
        let next = live.len();
        *live.entry(k).or_insert(next)
    };
    for (k, s) in statements.iter().enumerate() {
        for &j in &s.slots {
            if chunk_of(j) != chunk_of(k) {
                place(j, &mut live);
            }
        }
    }
    let root_slots: Vec<Option<usize>> = roots.iter().map(|r| slot(prefix, r)).collect();
    for &k in root_slots.iter().flatten() {
        place(k, &mut live);
    }
    // The symbols, in the order they are first read.
    let mut symbol_place: HashMap<&str, usize> = HashMap::new();
    let mut symbols: Vec<&str> = Vec::new();
    for s in &statements {
        for &name in &s.symbols {
            symbol_place.entry(name).or_insert_with(|| {
                symbols.push(name);
                symbols.len() - 1
            });
        }
    }
    let (symbol_count, live_count) = (symbols.len(), live.len());
    let mut functions = String::new();
    let mut out = String::new();
    let mut calls = String::new();
    let visibility = if modules.is_some() { "pub(super) " } else { "" };
    // The structs of the crossing values and of the symbols, declared beside the chunks (in the
    // user's module, where the chunks' modules reach them as `super::…`, or in the method's
    // body with them).
    let (live_type, symbols_type) = (format!("{prefix}_Live"), format!("{prefix}_Symbols"));
    let path = |name: &str| {
        if modules.is_some() {
            format!("super::{name}")
        } else {
            name.to_string()
        }
    };
    let (live_path, symbols_path) = (path(&live_type), path(&symbols_type));
    for (name, count) in [(&live_type, live_count), (&symbols_type, symbol_count)] {
        let _ = write!(
            functions,
            "#[doc(hidden)] #[allow(non_camel_case_types, clippy::all, clippy::pedantic, \
             clippy::nursery)] struct {name} {{"
        );
        for k in 0..count {
            let _ = write!(functions, " s{k}: f64,");
        }
        functions.push_str(" }\n");
    }
    for (c, chunk) in statements.chunks(OPERATIONS_PER_CHUNK).enumerate() {
        let first = c * OPERATIONS_PER_CHUNK;
        if let Some(base) = modules.filter(|_| c % CHUNKS_PER_MODULE == 0) {
            if c > 0 {
                functions.push_str("}\n");
            }
            let _ = writeln!(
                functions,
                "#[doc(hidden)] #[allow(non_snake_case, unused, clippy::all, clippy::pedantic, \
                 clippy::nursery)] mod {base}{} {{",
                c / CHUNKS_PER_MODULE
            );
        }
        let _ = writeln!(
            out,
            "#[inline(never)] {visibility}fn {prefix}_chunk{c}(__y: &{symbols_path}, \
             __live: &mut {live_path}) {{"
        );
        let mut read_symbols: Vec<&str> = chunk.iter().flat_map(|s| s.symbols.clone()).collect();
        read_symbols.sort_by_key(|name| symbol_place[name]);
        read_symbols.dedup();
        for name in read_symbols {
            let _ = writeln!(out, "let {name}: f64 = __y.s{};", symbol_place[name]);
        }
        let mut read_slots: Vec<usize> = chunk
            .iter()
            .flat_map(|s| s.slots.iter().copied())
            .filter(|&j| j < first)
            .collect();
        read_slots.sort_unstable();
        read_slots.dedup();
        for j in read_slots {
            let _ = writeln!(out, "let {prefix}{j}: f64 = __live.s{};", live[&j]);
        }
        for s in chunk {
            out.push_str(s.line);
            out.push('\n');
        }
        for k in first..first + chunk.len() {
            if let Some(at) = live.get(&k) {
                let _ = writeln!(out, "__live.s{at} = {prefix}{k};");
            }
        }
        out.push_str("}\n");
        functions.push_str(&out);
        out.clear();
        let _ = writeln!(
            calls,
            "{}{prefix}_chunk{c}(&{prefix}_symbols, &mut {prefix}_live);",
            modules.map_or(String::new(), |base| format!(
                "{base}{}::",
                c / CHUNKS_PER_MODULE
            ))
        );
    }
    if modules.is_some() {
        functions.push_str("}\n");
    }
    let _ = write!(out, "let {prefix}_symbols = {symbols_type} {{");
    for (k, name) in symbols.iter().enumerate() {
        let _ = write!(out, " s{k}: {name},");
    }
    out.push_str(" };\n");
    let _ = write!(out, "let mut {prefix}_live = {live_type} {{");
    for k in 0..live_count {
        let _ = write!(out, " s{k}: 0.0f64,");
    }
    out.push_str(" };\n");
    out.push_str(&calls);
    let roots = roots
        .iter()
        .zip(&root_slots)
        .map(|(root, k)| match k {
            Some(k) => format!("{prefix}_live.s{}", live[k]),
            None => root.clone(),
        })
        .collect();
    Ok(Some(Chunked {
        functions,
        body: out,
        roots,
    }))
}

#[cfg(test)]
mod tests {
    use super::{CHUNK_OPERATIONS, CHUNKS_PER_MODULE, OPERATIONS_PER_CHUNK, chunked_in};

    /// The chunked tape with its functions nested, as the emitter's `tape` emits it:
    /// functions, then statements, as one text.
    fn chunked(
        prefix: &str,
        code: &str,
        roots: &[String],
    ) -> Result<Option<(String, Vec<String>)>, String> {
        Ok(chunked_in(prefix, code, roots, None)?.map(|c| (c.functions + &c.body, c.roots)))
    }

    /// `__t0 = __q0 + 1`, then each slot the previous one times `__q1`.
    fn running_product(len: usize) -> String {
        let mut code = String::from("let __t0: f64 = __q0 + 1.0f64;\n");
        for k in 1..len {
            code.push_str(&format!("let __t{k}: f64 = __t{} * __q1;\n", k - 1));
        }
        code
    }

    #[test]
    fn small_tapes_are_emitted_as_they_stand() {
        let code = running_product(CHUNK_OPERATIONS);
        assert_eq!(chunked("__t", &code, &["__t0".into()]), Ok(None));
    }

    #[test]
    fn values_cross_chunks_through_the_live_array() {
        let len = CHUNK_OPERATIONS + 2;
        let code = running_product(len);
        let roots = vec![
            format!("__t{}", len - 1),
            "__q0".to_string(),
            "2.0f64".into(),
        ];
        let Ok(Some((text, roots))) = chunked("__t", &code, &roots) else {
            panic!("a tape of {len} operations is chunked");
        };
        // The last value of each chunk but the last crosses (places 0, 1, …), and the root is
        // read back from the place after them.
        let chunks = len.div_ceil(OPERATIONS_PER_CHUNK);
        assert!(chunks >= 2);
        assert_eq!(
            text.matches("#[inline(never)] fn __t_chunk").count(),
            chunks
        );
        let last = OPERATIONS_PER_CHUNK - 1;
        assert!(text.contains(&format!("__live.s0 = __t{last};")), "{text}");
        assert!(
            text.contains(&format!("let __t{last}: f64 = __live.s0;")),
            "{text}"
        );
        assert!(
            text.contains("let __t_symbols = __t_Symbols { s0: __q0, s1: __q1, };"),
            "{text}"
        );
        let root = format!("__t_live.s{}", chunks - 1);
        assert_eq!(roots, [root.as_str(), "__q0", "2.0f64"]);
    }

    #[test]
    fn chunks_in_modules_are_called_through_their_module() {
        // Enough chunks for two modules, the second one partly filled.
        let chunks = CHUNKS_PER_MODULE + 2;
        let len = (chunks - 1) * OPERATIONS_PER_CHUNK + 1;
        let code = running_product(len);
        let roots = vec![format!("__t{}", len - 1)];
        let Ok(Some(placed)) = chunked_in("__t", &code, &roots, Some("__eom_M_chunks")) else {
            panic!("a tape of {len} operations is chunked");
        };
        let functions = &placed.functions;
        assert_eq!(
            functions.matches("mod __eom_M_chunks").count(),
            2,
            "{functions}"
        );
        assert_eq!(
            functions.matches("pub(super) fn __t_chunk").count(),
            chunks,
            "{functions}"
        );
        // The first module ends before the second opens, after its last chunk.
        let second = functions
            .find("mod __eom_M_chunks1 {")
            .unwrap_or_else(|| panic!("{functions}"));
        let last_of_first = format!("fn __t_chunk{}(", CHUNKS_PER_MODULE - 1);
        let first_of_second = format!("fn __t_chunk{CHUNKS_PER_MODULE}(");
        assert!(functions[..second].contains(&last_of_first), "{functions}");
        assert!(
            functions[second..].contains(&first_of_second),
            "{functions}"
        );
        // The body calls every chunk once, in order, through its module; no function in it.
        let body = &placed.body;
        assert!(!body.contains("fn "), "{body}");
        for c in 0..chunks {
            let call = format!(
                "__eom_M_chunks{}::__t_chunk{c}(&__t_symbols, &mut __t_live);",
                c / CHUNKS_PER_MODULE
            );
            assert_eq!(body.matches(&call).count(), 1, "{call} in {body}");
        }
        // The same chunks as without modules, and the same roots.
        let Ok(Some((nested, nested_roots))) = chunked("__t", &code, &roots) else {
            panic!("a tape of {len} operations is chunked");
        };
        assert_eq!(placed.roots, nested_roots);
        assert_eq!(
            nested.matches("#[inline(never)] fn __t_chunk").count(),
            chunks
        );
    }

    #[test]
    fn text_that_is_not_a_tape_is_an_error() {
        let mut code = running_product(CHUNK_OPERATIONS + 1);
        code.push_str("let __t7: f64 = 1.0f64;\n");
        assert!(chunked("__t", &code, &[]).is_err());
    }
}
