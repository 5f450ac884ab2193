//! Prepares the README and the longer documents for rustdoc, so that the crate's documentation
//! shows what GitHub shows: images under `docs/` are embedded as data URIs (a relative path does
//! not resolve from `target/doc/eom/`), and links to the repository's Markdown files become
//! links to the pages of `eom::guide`. The originals stay plain Markdown for reading in the
//! repository.

use std::path::Path;

/// Markdown files of the repository that have a page in `eom::guide`, and that page's path.
const PAGES: [(&str, &str); 3] = [
    ("benches/README.md", "crate::guide::performance"),
    ("docs/reference_cases.md", "crate::guide::reference_cases"),
    ("docs/response.md", "crate::guide::response"),
];

fn main() {
    let out = std::env::var("OUT_DIR").unwrap_or_else(|_| ".".to_string());
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=docs");
    let mut files = vec!["README.md"];
    files.extend(PAGES.iter().map(|(file, _)| *file));
    for file in files {
        println!("cargo:rerun-if-changed={file}");
        let text = std::fs::read_to_string(file).unwrap_or_else(|e| {
            // A build script reports by failing the build; the message says which file.
            panic!("eom's build script cannot read {file}: {e}")
        });
        let name = file.replace('/', "_");
        let target = Path::new(&out).join(name);
        if let Err(e) = std::fs::write(&target, for_rustdoc(&text)) {
            panic!("eom's build script cannot write {}: {e}", target.display());
        }
    }
}

/// The Markdown `text` with `](docs/….png)` images inlined and `](file.md)` links to the guide.
fn for_rustdoc(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find("](") {
        out.push_str(&rest[..at + 2]);
        rest = &rest[at + 2..];
        let end = rest.find(')').unwrap_or(rest.len());
        let target = &rest[..end];
        if target.starts_with("docs/") && target.ends_with(".png") {
            match std::fs::read(target) {
                Ok(bytes) => {
                    out.push_str("data:image/png;base64,");
                    out.push_str(&base64(&bytes));
                }
                Err(e) => panic!("eom's build script cannot read the image {target}: {e}"),
            }
        } else if let Some((_, page)) = PAGES.iter().find(|(file, _)| *file == target) {
            out.push_str(page);
        } else {
            out.push_str(target);
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// Standard base64 with padding (RFC 4648 §4).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(char::from(ALPHABET[(n >> shift) as usize & 63]));
            } else {
                out.push('=');
            }
        }
    }
    out
}
