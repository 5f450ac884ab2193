// A definition cannot take the name of a parameter.
#[eom::lagrangian(coordinates(x), define(m = [x, 0.0]), particle(mass = m, at = [x, 0.0]))]
pub struct S { pub m: f64 }
fn main() {}
