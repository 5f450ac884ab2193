#[eom::lagrangian(coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), damping = c)]
pub struct S { pub m: f64, pub c: f64 }
fn main() {}
