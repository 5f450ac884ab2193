#[eom::lagrangian(coordinates(x), kinetic = m / 2.0 * dot(x).powi(2))]
pub struct S { pub m: f32 }
fn main() {}
