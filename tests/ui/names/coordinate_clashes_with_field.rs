#[eom::lagrangian(coordinates(x, m), kinetic = m / 2.0 * dot(x).powi(2))]
pub struct S { pub m: f64 }
fn main() {}
