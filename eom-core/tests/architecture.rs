//! The layout of eom-core, checked on its sources: three parts with arrows one way only.
//!
//! - `symbolic/` never reaches the numeric part, the bridge, nalgebra or faer;
//! - `numeric/` never reaches the symbolic part, the bridge, or the syntax crates (syn, quote,
//!   proc-macro2);
//! - `bridge/` may use both;
//! - the shared vocabulary at the top (`error.rs`, `matrices.rs`) reaches no part.
//!
//! A reference is any path in code or in doc links: `crate::numeric::…`, `use nalgebra…`, or a
//! chain of `super::` that climbs out of the file's own part.

use std::path::{Path, PathBuf};

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Part {
    Symbolic,
    Numeric,
    Bridge,
    Shared,
}

impl Part {
    /// The paths a file of this part must not name.
    fn forbidden(self) -> &'static [&'static str] {
        match self {
            Part::Symbolic => &[
                "crate::numeric",
                "crate::bridge",
                "nalgebra::",
                "faer::",
                "serde::",
            ],
            Part::Numeric => &[
                "crate::symbolic",
                "crate::bridge",
                "syn::",
                "quote::",
                "proc_macro2::",
            ],
            Part::Bridge => &[],
            Part::Shared => &[
                "crate::symbolic",
                "crate::numeric",
                "crate::bridge",
                "nalgebra::",
                "faer::",
                "syn::",
            ],
        }
    }
}

/// The part a source file (relative to `src/`) belongs to, and how many modules deep it sits
/// inside that part (`symbolic/mod.rs` is 0, `symbolic/derive.rs` 1, `symbolic/sym/arena.rs` 2).
fn classify(relative: &Path) -> (Part, usize) {
    let parts: Vec<String> = relative
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect();
    let part = match parts.first().map(String::as_str) {
        Some("symbolic") => Part::Symbolic,
        Some("numeric") => Part::Numeric,
        Some("bridge") => Part::Bridge,
        _ => Part::Shared,
    };
    let is_mod = parts.last().is_some_and(|f| f == "mod.rs" || f == "lib.rs");
    let depth = parts.len().saturating_sub(if is_mod { 2 } else { 1 });
    (part, depth)
}

/// Every reference of `source` (a file of `part`, `depth` modules inside it) across a forbidden
/// edge, as `line: text`.
fn violations(part: Part, depth: usize, source: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (number, line) in source.lines().enumerate() {
        let code = line.trim_start();
        // Plain comments are prose; doc comments and code are references.
        if code.starts_with("//") && !code.starts_with("///") && !code.starts_with("//!") {
            continue;
        }
        for path in part.forbidden() {
            let found = line.match_indices(path).any(|(at, _)| {
                // The start of a path: not the tail of a longer identifier, and not a segment
                // of another path (generated code names `__eom::nalgebra::…`, the user's
                // re-export, in text).
                let before = line[..at].chars().next_back();
                !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':')
            });
            if found {
                out.push(format!("{}: `{path}` in `{}`", number + 1, line.trim()));
            }
        }
        if part != Part::Shared && part != Part::Bridge {
            for (at, _) in line.match_indices("super::") {
                if line[..at].ends_with("super::") {
                    continue; // counted from the first `super::` of the chain
                }
                let mut climbs = 0;
                let mut rest = &line[at..];
                while let Some(tail) = rest.strip_prefix("super::") {
                    climbs += 1;
                    rest = tail;
                }
                if climbs > depth {
                    out.push(format!(
                        "{}: `super::` × {climbs} leaves the part in `{}`",
                        number + 1,
                        line.trim()
                    ));
                }
            }
        }
    }
    out
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn each_part_imports_only_what_it_may() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    assert!(
        files.len() > 20,
        "eom-core/src should hold the three parts: found {files:?}"
    );
    let mut seen = [false; 3];
    let mut report = Vec::new();
    for file in &files {
        let relative = file.strip_prefix(&src).unwrap_or(file);
        let (part, depth) = classify(relative);
        match part {
            Part::Symbolic => seen[0] = true,
            Part::Numeric => seen[1] = true,
            Part::Bridge => seen[2] = true,
            Part::Shared => {}
        }
        let text = std::fs::read_to_string(file).unwrap_or_default();
        for v in violations(part, depth, &text) {
            report.push(format!("{} ({part:?}) line {v}", relative.display()));
        }
    }
    assert_eq!(
        seen, [true; 3],
        "symbolic/, numeric/ and bridge/ must all exist"
    );
    assert!(
        report.is_empty(),
        "imports across a forbidden edge:\n{}",
        report.join("\n")
    );
}

#[test]
fn the_checker_catches_each_forbidden_edge() {
    // Each line below, added to a file of that part, must be reported.
    let cases = [
        (Part::Symbolic, 1, "use crate::numeric::LinearModel;"),
        (Part::Symbolic, 1, "use crate::bridge::RuntimeModel;"),
        (Part::Symbolic, 2, "use nalgebra::DMatrix;"),
        (Part::Symbolic, 1, "use faer::Mat;"),
        (Part::Symbolic, 1, "/// See [`crate::numeric::Modes`]."),
        (Part::Symbolic, 1, "use super::super::numeric::Modes;"),
        (Part::Numeric, 1, "use crate::symbolic::Derivation;"),
        (Part::Numeric, 2, "use crate::bridge::Lagrangian;"),
        (Part::Numeric, 1, "let e: syn::Expr = todo!();"),
        (Part::Numeric, 0, "use super::symbolic::Derivation;"),
        (Part::Shared, 0, "use crate::numeric::LinearModel;"),
    ];
    for (part, depth, line) in cases {
        assert!(
            !violations(part, depth, line).is_empty(),
            "not caught in {part:?} (depth {depth}): {line}"
        );
    }
    // And these are allowed.
    let allowed = [
        (Part::Symbolic, 2, "use super::super::derive::Derivation;"),
        (Part::Symbolic, 1, "use crate::symbolic::sym::Arena;"),
        (Part::Symbolic, 1, "use crate::{Error, MatrixKind};"),
        (Part::Numeric, 2, "use super::super::linalg::backend;"),
        (
            Part::Numeric,
            1,
            "// the numeric part never sees crate::symbolic",
        ),
        (Part::Bridge, 1, "use crate::symbolic::Derivation;"),
        (Part::Bridge, 1, "use crate::numeric::LinearModel;"),
        (Part::Numeric, 1, "let nalgebra_free = 1;"),
        (Part::Symbolic, 1, "//! Never depends on nalgebra."),
        (
            Part::Symbolic,
            1,
            "out.push_str(\"__eom::nalgebra::DVector::zeros(3)\");",
        ),
    ];
    for (part, depth, line) in allowed {
        assert_eq!(
            violations(part, depth, line),
            Vec::<String>::new(),
            "wrongly reported in {part:?}: {line}"
        );
    }
}

#[test]
fn files_are_classified_by_their_folder() {
    assert_eq!(
        classify(Path::new("symbolic/sym/arena.rs")),
        (Part::Symbolic, 2)
    );
    assert_eq!(classify(Path::new("symbolic/mod.rs")), (Part::Symbolic, 0));
    assert_eq!(classify(Path::new("numeric/modal.rs")), (Part::Numeric, 1));
    assert_eq!(classify(Path::new("bridge/runtime.rs")), (Part::Bridge, 1));
    assert_eq!(classify(Path::new("matrices.rs")), (Part::Shared, 0));
}
