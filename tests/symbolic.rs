//! Snapshots of the symbolic linearized matrices (read them: each was checked by hand against
//! the closed forms in the comments), and the runtime entry point against the macro.

mod models;

use eom::Lagrangian;
use models::*;

#[test]
fn double_pendulum_symbolic() {
    // Expected (reference case MEIR-DP-LAGRANGE): M = m[[l1², l1·l2/2], [l1·l2/2, l2²/3]],
    // K = m·g·diag(l1, l2/2), B = [l1, l2]ᵀ, C = G = H = 0.
    insta::assert_snapshot!(DoublePendulum::symbolic().to_string());
}

#[test]
fn three_dof_chain_symbolic() {
    // Expected (reference case MEIR-3DOF-EIG): M = m·diag(1, 1, 2), K = k[[2, −1, 0], [−1, 3, −2], [0, −2, 2]].
    insta::assert_snapshot!(Chain3::symbolic().linear_matrices());
}

#[test]
fn torsional_three_disks_symbolic() {
    // Expected (reference case MEIR-TORSION-RBM): M = diag(I1, I2, I3),
    // K = [[k1, −k1, 0], [−k1, k1 + k2, −k2], [0, −k2, k2]].
    insta::assert_snapshot!(Torsion3::symbolic().linear_matrices());
}

#[test]
fn rotating_frame_symbolic() {
    // Expected: G = [[0, −2mΩ], [2mΩ, 0]], K = diag(kx − mΩ², ky − mΩ²).
    insta::assert_snapshot!(RotatingFrame::symbolic().linear_matrices());
}

#[test]
fn runtime_entry_point_gives_the_macros_text() {
    assert_eq!(
        runtime::<DoublePendulum>(DOUBLE_PENDULUM).symbolic(),
        DoublePendulum::symbolic()
    );
    assert_eq!(runtime::<Chain3>(CHAIN3).symbolic(), Chain3::symbolic());
    assert_eq!(
        runtime::<Torsion3>(TORSION3).symbolic(),
        Torsion3::symbolic()
    );
    assert_eq!(
        runtime::<RotatingFrame>(ROTATING_FRAME).symbolic(),
        RotatingFrame::symbolic()
    );
    assert_eq!(
        runtime::<InvertedPendulum>(INVERTED_PENDULUM).symbolic(),
        InvertedPendulum::symbolic()
    );
    assert_eq!(
        runtime::<HangingSpring>(HANGING_SPRING).symbolic(),
        HangingSpring::symbolic()
    );
    assert_eq!(
        runtime::<FollowerForce>(FOLLOWER_FORCE).symbolic(),
        FollowerForce::symbolic()
    );
}

fn same_numbers<M: Lagrangian>(model: &M, text: &str) {
    let by_macro = model.linearize().unwrap_or_else(|e| panic!("{e}"));
    let by_runtime = runtime::<M>(text)
        .linearize(&model.parameter_values())
        .unwrap_or_else(|e| panic!("{e}"));
    // The two evaluate the same tape, operation for operation: the matrices are identical.
    assert_eq!(by_macro, by_runtime);
}

#[test]
fn runtime_entry_point_gives_the_macros_matrices() {
    same_numbers(
        &DoublePendulum {
            m: 1.3,
            l1: 0.7,
            l2: 1.1,
            g: 9.81,
        },
        DOUBLE_PENDULUM,
    );
    same_numbers(&Chain3 { m: 1.5, k: 4.0 }, CHAIN3);
    same_numbers(
        &Torsion3 {
            i1: 1.0,
            i2: 2.0,
            i3: 3.0,
            k1: 1.0,
            k2: 2.0,
        },
        TORSION3,
    );
    same_numbers(
        &RotatingFrame {
            m: 2.0,
            omega: 0.7,
            kx: 5.0,
            ky: 9.0,
        },
        ROTATING_FRAME,
    );
    same_numbers(
        &InvertedPendulum {
            m: 1.5,
            l: 0.8,
            g: 9.81,
        },
        INVERTED_PENDULUM,
    );
    same_numbers(
        &HangingSpring {
            m: 2.0,
            k: 50.0,
            g: 9.81,
            c: 0.3,
        },
        HANGING_SPRING,
    );
    same_numbers(
        &FollowerForce {
            m: 1.0,
            k: 3.0,
            p: 0.4,
        },
        FOLLOWER_FORCE,
    );
}

#[test]
fn symbolic_text_is_deterministic() {
    let first = runtime::<DoublePendulum>(DOUBLE_PENDULUM)
        .symbolic()
        .to_string();
    for _ in 0..5 {
        assert_eq!(
            runtime::<DoublePendulum>(DOUBLE_PENDULUM)
                .symbolic()
                .to_string(),
            first
        );
    }
}
