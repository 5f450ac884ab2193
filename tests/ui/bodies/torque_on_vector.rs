// `on` names a rotation, not a vector.
#[eom::lagrangian(coordinates(a), inputs(tau), body(mass = m, at = [0.0, 0.0], angle = a, inertia = j), torque(tau, on = [a, 0.0]))]
pub struct S { pub m: f64, pub j: f64 }
fn main() {}
