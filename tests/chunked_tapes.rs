//! A model big enough that the generated code splits its largest tapes into chunk functions
//! (more than 1000 operations each: the 4-link spatial chain's `linearize_at`, `forcing_at`,
//! `mass_matrix_at` and `accelerations`), against the runtime entry point, which evaluates the
//! same tapes unchunked: every number equal bit for bit.

use eom::{Lagrangian, MatrixKind};

macro_rules! model {
    ($name:ident, $text:ident, [$($field:ident),*], $($attr:tt)*) => {
        #[eom::lagrangian($($attr)*)]
        #[derive(Debug, Clone, Copy)]
        struct $name { $($field: f64),* }
        const $text: &str = stringify!($($attr)*);
    };
}

// scripts/sympy_bodies.py's `chain_text(4)`: two angles per spherical joint, rigid links.
model!(
    SpatialChain4,
    SPATIAL_CHAIN4,
    [m, l, jx, jy, jz, g],
    coordinates(a1, b1, a2, b2, a3, b3, a4, b4),
    define(
        link1 = rot_x(a1) * rot_y(b1),
        link2 = link1 * rot_x(a2) * rot_y(b2),
        link3 = link2 * rot_x(a3) * rot_y(b3),
        link4 = link3 * rot_x(a4) * rot_y(b4),
        joint2 = link1 * [0.0, 0.0, -l],
        joint3 = joint2 + link2 * [0.0, 0.0, -l],
        joint4 = joint3 + link3 * [0.0, 0.0, -l]
    ),
    body(
        mass = m,
        at = link1 * [0.0, 0.0, -l / 2.0],
        rotation = link1,
        inertia = [jx, jy, jz]
    ),
    body(
        mass = m,
        at = joint2 + link2 * [0.0, 0.0, -l / 2.0],
        rotation = link2,
        inertia = [jx, jy, jz]
    ),
    body(
        mass = m,
        at = joint3 + link3 * [0.0, 0.0, -l / 2.0],
        rotation = link3,
        inertia = [jx, jy, jz]
    ),
    body(
        mass = m,
        at = joint4 + link4 * [0.0, 0.0, -l / 2.0],
        rotation = link4,
        inertia = [jx, jy, jz]
    ),
    gravity = [0.0, 0.0, -g],
);

const CHAIN: SpatialChain4 = SpatialChain4 {
    m: 0.8,
    l: 0.5,
    jx: 0.02,
    jy: 0.018,
    jz: 0.003,
    g: 9.81,
};

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|x| x.to_bits()).collect()
}

/// Pseudo-random states (a fixed LCG), angles in ±3 rad and rates in ±3 rad/s.
fn states(count: usize) -> Vec<([f64; 8], [f64; 8])> {
    let mut seed = 2026u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 6.0 - 3.0
    };
    (0..count)
        .map(|_| {
            (
                std::array::from_fn(|_| next()),
                std::array::from_fn(|_| next()),
            )
        })
        .collect()
}

fn runtime() -> eom::NonlinearRuntime {
    eom::RuntimeModel::new(SPATIAL_CHAIN4, SpatialChain4::PARAMETERS)
        .and_then(|m| m.nonlinear(&CHAIN.parameter_values()))
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn chunked_nonlinear_functions_equal_the_runtime_bit_for_bit() {
    let runtime = runtime();
    for (q, dq) in states(20) {
        let ok = |r: Result<eom::nalgebra::DVector<f64>, eom::Error>| {
            r.unwrap_or_else(|e| panic!("q = {q:?}: {e}"))
        };
        assert_eq!(
            bits(ok(CHAIN.accelerations(0.0, &q, &dq, &[])).as_slice()),
            bits(ok(runtime.accelerations(0.0, &q, &dq, &[])).as_slice()),
            "accelerations at q = {q:?}, q̇ = {dq:?}"
        );
        assert_eq!(
            bits(ok(CHAIN.forcing_at(0.0, &q, &dq, &[])).as_slice()),
            bits(ok(runtime.forcing_at(0.0, &q, &dq, &[])).as_slice()),
            "f at q = {q:?}, q̇ = {dq:?}"
        );
        let mass = CHAIN.mass_matrix_at(&q).unwrap_or_else(|e| panic!("{e}"));
        let expected = runtime.mass_matrix_at(&q).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            bits(mass.as_slice()),
            bits(expected.as_slice()),
            "M at q = {q:?}"
        );
        let energy = (CHAIN.energy(&q, &dq), runtime.energy(&q, &dq));
        assert_eq!(
            energy.0.map(f64::to_bits).ok(),
            energy.1.map(f64::to_bits).ok()
        );
        let jacobi = (
            CHAIN.jacobi_integral(&q, &dq),
            runtime.jacobi_integral(&q, &dq),
        );
        assert_eq!(
            jacobi.0.map(f64::to_bits).ok(),
            jacobi.1.map(f64::to_bits).ok()
        );
    }
}

#[test]
fn chunked_operating_points_equal_the_runtime_bit_for_bit() {
    let runtime = runtime();
    for (q, _) in states(10) {
        let point = CHAIN
            .linearize_at(&q, &[])
            .unwrap_or_else(|e| panic!("{e}"));
        let expected = runtime
            .linearize_at(&q, &[])
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            bits(point.residual.as_slice()),
            bits(expected.residual.as_slice())
        );
        assert_eq!(
            bits(point.residual_scale.as_slice()),
            bits(expected.residual_scale.as_slice())
        );
        for kind in MatrixKind::ALL {
            assert_eq!(
                bits(point.model.matrix(kind).as_slice()),
                bits(expected.model.matrix(kind).as_slice()),
                "{kind:?} at q = {q:?}"
            );
        }
    }
}
