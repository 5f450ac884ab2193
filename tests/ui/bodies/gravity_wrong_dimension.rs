// Planar masses with a 3-D gravity vector.
#[eom::lagrangian(coordinates(a), particle(mass = m, at = l * [a.sin(), -a.cos()]), gravity = [0.0, 0.0, -g])]
pub struct S { pub m: f64, pub l: f64, pub g: f64 }
fn main() {}
