//! Loads on the mechanism, as virtual work:
//!
//! - `force(F, at = p)` with a vector F: `Q_i += F · ∂p/∂q_i`;
//! - `torque(τ, on = R, axis = a)`: a torque τ about the body-frame axis a of the body
//!   oriented by R, `Q_i += τ a · ∂Ω/∂q̇_i`;
//! - `torque(τ, on = R)` with a world-frame vector τ: `Q_i += τ · R ∂Ω/∂q̇_i` (R Ω is the
//!   world-frame angular velocity);
//! - planar, `torque(τ, on = R)` with a planar R: `Q_i += τ ∂θ̇/∂q̇_i`.
//!
//! (Ω is linear in q̇, so ∂Ω/∂q̇_i is the rotation's angular-velocity Jacobian.)

use super::value::{self, Value};
use super::{Mechanism, Role};
use crate::symbolic::front::keys::{Keys, Torque};
use crate::symbolic::sym::ExprId;

/// Every `force(F, at = p)`.
pub(crate) fn forces(m: &mut Mechanism, keys: &Keys) {
    for f in keys.forces.iter().filter(|f| f.at) {
        let force = m.lower(f.force, Role::Load("a force"));
        let force = m.vector(force, f.force, "the force of `force(F, at = p)`");
        let at = m.lower(
            f.point,
            Role::Position("the point of application of a force"),
        );
        let at = m.vector(at, f.point, "the point `at` of a force");
        let (Some(force), Some(at)) = (force, at) else {
            continue;
        };
        if force.len() != at.len() {
            m.error(
                f.force,
                format!(
                    "the force is a {}-vector but its point a {}-vector: give them the same dimension",
                    force.len(),
                    at.len()
                ),
            );
            continue;
        }
        let jacobian: Vec<Vec<ExprId>> = at.iter().map(|&x| m.gradient(x)).collect();
        let n = m.motion.coordinates.len();
        let work: Vec<ExprId> = (0..n)
            .map(|i| {
                let column: Vec<ExprId> = jacobian.iter().map(|row| row[i]).collect();
                value::inner(m.arena, &force, &column)
            })
            .collect();
        m.add_forces(work);
    }
}

/// Every `torque(...)`.
pub(crate) fn torques(m: &mut Mechanism, list: &[Torque]) {
    for t in list {
        let torque = m.lower(t.torque, Role::Load("a torque"));
        let on = m.lower(t.on, Role::Position("the rotation a torque acts on"));
        let axis = t
            .axis
            .map(|node| (m.lower(node, Role::Constant("the axis of a torque")), node));
        let rotation = match on {
            Value::Rotation(r) => r,
            Value::Invalid => continue,
            Value::Scalar(e) if m.arena.is_undefined(e) => continue,
            other => {
                m.error(
                    t.on,
                    format!(
                        "`on` names the rotation of the body the torque acts on (`rot(θ)`, `rot_x(θ)`, … and their products), not {}",
                        other.type_name()
                    ),
                );
                continue;
            }
        };
        // The torque's direction in the frame its angular-velocity Jacobian is taken in.
        let direction: Vec<ExprId> = match (rotation.dimension(), axis) {
            (2, None) => {
                let Some(tau) = m.scalar(torque, t.torque, "a planar torque") else {
                    continue;
                };
                vec![tau]
            }
            (2, Some((_, node))) => {
                m.error(node, "a planar torque acts about the plane's normal: write `torque(tau, on = R)` without `axis`");
                continue;
            }
            (_, Some((axis, node))) => {
                let tau = m.scalar(torque, t.torque, "a torque about an `axis`");
                let axis = m.vector(axis, node, "the `axis` of a torque");
                let (Some(tau), Some(axis)) = (tau, axis) else {
                    continue;
                };
                if axis.len() != 3 {
                    m.error(
                        node,
                        "the `axis` of a torque on a 3-D rotation is a 3-vector",
                    );
                    continue;
                }
                axis.iter().map(|&a| m.arena.mul2(tau, a)).collect()
            }
            (_, None) => {
                let Some(tau) = m.vector(
                    torque,
                    t.torque,
                    "a torque without `axis` (a world-frame vector)",
                ) else {
                    continue;
                };
                if tau.len() != 3 {
                    m.error(t.torque, "a torque on a 3-D rotation is a 3-vector");
                    continue;
                }
                // τ · R ∂Ω/∂q̇ = (Rᵀ τ) · ∂Ω/∂q̇.
                let rt = value::transpose(&rotation.matrix, 3);
                value::apply(m.arena, &rt, &tau)
            }
        };
        let jacobian: Vec<Vec<ExprId>> = rotation
            .omega
            .iter()
            .map(|&w| m.velocity_gradient(w))
            .collect();
        let n = m.motion.coordinates.len();
        let work: Vec<ExprId> = (0..n)
            .map(|i| {
                let column: Vec<ExprId> = jacobian.iter().map(|row| row[i]).collect();
                value::inner(m.arena, &direction, &column)
            })
            .collect();
        m.add_forces(work);
    }
}
