// `*` of two vectors is neither product: the error is at the `*` and names both types.
#[eom::lagrangian(coordinates(x), kinetic = m / 2.0 * dot(x).powi(2), potential = k * ([x, 0.0] * [1.0, 0.0]).x())]
pub struct S { pub m: f64, pub k: f64 }
fn main() {}
