//! Every key of `#[lagrangian(...)]`, defined once.

/// `coordinates(q1, …)` — required.
pub const COORDINATES: &str = "coordinates";
/// `inputs(u1, …)`.
pub const INPUTS: &str = "inputs";
/// `kinetic = expr` — required.
pub const KINETIC: &str = "kinetic";
/// `potential = expr`.
pub const POTENTIAL: &str = "potential";
/// `dissipation = expr`.
pub const DISSIPATION: &str = "dissipation";
/// `force(F, along = x)`, repeatable.
pub const FORCE: &str = "force";
/// `along = x` inside `force(...)`.
pub const ALONG: &str = "along";
/// `generalized_force(q = expr, …)`, repeatable.
pub const GENERALIZED_FORCE: &str = "generalized_force";
/// `equilibrium(q = expr, …)` or `equilibrium(solve(q = guess, …))`.
pub const EQUILIBRIUM: &str = "equilibrium";
/// `solve(...)` inside `equilibrium(...)`.
pub const SOLVE: &str = "solve";
/// `crate = "path"`.
pub const CRATE: &str = "crate";

/// Every top-level key, in the order the docs list them.
pub const ALL: [&str; 9] = [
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

/// Names the language reserves (they cannot be coordinates, inputs or parameters).
pub const RESERVED: [&str; 3] = ["t", "PI", "dot"];
