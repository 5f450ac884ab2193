// A spatial body takes principal inertias or a 3 × 3 matrix, not a scalar.
#[eom::lagrangian(coordinates(a), body(mass = m, at = rot_x(a) * [0.0, 0.0, -l], rotation = rot_x(a), inertia = j))]
pub struct S { pub m: f64, pub l: f64, pub j: f64 }
fn main() {}
