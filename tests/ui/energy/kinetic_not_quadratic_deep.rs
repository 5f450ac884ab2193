// One term of a long kinetic energy is quartic in a velocity: the error is at `dot(y).powi(4)`,
// not at the whole kinetic energy.
#[eom::lagrangian(
    coordinates(x, y),
    kinetic = m / 2.0 * (dot(x).powi(2) + dot(y).powi(2))
        + m * l * x.cos() * dot(x) * dot(y)
        + a * (1.0 + y.sin().powi(2)) * dot(y).powi(4),
    potential = k / 2.0 * (x.powi(2) + y.powi(2)),
)]
pub struct S { pub m: f64, pub l: f64, pub a: f64, pub k: f64 }
fn main() {}
