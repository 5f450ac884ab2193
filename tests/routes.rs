//! For conservative systems the Jacobian route (`K + H = −∂f/∂q`, `C + G = −∂f/∂q̇`)
//! and the energy route (`K = ∂²(V − T₀)/∂q²`, `C = ∂²D/∂q̇²`, G from the terms of T linear in
//! q̇) must agree. Both are expanded into the canonical form, so agreement is identity of text.

mod models;

use eom::{Lagrangian, MatrixKind};
use eom_core::symbolic::Derivation;
use models::*;

/// The derivation of a test model, by the macro's own path (`syn` and the lowering).
fn derivation<M: Lagrangian>(text: &str) -> Derivation {
    let parameters: Vec<String> = M::PARAMETERS.iter().map(|p| p.to_string()).collect();
    eom_core::bridge::__private::derive_general(text, &parameters).unwrap_or_else(|e| panic!("{e}"))
}

fn both_routes_agree<M: Lagrangian>(text: &str) {
    let mut d = derivation::<M>(text);
    let qe = d
        .equilibrium()
        .map(<[_]>::to_vec)
        .unwrap_or_else(|| panic!("no equilibrium"));
    let lin = d
        .linearized()
        .cloned()
        .unwrap_or_else(|| panic!("not linearized"));
    let (k, c, g) = d.energy_route(&qe);
    let show = |m: &Vec<Vec<eom_core::symbolic::sym::ExprId>>| -> Vec<Vec<String>> {
        m.iter()
            .map(|r| r.iter().map(|&e| d.arena().to_text(e)).collect())
            .collect()
    };
    assert_eq!(
        show(&lin.matrices[MatrixKind::Stiffness]),
        show(&k),
        "K of {text}"
    );
    assert_eq!(
        show(&lin.matrices[MatrixKind::Damping]),
        show(&c),
        "C of {text}"
    );
    assert_eq!(
        show(&lin.matrices[MatrixKind::Gyroscopic]),
        show(&g),
        "G of {text}"
    );
    assert!(
        lin.matrices[MatrixKind::Circulatory]
            .iter()
            .flatten()
            .all(|&e| d.arena().is_zero(e)),
        "H of {text}"
    );
}

#[test]
fn jacobian_and_energy_routes_agree_on_every_conservative_model() {
    both_routes_agree::<DoublePendulum>(DOUBLE_PENDULUM);
    both_routes_agree::<Chain3>(CHAIN3);
    both_routes_agree::<Torsion3>(TORSION3);
    both_routes_agree::<RotatingFrame>(ROTATING_FRAME);
    both_routes_agree::<InvertedPendulum>(INVERTED_PENDULUM);
    both_routes_agree::<HangingSpring>(HANGING_SPRING);
}

#[test]
fn routes_differ_for_a_follower_force_as_they_must() {
    // The energy route knows nothing of non-conservative forces: its K is k·I, while the
    // Jacobian route splits −∂f/∂q = [[k, −p], [0, k]] into K and H.
    let mut d = derivation::<FollowerForce>(FOLLOWER_FORCE);
    let qe = d.equilibrium().map(<[_]>::to_vec).unwrap_or_default();
    let (k, _, _) = d.energy_route(&qe);
    let lin = d
        .linearized()
        .cloned()
        .unwrap_or_else(|| panic!("not linearized"));
    assert_eq!(d.arena().to_text(k[0][1]), "0");
    assert_eq!(
        d.arena().to_text(lin.matrices[MatrixKind::Stiffness][0][1]),
        "-p/2"
    );
    assert_eq!(
        d.arena()
            .to_text(lin.matrices[MatrixKind::Circulatory][1][0]),
        "p/2"
    );
}
