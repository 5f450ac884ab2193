// `+` of a vector and a scalar, at the `+`.
#[eom::lagrangian(coordinates(x), define(p = [x, 0.0] + 1.0), particle(mass = m, at = p))]
pub struct S { pub m: f64 }
fn main() {}
