// A body needs its centre of mass.
#[eom::lagrangian(coordinates(a), body(mass = m, rotation = rot(a), inertia = j))]
pub struct S { pub m: f64, pub j: f64 }
fn main() {}
