use eom::Lagrangian;

// Functions as calls, powf, sqrt, the path to PI; θ from the upward vertical, so θ = π hangs.
#[eom::lagrangian(
    coordinates(theta, r),
    kinetic = m / 2.0 * (powi(dot(r), 2) + r.powi(2) * dot(theta).powi(2)),
    potential = m * g * r * cos(theta) + k / 2.0 * powf(sqrt((r - l0).powi(2)), 2.0),
    equilibrium(theta = std::f64::consts::PI, r = l0 + m * g / k),
)]
pub struct Hanging { pub m: f64, pub g: f64, pub k: f64, pub l0: f64 }

fn main() {
    let lin = Hanging { m: 1.0, g: 9.81, k: 100.0, l0: 1.0 }.linearize().unwrap_or_else(|e| panic!("{e}"));
    let r = 1.0 + 9.81 / 100.0;
    assert!((lin.stiffness()[(0, 0)] - 9.81 * r).abs() < 1e-12);
    assert!((lin.stiffness()[(1, 1)] - 100.0).abs() < 1e-12);
}
