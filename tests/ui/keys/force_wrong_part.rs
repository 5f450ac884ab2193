#[eom::lagrangian(coordinates(x), inputs(f), kinetic = m / 2.0 * dot(x).powi(2), force(f, at = x))]
pub struct S { pub m: f64 }
fn main() {}
