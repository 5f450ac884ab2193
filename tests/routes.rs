//! For conservative systems the Jacobian route (`K + H = −∂f/∂q`, `C + G = −∂f/∂q̇`)
//! and the energy route (`K = ∂²(V − T₀)/∂q²`, `C = ∂²D/∂q̇²`, G from the terms of T linear in
//! q̇) must agree. Both are expanded into the canonical form, so agreement is identity of text.

mod models;

use eom::Lagrangian;
use models::*;

fn both_routes_agree<M: Lagrangian>(text: &str) {
    let model = runtime::<M>(text);
    let mut d = model.derivation().clone();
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
    assert_eq!(show(&lin.stiffness), show(&k), "K of {text}");
    assert_eq!(show(&lin.damping), show(&c), "C of {text}");
    assert_eq!(show(&lin.gyroscopic), show(&g), "G of {text}");
    assert!(
        lin.circulatory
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
    let model = runtime::<FollowerForce>(FOLLOWER_FORCE);
    let mut d = model.derivation().clone();
    let qe = d.equilibrium().map(<[_]>::to_vec).unwrap_or_default();
    let (k, _, _) = d.energy_route(&qe);
    let lin = d
        .linearized()
        .cloned()
        .unwrap_or_else(|| panic!("not linearized"));
    assert_eq!(d.arena().to_text(k[0][1]), "0");
    assert_eq!(d.arena().to_text(lin.stiffness[0][1]), "-p/2");
    assert_eq!(d.arena().to_text(lin.circulatory[1][0]), "p/2");
}
