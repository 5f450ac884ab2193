#[eom::lagrangian(coordinates(x), kinetic = m / 2.0f32 * dot(x).powi(2))]
pub struct S { pub m: f64 }
fn main() {}
