// A spring joins two points.
#[eom::lagrangian(coordinates(x), particle(mass = m, at = [x, 0.0]), spring(k, between = ([x, 0.0])))]
pub struct S { pub m: f64, pub k: f64 }
fn main() {}
