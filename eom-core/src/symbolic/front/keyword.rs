//! Every keyword of `#[lagrangian(...)]` and of its expression language, defined once.

/// `coordinates(q1, …)` — required.
pub(crate) const COORDINATES: &str = "coordinates";
/// `inputs(u1, …)`.
pub(crate) const INPUTS: &str = "inputs";
/// `kinetic = expr` — required.
pub(crate) const KINETIC: &str = "kinetic";
/// `potential = expr`.
pub(crate) const POTENTIAL: &str = "potential";
/// `dissipation = expr`.
pub(crate) const DISSIPATION: &str = "dissipation";
/// `force(F, along = x)`, repeatable.
pub(crate) const FORCE: &str = "force";
/// `along = x` inside `force(...)`.
pub(crate) const ALONG: &str = "along";
/// `generalized_force(q = expr, …)`, repeatable.
pub(crate) const GENERALIZED_FORCE: &str = "generalized_force";
/// `equilibrium(q = expr, …)` or `equilibrium(solve(q = guess, …))`.
pub(crate) const EQUILIBRIUM: &str = "equilibrium";
/// `solve(...)` inside `equilibrium(...)`.
pub(crate) const SOLVE: &str = "solve";
/// `crate = "path"`.
pub(crate) const CRATE: &str = "crate";

/// Every top-level key, in the order the docs list them.
pub(crate) const ALL: [&str; 9] = [
    COORDINATES,
    INPUTS,
    KINETIC,
    POTENTIAL,
    DISSIPATION,
    FORCE,
    GENERALIZED_FORCE,
    EQUILIBRIUM,
    CRATE,
];

/// The keys whose arguments are read whole, even after an error (what an error leaves unread
/// inside their own parentheses is not reported again).
pub(crate) const READ_WHOLE: [&str; 3] = [FORCE, GENERALIZED_FORCE, EQUILIBRIUM];

/// The keys that may appear more than once.
pub(crate) const REPEATABLE: [&str; 2] = [FORCE, GENERALIZED_FORCE];

/// Time.
pub(crate) const TIME: &str = "t";
/// π.
pub(crate) const PI: &str = "PI";
/// `dot(q)`, a coordinate's velocity.
pub(crate) const DOT: &str = "dot";

/// Names the language reserves (they cannot be coordinates, inputs or parameters).
pub(crate) const RESERVED: [&str; 3] = [TIME, PI, DOT];

/// The paths that name π besides `PI`.
pub(crate) const PI_PATHS: [&str; 4] = [
    "std::f64::consts::PI",
    "core::f64::consts::PI",
    "f64::consts::PI",
    "consts::PI",
];

/// True for a word Rust reserves, which is never a name (`syn`'s list: what `syn::Ident`
/// refuses).
pub(crate) fn is_rust_keyword(word: &str) -> bool {
    matches!(
        word,
        "_" | "abstract"
            | "as"
            | "async"
            | "await"
            | "become"
            | "box"
            | "break"
            | "const"
            | "continue"
            | "crate"
            | "do"
            | "dyn"
            | "else"
            | "enum"
            | "extern"
            | "false"
            | "final"
            | "fn"
            | "for"
            | "if"
            | "impl"
            | "in"
            | "let"
            | "loop"
            | "macro"
            | "match"
            | "mod"
            | "move"
            | "mut"
            | "override"
            | "priv"
            | "pub"
            | "ref"
            | "return"
            | "Self"
            | "self"
            | "static"
            | "struct"
            | "super"
            | "trait"
            | "true"
            | "try"
            | "type"
            | "typeof"
            | "unsafe"
            | "unsized"
            | "use"
            | "virtual"
            | "where"
            | "while"
            | "yield"
    )
}
