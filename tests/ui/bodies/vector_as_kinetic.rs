// The kinetic energy is a scalar.
#[eom::lagrangian(coordinates(x), kinetic = [1.0, 2.0])]
pub struct S { pub m: f64 }
fn main() {}
