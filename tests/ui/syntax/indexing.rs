#[eom::lagrangian(coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k[0] * x)]
pub struct S { pub m: f64, pub k: f64 }
fn main() {}
