// `cross` takes two vectors.
#[eom::lagrangian(coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k * cross(x, x))]
pub struct S { pub m: f64, pub k: f64 }
fn main() {}
