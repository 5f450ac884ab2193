// (3x)^80 has the exact coefficient 3^80 < 2^127, but its derivative's 80·3^80 does not fit:
// the error is at that power, not at the whole attribute.
#[eom::lagrangian(
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k / 2.0 * x.powi(2) + k * x.cos() * (1.0 + x.sin()) + k * (3.0 * x).powi(80),
)]
pub struct S { pub m: f64, pub k: f64 }
fn main() {}
