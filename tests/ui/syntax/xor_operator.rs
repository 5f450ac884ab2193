#[eom::lagrangian(coordinates(x), kinetic = m / 2.0 * dot(x) ^ 2)]
pub struct S { pub m: f64 }
fn main() {}
