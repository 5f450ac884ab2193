// M = ∂²T/∂q̇² = m + 12 a dot(x)² depends on the velocity: no M(q) exists.
#[eom::lagrangian(
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2) + a * dot(x).powi(4),
    potential = k / 2.0 * x.powi(2),
)]
pub struct Stiffening { pub m: f64, pub a: f64, pub k: f64 }

fn main() {}
