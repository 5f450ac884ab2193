#[eom::lagrangian(coordinates(x), kinetic = 1e300 * m * dot(x).powi(2))]
pub struct S { pub m: f64 }
fn main() {}
