#[eom::lagrangian(coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), kinetic = m)]
pub struct S { pub m: f64 }
fn main() {}
