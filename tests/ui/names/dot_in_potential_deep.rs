// A velocity deep inside the potential energy: the error is at that `dot(y)`.
#[eom::lagrangian(
    coordinates(x, y),
    kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2)),
    potential = k / 2.0 * (x.powi(2) + y.powi(2))
        + m * g * l * (1.0 - (x - y).cos() * (1.0 + (x * y).sin() / (2.0 + dot(y) * y.cos()))),
)]
pub struct S { pub m: f64, pub k: f64, pub g: f64, pub l: f64 }
fn main() {}
