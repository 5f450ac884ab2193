// Functions take scalars.
#[eom::lagrangian(coordinates(x), particle(mass = m, at = [x, 0.0]), potential = k * [x, 0.0].sin())]
pub struct S { pub m: f64, pub k: f64 }
fn main() {}
