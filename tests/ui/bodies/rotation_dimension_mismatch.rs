// A planar rotation cannot turn a 3-vector.
#[eom::lagrangian(coordinates(a), particle(mass = m, at = rot(a) * [0.0, 0.0, 1.0]))]
pub struct S { pub m: f64 }
fn main() {}
