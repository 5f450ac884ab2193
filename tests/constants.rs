//! Numbers that are no longer symbols by the time code is generated: a literal equilibrium
//! inside each function of the language (`q_e = 0.3` turns `x.sin()` into `sin(0.3)`) and
//! functions of constants (`PI`, `PI * PI`, `2.0.sqrt()`, `exp(1.0)`, `2.0.powf(x)`). The
//! generated code must compile (every literal it prints is typed) and compute, operation for
//! operation, what the runtime entry point computes from the same text: the results are equal,
//! not close.

use eom::{Lagrangian, RuntimeModel};

/// Declares a one-coordinate model `$name { m, k }` with `#[lagrangian($attr)]` and its
/// attribute text as `$text`.
macro_rules! model {
    ($name:ident, $text:ident, $($attr:tt)*) => {
        #[eom::lagrangian($($attr)*)]
        #[derive(Debug, Clone, Copy)]
        struct $name {
            m: f64,
            k: f64,
        }
        const $text: &str = stringify!($($attr)*);
    };
}

// V = k/2 (x − 0.3)² F(x) has its equilibrium at x = 0.3 for any F, with K = k F(0.3): the
// linearized code evaluates F at the literal.
macro_rules! at_literal {
    ($name:ident, $text:ident, $f:ident $(, $arg:tt)?) => {
        model!(
            $name,
            $text,
            coordinates(x),
            kinetic = m / 2.0 * dot(x).powi(2),
            potential = k / 2.0 * (x - 0.3).powi(2) * x.$f($($arg)?),
            equilibrium(x = 0.3),
        );
    };
}

at_literal!(Sin, SIN, sin);
at_literal!(Cos, COS, cos);
at_literal!(Tan, TAN, tan);
at_literal!(Asin, ASIN, asin);
at_literal!(Acos, ACOS, acos);
at_literal!(Atan, ATAN, atan);
at_literal!(Sinh, SINH, sinh);
at_literal!(Cosh, COSH, cosh);
at_literal!(Tanh, TANH, tanh);
at_literal!(Exp, EXP, exp);
at_literal!(Ln, LN, ln);
at_literal!(Sqrt, SQRT, sqrt);
at_literal!(Powi, POWI, powi, 3);
at_literal!(Powf, POWF, powf, 1.5);

// The function form at a literal, and a function of a function.
model!(
    CallForm,
    CALL_FORM,
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k / 2.0 * (x - 0.25).powi(2) * (2.0 + cos(sin(x))),
    equilibrium(x = 0.25),
);

// Constants alone: a single PI, PI², √2, e, 2^x (with ln 2).
model!(
    OnePi,
    ONE_PI,
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k * PI * x.powi(2),
);
model!(
    PiSquared,
    PI_SQUARED,
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = 4.0 * PI * PI * k / 2.0 * x.powi(2),
);
model!(
    SqrtTwo,
    SQRT_TWO,
    coordinates(x),
    kinetic = 2.0.sqrt() * m / 2.0 * dot(x).powi(2),
    potential = 2.0.sqrt() * k / 2.0 * x.powi(2),
);
model!(
    ExpOne,
    EXP_ONE,
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = exp(1.0) * k / 2.0 * x.powi(2),
);
model!(
    PowfOfCoordinate,
    POWF_OF_COORDINATE,
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k * 2.0.powf(x) - k * ln(2.0) * x,
);

/// The macro's numbers against the runtime's from the same text: the linear model, an
/// operating point, accelerations and energy, all equal; returns the stiffness.
fn same_numbers<M: Lagrangian>(model: &M, text: &str) -> f64 {
    let parameters = model.parameter_values();
    let runtime = RuntimeModel::new(text, M::PARAMETERS).unwrap_or_else(|e| panic!("{text}: {e}"));
    let linear = model.linearize().unwrap_or_else(|e| panic!("{text}: {e}"));
    let expected = runtime
        .linearize(&parameters)
        .unwrap_or_else(|e| panic!("{text}: {e}"));
    assert_eq!(linear, expected, "{text}");
    let nonlinear = runtime
        .nonlinear(&parameters)
        .unwrap_or_else(|e| panic!("{text}: {e}"));
    let (q, dq) = ([0.35], [-0.7]);
    let point = model.linearize_at(&q, &[]);
    assert_eq!(point, nonlinear.linearize_at(&q, &[]), "{text}");
    let accelerations = model.accelerations(0.0, &q, &dq, &[]);
    assert_eq!(
        accelerations,
        nonlinear.accelerations(0.0, &q, &dq, &[]),
        "{text}"
    );
    let energy = model.energy(&q, &dq).unwrap_or_else(|e| panic!("{e}"));
    let expected = nonlinear.energy(&q, &dq).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(energy.to_bits(), expected.to_bits(), "{text}");
    linear.stiffness()[(0, 0)]
}

fn assert_close(got: f64, expected: f64, what: &str) {
    assert!(
        (got - expected).abs() <= 1e-14 * expected.abs().max(1.0),
        "{what}: {got} against {expected}"
    );
}

#[test]
fn a_literal_equilibrium_inside_each_function() {
    let (m, k) = (1.5, 2.0);
    let x = 0.3f64;
    let cases: [(f64, &str, f64); 14] = [
        (same_numbers(&Sin { m, k }, SIN), "sin", x.sin()),
        (same_numbers(&Cos { m, k }, COS), "cos", x.cos()),
        (same_numbers(&Tan { m, k }, TAN), "tan", x.tan()),
        (same_numbers(&Asin { m, k }, ASIN), "asin", x.asin()),
        (same_numbers(&Acos { m, k }, ACOS), "acos", x.acos()),
        (same_numbers(&Atan { m, k }, ATAN), "atan", x.atan()),
        (same_numbers(&Sinh { m, k }, SINH), "sinh", x.sinh()),
        (same_numbers(&Cosh { m, k }, COSH), "cosh", x.cosh()),
        (same_numbers(&Tanh { m, k }, TANH), "tanh", x.tanh()),
        (same_numbers(&Exp { m, k }, EXP), "exp", x.exp()),
        (same_numbers(&Ln { m, k }, LN), "ln", x.ln()),
        (same_numbers(&Sqrt { m, k }, SQRT), "sqrt", x.sqrt()),
        (same_numbers(&Powi { m, k }, POWI), "powi", x.powi(3)),
        (same_numbers(&Powf { m, k }, POWF), "powf", x.powf(1.5)),
    ];
    // K = k F(0.3).
    for (stiffness, name, f) in cases {
        assert_close(stiffness, k * f, name);
    }
    let stiffness = same_numbers(&CallForm { m, k }, CALL_FORM);
    assert_close(stiffness, k * (2.0 + 0.25f64.sin().cos()), "cos(sin(x))");
}

#[test]
fn functions_of_constants() {
    let (m, k) = (1.5, 2.0);
    let pi = std::f64::consts::PI;
    assert_close(same_numbers(&OnePi { m, k }, ONE_PI), 2.0 * pi * k, "PI");
    assert_close(
        same_numbers(&PiSquared { m, k }, PI_SQUARED),
        4.0 * pi * pi * k,
        "PI * PI",
    );
    assert_close(
        same_numbers(&SqrtTwo { m, k }, SQRT_TWO),
        2f64.sqrt() * k,
        "2.0.sqrt()",
    );
    let mass = SqrtTwo { m, k }
        .linearize()
        .unwrap_or_else(|e| panic!("{e}"))
        .mass()[(0, 0)];
    assert_close(mass, 2f64.sqrt() * m, "2.0.sqrt() in T");
    assert_close(
        same_numbers(&ExpOne { m, k }, EXP_ONE),
        1f64.exp() * k,
        "exp(1.0)",
    );
    assert_close(
        same_numbers(&PowfOfCoordinate { m, k }, POWF_OF_COORDINATE),
        k * 2f64.ln().powi(2),
        "2.0.powf(x)",
    );
}
