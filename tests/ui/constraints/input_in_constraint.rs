#[eom::lagrangian(coordinates(x, y), inputs(u), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)), force(u, along = x), constraints(x - l * u))]
pub struct S { pub m: f64, pub l: f64 }
fn main() {}
