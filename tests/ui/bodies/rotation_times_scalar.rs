// A rotation cannot be scaled.
#[eom::lagrangian(coordinates(a), body(mass = m, at = [0.0, 0.0], rotation = 2.0 * rot(a), inertia = j))]
pub struct S { pub m: f64, pub j: f64 }
fn main() {}
