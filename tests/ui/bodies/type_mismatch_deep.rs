// A vector where a scalar is needed, deep inside a long potential: the error is at the `*`
// that multiplies the two vectors, not at the potential.
#[eom::lagrangian(
    coordinates(x, y),
    define(p = [x, y, 0.0]),
    kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)),
    potential = k / 2.0 * (x.powi(2) + y.powi(2))
        + m * g * l * (1.0 - (x - y).cos() * (1.0 + (x * y).sin() / (2.0 + p * p))),
)]
pub struct S { pub m: f64, pub k: f64, pub g: f64, pub l: f64 }
fn main() {}
