//! Particles and rigid bodies (their kinetic energy) and gravity (the potential energy of
//! every mass in a uniform field).
//!
//! - `particle(mass = m, at = p)`: `T += ½ m |ṗ|²`;
//! - `body(mass = m, at = c, rotation = R, inertia = I)`: `T += ½ m |ċ|² + ½ Ωᵀ I Ω`, with Ω the
//!   body-frame angular velocity, `skew(Ω) = Rᵀ Ṙ` (planar: `½ I θ̇²`); I is a scalar (planar),
//!   `[Ixx, Iyy, Izz]` (principal axes) or a symmetric 3 × 3 matrix;
//! - `gravity = g`: `V += −Σ m g·c` over the particles and bodies.
//!
//! ṗ is the total time derivative of p (see [`Motion`](crate::symbolic::lower::Motion)).

use super::value::{self, Rotation, Value};
use super::{Mechanism, Role};
use crate::symbolic::front::NodeId;
use crate::symbolic::front::keys::Keys;
use crate::symbolic::sym::ExprId;

/// A mass and where it is, for gravity.
#[derive(Clone, Debug)]
pub(crate) struct Mass {
    /// m.
    pub mass: ExprId,
    /// Its position (centre of mass).
    pub at: Vec<ExprId>,
}

/// What one particle or body contributes to T, kept in its parts for the equations of motion
/// in the structured form (see [`equations::inertial`](super::equations::inertial)).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Inertial {
    /// `½ m |ċ|²`: the mass m and the position c(q, t).
    Translation {
        /// m.
        mass: ExprId,
        /// c(q, t).
        at: Vec<ExprId>,
    },
    /// `½ Ωᵀ I Ω`: I in body axes (row-major 3 × 3, or one entry for a planar body) and the
    /// body-frame angular velocity Ω (three components, or θ̇ for a planar body).
    Rotation {
        /// I.
        inertia: Vec<ExprId>,
        /// Ω, linear in the velocities.
        omega: Vec<ExprId>,
    },
}

/// ½ m |ṗ|², the translational kinetic energy of a mass m at p.
fn translational(m: &mut Mechanism, mass: ExprId, at: &[ExprId]) -> ExprId {
    let velocity: Vec<ExprId> = at
        .iter()
        .map(|&x| m.motion.derivative(m.arena, x))
        .collect();
    let square = value::inner(m.arena, &velocity, &velocity);
    let half = m.arena.fraction(1, 2);
    m.arena.mul(&[half, mass, square])
}

/// Lowers every particle and body, adding their kinetic energy; returns the masses.
pub(crate) fn lower(m: &mut Mechanism, keys: &Keys) -> Vec<Mass> {
    let mut masses = Vec::new();
    for p in &keys.particles {
        let mass = m.lower(p.mass, Role::Constant("the mass of a particle"));
        let mass = m.scalar(mass, p.mass, "the mass of a particle");
        let at = m.lower(p.at, Role::Position("the position of a particle"));
        let at = m.vector(at, p.at, "the position `at` of a particle");
        let (Some(mass), Some(at)) = (mass, at) else {
            continue;
        };
        let t = translational(m, mass, &at);
        m.out.kinetic.push(t);
        m.out.inertial.push(Inertial::Translation {
            mass,
            at: at.clone(),
        });
        masses.push(Mass { mass, at });
    }
    for b in &keys.bodies {
        let mass = m.lower(b.mass, Role::Constant("the mass of a body"));
        let mass = m.scalar(mass, b.mass, "the mass of a body");
        let at = m.lower(b.at, Role::Position("the centre of mass of a body"));
        let at = m.vector(at, b.at, "the centre of mass `at` of a body");
        let rotation = rotation(m, b.rotation, b.angle);
        let inertia = m.lower(b.inertia, Role::Constant("the inertia of a body"));
        let (Some(mass), Some(at), Some(rotation)) = (mass, at, rotation) else {
            continue;
        };
        if at.len() != rotation.dimension() {
            m.error(
                b.at,
                format!(
                    "the centre of mass of a body with {} is a {}-vector, not a {}-vector",
                    Value::Rotation(rotation.clone()).type_name(),
                    rotation.dimension(),
                    at.len()
                ),
            );
            continue;
        }
        let Some(rotational) = rotational(m, &rotation, inertia.clone(), b.inertia) else {
            continue;
        };
        let t = translational(m, mass, &at);
        m.out.kinetic.push(t);
        m.out.kinetic.push(rotational);
        m.out.inertial.push(Inertial::Translation {
            mass,
            at: at.clone(),
        });
        if let Some(inertia) = inertia_matrix(m, &inertia) {
            m.out.inertial.push(Inertial::Rotation {
                inertia,
                omega: rotation.omega.clone(),
            });
        }
        masses.push(Mass { mass, at });
    }
    masses
}

/// A body's rotation: `rotation = R`, or `angle = θ` (planar).
fn rotation(m: &mut Mechanism, node: NodeId, angle: bool) -> Option<Rotation> {
    let v = m.lower(node, Role::Position("the rotation of a body"));
    if angle {
        let theta = m.scalar(v, node, "the `angle` of a body")?;
        let rate = m.motion.derivative(m.arena, theta);
        return Some(value::planar(m.arena, theta, rate));
    }
    match v {
        Value::Rotation(r) => Some(r),
        Value::Invalid => None,
        Value::Scalar(e) if m.arena.is_undefined(e) => None,
        other => {
            m.error(
                node,
                format!(
                    "the `rotation` of a body is a rotation (`rot(θ)`, `rot_x(θ)`, … and their products), not {}; a planar body may give `angle = θ` instead",
                    other.type_name()
                ),
            );
            None
        }
    }
}

/// ½ Ωᵀ I Ω for the inertia `inertia` (written at `node`) of a body turning by `r`.
fn rotational(m: &mut Mechanism, r: &Rotation, inertia: Value, node: NodeId) -> Option<ExprId> {
    let half = m.arena.fraction(1, 2);
    let omega = r.omega.clone();
    let energy = match (&inertia, r.dimension()) {
        (Value::Invalid, _) => return None,
        (Value::Scalar(e), _) if m.arena.is_undefined(*e) => return None,
        (Value::Scalar(i), 2) => {
            let square = m.arena.powi(omega[0], 2);
            m.arena.mul(&[half, *i, square])
        }
        (Value::Vector(principal), 3) if principal.len() == 3 => {
            let terms: Vec<ExprId> = principal
                .iter()
                .zip(&omega)
                .map(|(&i, &w)| {
                    let square = m.arena.powi(w, 2);
                    m.arena.mul(&[half, i, square])
                })
                .collect();
            m.arena.add(&terms)
        }
        (Value::Matrix(full), 3) => {
            if (0..3).any(|i| (0..3).any(|j| full[i * 3 + j] != full[j * 3 + i])) {
                m.error(node, "the inertia matrix of a body must be symmetric: entry (i, j) equal to entry (j, i)");
                return None;
            }
            let turned = value::apply(m.arena, full, &omega);
            let square = value::inner(m.arena, &omega, &turned);
            m.arena.mul2(half, square)
        }
        (other, dimension) => {
            let expected = if dimension == 2 {
                "a scalar (the moment of inertia about the plane's normal)"
            } else {
                "`[Ixx, Iyy, Izz]` (principal axes) or a symmetric `[[…], […], […]]`"
            };
            m.error(
                node,
                format!(
                    "the inertia of a body with {} is {expected}, not {}",
                    Value::Rotation(r.clone()).type_name(),
                    other.type_name()
                ),
            );
            return None;
        }
    };
    Some(energy)
}

/// The inertia of a body whose `rotational` energy was accepted, as a row-major matrix (one
/// entry for a planar body; principal moments on the diagonal).
fn inertia_matrix(m: &mut Mechanism, inertia: &Value) -> Option<Vec<ExprId>> {
    match inertia {
        Value::Scalar(i) => Some(vec![*i]),
        Value::Vector(principal) if principal.len() == 3 => {
            let zero = m.arena.zero();
            let mut full = vec![zero; 9];
            for (k, &i) in principal.iter().enumerate() {
                full[k * 3 + k] = i;
            }
            Some(full)
        }
        Value::Matrix(full) => Some(full.clone()),
        _ => None,
    }
}

/// `gravity = g`: `V += −Σ m g·c` over `masses`.
pub(crate) fn gravity(m: &mut Mechanism, node: Option<NodeId>, masses: &[Mass]) {
    let Some(node) = node else {
        return;
    };
    let g = m.lower(node, Role::Constant("gravity"));
    let Some(g) = m.vector(g, node, "`gravity`") else {
        return;
    };
    let first = m.out.potential.len();
    for mass in masses {
        if mass.at.len() != g.len() {
            m.error(
                node,
                format!(
                    "`gravity` is a {}-vector, but the masses' positions are {}-vectors: give gravity one component per axis",
                    g.len(),
                    mass.at.len()
                ),
            );
            return;
        }
        let height = value::inner(m.arena, &g, &mass.at);
        let minus_one = m.arena.minus_one();
        let v = m.arena.mul(&[minus_one, mass.mass, height]);
        m.out.potential.push(v);
    }
    m.out.gravity = Some(super::Gravity {
        field: g,
        terms: first..m.out.potential.len(),
    });
}
