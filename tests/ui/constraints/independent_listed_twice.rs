#[eom::lagrangian(coordinates(x, y, z), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2) + dot(z).powi(2)), constraints(x.powi(2) + y.powi(2) + z.powi(2) - l.powi(2)), independent(x, x))]
pub struct S { pub m: f64, pub l: f64 }
fn main() {}
