//! Regressions of issue 17 ("never a silent wrong number") on how the generated code evaluates
//! the derived expressions, against the runtime entry point, which must give the same numbers
//! and the same errors.

// A failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use eom::{Error, Lagrangian, RuntimeModel};

mod chain_300 {
    include!("models/chain_300.rs");
}

macro_rules! model {
    ($name:ident, $text:ident, [$($field:ident),*], $($attr:tt)*) => {
        #[eom::lagrangian($($attr)*)]
        #[derive(Debug, Clone, Copy)]
        struct $name { $($field: f64),* }
        const $text: &str = stringify!($($attr)*);
    };
}

model!(
    ShiftedQuartic,
    SHIFTED_QUARTIC,
    [m, k, a],
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k / 4.0 * (x - a).powi(4),
);

model!(
    LogarithmicWell,
    LOGARITHMIC_WELL,
    [m, k],
    coordinates(x, y),
    kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)) + m / 2.0 * dot(x).powi(2) / y,
    potential = -k * x.ln() + k / 2.0 * y.powi(2),
    equilibrium(x = 1.0, y = 1.0),
);

/// `m ẍ = −k (x − a)³` at `x = a + d`, `x − a` exact: the forcing evaluated from expanded
/// monomials of size `k a³` was 43 % off at a = 1e3 and −0.5 instead of −1e-6 at a = 1e5.
#[test]
fn generated_accelerations_of_a_shifted_quartic_are_accurate() {
    let runtime = RuntimeModel::new(SHIFTED_QUARTIC, &["m", "k", "a"]).unwrap();
    for a in [1e3, 1e5, 1e7] {
        let d = 1.0 / 128.0;
        let model = ShiftedQuartic { m: 1.0, k: 1.0, a };
        let acc = model.accelerations(0.0, &[a + d], &[0.0], &[]).unwrap();
        let exact = -d * d * d;
        assert!(
            ((acc[0] - exact) / exact).abs() < 1e-14,
            "a = {a}: {} instead of {exact}",
            acc[0]
        );
        let f = model.forcing_at(0.0, &[a + d], &[0.0], &[]).unwrap();
        assert!(((f[0] - exact) / exact).abs() < 1e-14, "{}", f[0]);
        let point = model.linearize_at(&[a + d], &[]).unwrap();
        let k = point.model.stiffness()[(0, 0)];
        assert!(((k - 3.0 * d * d) / (3.0 * d * d)).abs() < 1e-14, "K = {k}");
        let nonlinear = runtime.nonlinear(&[1.0, 1.0, a]).unwrap();
        let same = nonlinear.accelerations(0.0, &[a + d], &[0.0], &[]).unwrap();
        assert_eq!(acc[0].to_bits(), same[0].to_bits());
    }
}

/// `f_x = k / x` is infinite at x = 0, and `M_xx = m (1 + 1/y)` at y = 0: an error naming the
/// entry and the state, never −inf or NaN accelerations.
#[test]
fn a_logarithmic_singularity_is_a_named_error() {
    let model = LogarithmicWell { m: 1.0, k: 2.0 };
    let runtime = RuntimeModel::new(LOGARITHMIC_WELL, &["m", "k"]).unwrap();
    let nonlinear = runtime.nonlinear(&[1.0, 2.0]).unwrap();
    let force = |e: &Error| match e {
        Error::NonFiniteResult {
            quantity,
            configuration,
            velocities,
            ..
        } => {
            quantity.contains("force f of `x`")
                && configuration == &[0.0, 1.0]
                && velocities == &[0.5, 0.0]
        }
        _ => false,
    };
    let generated = model
        .accelerations(0.0, &[0.0, 1.0], &[0.5, 0.0], &[])
        .unwrap_err();
    assert!(force(&generated), "{generated}");
    assert!(generated.to_string().contains("`x`"), "{generated}");
    let runtime_error = nonlinear
        .accelerations(0.0, &[0.0, 1.0], &[0.5, 0.0], &[])
        .unwrap_err();
    assert_eq!(generated, runtime_error);
    let forcing = model
        .forcing_at(0.0, &[0.0, 1.0], &[0.5, 0.0], &[])
        .unwrap_err();
    assert!(force(&forcing), "{forcing}");
    // The mass matrix at y = 0.
    let mass = model.mass_matrix_at(&[1.0, 0.0]).unwrap_err();
    assert!(
        matches!(&mass, Error::NonFiniteResult { quantity, .. } if quantity.contains("mass matrix entry (`x`, `x`)")),
        "{mass}"
    );
    let acc = model
        .accelerations(0.0, &[1.0, 0.0], &[0.0, 0.0], &[])
        .unwrap_err();
    assert!(
        matches!(&acc, Error::NonFiniteResult { quantity, .. } if quantity.contains("mass matrix entry")),
        "{acc}"
    );
    assert_eq!(
        acc,
        nonlinear
            .accelerations(0.0, &[1.0, 0.0], &[0.0, 0.0], &[])
            .unwrap_err()
    );
    // Away from the singularities, finite numbers as before.
    let a = model
        .accelerations(0.0, &[1.0, 1.0], &[0.0, 0.0], &[])
        .unwrap();
    assert!(
        (a[0] - 1.0).abs() < 1e-15 && (a[1] + 2.0).abs() < 1e-15,
        "{a}"
    );
}

/// The generated code of a 300-coordinate chain kept three 300 × 300 arrays (2.1 MB) on the
/// stack: `accelerations` in a spawned thread (2 MiB stack) aborted the process.
#[test]
fn a_300_coordinate_chain_accelerates_on_a_default_thread_stack() {
    let handle = std::thread::spawn(|| {
        let chain = chain_300::Chain300 { m: 2.0, k: 3.0 };
        let mut q = vec![0.0; 300];
        q[149] = 1.0;
        chain.accelerations(0.0, &q, &vec![0.0; 300], &[])
    });
    let acc = handle.join().unwrap().unwrap();
    // m ẍ = −k (2 x_i − x_{i−1} − x_{i+1}) (the last mass has one spring).
    for (i, &a) in acc.iter().enumerate() {
        let expected = match i {
            149 => -2.0 * 3.0 / 2.0,
            148 | 150 => 3.0 / 2.0,
            _ => 0.0,
        };
        assert!((a - expected).abs() < 1e-12, "ẍ_{i} = {a}");
    }
}
