use eom::Lagrangian;

#[eom::lagrangian(
    coordinates(x, theta),
    inputs(f, y),
    kinetic = m / 2.0 * dot(x).powi(2) + j / 2.0 * dot(theta).powi(2),
    potential = k / 2.0 * (x - y).powi(2) + kt / 2.0 * theta.powi(2) - m * g * x,
    dissipation = c / 2.0 * dot(x).powi(2),
    force(f, along = x + r * theta.sin()),
    generalized_force(theta = -0.1 * dot(theta)),
    equilibrium(x = m * g / k),
    crate = "::eom",
)]
pub struct Everything { pub m: f64, pub j: f64, pub k: f64, pub kt: f64, pub c: f64, pub g: f64, pub r: f64 }

fn main() {
    let model = Everything { m: 1.0, j: 0.5, k: 10.0, kt: 3.0, c: 0.2, g: 9.81, r: 0.1 };
    let linear = model.linearize().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(linear.dof(), 2);
    assert_eq!(Everything::INPUTS, ["f", "y"]);
}
