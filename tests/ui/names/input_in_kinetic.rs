#[eom::lagrangian(coordinates(x), inputs(u), kinetic = m / 2.0 * dot(x).powi(2) + u)]
pub struct S { pub m: f64 }
fn main() {}
