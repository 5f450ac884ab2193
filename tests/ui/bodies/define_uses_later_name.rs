// A definition may use only the names before it.
#[eom::lagrangian(coordinates(x), define(p = q + [1.0, 0.0], q = [x, 0.0]), particle(mass = m, at = p))]
pub struct S { pub m: f64 }
fn main() {}
