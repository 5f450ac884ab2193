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
/// `constraints(φ1, …)`: holonomic constraints `φ(q) = 0`.
pub(crate) const CONSTRAINTS: &str = "constraints";
/// `independent(q…)`: the coordinates a constrained model is linearized in.
pub(crate) const INDEPENDENT: &str = "independent";
/// `define(name = expr, …)`: named scalars, vectors and rotations.
pub(crate) const DEFINE: &str = "define";
/// `particle(mass = m, at = p)`, repeatable.
pub(crate) const PARTICLE: &str = "particle";
/// `body(mass = m, at = c, rotation = R, inertia = I)`, repeatable.
pub(crate) const BODY: &str = "body";
/// `gravity = g_vector`.
pub(crate) const GRAVITY: &str = "gravity";
/// `spring(k, between = (p1, p2), rest = l0)`, repeatable.
pub(crate) const SPRING: &str = "spring";
/// `damper(c, between = (p1, p2))`, repeatable.
pub(crate) const DAMPER: &str = "damper";
/// `torque(τ, on = R, axis = a)`, repeatable.
pub(crate) const TORQUE: &str = "torque";

/// `at = p` inside `force(...)`, `particle(...)` and `body(...)`.
pub(crate) const AT: &str = "at";
/// `mass = m` inside `particle(...)` and `body(...)`.
pub(crate) const MASS: &str = "mass";
/// `rotation = R` inside `body(...)`.
pub(crate) const ROTATION: &str = "rotation";
/// `angle = θ` inside `body(...)` (planar).
pub(crate) const ANGLE: &str = "angle";
/// `inertia = I` inside `body(...)`.
pub(crate) const INERTIA: &str = "inertia";
/// `between = (p1, p2)` inside `spring(...)` and `damper(...)`.
pub(crate) const BETWEEN: &str = "between";
/// `rest = l0` inside `spring(...)`.
pub(crate) const REST: &str = "rest";
/// `on = R` inside `torque(...)`.
pub(crate) const ON: &str = "on";
/// `axis = a` inside `torque(...)`.
pub(crate) const AXIS: &str = "axis";

/// Every top-level key, in the order the docs list them.
pub(crate) const ALL: [&str; 18] = [
    COORDINATES,
    INPUTS,
    DEFINE,
    KINETIC,
    POTENTIAL,
    DISSIPATION,
    PARTICLE,
    BODY,
    GRAVITY,
    SPRING,
    DAMPER,
    FORCE,
    TORQUE,
    GENERALIZED_FORCE,
    CONSTRAINTS,
    INDEPENDENT,
    EQUILIBRIUM,
    CRATE,
];

/// The keys whose arguments are read whole, even after an error (what an error leaves unread
/// inside their own parentheses is not reported again).
pub(crate) const READ_WHOLE: [&str; 10] = [
    DEFINE,
    CONSTRAINTS,
    PARTICLE,
    BODY,
    SPRING,
    DAMPER,
    FORCE,
    TORQUE,
    GENERALIZED_FORCE,
    EQUILIBRIUM,
];

/// The keys that may appear more than once.
pub(crate) const REPEATABLE: [&str; 7] = [
    FORCE,
    GENERALIZED_FORCE,
    PARTICLE,
    BODY,
    SPRING,
    DAMPER,
    TORQUE,
];

/// Time.
pub(crate) const TIME: &str = "t";
/// π.
pub(crate) const PI: &str = "PI";
/// `dot(q)`, a coordinate's velocity.
pub(crate) const DOT: &str = "dot";

/// `rot(θ)`: a planar rotation.
pub(crate) const ROT: &str = "rot";
/// `rot_x(θ)`: a rotation about x.
pub(crate) const ROT_X: &str = "rot_x";
/// `rot_y(θ)`: a rotation about y.
pub(crate) const ROT_Y: &str = "rot_y";
/// `rot_z(θ)`: a rotation about z.
pub(crate) const ROT_Z: &str = "rot_z";
/// `inner(v, w)`: the scalar product.
pub(crate) const INNER: &str = "inner";
/// `cross(v, w)`: the vector product (a scalar for 2-vectors).
pub(crate) const CROSS: &str = "cross";
/// `norm(v)`: the Euclidean length.
pub(crate) const NORM: &str = "norm";
/// `R.transpose()`.
pub(crate) const TRANSPOSE: &str = "transpose";
/// The components `v.x()`, `v.y()`, `v.z()`.
pub(crate) const COMPONENTS: [&str; 3] = ["x", "y", "z"];

/// The vector and rotation functions of the language.
pub(crate) const KINEMATIC_FUNCTIONS: [&str; 8] =
    [ROT, ROT_X, ROT_Y, ROT_Z, INNER, CROSS, NORM, TRANSPOSE];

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
