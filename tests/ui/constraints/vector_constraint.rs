#[eom::lagrangian(coordinates(x, y), kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)), constraints([x, y]))]
pub struct S { pub m: f64, pub l: f64 }
fn main() {}
