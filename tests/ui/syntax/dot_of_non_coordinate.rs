#[eom::lagrangian(coordinates(x), kinetic = m / 2.0 * dot(m).powi(2))]
pub struct S { pub m: f64 }
fn main() {}
