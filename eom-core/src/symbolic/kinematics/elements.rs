//! Springs and dampers between two points.
//!
//! - `spring(k, between = (p1, p2), rest = l0)`: `V += ½ k (|p1 − p2| − l0)²`; without `rest`,
//!   `V += ½ k |p1 − p2|²` (a zero-length spring, no square root);
//! - `damper(c, between = (p1, p2))`: `D += ½ c (d/dt |p1 − p2|)² = ½ c (d·ḋ)² / (d·d)` with
//!   `d = p1 − p2`, a dashpot along the line between the points.
//!
//! Both are singular where p1 = p2 (with a rest length, or for the damper).

use super::value;
use super::{Mechanism, Role};
use crate::symbolic::front::keys::Spring;
use crate::symbolic::sym::ExprId;

/// `p1 − p2` of an element, when both are vectors of one dimension.
fn separation(m: &mut Mechanism, element: &Spring, what: &'static str) -> Option<Vec<ExprId>> {
    let (n1, n2) = element.between;
    let p1 = m.lower(n1, Role::Position(what));
    let p2 = m.lower(n2, Role::Position(what));
    let p1 = m.vector(p1, n1, "each point of `between`");
    let p2 = m.vector(p2, n2, "each point of `between`");
    let (p1, p2) = (p1?, p2?);
    if p1.len() != p2.len() {
        m.error(
            n2,
            format!(
                "the two points of `between` are a {}-vector and a {}-vector: give them the same dimension",
                p1.len(),
                p2.len()
            ),
        );
        return None;
    }
    Some(
        p1.iter()
            .zip(&p2)
            .map(|(&a, &b)| m.arena.sub(a, b))
            .collect(),
    )
}

/// Every `spring(...)`.
pub(crate) fn springs(m: &mut Mechanism, list: &[Spring]) {
    for s in list {
        let k = m.lower(s.coefficient, Role::Constant("the stiffness of a spring"));
        let k = m.scalar(k, s.coefficient, "the stiffness of a spring");
        let rest = s.rest.map(|node| {
            let v = m.lower(node, Role::Constant("the rest length of a spring"));
            (m.scalar(v, node, "the rest length of a spring"), node)
        });
        let d = separation(m, s, "the end of a spring");
        let (Some(k), Some(d)) = (k, d) else {
            continue;
        };
        let square = value::inner(m.arena, &d, &d);
        let stretch = match rest {
            None => None,
            Some((None, _)) => continue,
            Some((Some(l0), _)) => Some(l0),
        };
        let half = m.arena.fraction(1, 2);
        let energy = match stretch {
            None => m.arena.mul(&[half, k, square]),
            Some(l0) => {
                let length = m.arena.sqrt(square);
                let extension = m.arena.sub(length, l0);
                let e2 = m.arena.powi(extension, 2);
                m.arena.mul(&[half, k, e2])
            }
        };
        m.out.potential.push(energy);
    }
}

/// Every `damper(...)`.
pub(crate) fn dampers(m: &mut Mechanism, list: &[Spring]) {
    for s in list {
        let c = m.lower(s.coefficient, Role::Constant("the coefficient of a damper"));
        let c = m.scalar(c, s.coefficient, "the coefficient of a damper");
        let d = separation(m, s, "the end of a damper");
        let (Some(c), Some(d)) = (c, d) else {
            continue;
        };
        let rate: Vec<ExprId> = d.iter().map(|&x| m.motion.derivative(m.arena, x)).collect();
        let along = value::inner(m.arena, &d, &rate);
        let square = value::inner(m.arena, &d, &d);
        let along2 = m.arena.powi(along, 2);
        let rate2 = m.arena.div(along2, square);
        let half = m.arena.fraction(1, 2);
        let d = m.arena.mul(&[half, c, rate2]);
        m.out.dissipation.push(d);
    }
}
