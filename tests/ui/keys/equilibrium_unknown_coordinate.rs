#[eom::lagrangian(coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), equilibrium(y = 1.0))]
pub struct S { pub m: f64 }
fn main() {}
