//! One route to each factorization: the solvers of the numeric part factor matrices only through
//! its linear-algebra layer (`numeric/linalg/`), never by calling nalgebra's or faer's
//! decompositions themselves. Checked on the sources.

use std::path::{Path, PathBuf};

/// What a solver file must not contain: faer itself, and nalgebra's decompositions.
const FORBIDDEN: &[&str] = &[
    "faer::",
    ".lu()",
    ".full_piv_lu()",
    ".cholesky()",
    ".qr()",
    ".svd(",
    ".singular_values()",
    ".symmetric_eigen()",
    ".symmetric_eigenvalues()",
    ".complex_eigenvalues()",
    ".schur()",
    ".try_inverse()",
    ".determinant()",
];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        panic!("cannot read {}", dir.display());
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n == "linalg") {
                continue;
            }
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn solvers_factor_only_through_the_linear_algebra_layer() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/numeric");
    let mut files = Vec::new();
    sources(&root, &mut files);
    assert!(files.len() > 5, "found only {files:?}");
    let mut found = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap_or_default();
        // Unit tests may build reference values any way they like.
        let code = text.split("#[cfg(test)]").next().unwrap_or_default();
        for (number, line) in code.lines().enumerate() {
            let trimmed = line.trim_start();
            if trimmed.starts_with("//") {
                continue;
            }
            for pattern in FORBIDDEN {
                if line.contains(pattern) {
                    found.push(format!(
                        "{}:{}: {}",
                        file.display(),
                        number + 1,
                        line.trim()
                    ));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "factorizations outside numeric/linalg/:\n{}",
        found.join("\n")
    );
}
