use eom::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k / 2.0 * x.powi(2),
    dissipation = c / 2.0 * x.powi(2),
)]
pub struct DampedByPosition {
    pub m: f64,
    pub k: f64,
    pub c: f64,
}

fn main() {}
