#[eom::lagrangian(coordinates(x, y), kinetic = m / 2.0 * dot(x, y).powi(2))]
pub struct S { pub m: f64 }
fn main() {}
