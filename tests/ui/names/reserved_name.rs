#[eom::lagrangian(coordinates(t), kinetic = m / 2.0 * dot(t).powi(2))]
pub struct S { pub m: f64 }
fn main() {}
